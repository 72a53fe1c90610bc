//! The look of glTF primitives: `TEXCOORD_0`, `NORMAL` and the material's
//! `baseColorFactor` and `baseColorTexture` (its image read by the folder rule, from a
//! file, a `data:` URI or a buffer view, and decoded with `image`).
//!
//! Only `TEXCOORD_0` is read; a base colour texture on another set is refused. Samplers
//! are not read: textures repeat and are filtered linearly with mipmaps. A texture that
//! cannot be read or decoded is a warning naming it (the material keeps its factor); one
//! outside the model's folder is an error, as for buffers.

use std::collections::HashMap;
use std::path::Path;
use std::sync::Arc;

use glam::{Mat3, Mat4, Vec2, Vec3};
use gltf::accessor::{DataType, Dimensions};

use super::files::LoadOptions;
use super::gltf_loader::{ReadFile, elements, external};
use super::surface::{Material, SurfaceBuilder, Texture};
use crate::error::{Result, SimError};

/// Reads the look of each primitive and collects it per triangle.
pub(super) struct GltfLook<'a, 'r> {
    pub(super) surface: SurfaceBuilder,
    document: &'a gltf::Document,
    buffers: &'a [Vec<u8>],
    model: &'a Path,
    options: &'a LoadOptions,
    read: &'a mut ReadFile<'r>,
    /// glTF material index → index in the surface's materials.
    materials: HashMap<usize, u32>,
    /// glTF image index → decoded texture.
    textures: HashMap<usize, Arc<Texture>>,
}

/// The per-vertex attributes of one primitive.
pub(super) struct Attributes {
    uv: Option<Vec<Vec2>>,
    normal: Option<Vec<Vec3>>,
    material: Option<u32>,
}

impl<'a, 'r> GltfLook<'a, 'r> {
    pub(super) fn new(
        document: &'a gltf::Document,
        buffers: &'a [Vec<u8>],
        model: &'a Path,
        options: &'a LoadOptions,
        read: &'a mut ReadFile<'r>,
    ) -> Self {
        GltfLook {
            surface: SurfaceBuilder::default(),
            document,
            buffers,
            model,
            options,
            read,
            materials: HashMap::new(),
            textures: HashMap::new(),
        }
    }

    /// Reads `prim`'s texture coordinates, normals (into world space by `world`) and
    /// material; `vertices` is its POSITION count.
    pub(super) fn attributes(
        &mut self,
        what: &str,
        prim: &gltf::Primitive<'_>,
        world: Mat4,
        vertices: usize,
    ) -> Result<Attributes> {
        let err = |reason: String| SimError::mesh(self.model, format!("{what}: {reason}"));
        let uv = match prim.get(&gltf::Semantic::TexCoords(0)) {
            Some(acc) => Some(texcoords(&acc, self.buffers, vertices).map_err(err)?),
            None => None,
        };
        let normal = match prim.get(&gltf::Semantic::Normals) {
            Some(acc) => Some(normals(&acc, self.buffers, vertices, world).map_err(err)?),
            None => None,
        };
        let material = match prim.material().index() {
            Some(i) => Some(self.material(&prim.material(), i)?),
            None => None,
        };
        Ok(Attributes {
            uv,
            normal,
            material,
        })
    }

    /// Adds the look of one triangle with the primitive's vertex indices `t` (in the
    /// order the triangle is stored).
    pub(super) fn push(&mut self, a: &Attributes, t: [u32; 3]) {
        let at = |i: u32| i as usize;
        let uv =
            a.uv.as_ref()
                .map(|v| t.map(|i| v.get(at(i)).copied().unwrap_or_default()));
        let normal = a
            .normal
            .as_ref()
            .map(|v| t.map(|i| v.get(at(i)).copied().unwrap_or_default()));
        self.surface.push(uv, normal, a.material);
    }

    fn material(&mut self, m: &gltf::Material<'_>, index: usize) -> Result<u32> {
        if let Some(&i) = self.materials.get(&index) {
            return Ok(i);
        }
        let pbr = m.pbr_metallic_roughness();
        let factor = pbr
            .base_color_factor()
            .map(|c| if c.is_finite() { c } else { 1.0 });
        let name = m
            .name()
            .map_or_else(|| format!("material {index}"), str::to_owned);
        let texture = match pbr.base_color_texture() {
            Some(info) if info.tex_coord() != 0 => {
                return Err(SimError::mesh(
                    self.model,
                    format!(
                        "material {index}: the base colour texture uses TEXCOORD_{}; only TEXCOORD_0 is supported",
                        info.tex_coord()
                    ),
                ));
            }
            Some(info) => match self.texture(info.texture().source().index()) {
                Ok(t) => Some(t),
                Err(e @ SimError::OutsideFolder { .. }) => return Err(e),
                Err(e) => {
                    self.surface
                        .warnings
                        .push(format!("{e}; drawn in its baseColorFactor"));
                    None
                }
            },
            None => None,
        };
        let i = self.surface.add_material(Material {
            name,
            base_color_factor: factor,
            base_color_texture: texture,
        });
        self.materials.insert(index, i);
        Ok(i)
    }

