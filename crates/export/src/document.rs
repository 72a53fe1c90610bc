//! The glTF document of an export, built with `gltf-json` (the `gltf` crate's own
//! types) from the [`Layout`] and the rest geometry alone, before anything is
//! simulated: so its exact size is known up front.
//!
//! One node and one mesh per fragment, under one root node `explosion`. A fragment's
//! triangle is stored once, in its rest frame relative to its rest centroid
//! (`ρ_ij = r_ij − m_i`, docs/model.md §5), so the node's translation is the centroid
//! `c_i = m_i + x_i` and its rotation `q̂_i`: the node puts the corners at
//! `c_i + R(q̂_i)·ρ_ij`, docs/model.md §5.1's current vertices. Colliders are top-level
//! nodes of their own beside `explosion` ([`super::colliders`]).

use std::collections::BTreeMap;

use exploder_sim::Fragments;
use exploder_sim::subdivide::Look;
use glam::{Vec2, Vec3};
use gltf::json;
use json::accessor::{ComponentType, GenericComponentType, Type};
use json::animation::{Interpolation, Property};
use json::validation::Checked::Valid;
use json::validation::USize64;
use json::{Index, Root};

use super::colliders::ColliderTrack;
use super::layout::{CornerKinds, Layout};
use super::look::Materials;

/// The rest geometry of the exported fragments, in fragment order.
#[derive(Clone, Debug, Default)]
pub struct Geometry {
    /// Rest centroid `m_i`: the node's translation at rest.
    pub centroids: Vec<Vec3>,
    /// Triangles relative to the centroid (`ρ_ij = r_ij − m_i`), [`Geometry::triangles`]
    /// per fragment: its own triangle, or the prism of [`super::prism`].
    pub corners: Vec<[Vec3; 3]>,
    /// Triangles per fragment: 1, or 8 for a prism.
    pub triangles: usize,
    /// Per-corner attributes besides the position (from the source's look).
    pub attributes: CornerAttributes,
    /// The materials and each fragment's (empty without a look).
    pub materials: Materials,
}

/// Optional per-corner attributes, in the fragment's rest frame, per triangle of
/// [`Geometry::corners`]. Each one that is `Some` gets a buffer region ([`CornerKinds`]) and an
/// accessor per fragment (`NORMAL`, `TEXCOORD_0`).
#[derive(Clone, Debug, Default)]
pub struct CornerAttributes {
    /// Unit normal per corner.
    pub normals: Option<Vec<[Vec3; 3]>>,
    /// Texture coordinate per corner.
    pub texcoords: Option<Vec<[Vec2; 3]>>,
}

impl Geometry {
    /// The rest geometry of `frags`: corners about the centroid the engines compute,
    /// with `look`'s normals, texture coordinates and materials.
    pub fn of(frags: &Fragments, look: Option<&Look>) -> Geometry {
        let (centroids, corners) = (0..frags.len())
            .map(|i| {
                let m = frags.rest_centroid(i);
                (m, frags.rest_vertices(i).map(|r| r - m))
            })
            .unzip();
        let n = frags.len();
        let attributes = look.map_or_else(CornerAttributes::default, |l| {
            super::look::corner_attributes(l, n)
        });
        let uv = attributes.texcoords.is_some();
        Geometry {
            centroids,
            corners,
            triangles: 1,
            materials: look.map_or_else(Materials::default, |l| Materials::of(l, n, uv)),
            attributes,
        }
    }

    /// Which optional attributes are present.
    pub fn kinds(&self) -> CornerKinds {
        CornerKinds {
            normals: self.attributes.normals.is_some(),
            texcoords: self.attributes.texcoords.is_some(),
        }
    }
}

/// An accessor of `count` f32 elements of `type_` at `offset` in `view`.
pub(super) fn accessor(
    view: Index<json::buffer::View>,
    offset: u64,
    count: u64,
    type_: Type,
    bounds: Option<(Vec<f32>, Vec<f32>)>,
) -> json::Accessor {
    let (min, max) = match bounds {
        Some((lo, hi)) => (Some(json::Value::from(lo)), Some(json::Value::from(hi))),
        None => (None, None),
    };
    json::Accessor {
        buffer_view: Some(view),
        byte_offset: Some(USize64(offset)),
        count: USize64(count),
        component_type: Valid(GenericComponentType(ComponentType::F32)),
        extensions: None,
        extras: Default::default(),
        type_: Valid(type_),
        min,
        max,
        name: None,
        normalized: false,
        sparse: None,
    }
}

/// A buffer view over `range` of buffer 0. Vertex attributes (`vertex`: the element
/// size) need a stride, since every fragment's accessor shares the view.
pub(super) fn view(
    root: &mut Root,
    range: &std::ops::Range<u64>,
    vertex: Option<usize>,
) -> Index<json::buffer::View> {
    root.push(json::buffer::View {
        buffer: Index::new(0),
        byte_length: USize64(range.end - range.start),
        byte_offset: Some(USize64(range.start)),
        byte_stride: vertex.map(json::buffer::Stride),
        name: None,
        target: vertex.map(|_| Valid(json::buffer::Target::ArrayBuffer)),
        extensions: None,
        extras: Default::default(),
    })
}

/// Componentwise bounds of `points` (glTF requires them on `POSITION` and on
/// animation inputs, exactly equal to the stored values).
pub(super) fn bounds<const N: usize>(
    points: impl Iterator<Item = [f32; N]>,
) -> (Vec<f32>, Vec<f32>) {
    let (mut lo, mut hi) = ([f32::INFINITY; N], [f32::NEG_INFINITY; N]);
    for p in points {
        for c in 0..N {
            lo[c] = lo[c].min(p[c]);
            hi[c] = hi[c].max(p[c]);
        }
    }
    (lo.to_vec(), hi.to_vec())
}

