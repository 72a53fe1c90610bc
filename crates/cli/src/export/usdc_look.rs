//! The materials of the crate layer: the same prims as the text layer's
//! ([`super::usda_look`], from the same [`UsdLook::entries`]): a `GeomSubset` per
//! material with faces, bound by `material:binding`, and the `Looks` scope of
//! `UsdPreviewSurface` materials reading the base colour texture beside the layer.

use std::io::{self, Write};

use super::usda_look::{Entry, UsdLook};
use super::usdc_crate::{Crate, PathId};
use super::usdc_prim::Prim;

/// Describes the look's family type, subsets and `Looks` under `mesh`.
pub fn write(c: &mut Crate, w: &mut impl Write, mesh: &mut Prim, look: &UsdLook) -> io::Result<()> {
    let entries = look.entries();
    if entries.is_empty() {
        return Ok(());
    }
    mesh.uniform_token(c, "subsetFamily:materialBind:familyType", "nonOverlapping");
    let mut looks = Prim::new(c, mesh.path, "Looks");
    let mut materials = Vec::new();
    for e in &entries {
        looks.children.push(e.name.to_owned());
        materials.push(material(c, w, looks.path, e)?);
    }
    for (e, &m) in entries.iter().zip(&materials) {
        if e.faces.is_empty() {
            continue;
        }
        mesh.children.push(e.name.to_owned());
        let mut subset = Prim::new(c, mesh.path, e.name);
        subset.uniform_token(c, "elementType", "face");
        subset.uniform_token(c, "familyName", "materialBind");
        let faces = c.ints(w, e.faces.iter().map(|&i| i as i32))?;
        subset.attr(c, "indices", "int[]", &[("default", faces)]);
        subset.rel(c, w, "material:binding", m)?;
        let schemas = c.prepend_tokens(w, &["MaterialBindingAPI"])?;
        subset.close(c, w, "GeomSubset", &[("apiSchemas", schemas)])?;
    }
    mesh.children.push("Looks".into());
    looks.close(c, w, "Scope", &[])
}

/// Describes material `e` under `looks`; returns its path.
fn material(c: &mut Crate, w: &mut impl Write, looks: PathId, e: &Entry) -> io::Result<PathId> {
    let mut m = Prim::new(c, looks, e.name);
    let [r, g, b, a] = e.factor;
    let mut surface = Prim::new(c, m.path, "surface");
    m.children.push("surface".into());
    let rgb = match &e.texture {
        Some(file) => Some(texture(c, w, &mut m, file, e.factor)?),
        None => None,
    };
    surface.uniform_token(c, "info:id", "UsdPreviewSurface");
    match rgb {
        Some(rgb) => surface.connect(c, w, "inputs:diffuseColor", "color3f", rgb)?,
        None => {
            let colour = c.floats(w, &[r, g, b])?;
            surface.attr(c, "inputs:diffuseColor", "color3f", &[("default", colour)]);
        }
    }
    surface.attr(
        c,
        "inputs:opacity",
        "float",
        &[("default", Crate::float(a))],
    );
    let out = surface.attr(c, "outputs:surface", "token", &[]);
    surface.close(c, w, "Shader", &[])?;
    m.connect(c, w, "outputs:surface", "token", out)?;
    let path = m.path;
    m.close(c, w, "Material", &[])?;
    Ok(path)
}

/// Describes the `st` reader and the `texture` shader of `file` under `m`; returns the
/// texture's `outputs:rgb`.
fn texture(
    c: &mut Crate,
    w: &mut impl Write,
    m: &mut Prim,
    file: &str,
    factor: [f32; 4],
) -> io::Result<PathId> {
    let mut st = Prim::new(c, m.path, "st");
    m.children.push("st".into());
    st.uniform_token(c, "info:id", "UsdPrimvarReader_float2");
    let name = c.string("st");
    st.attr(c, "inputs:varname", "string", &[("default", name)]);
    let uv = st.attr(c, "outputs:result", "float2", &[]);
    st.close(c, w, "Shader", &[])?;
    let mut t = Prim::new(c, m.path, "texture");
    m.children.push("texture".into());
    t.uniform_token(c, "info:id", "UsdUVTexture");
    let asset = c.asset(&format!("./{file}"));
    t.attr(c, "inputs:file", "asset", &[("default", asset)]);
    let scale = c.floats(w, &factor)?;
    t.attr(c, "inputs:scale", "float4", &[("default", scale)]);
    let srgb = c.token_value("sRGB");
    t.attr(c, "inputs:sourceColorSpace", "token", &[("default", srgb)]);
    t.connect(c, w, "inputs:st", "float2", uv)?;
    for wrap in ["inputs:wrapS", "inputs:wrapT"] {
        let repeat = c.token_value("repeat");
        t.attr(c, wrap, "token", &[("default", repeat)]);
    }
    let rgb = t.attr(c, "outputs:rgb", "float3", &[]);
    t.close(c, w, "Shader", &[])?;
    Ok(rgb)
}
