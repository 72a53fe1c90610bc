//! The materials of the USD layer ([`super::usda`]): a `UsdPreviewSurface` per source
//! material under `/explosion/Looks` (under the default prim, so a reference to it
//! brings them along), its `diffuseColor` and `opacity` the base colour factor, a
//! `UsdUVTexture` reading the base colour texture copied beside the layer as the OBJ
//! base mesh copies it (scaled by the factor); each bound to its fragments' faces by a
//! `GeomSubset` of family `materialBind`. Fragments without a material get no subset.

use std::io::Write;
use std::path::{Path, PathBuf};

use exploder_sim::subdivide::Look;

use super::base_mesh::texture_paths;
use super::look::Materials;

/// The materials, their prim names and their textures' files.
#[derive(Default)]
pub struct UsdLook {
    /// One file per distinct base colour texture, in [`Materials::images`] order.
    pub textures: Vec<PathBuf>,
    materials: Materials,
    /// Unique USD identifiers, in `materials.materials` order.
    names: Vec<String>,
}

impl UsdLook {
    /// The look of `fragments` fragments of `look` in the layer at `out`; `uv`: whether
    /// the layer has texture coordinates (a texture needs them).
    pub fn plan(out: &Path, look: Option<&Look>, fragments: usize, uv: bool) -> UsdLook {
        let Some(look) = look else {
            return UsdLook::default();
        };
        let materials = Materials::of(look, fragments, uv);
        let mut names: Vec<String> = Vec::new();
        for (k, m) in materials.materials.iter().enumerate() {
            let mut name = identifier(&m.name);
            if names.contains(&name) || name == "Looks" {
                name = format!("{name}_{k}");
            }
            names.push(name);
        }
        UsdLook {
            textures: texture_paths(out, &materials),
            materials,
            names,
        }
    }

    /// How many materials the layer holds.
    pub fn materials(&self) -> usize {
        self.names.len()
    }

    /// The encoded bytes of texture `k`.
    pub fn texture(&self, k: usize) -> &[u8] {
        &self.materials.images[k].encoded
    }

    /// About how many bytes the look takes in the layer and beside it.
    pub fn estimated_len(&self) -> u64 {
        let images: u64 = self.materials.image_lens().iter().sum();
        images + 8 * self.materials.of_fragment.len() as u64 + 2048 * self.names.len() as u64
    }

    /// The materials as both layers describe them, in `Looks` order.
    pub fn entries(&self) -> Vec<Entry<'_>> {
        let of = &self.materials.of_fragment;
        self.names
            .iter()
            .enumerate()
            .map(|(k, name)| {
                let m = &self.materials.materials[k];
                Entry {
                    name,
                    faces: (0..of.len()).filter(|&i| of[i] == Some(k)).collect(),
                    factor: m.base_color_factor,
                    texture: m.image.map(|i| {
                        self.textures[i]
                            .file_name()
                            .map_or(String::new(), |n| n.to_string_lossy().into_owned())
                    }),
                }
            })
            .collect()
    }

    /// Writes the subsets and the `Looks` scope, inside the mesh's braces.
    pub fn write(&self, w: &mut impl Write) -> std::io::Result<()> {
        if self.names.is_empty() {
            return Ok(());
        }
        writeln!(
            w,
            "    uniform token subsetFamily:materialBind:familyType = \"nonOverlapping\""
        )?;
        let entries = self.entries();
        for e in entries.iter().filter(|e| !e.faces.is_empty()) {
            let name = e.name;
            writeln!(w, "\n    def GeomSubset \"{name}\" (")?;
            writeln!(
                w,
                "        prepend apiSchemas = [\"MaterialBindingAPI\"]\n    )\n    {{"
            )?;
            writeln!(w, "        uniform token elementType = \"face\"")?;
            writeln!(w, "        uniform token familyName = \"materialBind\"")?;
            write!(w, "        int[] indices = [")?;
            for (n, i) in e.faces.iter().enumerate() {
                match n {
                    0 => write!(w, "{i}")?,
                    _ => write!(w, ", {i}")?,
                }
            }
            writeln!(w, "]")?;
            writeln!(
                w,
                "        rel material:binding = </explosion/Looks/{name}>\n    }}"
            )?;
        }
        writeln!(w, "\n    def Scope \"Looks\"\n    {{")?;
        for e in &entries {
            write_material(w, e)?;
        }
        writeln!(w, "    }}\n")
    }
}

