//! What a mesh looks like: per-corner texture coordinates and normals, and materials
//! (glTF `baseColorFactor` / `baseColorTexture`, OBJ `.mtl` `Kd` / `map_Kd`).
//!
//! Render-side data only: the simulation never reads it. Each attribute is stored only
//! when the source has it, so a plain mesh pays nothing.

use std::path::PathBuf;
use std::sync::Arc;

use glam::{Vec2, Vec3};

/// Material index of a triangle that has none (drawn in the scene's `[render] color`).
pub const NO_MATERIAL: u32 = u32::MAX;

/// The largest texture side accepted, in pixels (checked before decoding).
pub const MAX_TEXTURE_SIDE: u32 = 16384;

/// Per-triangle-corner attributes and materials of a [`super::Mesh`], parallel to its
/// `triangles`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Surface {
    /// Texture coordinates of each corner, glTF convention (origin at the image's top
    /// left, `v` down; OBJ `vt` are flipped to it). Corners the source gave none are 0.
    pub uv: Option<Vec<[Vec2; 3]>>,
    /// Unit normals of each corner in world space. A corner the source gave none is
    /// zero and takes the face normal in subdivision.
    pub normal: Option<Vec<[Vec3; 3]>>,
    /// Material of each triangle, an index into `materials` or [`NO_MATERIAL`].
    pub material: Option<Vec<u32>>,
    /// The materials triangles refer to.
    pub materials: Vec<Material>,
}

impl Surface {
    /// True when the source had no texture coordinates, normals or materials.
    pub fn is_empty(&self) -> bool {
        self.uv.is_none() && self.normal.is_none() && self.material.is_none()
    }

    /// Keeps the triangles whose `keep` is true (as the mesh drops degenerate ones).
    pub(crate) fn retain(&mut self, keep: &[bool]) {
        fn filter<T: Copy>(v: &mut Option<Vec<T>>, keep: &[bool]) {
            if let Some(v) = v {
                let mut k = keep.iter();
                v.retain(|_| k.next().copied().unwrap_or(false));
            }
        }
        filter(&mut self.uv, keep);
        filter(&mut self.normal, keep);
        filter(&mut self.material, keep);
    }
}

/// A material: base colour = `base_color_factor` × the texture sampled at the
/// interpolated UV (when there is one).
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    /// The name in the source (glTF material name or index, MTL `newmtl`).
    pub name: String,
    /// Linear RGBA (glTF `baseColorFactor`; OBJ `Kd` with `d` as alpha).
    pub base_color_factor: [f32; 4],
    /// The base colour texture (glTF `baseColorTexture`, OBJ `map_Kd`).
    pub base_color_texture: Option<Arc<Texture>>,
}

/// A decoded texture and the bytes it was decoded from.
#[derive(Clone, PartialEq)]
pub struct Texture {
    /// How the model names it: the URI or `map_Kd` name, or `image 2` when embedded.
    pub name: String,
    /// The file it was read from, when it was a file.
    pub file: Option<PathBuf>,
    /// The encoded bytes as read (PNG or JPEG), for exporters that embed them as they are.
    pub encoded: Vec<u8>,
    /// `image/png` or `image/jpeg`.
    pub mime: &'static str,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGBA8 pixels, sRGB-encoded colour, rows from the top.
    pub rgba: Vec<u8>,
}

impl std::fmt::Debug for Texture {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Texture")
            .field("name", &self.name)
            .field("file", &self.file)
            .field("size", &(self.width, self.height))
            .finish_non_exhaustive()
    }
}

impl Texture {
    /// Decodes PNG or JPEG `encoded` (sides up to [`MAX_TEXTURE_SIDE`]); the error says
    /// what is wrong, without the name.
    pub fn decode(
        name: String,
        file: Option<PathBuf>,
        encoded: Vec<u8>,
    ) -> Result<Texture, String> {
        let format =
            image::guess_format(&encoded).map_err(|_| "not a PNG or JPEG image".to_string())?;
        let mime = match format {
            image::ImageFormat::Png => "image/png",
            image::ImageFormat::Jpeg => "image/jpeg",
            other => return Err(format!("{other:?} images are not supported (PNG or JPEG)")),
        };
        let mut reader = image::ImageReader::with_format(std::io::Cursor::new(&encoded), format);
        let mut limits = image::Limits::default();
        limits.max_image_width = Some(MAX_TEXTURE_SIDE);
        limits.max_image_height = Some(MAX_TEXTURE_SIDE);
        reader.limits(limits);
        let decoded = reader.decode().map_err(|e| format!("cannot decode: {e}"))?;
        let rgba = decoded.to_rgba8();
        let (width, height) = rgba.dimensions();
        if width == 0 || height == 0 {
            return Err("the image is empty".into());
        }
        Ok(Texture {
            name,
            file,
            encoded,
            mime,
            width,
            height,
            rgba: rgba.into_raw(),
        })
    }
}

/// Collects a [`Surface`] triangle by triangle while a loader adds triangles; an
/// attribute's list is created the first time a triangle has it.
#[derive(Debug, Default)]
pub(crate) struct SurfaceBuilder {
    surface: Surface,
    triangles: usize,
    /// What was left out of the look, for [`super::LoadReport::warnings`].
    pub(crate) warnings: Vec<String>,
}

impl SurfaceBuilder {
    /// Adds the attributes of the next triangle.
    pub(crate) fn push(
        &mut self,
        uv: Option<[Vec2; 3]>,
        normal: Option<[Vec3; 3]>,
        material: Option<u32>,
    ) {
        fn add<T: Copy>(list: &mut Option<Vec<T>>, value: Option<T>, before: usize, none: T) {
            match (list.as_mut(), value) {
                (Some(l), v) => l.push(v.unwrap_or(none)),
                (None, Some(v)) => {
                    let mut l = vec![none; before];
                    l.push(v);
                    *list = Some(l);
                }
                (None, None) => {}
            }
        }
        let s = &mut self.surface;
        add(&mut s.uv, uv, self.triangles, [Vec2::ZERO; 3]);
        add(&mut s.normal, normal, self.triangles, [Vec3::ZERO; 3]);
        add(&mut s.material, material, self.triangles, NO_MATERIAL);
        self.triangles += 1;
    }

    /// Adds a material; returns its index.
    pub(crate) fn add_material(&mut self, material: Material) -> u32 {
        self.surface.materials.push(material);
        (self.surface.materials.len() - 1) as u32
    }

    /// The surface of the triangles pushed so far, and the warnings.
    pub(crate) fn finish(self) -> (Surface, Vec<String>) {
        (self.surface, self.warnings)
    }
}
