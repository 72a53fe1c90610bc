//! Colliders in an export (docs/model.md §8): each one a mesh node of its own beside the
//! `explosion` node, its triangles in its frame in its colour's material, moved by
//! LINEAR translation keys at the exported frames. Their path `X(t)` is known without
//! simulating, so their keys are written with the rest geometry.

use exploder_sim::collider_contact::ColliderState;
use glam::Vec3;
use gltf::json;
use json::accessor::Type;
use json::animation::Property;
use json::validation::Checked::Valid;
use json::{Index, Root};

use super::document::{accessor, bounds, channel, view};
use super::layout::Layout;

/// Roughness of a collider's material: matte, like the fragments'.
const ROUGHNESS: f32 = 0.8;

/// One collider as exported.
#[derive(Clone, Debug, PartialEq)]
pub struct ColliderTrack {
    /// Triangles in the collider's frame (corners relative to its centre).
    pub triangles: Vec<[Vec3; 3]>,
    /// Linear RGB colour.
    pub color: [f32; 3],
    /// The centre at each key time; before its start, where it will appear (as the
    /// renderer draws it).
    pub keys: Vec<Vec3>,
}

/// The tracks of `colliders` at `times`, coloured by `color(i)`.
pub fn tracks(
    colliders: &[ColliderState],
    times: &[f32],
    color: impl Fn(usize) -> [f32; 3],
) -> Vec<ColliderTrack> {
    colliders
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let c = &c.collider;
            ColliderTrack {
                triangles: c.shape.triangles.clone(),
                color: color(i),
                keys: times
                    .iter()
                    .map(|&t| c.centre(t).unwrap_or(c.position))
                    .collect(),
            }
        })
        .collect()
}

/// Triangle counts of `tracks`, for [`Layout::new`].
pub fn triangle_counts(tracks: &[ColliderTrack]) -> Vec<u64> {
    tracks.iter().map(|t| t.triangles.len() as u64).collect()
}

/// Pushes each collider's material, mesh and node, and its translation channel on
/// the key times `input` into `animation`; returns the nodes.
pub fn push(
    root: &mut Root,
    layout: &Layout,
    tracks: &[ColliderTrack],
    input: Index<json::Accessor>,
    animation: &mut json::Animation,
) -> Vec<Index<json::Node>> {
    let frames = layout.shape.frames;
    let mut nodes = Vec::with_capacity(tracks.len());
    for (i, (track, region)) in tracks.iter().zip(&layout.colliders).enumerate() {
        let positions = view(root, &region.positions, Some(12));
        let b = bounds(track.triangles.iter().flatten().map(|p| p.to_array()));
        let count = 3 * track.triangles.len() as u64;
        let p = root.push(accessor(positions, 0, count, Type::Vec3, Some(b)));
        let [r, g, bl] = track.color;
        let material = root.push(json::Material {
            name: Some(format!("collider_{i}")),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([r, g, bl, 1.0]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(ROUGHNESS),
                ..Default::default()
            },
            ..Default::default()
        });
        // Non-indexed and without normals: glTF clients shade such triangles flat.
        let primitive = json::mesh::Primitive {
            attributes: [(Valid(json::mesh::Semantic::Positions), p)].into(),
            extensions: None,
            extras: Default::default(),
            indices: None,
            material: Some(material),
            mode: Valid(json::mesh::Mode::Triangles),
            targets: None,
        };
        let mesh = root.push(json::Mesh {
            extensions: None,
            extras: Default::default(),
            name: Some(format!("collider_{i}")),
            primitives: vec![primitive],
            weights: None,
        });
        let node = root.push(json::Node {
            mesh: Some(mesh),
            name: Some(format!("collider_{i}")),
            translation: track.keys.first().map(|k| k.to_array()),
            ..Default::default()
        });
        let keys = view(root, &region.translations, None);
        let output = root.push(accessor(keys, 0, frames, Type::Vec3, None));
        channel(animation, input, output, node, Property::Translation);
        nodes.push(node);
    }
    nodes
}

/// Writes each collider's corners and keys into its regions of `bytes`.
pub fn write(bytes: &mut [u8], layout: &Layout, tracks: &[ColliderTrack]) {
    for (track, region) in tracks.iter().zip(&layout.colliders) {
        let corners: Vec<f32> = track
            .triangles
            .iter()
            .flatten()
            .flat_map(|p| p.to_array())
            .collect();
        super::bin::put(bytes, region.positions.start as usize, &corners);
        let keys: Vec<f32> = track.keys.iter().flat_map(|p| p.to_array()).collect();
        super::bin::put(bytes, region.translations.start as usize, &keys);
    }
}
