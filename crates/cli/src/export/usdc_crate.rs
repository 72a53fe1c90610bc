//! The tables and values of a USD crate file (`.usdc`, docs/decisions.md "USD (issue
//! 25)"), written by our own code: values go to the file as they are made, at the
//! offset the writer has reached, and only their 8-byte `ValueRep`s, the tokens, paths
//! and specs stay in memory until [`Crate::finish`](super::usdc_sections) writes the
//! structural sections after them. Only the value kinds the export uses are here.

use std::collections::HashMap;
use std::io::{self, Write};

/// The crate version written: 0.8.0 holds every value kind used here and is read by
/// every `usd-core` and Blender since USD 20.x (newer versions add kinds we do not use).
pub const VERSION: [u8; 3] = [0, 8, 0];
/// `PXR-USDC`, the version, the table of contents' offset and eight reserved words.
pub const BOOTSTRAP_LEN: u64 = 88;

const ARRAY: u64 = 1 << 63;
const INLINED: u64 = 1 << 62;
const PAYLOAD: u64 = (1 << 48) - 1;

/// A value's type in its `ValueRep` (`crateDataTypes.h`'s numbering).
#[derive(Clone, Copy)]
enum Ty {
    Bool = 1,
    Int = 3,
    Float = 8,
    Double = 9,
    String = 10,
    Token = 11,
    AssetPath = 12,
    Vec2f = 20,
    Vec3f = 24,
    Vec4f = 28,
    TokenListOp = 32,
    PathListOp = 34,
    TokenVector = 41,
    Specifier = 42,
    Variability = 44,
    TimeSamples = 46,
    DoubleVector = 48,
}

/// A value as a field holds it: inlined, or the offset of its bytes in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rep(pub u64);

impl Rep {
    fn inline(ty: Ty, payload: u64) -> Rep {
        Rep(INLINED | (ty as u64) << 48 | (payload & PAYLOAD))
    }

    fn at(ty: Ty, offset: u64) -> Rep {
        Rep((ty as u64) << 48 | (offset & PAYLOAD))
    }

    fn array(ty: Ty, offset: u64) -> Rep {
        Rep(ARRAY | Rep::at(ty, offset).0)
    }
}

/// A spec's kind (`SdfSpecType`).
#[derive(Clone, Copy)]
pub enum SpecType {
    /// An attribute.
    Attribute = 1,
    /// A prim.
    Prim = 6,
    /// The layer's root `/`, holding its metadata.
    PseudoRoot = 7,
    /// A relationship.
    Relationship = 8,
}

/// A path in the layer: an index into the path table (0 is `/`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct PathId(pub u32);

/// The root path `/`.
pub const ROOT: PathId = PathId(0);

/// A node of the path tree: its last element and whether it names a property.
pub(super) struct Node {
    pub name: u32,
    pub property: bool,
    pub children: Vec<u32>,
}

/// The crate file being written: its offset and its tables.
pub struct Crate {
    /// Bytes written so far.
    pub(super) pos: u64,
    pub(super) tokens: Vec<String>,
    token_ids: HashMap<String, u32>,
    /// Token index of each string value.
    pub(super) strings: Vec<u32>,
    /// (name token, value) per field.
    pub(super) fields: Vec<(u32, Rep)>,
    /// Field indices, each set ended by `u32::MAX`.
    pub(super) fieldsets: Vec<u32>,
    pub(super) nodes: Vec<Node>,
    /// (path, field set, spec type) per spec.
    pub(super) specs: Vec<(u32, u32, u32)>,
}

impl Crate {
    /// An empty layer whose first token is `first` (so that no property name has token
    /// index 0: the path table marks properties by a negative index).
    pub fn new(first: &str) -> Crate {
        let mut c = Crate {
            pos: 0,
            tokens: Vec::new(),
            token_ids: HashMap::new(),
            strings: Vec::new(),
            fields: Vec::new(),
            fieldsets: Vec::new(),
            nodes: Vec::new(),
            specs: Vec::new(),
        };
        let name = c.token(first);
        c.nodes.push(Node {
            name,
            property: false,
            children: Vec::new(),
        });
        c
    }

    /// Writes the bootstrap header, its table-of-contents offset 0 until
    /// [`Crate::finish`] patches it.
    pub fn bootstrap(&mut self, w: &mut impl Write) -> io::Result<()> {
        let mut boot = [0u8; BOOTSTRAP_LEN as usize];
        boot[..8].copy_from_slice(b"PXR-USDC");
        boot[8..11].copy_from_slice(&VERSION);
        self.put(w, &boot)
    }

    /// Writes `bytes` at the current offset.
    pub fn put(&mut self, w: &mut impl Write, bytes: &[u8]) -> io::Result<()> {
        w.write_all(bytes)?;
        self.pos += bytes.len() as u64;
        Ok(())
    }

    pub(super) fn put_u64(&mut self, w: &mut impl Write, v: u64) -> io::Result<()> {
        self.put(w, &v.to_le_bytes())
    }

