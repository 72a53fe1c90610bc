//! `[[collider]]` (docs/model.md §8): a mesh thrown at the object.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;
use serde::{Deserialize, Serialize};

use super::{Falloff, LoadedScene, Scene, default_contact_duration, default_k};
use crate::collider::{Collider, ColliderShape};
use crate::error::{Result, SimError};
use crate::mesh::{LoadOptions, Mesh};

/// `[[collider]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
// The derives as plain functions: `falloff_table!` below reads the falloff keys with them.
#[serde(remote = "Self", deny_unknown_fields)]
pub struct ColliderSpec {
    /// `.obj`, `.gltf` or `.glb`, relative to the scene file. Closed and outward-wound;
    /// a mesh wound inside out is turned.
    pub path: PathBuf,
    /// The bounding radius the mesh is scaled to (centred at its bounding-box centre).
    #[serde(default = "default_collider_radius")]
    pub radius: f32,
    /// Centre `X_0` at `start`.
    pub position: [f32; 3],
    /// Constant velocity `v`.
    pub velocity: [f32; 3],
    /// Time `t_0` the collider appears.
    #[serde(default)]
    pub start: f32,
    /// Exponent `k` of `|v̂·n̂|^k`.
    #[serde(default = "default_k")]
    pub k: f32,
    /// Duration `ε_c` of spawned bombs.
    #[serde(default = "default_contact_duration")]
    pub duration: f32,
    /// `a₀`, `b₀`, `c₀` and `p₀` of spawned bombs.
    #[serde(flatten, skip_deserializing)]
    pub falloff: Falloff,
    /// Drawing colour; the default collider colour when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<[f32; 3]>,
}

/// The colour colliders are drawn in when the scene gives none: a warm stone grey,
/// apart from the fragments' default and the bombs' palette.
pub const DEFAULT_COLLIDER_COLOR: [f32; 3] = [0.55, 0.45, 0.38];

fn default_collider_radius() -> f32 {
    0.3
}

super::falloff::falloff_table!(
    ColliderSpec,
    [
        "path",
        "radius",
        "position",
        "velocity",
        "start",
        "k",
        "duration",
        "a",
        "b",
        "c",
        "expansion",
        "color",
    ]
);

impl ColliderSpec {
    /// A collider of mesh `path` with the defaults: at `position`, moving at `velocity`.
    pub fn new(path: PathBuf, position: [f32; 3], velocity: [f32; 3]) -> Self {
        Self {
            path,
            radius: default_collider_radius(),
            position,
            velocity,
            start: 0.0,
            k: default_k(),
            duration: default_contact_duration(),
            falloff: Falloff::default(),
            color: None,
        }
    }

    /// The colour it is drawn in.
    pub fn draw_color(&self) -> [f32; 3] {
        self.color.unwrap_or(DEFAULT_COLLIDER_COLOR)
    }

    /// The simulation's collider of this spec with `shape`.
    pub fn to_collider(&self, shape: Arc<ColliderShape>) -> Collider {
        Collider {
            shape,
            position: Vec3::from_array(self.position),
            velocity: Vec3::from_array(self.velocity),
            start: self.start,
            k: self.k,
            duration: self.duration,
            abc: [self.falloff.a, self.falloff.b, self.falloff.c],
            expansion: self.falloff.expansion,
        }
    }
}

/// Loads collider mesh `path` (under the loader's folder rule and caps) and makes its
/// shape at `radius`; errors name the file.
pub fn load_collider_shape(
    path: &Path,
    radius: f32,
    options: &LoadOptions,
) -> Result<ColliderShape> {
    let (mesh, _) = Mesh::load_with(path, options)?;
    ColliderShape::from_mesh(&mesh, radius)
        .map_err(|e| SimError::mesh(path, format!("as a collider, {e}")))
}

impl Scene {
    /// The colour collider `i` is drawn in: its own or [`DEFAULT_COLLIDER_COLOR`].
    pub fn collider_color(&self, i: usize) -> [f32; 3] {
        self.colliders
            .get(i)
            .map_or(DEFAULT_COLLIDER_COLOR, ColliderSpec::draw_color)
    }
}

impl LoadedScene {
    /// Collider `i`'s mesh file, resolved against the scene file's folder.
    pub fn collider_path(&self, i: usize) -> PathBuf {
        let dir = self.path.parent().unwrap_or_else(|| Path::new(""));
        dir.join(&self.scene.colliders[i].path)
    }

    /// Every collider of the scene, its mesh loaded and its BVH built.
    pub fn colliders(&self, options: &LoadOptions) -> Result<Vec<Collider>> {
        (0..self.scene.colliders.len())
            .map(|i| {
                let spec = &self.scene.colliders[i];
                let shape = load_collider_shape(&self.collider_path(i), spec.radius, options)?;
                Ok(spec.to_collider(Arc::new(shape)))
            })
            .collect()
    }
}
