//! A prim being described in a crate file ([`super::usdc_crate`]): its path, and the
//! names of its properties and children in the order the text layer lists them (the
//! `properties` and `primChildren` fields), written as its spec when closed.

use std::io::{self, Write};

use super::usdc_crate::{Crate, PathId, Rep, SpecType};

/// A prim's path and the names its spec will list.
pub struct Prim {
    /// The prim's path.
    pub path: PathId,
    props: Vec<String>,
    /// Child prims' names, in order (pushed by the caller, which may describe them in
    /// another order).
    pub children: Vec<String>,
}

impl Prim {
    /// The prim `name` under `parent`.
    pub fn new(c: &mut Crate, parent: PathId, name: &str) -> Prim {
        Prim {
            path: c.prim_path(parent, name),
            props: Vec::new(),
            children: Vec::new(),
        }
    }

    /// Names property `name` (its place in the order) without its spec yet.
    pub fn declare(&mut self, c: &mut Crate, name: &str) -> PathId {
        self.props.push(name.to_owned());
        c.property_path(self.path, name)
    }

    /// The attribute `name` of type `type_name` holding `fields`.
    pub fn attr(
        &mut self,
        c: &mut Crate,
        name: &str,
        type_name: &str,
        fields: &[(&str, Rep)],
    ) -> PathId {
        let path = self.declare(c, name);
        define(c, path, type_name, fields);
        path
    }

    /// A `uniform` attribute `name` of type `type_name` whose default is `value`.
    pub fn uniform(&mut self, c: &mut Crate, name: &str, type_name: &str, value: Rep) {
        let fields = [("variability", Crate::uniform()), ("default", value)];
        self.attr(c, name, type_name, &fields);
    }

    /// A `uniform token` attribute.
    pub fn uniform_token(&mut self, c: &mut Crate, name: &str, value: &str) {
        let v = c.token_value(value);
        self.uniform(c, name, "token", v);
    }

    /// The attribute `name.connect = <target>`.
    pub fn connect(
        &mut self,
        c: &mut Crate,
        w: &mut impl Write,
        name: &str,
        type_name: &str,
        target: PathId,
    ) -> io::Result<()> {
        let list = c.explicit_path(w, target)?;
        self.attr(c, name, type_name, &[("connectionPaths", list)]);
        Ok(())
    }

    /// The relationship `rel name = <target>` (uniform, as the text format's `rel`).
    pub fn rel(
        &mut self,
        c: &mut Crate,
        w: &mut impl Write,
        name: &str,
        target: PathId,
    ) -> io::Result<()> {
        let list = c.explicit_path(w, target)?;
        let path = self.declare(c, name);
        let fields = [("targetPaths", list), ("variability", Crate::uniform())];
        c.spec(path, SpecType::Relationship, &fields);
        Ok(())
    }

    /// Writes the prim's spec: `def type_name`, its property and child names and
    /// `fields`.
    pub fn close(
        self,
        c: &mut Crate,
        w: &mut impl Write,
        type_name: &str,
        fields: &[(&str, Rep)],
    ) -> io::Result<()> {
        let mut all = vec![
            ("specifier", Crate::def()),
            ("typeName", c.token_value(type_name)),
        ];
        all.extend_from_slice(fields);
        if !self.props.is_empty() {
            all.push(("properties", c.token_vector(w, &self.props)?));
        }
        if !self.children.is_empty() {
            all.push(("primChildren", c.token_vector(w, &self.children)?));
        }
        c.spec(self.path, SpecType::Prim, &all);
        Ok(())
    }
}

/// Writes the spec of attribute `path` of type `type_name` holding `fields`.
pub fn define(c: &mut Crate, path: PathId, type_name: &str, fields: &[(&str, Rep)]) {
    let mut all = vec![("typeName", c.token_value(type_name))];
    all.extend_from_slice(fields);
    c.spec(path, SpecType::Attribute, &all);
}
