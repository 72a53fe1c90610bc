//! OBJ materials: the `.mtl` files a model names (`mtllib`), parsed by `tobj`, and their
//! `Kd` (with `d` as alpha) and `map_Kd` textures.
//!
//! `.mtl` files are read only for models on disk, by the folder rule of the OBJ; a
//! texture must stay inside the folder of the `.mtl` that names it (else an error). A
//! missing or broken `.mtl` or texture is a warning naming the file, and the model loads
//! without it: many OBJ files name an `.mtl` that was never shipped with them.

use std::path::Path;
use std::sync::Arc;

use super::files::{FileRef, LoadOptions, read_ref};
use super::surface::{Material, Texture};
use crate::error::{Result, SimError};

/// A parsed `.mtl` file: what `tobj` gets back when the cleaned OBJ names it.
pub(super) type Library = tobj::MTLLoadResult;

/// The materials of one `.mtl` file, as `tobj` merges them.
type Materials = <Library as IntoIterator>::Item;

/// Reads and parses the `.mtl` file `file` that line `lineno` of the OBJ at `model` names;
/// one that cannot be read or parsed gives no materials and a warning.
pub(super) fn read_library(
    model: &Path,
    lineno: usize,
    file: &FileRef,
    options: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<Materials> {
    let at = |reason: String| {
        SimError::mesh(
            model,
            format!("line {lineno}: mtllib {:?}: {reason}", file.uri),
        )
    };
    let parsed = match read_ref(model, file, options) {
        Err(e @ SimError::OutsideFolder { .. }) => return Err(e),
        Err(e) => Err(at(format!("{e}; loaded without its materials"))),
        Ok(bytes) => tobj::load_mtl_buf(&mut bytes.as_slice())
            .map_err(|e| at(format!("{e}; loaded without its materials"))),
    };
    Ok(parsed.unwrap_or_else(|e| {
        warnings.push(e.to_string());
        Default::default()
    }))
}

/// The materials `tobj` collected, in its order (the models' `material_id` index them),
/// with their textures read relative to the `.mtl` file that defines them.
///
/// `tobj` does not say which `.mtl` a material came from, so a texture is looked up in
/// the folders of the libraries in order; libraries in other folders than the model's
/// are rare, and every candidate is held to its own folder rule.
pub(super) fn materials(
    model: &Path,
    libraries: &[(usize, FileRef)],
    found: &[tobj::Material],
    options: &LoadOptions,
    warnings: &mut Vec<String>,
) -> Result<Vec<Material>> {
    let mut textures: Vec<(String, Arc<Texture>)> = Vec::new();
    found
        .iter()
        .map(|m| {
            let [r, g, b] = m.diffuse.unwrap_or([1.0; 3]);
            let alpha = m.dissolve.unwrap_or(1.0);
            let factor = [r, g, b, alpha].map(|c| if c.is_finite() { c } else { 1.0 });
            let texture = match &m.diffuse_texture {
                Some(map) => {
                    // Options (`-s 1 1 1`, `-bm 0.5`) come first; the file name is last.
                    let name = map.split_whitespace().last().unwrap_or_default();
                    if let Some((_, t)) = textures.iter().find(|(n, _)| n == name) {
                        Some(t.clone())
                    } else {
                        match texture(model, libraries, &m.name, name, options) {
                            Ok(t) => {
                                let t = Arc::new(t);
                                textures.push((name.to_owned(), t.clone()));
                                Some(t)
                            }
                            Err(e @ SimError::OutsideFolder { .. }) => return Err(e),
                            Err(e) => {
                                warnings.push(format!("{e}; drawn in its Kd colour"));
                                None
                            }
                        }
                    }
                }
                None => None,
            };
            Ok(Material {
                name: m.name.clone(),
                base_color_factor: factor,
                base_color_texture: texture,
            })
        })
        .collect()
}

/// Reads and decodes `map_Kd` `name` of `material`.
fn texture(
    model: &Path,
    libraries: &[(usize, FileRef)],
    material: &str,
    name: &str,
    options: &LoadOptions,
) -> Result<Texture> {
    let what = format!("material '{material}': map_Kd");
    let err = |reason: String| SimError::mesh(model, format!("{what} {name:?}: {reason}"));
    let folder = model.parent().unwrap_or_else(|| Path::new(""));
    let mut first_error = None;
    for (_, lib) in libraries {
        let mtl = folder.join(&lib.path);
        let file = FileRef::resolve(&mtl, what.clone(), name, name, options)?;
        match read_ref(&mtl, &file, options) {
            Ok(bytes) => {
                let path = mtl.parent().unwrap_or(folder).join(&file.path);
                let shown = path.display().to_string();
                return Texture::decode(name.to_owned(), Some(path), bytes)
                    .map_err(|e| err(format!("texture {shown}: {e}")));
            }
            Err(e @ SimError::OutsideFolder { .. }) => return Err(e),
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    Err(match first_error {
        Some(e) => err(e.to_string()),
        None => err("no mtllib to resolve it against".into()),
    })
}