    /// Pads to a multiple of 8 bytes, so that values start aligned.
    fn align(&mut self, w: &mut impl Write) -> io::Result<()> {
        let pad = (8 - self.pos % 8) % 8;
        self.put(w, &[0u8; 8][..pad as usize])
    }

    /// The index of token `s`, added if new.
    pub fn token(&mut self, s: &str) -> u32 {
        if let Some(&k) = self.token_ids.get(s) {
            return k;
        }
        let k = self.tokens.len() as u32;
        self.tokens.push(s.to_owned());
        self.token_ids.insert(s.to_owned(), k);
        k
    }

    /// The path of prim `name` under `parent`.
    pub fn prim_path(&mut self, parent: PathId, name: &str) -> PathId {
        self.node(parent, name, false)
    }

    /// The path of property `name` of prim `prim`.
    pub fn property_path(&mut self, prim: PathId, name: &str) -> PathId {
        self.node(prim, name, true)
    }

    fn node(&mut self, parent: PathId, name: &str, property: bool) -> PathId {
        let name = self.token(name);
        let id = self.nodes.len() as u32;
        self.nodes.push(Node {
            name,
            property,
            children: Vec::new(),
        });
        self.nodes[parent.0 as usize].children.push(id);
        PathId(id)
    }

    /// Adds the spec of `path` holding `fields` (name, value).
    pub fn spec(&mut self, path: PathId, kind: SpecType, fields: &[(&str, Rep)]) {
        let set = self.fieldsets.len() as u32;
        for &(name, rep) in fields {
            let name = self.token(name);
            self.fieldsets.push(self.fields.len() as u32);
            self.fields.push((name, rep));
        }
        self.fieldsets.push(u32::MAX);
        self.specs.push((path.0, set, kind as u32));
    }

    /// A token value.
    pub fn token_value(&mut self, s: &str) -> Rep {
        let t = self.token(s);
        Rep::inline(Ty::Token, t.into())
    }

    /// A string value.
    pub fn string(&mut self, s: &str) -> Rep {
        let t = self.token(s);
        self.strings.push(t);
        Rep::inline(Ty::String, self.strings.len() as u64 - 1)
    }

    /// An asset path value.
    pub fn asset(&mut self, s: &str) -> Rep {
        let t = self.token(s);
        Rep::inline(Ty::AssetPath, t.into())
    }

    /// A bool value.
    pub fn bool(v: bool) -> Rep {
        Rep::inline(Ty::Bool, v.into())
    }

    /// A float value.
    pub fn float(v: f32) -> Rep {
        Rep::inline(Ty::Float, v.to_bits().into())
    }

    /// `def` (`SdfSpecifierDef`).
    pub fn def() -> Rep {
        Rep::inline(Ty::Specifier, 0)
    }

    /// `uniform` (`SdfVariabilityUniform`).
    pub fn uniform() -> Rep {
        Rep::inline(Ty::Variability, 1)
    }

    /// A double value.
    pub fn double(&mut self, w: &mut impl Write, v: f64) -> io::Result<Rep> {
        self.align(w)?;
        let rep = Rep::at(Ty::Double, self.pos);
        self.put(w, &v.to_le_bytes())?;
        Ok(rep)
    }

    /// A `float3`/`color3f` (`Vec4f` for four) value.
    pub fn floats(&mut self, w: &mut impl Write, v: &[f32]) -> io::Result<Rep> {
        self.align(w)?;
        let ty = if v.len() == 4 { Ty::Vec4f } else { Ty::Vec3f };
        let rep = Rep::at(ty, self.pos);
        for c in v {
            self.put(w, &c.to_le_bytes())?;
        }
        Ok(rep)
    }

    /// Starts an array of `count` elements of `ty` (its bytes follow through
    /// [`Crate::put`]); an empty array has no bytes.
    fn array(&mut self, w: &mut impl Write, ty: Ty, count: usize) -> io::Result<Rep> {
        if count == 0 {
            return Ok(Rep(ARRAY | (ty as u64) << 48));
        }
        self.align(w)?;
        let rep = Rep::array(ty, self.pos);
        self.put_u64(w, count as u64)?;
        Ok(rep)
    }

    /// An `int[]` value.
    pub fn ints(
        &mut self,
        w: &mut impl Write,
        v: impl ExactSizeIterator<Item = i32>,
    ) -> io::Result<Rep> {
        let rep = self.array(w, Ty::Int, v.len())?;
        let bytes: Vec<u8> = v.flat_map(i32::to_le_bytes).collect();
        self.put(w, &bytes)?;
        Ok(rep)
    }

    /// A `float2[]` (`Vec2f`) or `float3[]` (`Vec3f`) value of `count` elements of `N`
    /// floats.
    pub fn vec_array<const N: usize>(
        &mut self,
        w: &mut impl Write,
        count: usize,
        v: impl Iterator<Item = [f32; N]>,
        buf: &mut Vec<u8>,
    ) -> io::Result<Rep> {
        let ty = if N == 2 { Ty::Vec2f } else { Ty::Vec3f };
        let rep = self.array(w, ty, count)?;
        buf.clear();
        buf.extend(v.take(count).flatten().flat_map(f32::to_le_bytes));
        self.put(w, buf)?;
        Ok(rep)
    }

