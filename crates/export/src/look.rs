//! The source's look in the export ([`exploder_sim::subdivide::Look`]): per-corner
//! normals and texture coordinates for [`super::document::CornerAttributes`], and glTF
//! materials whose base colour textures embed the source's encoded image bytes, as
//! they were read, in a buffer view of the one buffer (so `.glb` and `.gltf` + `.bin`
//! alike are self-contained).
//!
//! The materials match the renderer: two-sided, opaque, `baseColorFactor` × the texture
//! sampled with REPEAT wrapping and linear (mipmapped) filtering. The renderer lights
//! with Lambert plus a weak Blinn-Phong highlight (exponent 40); the nearest PBR is a
//! dielectric (`metallicFactor` 0) with `roughnessFactor` 0.5 (GGX `α = √(2/(40+2))`
//! ≈ 0.22, roughness `√α` ≈ 0.47).

use std::sync::Arc;

use exploder_sim::mesh::Texture;
use exploder_sim::subdivide::Look;
use glam::{Vec2, Vec3};
use gltf::json;
use json::validation::Checked::Valid;
use json::validation::USize64;
use json::{Index, Root};

use super::document::CornerAttributes;
use super::layout::Layout;

/// See the module docs: the renderer's highlight as a PBR roughness.
const ROUGHNESS: f32 = 0.5;

/// The materials of an export and each fragment's.
#[derive(Clone, Debug, Default)]
pub struct Materials {
    /// In [`Look::materials`] order.
    pub materials: Vec<MaterialDesc>,
    /// The distinct base colour textures (shared ones once), in first-use order: one
    /// glTF image, texture and buffer region ([`Layout::images`]) each.
    pub images: Vec<Arc<Texture>>,
    /// Index into `materials` per fragment (`None`: no material).
    pub of_fragment: Vec<Option<usize>>,
}

/// One material as exported.
#[derive(Clone, Debug)]
pub struct MaterialDesc {
    /// The source's name.
    pub name: String,
    /// Linear RGBA.
    pub base_color_factor: [f32; 4],
    /// Index into [`Materials::images`].
    pub image: Option<usize>,
}

impl Materials {
    /// The materials of `look` for its first `fragments` fragments. Without texture
    /// coordinates (`uv` false) a texture cannot be placed and is left out.
    pub fn of(look: &Look, fragments: usize, uv: bool) -> Materials {
        let mut images: Vec<Arc<Texture>> = Vec::new();
        let materials = look
            .materials
            .iter()
            .map(|m| {
                let texture = m.base_color_texture.as_ref().filter(|_| uv);
                let image = texture.map(|t| match images.iter().position(|u| Arc::ptr_eq(u, t)) {
                    Some(k) => k,
                    None => {
                        images.push(t.clone());
                        images.len() - 1
                    }
                });
                MaterialDesc {
                    name: m.name.clone(),
                    base_color_factor: m.base_color_factor,
                    image,
                }
            })
            .collect();
        let mut of_fragment = vec![None; fragments];
        for run in &look.runs {
            let end = run.fragments.end.min(fragments);
            for m in of_fragment.iter_mut().take(end).skip(run.fragments.start) {
                *m = run.material;
            }
        }
        Materials {
            materials,
            images,
            of_fragment,
        }
    }

    /// Encoded bytes of each image, for [`Layout::new`].
    pub fn image_lens(&self) -> Vec<u64> {
        self.images.iter().map(|t| t.encoded.len() as u64).collect()
    }
}

/// `look`'s normals and texture coordinates for `fragments` fragments, grouped per
/// fragment (corner `j` of fragment `i` at `3i + j`). Normals are stored at rest: the
/// node's rotation turns them with the fragment, and, as directions, they need no
/// centroid offset. A list of the wrong length is left out rather than misaligned.
pub fn corner_attributes(look: &Look, fragments: usize) -> CornerAttributes {
    fn grouped<const N: usize, T>(
        v: &Option<Vec<[f32; N]>>,
        fragments: usize,
        f: impl Fn([f32; N]) -> T,
    ) -> Option<Vec<[T; 3]>> {
        let v = v.as_ref().filter(|v| v.len() == 3 * fragments)?;
        Some(
            v.chunks_exact(3)
                .map(|c| [f(c[0]), f(c[1]), f(c[2])])
                .collect(),
        )
    }
    CornerAttributes {
        normals: grouped(&look.normal, fragments, Vec3::from_array),
        texcoords: grouped(&look.uv, fragments, Vec2::from_array),
    }
}

/// Pushes the images (buffer views over [`Layout::images`]), one sampler, the textures
/// and the materials; the materials' indices, in `materials.materials` order.
pub fn push(root: &mut Root, materials: &Materials, layout: &Layout) -> Vec<Index<json::Material>> {
    let sampler = (!materials.images.is_empty()).then(|| {
        root.push(json::texture::Sampler {
            mag_filter: Some(Valid(json::texture::MagFilter::Linear)),
            min_filter: Some(Valid(json::texture::MinFilter::LinearMipmapLinear)),
            wrap_s: Valid(json::texture::WrappingMode::Repeat),
            wrap_t: Valid(json::texture::WrappingMode::Repeat),
            ..Default::default()
        })
    });
    let textures: Vec<Index<json::Texture>> = materials
        .images
        .iter()
        .zip(&layout.images)
        .map(|(t, range)| {
            let view = root.push(json::buffer::View {
                buffer: Index::new(0),
                byte_length: USize64(range.end - range.start),
                byte_offset: Some(USize64(range.start)),
                byte_stride: None,
                name: None,
                target: None,
                extensions: None,
                extras: Default::default(),
            });
            let source = root.push(json::Image {
                buffer_view: Some(view),
                mime_type: Some(json::image::MimeType(t.mime.into())),
                name: Some(t.name.clone()),
                uri: None,
                extensions: None,
                extras: Default::default(),
            });
            root.push(json::Texture {
                name: Some(t.name.clone()),
                sampler,
                source,
                extensions: None,
                extras: Default::default(),
            })
        })
        .collect();
    materials
        .materials
        .iter()
        .map(|m| {
            let base_color_texture = m.image.map(|k| json::texture::Info {
                index: textures[k],
                tex_coord: 0,
                extensions: None,
                extras: Default::default(),
            });
            root.push(json::Material {
                name: Some(m.name.clone()),
                double_sided: true,
                pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                    base_color_factor: json::material::PbrBaseColorFactor(m.base_color_factor),
                    base_color_texture,
                    metallic_factor: json::material::StrengthFactor(0.0),
                    roughness_factor: json::material::StrengthFactor(ROUGHNESS),
                    ..Default::default()
                },
                ..Default::default()
            })
        })
        .collect()
}