    /// Image `index`, read and decoded once. The JSON is read directly: `gltf`'s
    /// `Image::source` panics on an image with neither URI nor buffer view.
    fn texture(&mut self, index: usize) -> Result<Arc<Texture>> {
        if let Some(t) = self.textures.get(&index) {
            return Ok(t.clone());
        }
        let what = format!("image {index}");
        let err = |reason: String| SimError::mesh(self.model, format!("{what}: {reason}"));
        let json = self.document.as_json();
        let image = json
            .images
            .get(index)
            .ok_or_else(|| err("does not exist".into()))?;
        let (name, file, bytes) = match (&image.uri, &image.buffer_view) {
            (Some(uri), _) => match external(self.model, what.clone(), uri, self.options)? {
                Some(file) => {
                    let bytes = (self.read)(&file).map_err(|e| match e {
                        SimError::OutsideFolder { .. } => e,
                        e => err(format!("{uri:?}: {e}")),
                    })?;
                    let path = self.model.parent().map(|p| p.join(&file.path));
                    (uri.clone(), path, bytes)
                }
                None => {
                    let source = gltf::buffer::Source::Uri(uri);
                    let data = gltf::buffer::Data::from_source_and_blob(source, None, &mut None)
                        .map_err(|e| err(format!("{e}")))?;
                    (what.clone(), None, data.0)
                }
            },
            (None, Some(view)) => {
                let view = self
                    .document
                    .views()
                    .nth(view.value())
                    .ok_or_else(|| err("its buffer view does not exist".into()))?;
                let bytes = self
                    .buffers
                    .get(view.buffer().index())
                    .and_then(|b| b.get(view.offset()..view.offset().checked_add(view.length())?))
                    .ok_or_else(|| err("its buffer view lies outside its buffer".into()))?;
                (what.clone(), None, bytes.to_vec())
            }
            (None, None) => return Err(err("has neither a URI nor a buffer view".into())),
        };
        let shown = file
            .as_ref()
            .map_or(name.clone(), |f| f.display().to_string());
        let texture =
            Texture::decode(name, file, bytes).map_err(|e| err(format!("texture {shown}: {e}")))?;
        let texture = Arc::new(texture);
        self.textures.insert(index, texture.clone());
        Ok(texture)
    }
}

/// `TEXCOORD_0` as floats: FLOAT, or normalised UNSIGNED_BYTE / UNSIGNED_SHORT, VEC2.
fn texcoords(
    acc: &gltf::Accessor<'_>,
    buffers: &[Vec<u8>],
    vertices: usize,
) -> std::result::Result<Vec<Vec2>, String> {
    let (size, scale) = match (acc.data_type(), acc.normalized()) {
        (DataType::F32, _) => (8, 0.0),
        (DataType::U8, true) => (2, 1.0 / 255.0),
        (DataType::U16, true) => (4, 1.0 / 65535.0),
        (t, _) => {
            return Err(format!(
                "TEXCOORD_0 accessor {} is {t:?}; expected FLOAT or normalised UNSIGNED_BYTE/SHORT",
                acc.index()
            ));
        }
    };
    check_shape(acc, Dimensions::Vec2, vertices, "TEXCOORD_0")?;
    let uv = elements(acc, size, buffers)
        .map_err(|e| format!("TEXCOORD_0 accessor {}: {e}", acc.index()))?
        .map(|b| {
            let v = match size {
                8 => {
                    let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
                    Vec2::new(f(0), f(4))
                }
                2 => Vec2::new(f32::from(b[0]), f32::from(b[1])) * scale,
                _ => {
                    let u = |o: usize| f32::from(u16::from_le_bytes([b[o], b[o + 1]]));
                    Vec2::new(u(0), u(2)) * scale
                }
            };
            if v.is_finite() { v } else { Vec2::ZERO }
        })
        .collect();
    Ok(uv)
}

/// `NORMAL` (FLOAT VEC3) in world space: by the inverse transpose of `world`, unit
/// length (zero where that is undefined).
fn normals(
    acc: &gltf::Accessor<'_>,
    buffers: &[Vec<u8>],
    vertices: usize,
    world: Mat4,
) -> std::result::Result<Vec<Vec3>, String> {
    if acc.data_type() != DataType::F32 {
        return Err(format!(
            "NORMAL accessor {} is {:?}; only FLOAT is supported",
            acc.index(),
            acc.data_type()
        ));
    }
    check_shape(acc, Dimensions::Vec3, vertices, "NORMAL")?;
    let m = Mat3::from_mat4(world).inverse().transpose();
    let n = elements(acc, 12, buffers)
        .map_err(|e| format!("NORMAL accessor {}: {e}", acc.index()))?
        .map(|b| {
            let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
            (m * Vec3::new(f(0), f(4), f(8))).normalize_or_zero()
        })
        .collect();
    Ok(n)
}

fn check_shape(
    acc: &gltf::Accessor<'_>,
    dims: Dimensions,
    vertices: usize,
    name: &str,
) -> std::result::Result<(), String> {
    if acc.dimensions() != dims {
        return Err(format!(
            "{name} accessor {} is {:?}; expected {dims:?}",
            acc.index(),
            acc.dimensions()
        ));
    }
    if acc.count() != vertices {
        return Err(format!(
            "{name} accessor {} has {} elements but POSITION has {vertices}",
            acc.index(),
            acc.count()
        ));
    }
    Ok(())
}