/// The document: `geometry` and `colliders` laid out as `layout`, keys at `times`, the
/// buffer at `bin_uri` (`None`: the GLB's own binary chunk).
pub fn build(
    geometry: &Geometry,
    colliders: &[ColliderTrack],
    layout: &Layout,
    times: &[f32],
    bin_uri: Option<String>,
) -> Root {
    let mut root = Root {
        asset: json::Asset {
            generator: Some(format!("exploder {}", env!("CARGO_PKG_VERSION"))),
            ..Default::default()
        },
        ..Default::default()
    };
    root.push(json::Buffer {
        byte_length: USize64(layout.len),
        name: None,
        uri: bin_uri,
        extensions: None,
        extras: Default::default(),
    });
    let frames = layout.shape.frames;
    let times_view = view(&mut root, &layout.times, None);
    let input = root.push(accessor(
        times_view,
        0,
        frames,
        Type::Scalar,
        Some(bounds(times.iter().map(|&t| [t]))),
    ));
    let fragment_meshes = meshes(&mut root, geometry, layout);
    let translation_view = view(&mut root, &layout.translations, None);
    let rotation_view = layout.rotations.as_ref().map(|r| view(&mut root, r, None));
    let mut animation = json::Animation {
        extensions: None,
        extras: Default::default(),
        channels: Vec::new(),
        name: Some("explosion".into()),
        samplers: Vec::new(),
    };
    let mut children = Vec::with_capacity(fragment_meshes.len());
    for (i, mesh) in fragment_meshes.into_iter().enumerate() {
        let node = root.push(json::Node {
            mesh: Some(mesh),
            name: Some(format!("fragment_{i}")),
            translation: Some(geometry.centroids[i].to_array()),
            ..Default::default()
        });
        children.push(node);
        let track = i as u64 * layout.translation_track();
        let output = root.push(accessor(translation_view, track, frames, Type::Vec3, None));
        channel(&mut animation, input, output, node, Property::Translation);
        if let Some(v) = rotation_view {
            let track = i as u64 * layout.rotation_track();
            let output = root.push(accessor(v, track, frames, Type::Vec4, None));
            channel(&mut animation, input, output, node, Property::Rotation);
        }
    }
    let collider_nodes =
        super::colliders::push(&mut root, layout, colliders, input, &mut animation);
    root.push(animation);
    let top = root.push(json::Node {
        children: Some(children),
        name: Some("explosion".into()),
        ..Default::default()
    });
    let scene = root.push(json::Scene {
        extensions: None,
        extras: Default::default(),
        name: Some("exploder".into()),
        nodes: std::iter::once(top).chain(collider_nodes).collect(),
    });
    root.scene = Some(scene);
    root
}

/// One mesh per fragment: its triangles (and per-corner attributes) at its offset in
/// the regions of `layout`, with its material (pushed once here, with its texture).
fn meshes(root: &mut Root, geometry: &Geometry, layout: &Layout) -> Vec<Index<json::Mesh>> {
    let materials = super::look::push(root, &geometry.materials, layout);
    let of = &geometry.materials.of_fragment;
    let positions = view(root, &layout.positions, Some(12));
    let normals = layout.normals.as_ref().map(|r| view(root, r, Some(12)));
    let texcoords = layout.texcoords.as_ref().map(|r| view(root, r, Some(8)));
    let t = geometry.triangles.max(1);
    let mut out = Vec::with_capacity(geometry.corners.len() / t);
    for (i, corners) in geometry.corners.chunks_exact(t).enumerate() {
        let (i, t) = (i as u64, t as u64);
        let mut attributes = BTreeMap::new();
        let b = bounds(corners.iter().flatten().map(|c| c.to_array()));
        let p = root.push(accessor(positions, i * t * 36, 3 * t, Type::Vec3, Some(b)));
        attributes.insert(Valid(json::mesh::Semantic::Positions), p);
        if let Some(v) = normals {
            let a = root.push(accessor(v, i * t * 36, 3 * t, Type::Vec3, None));
            attributes.insert(Valid(json::mesh::Semantic::Normals), a);
        }
        if let Some(v) = texcoords {
            let a = root.push(accessor(v, i * t * 24, 3 * t, Type::Vec2, None));
            attributes.insert(Valid(json::mesh::Semantic::TexCoords(0)), a);
        }
        let material = of.get(i as usize).copied().flatten();
        let primitive = json::mesh::Primitive {
            attributes,
            extensions: None,
            extras: Default::default(),
            indices: None,
            material: material.and_then(|m| materials.get(m).copied()),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        };
        out.push(root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: None,
            primitives: vec![primitive],
            weights: None,
        }));
    }
    out
}

/// Adds a LINEAR sampler from `input` to `output` and its channel on `node`.
pub(super) fn channel(
    animation: &mut json::Animation,
    input: Index<json::Accessor>,
    output: Index<json::Accessor>,
    node: Index<json::Node>,
    path: Property,
) {
    let sampler = Index::push(
        &mut animation.samplers,
        json::animation::Sampler {
            extensions: None,
            extras: Default::default(),
            input,
            interpolation: Valid(Interpolation::Linear),
            output,
        },
    );
    animation.channels.push(json::animation::Channel {
        sampler,
        target: json::animation::Target {
            extensions: None,
            extras: Default::default(),
            node,
            path: Valid(path),
        },
        extensions: None,
        extras: Default::default(),
    });
}