    fn indices(&mut self, w: &mut impl Write, ty: Ty, v: &[u32]) -> io::Result<Rep> {
        self.align(w)?;
        let rep = Rep::at(ty, self.pos);
        self.put_u64(w, v.len() as u64)?;
        for i in v {
            self.put(w, &i.to_le_bytes())?;
        }
        Ok(rep)
    }

    /// A `token[]` field value (`primChildren`, `properties`).
    pub fn token_vector(&mut self, w: &mut impl Write, v: &[String]) -> io::Result<Rep> {
        let t: Vec<u32> = v.iter().map(|s| self.token(s)).collect();
        self.indices(w, Ty::TokenVector, &t)
    }

    /// `prepend apiSchemas = [v]`: a token list op of prepended items.
    pub fn prepend_tokens(&mut self, w: &mut impl Write, v: &[&str]) -> io::Result<Rep> {
        let t: Vec<u32> = v.iter().map(|s| self.token(s)).collect();
        let rep = self.prefixed(w, Ty::TokenListOp, 1 << 5)?;
        self.put_u64(w, t.len() as u64)?;
        for i in t {
            self.put(w, &i.to_le_bytes())?;
        }
        Ok(rep)
    }

    /// `= <target>` of a relationship or a connection: an explicit path list op.
    pub fn explicit_path(&mut self, w: &mut impl Write, target: PathId) -> io::Result<Rep> {
        let rep = self.prefixed(w, Ty::PathListOp, 0b11)?;
        self.put_u64(w, 1)?;
        self.put(w, &target.0.to_le_bytes())?;
        Ok(rep)
    }

    /// Starts a list op: its header byte of which lists follow.
    fn prefixed(&mut self, w: &mut impl Write, ty: Ty, header: u8) -> io::Result<Rep> {
        self.align(w)?;
        let rep = Rep::at(ty, self.pos);
        self.put(w, &[header])?;
        Ok(rep)
    }

    /// The time samples `values` at time codes `times`: the times as a double vector,
    /// then at the value's offset a relative jump (8) to the times' rep, that rep, a
    /// jump (8) to the sample count and one rep per sample.
    pub fn time_samples(
        &mut self,
        w: &mut impl Write,
        times: &[f64],
        values: &[Rep],
    ) -> io::Result<Rep> {
        self.align(w)?;
        let times_rep = Rep::at(Ty::DoubleVector, self.pos);
        self.put_u64(w, times.len() as u64)?;
        for t in times {
            self.put(w, &t.to_le_bytes())?;
        }
        self.align(w)?;
        let rep = Rep::at(Ty::TimeSamples, self.pos);
        self.put_u64(w, 8)?;
        self.put_u64(w, times_rep.0)?;
        self.put_u64(w, 8)?;
        self.put_u64(w, values.len() as u64)?;
        for v in values {
            self.put_u64(w, v.0)?;
        }
        Ok(rep)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn time_samples_jump_to_the_times_then_to_one_rep_per_sample() {
        let mut c = Crate::new("a");
        let mut out = Vec::new();
        c.bootstrap(&mut out).unwrap();
        assert_eq!(out[..16], *b"PXR-USDC\0\x08\0\0\0\0\0\0");
        assert_eq!(out.len(), 88);
        let rep = c
            .time_samples(&mut out, &[0.0, 1.0], &[Rep(7), Rep(9)])
            .unwrap();
        // The times at 88 (a double vector), the samples after them at 112.
        assert_eq!(rep, Rep(46 << 48 | 112));
        let u = |at: usize| u64::from_le_bytes(out[at..at + 8].try_into().unwrap());
        assert_eq!([u(88), u(96), u(104)], [2, 0f64.to_bits(), 1f64.to_bits()]);
        let samples = [u(112), u(120), u(128), u(136), u(144), u(152)];
        assert_eq!(samples, [8, 48 << 48 | 88, 8, 2, 7, 9]);
        assert_eq!(out.len(), 160);
    }

    #[test]
    fn small_values_are_inlined_and_arrays_written_after_their_count() {
        let mut c = Crate::new("a");
        assert_eq!(c.token_value("a"), Rep(1 << 62 | 11 << 48));
        assert_eq!(Crate::float(1.0), Rep(1 << 62 | 8 << 48 | 0x3f80_0000));
        let mut out = vec![0u8; 3];
        c.pos = 3;
        let rep = c.ints(&mut out, [5, -1].into_iter()).unwrap();
        assert_eq!(rep, Rep(1 << 63 | 3 << 48 | 8), "aligned to 8");
        assert_eq!(
            out[8..],
            [2, 0, 0, 0, 0, 0, 0, 0, 5, 0, 0, 0, 255, 255, 255, 255]
        );
    }
}