/// One material of the layer: its prim name, its faces (the subset's indices), its base
/// colour factor and its texture's file name beside the layer.
pub struct Entry<'a> {
    /// A unique USD identifier.
    pub name: &'a str,
    /// The faces (fragments) bound to it.
    pub faces: Vec<usize>,
    /// Linear RGBA.
    pub factor: [f32; 4],
    /// The base colour texture's file name.
    pub texture: Option<String>,
}

/// Writes material `e`: its surface and, with a texture, the texture and its reader.
fn write_material(w: &mut impl Write, e: &Entry) -> std::io::Result<()> {
    let at = format!("/explosion/Looks/{}", e.name);
    let [r, g, b, a] = e.factor;
    writeln!(w, "        def Material \"{}\"\n        {{", e.name)?;
    writeln!(
        w,
        "            token outputs:surface.connect = <{at}/surface.outputs:surface>"
    )?;
    writeln!(w, "\n            def Shader \"surface\"\n            {{")?;
    writeln!(
        w,
        "                uniform token info:id = \"UsdPreviewSurface\""
    )?;
    match e.texture {
        Some(_) => writeln!(
            w,
            "                color3f inputs:diffuseColor.connect = <{at}/texture.outputs:rgb>"
        )?,
        None => writeln!(
            w,
            "                color3f inputs:diffuseColor = ({r}, {g}, {b})"
        )?,
    }
    writeln!(w, "                float inputs:opacity = {a}")?;
    writeln!(w, "                token outputs:surface\n            }}")?;
    if let Some(file) = &e.texture {
        writeln!(w, "\n            def Shader \"st\"\n            {{")?;
        writeln!(
            w,
            "                uniform token info:id = \"UsdPrimvarReader_float2\""
        )?;
        writeln!(w, "                string inputs:varname = \"st\"")?;
        writeln!(w, "                float2 outputs:result\n            }}")?;
        writeln!(w, "\n            def Shader \"texture\"\n            {{")?;
        writeln!(
            w,
            "                uniform token info:id = \"UsdUVTexture\""
        )?;
        writeln!(
            w,
            "                asset inputs:file = {}",
            asset_path(file)
        )?;
        writeln!(
            w,
            "                float4 inputs:scale = ({r}, {g}, {b}, {a})"
        )?;
        writeln!(
            w,
            "                token inputs:sourceColorSpace = \"sRGB\""
        )?;
        writeln!(
            w,
            "                float2 inputs:st.connect = <{at}/st.outputs:result>"
        )?;
        writeln!(w, "                token inputs:wrapS = \"repeat\"")?;
        writeln!(w, "                token inputs:wrapT = \"repeat\"")?;
        writeln!(w, "                float3 outputs:rgb\n            }}")?;
    }
    writeln!(w, "        }}")
}

/// A USD prim name for `name`: letters, digits and `_`, not starting with a digit.
fn identifier(name: &str) -> String {
    let mut id: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
        .collect();
    if id.is_empty() || id.starts_with(|c: char| c.is_ascii_digit()) {
        id.insert(0, '_');
    }
    id
}

/// The asset path of `file` beside the layer: `@./file@`, or `@@@./file@@@` when the
/// name holds an `@` (which would end the short form).
fn asset_path(file: &str) -> String {
    match file.contains('@') {
        true => format!("@@@./{file}@@@"),
        false => format!("@./{file}@"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_usd_identifiers() {
        assert_eq!(identifier("checker"), "checker");
        assert_eq!(identifier("Mat.001 red"), "Mat_001_red");
        assert_eq!(identifier("1st"), "_1st");
        assert_eq!(identifier(""), "_");
        assert_eq!(asset_path("x_0.png"), "@./x_0.png@");
        assert_eq!(asset_path("a@b_0.png"), "@@@./a@b_0.png@@@");
    }
}
