//! Scene files (TOML): the public format read by `exploder simulate`, `render` and
//! `view`, and written by the viewer.
//!
//! Paths are relative to the scene file. With `mesh.normalize = true` (the default)
//! every position in the scene (bombs, ball, camera) is in the normalised space of the
//! mesh: centred at the origin with bounding radius 1. Unknown keys are rejected with
//! their line and column.

mod build;
mod collider_spec;
mod falloff;
mod render_spec;
mod subdivision;
mod validate;

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

pub use build::{BuiltScene, DEFAULT_MEMORY_LIMIT_MIB};
pub use collider_spec::{ColliderSpec, DEFAULT_COLLIDER_COLOR, load_collider_shape};
pub use falloff::Falloff;
pub use render_spec::{ColorBy, MAX_SHADOW_SOFTNESS, RenderSpec, SHADOW_RESOLUTIONS};
pub use subdivision::{
    DEFAULT_ADAPTIVE_EXPONENT, DEFAULT_MAX_FRAGMENTS, DEFAULT_MAX_SUBDIVISION, Subdivision,
};
pub use validate::MAX_MOTION_BLUR_SAMPLES;

use crate::error::{Result, SimError};
use crate::mesh::LoadOptions;
use crate::mesh::files::{ReadError, read_regular_file};

/// The largest scene file read: far above any hand-written or saved scene.
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

/// A whole scene, as in the TOML file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// The mesh to explode.
    pub mesh: MeshSpec,
    /// Time stepping.
    #[serde(default)]
    pub simulation: SimulationSpec,
    /// Bombs, any number (`[[bomb]]`).
    #[serde(default, rename = "bomb", skip_serializing_if = "Vec::is_empty")]
    pub bombs: Vec<BombSpec>,
    /// The optional ball (`[ball]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ball: Option<BallSpec>,
    /// Colliders of any shape, any number (`[[collider]]`, docs/model.md §8).
    #[serde(default, rename = "collider", skip_serializing_if = "Vec::is_empty")]
    pub colliders: Vec<ColliderSpec>,
    /// Rigid-fragment physics (`[physics]`, docs/model.md §5); paper mode when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub physics: Option<PhysicsSpec>,
    /// The ground plane (`[ground]`, docs/model.md §5.5); present = on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ground: Option<GroundSpec>,
    /// Camera for rendering and the viewer; framed on the mesh when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraSpec>,
    /// Image settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub render: Option<RenderSpec>,
}

/// `[mesh]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshSpec {
    /// `.obj`, `.gltf` or `.glb`, relative to the scene file.
    pub path: PathBuf,
    /// `n` (each triangle becomes `n²` fragments) or `"adaptive"` (docs/model.md §7).
    #[serde(default)]
    pub subdivision: Subdivision,
    /// Centre at the origin and scale to bounding radius 1.
    #[serde(default = "yes")]
    pub normalize: bool,
    /// `N`, the fragment budget of adaptive subdivision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_fragments: Option<u64>,
    /// `n_max`, the highest level of one triangle under adaptive subdivision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_subdivision: Option<u32>,
    /// `γ`, the weight of bomb strength against area under adaptive subdivision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adaptive_exponent: Option<f64>,
}

/// `[simulation]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationSpec {
    /// Frames per second.
    #[serde(default = "default_fps")]
    pub fps: f32,
    /// RK4 steps per frame.
    #[serde(default = "default_substeps")]
    pub substeps: u32,
    /// Length of the animation in seconds.
    #[serde(default = "default_duration")]
    pub duration: f32,
    /// Largest memory the fragments may take (docs/model.md §6), in MiB.
    #[serde(default = "default_memory_limit")]
    pub memory_limit_mib: u64,
}

impl Default for SimulationSpec {
    fn default() -> Self {
        Self {
            fps: default_fps(),
            substeps: default_substeps(),
            duration: default_duration(),
            memory_limit_mib: default_memory_limit(),
        }
    }
}

/// `[[bomb]]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
// The derives as plain functions: `falloff_table!` below reads the falloff keys with them.
#[serde(remote = "Self", deny_unknown_fields)]
pub struct BombSpec {
    /// Centre `o`.
    pub position: [f32; 3],
    /// Start time `t`.
    #[serde(default)]
    pub start: f32,
    /// Active duration `ε`.
    #[serde(default = "default_bomb_duration")]
    pub duration: f32,
    /// Attenuation `a`, `b`, `c` and expansion rate `p`.
    #[serde(flatten, skip_deserializing)]
    pub falloff: Falloff,
    /// Marker colour; the default palette when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub color: Option<[f32; 3]>,
}

impl Default for BombSpec {
    fn default() -> Self {
        Self {
            position: [0.0; 3],
            start: 0.0,
            duration: default_bomb_duration(),
            falloff: Falloff::default(),
            color: None,
        }
    }
}

falloff::falloff_table!(
    BombSpec,
    [
        "position",
        "start",
        "duration",
        "a",
        "b",
        "c",
        "expansion",
        "color",
    ]
);

/// `[ball]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
// The derives as plain functions: `falloff_table!` below reads the falloff keys with them.
#[serde(remote = "Self", deny_unknown_fields)]
pub struct BallSpec {
    /// Centre `C_0` at `start`.
    pub position: [f32; 3],
    /// Constant velocity `v`.
    pub velocity: [f32; 3],
    /// Radius `R`.
    #[serde(default = "default_radius")]
    pub radius: f32,
    /// Time `t_0` the ball appears.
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
}

impl Default for BallSpec {
    fn default() -> Self {
        Self {
            position: [-2.0, 0.0, 0.0],
            velocity: [3.0, 0.0, 0.0],
            radius: default_radius(),
            start: 0.0,
            k: default_k(),
            duration: default_contact_duration(),
            falloff: Falloff::default(),
        }
    }
}

falloff::falloff_table!(
    BallSpec,
    [
        "position",
        "velocity",
        "radius",
        "start",
        "k",
        "duration",
        "a",
        "b",
        "c",
        "expansion",
    ]
);

/// `[physics]` (docs/model.md §5): every key optional, the defaults are paper mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicsSpec {
    /// Rotation from torque (§5.3).
    #[serde(default)]
    pub rotation: bool,
    /// `"uniform"` (paper mode) or `"area"` (§5.2).
    #[serde(default)]
    pub mass: MassSpec,
    /// Gravity in scene units/s² (§5.4).
    #[serde(default)]
    pub gravity: [f32; 3],
    /// Linear drag `k_d` in 1/s.
    #[serde(default)]
    pub drag: f32,
    /// Angular drag `k_a` in 1/s.
    #[serde(default)]
    pub angular_drag: f32,
    /// `ω_max` in rad/s (§5.6), `inf` allowed: with rotation, no fragment spins faster
    /// than `min(ω_max, (π/4)/h)`.
    #[serde(default = "default_max_angular_speed")]
    pub max_angular_speed: f32,
}

impl Default for PhysicsSpec {
    fn default() -> Self {
        Self {
            rotation: false,
            mass: MassSpec::default(),
            gravity: [0.0; 3],
            drag: 0.0,
            angular_drag: 0.0,
            max_angular_speed: default_max_angular_speed(),
        }
    }
}

fn default_max_angular_speed() -> f32 {
    crate::physics::DEFAULT_MAX_ANGULAR_SPEED
}

/// `physics.mass`: how bombs scale with fragment size.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum MassSpec {
    /// Every fragment the same acceleration.
    #[default]
    Uniform,
    /// Mass ∝ area.
    Area,
}

/// `[ground]` (docs/model.md §5.5): the plane `y = height`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GroundSpec {
    /// `y_g`.
    #[serde(default = "default_ground_height")]
    pub height: f32,
    /// `e ∈ [0, 1]`.
    #[serde(default = "default_restitution")]
    pub restitution: f32,
    /// `μ ≥ 0`.
    #[serde(default = "default_friction")]
    pub friction: f32,
}

impl Default for GroundSpec {
    fn default() -> Self {
        Self {
            height: default_ground_height(),
            restitution: default_restitution(),
            friction: default_friction(),
        }
    }
}

/// `[camera]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CameraSpec {
    /// Eye position.
    pub eye: [f32; 3],
    /// Point looked at.
    #[serde(default)]
    pub target: [f32; 3],
    /// Vertical field of view in degrees.
    #[serde(default = "default_fov")]
    pub fov_y_degrees: f32,
}

/// The marker colour of bomb `i` when the scene gives none: red, green, then others
/// (as in the paper's figure 3).
pub fn default_bomb_color(i: usize) -> [f32; 3] {
    const PALETTE: [[f32; 3]; 6] = [
        [0.9, 0.1, 0.1],
        [0.1, 0.8, 0.2],
        [0.15, 0.35, 0.95],
        [0.95, 0.75, 0.1],
        [0.7, 0.2, 0.9],
        [0.1, 0.8, 0.85],
    ];
    PALETTE[i % PALETTE.len()]
}

fn yes() -> bool {
    true
}
fn default_fps() -> f32 {
    60.0
}
fn default_substeps() -> u32 {
    4
}
fn default_duration() -> f32 {
    3.0
}
fn default_memory_limit() -> u64 {
    DEFAULT_MEMORY_LIMIT_MIB
}
fn default_bomb_duration() -> f32 {
    0.4
}
fn default_radius() -> f32 {
    0.25
}
pub(crate) fn default_k() -> f32 {
    2.0
}
pub(crate) fn default_contact_duration() -> f32 {
    0.3
}
fn default_ground_height() -> f32 {
    -1.0
}
fn default_restitution() -> f32 {
    0.3
}
fn default_friction() -> f32 {
    0.5
}
fn default_fov() -> f32 {
    40.0
}

/// A scene with the file it came from (mesh paths are relative to it).
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedScene {
    /// The scene.
    pub scene: Scene,
    /// The scene file (or `<scene>` for scenes made in memory).
    pub path: PathBuf,
}

impl Scene {
    /// Parses and validates a scene from TOML text; `path` names it in errors.
    pub fn from_toml_str(text: &str, path: &Path) -> Result<Scene> {
        let scene: Scene = toml::from_str(text).map_err(|e| SimError::SceneParse {
            path: path.to_owned(),
            reason: e.to_string().trim_end().replace('\n', "\n  "),
        })?;
        scene.validate(path)?;
        Ok(scene)
    }

    /// Writes the scene as TOML in the format [`Scene::from_toml_str`] reads.
    pub fn to_toml_string(&self) -> String {
        // Serialising plain data with finite or infinite floats cannot fail.
        toml::to_string_pretty(self).unwrap_or_else(|e| format!("# could not write scene: {e}\n"))
    }

    /// The step `h = 1 / (fps · substeps)`.
    pub fn step_size(&self) -> f32 {
        1.0 / (self.simulation.fps * self.simulation.substeps as f32)
    }

    /// Number of RK4 steps needed to reach `seconds` (rounded to the nearest step).
    pub fn steps_until(&self, seconds: f32) -> u64 {
        (seconds as f64 * self.simulation.fps as f64 * self.simulation.substeps as f64).round()
            as u64
    }

    /// Number of frames in the animation (frame 0 is time 0, the last is `duration`).
    pub fn frame_count(&self) -> u64 {
        (self.simulation.duration as f64 * self.simulation.fps as f64).round() as u64 + 1
    }

    /// The colour of bomb `i`: its own or the default palette's.
    pub fn bomb_color(&self, i: usize) -> [f32; 3] {
        self.bombs
            .get(i)
            .and_then(|b| b.color)
            .unwrap_or_else(|| default_bomb_color(i))
    }
}

impl LoadedScene {
    /// Reads, parses and validates a scene file: a regular file of at most
    /// [`MAX_SCENE_BYTES`], checked before it is opened.
    pub fn load(path: &Path) -> Result<LoadedScene> {
        let bytes = read_regular_file(path, MAX_SCENE_BYTES, "scene").map_err(|e| match e {
            ReadError::Io(source) => SimError::Io {
                path: path.to_owned(),
                source,
            },
            ReadError::Refused(reason) => SimError::SceneParse {
                path: path.to_owned(),
                reason,
            },
        })?;
        let text = String::from_utf8(bytes).map_err(|e| SimError::SceneParse {
            path: path.to_owned(),
            reason: format!(
                "not a text file: invalid UTF-8 at byte {}",
                e.utf8_error().valid_up_to()
            ),
        })?;
        Ok(LoadedScene {
            scene: Scene::from_toml_str(&text, path)?,
            path: path.to_owned(),
        })
    }

    /// Parses and validates scene text that `path` names (in errors, and as the folder
    /// its mesh path is relative to), e.g. a scene handed to a page with its files in
    /// [`crate::mesh::LoadOptions::files`].
    pub fn from_text(text: &str, path: &Path) -> Result<LoadedScene> {
        Ok(LoadedScene {
            scene: Scene::from_toml_str(text, path)?,
            path: path.to_owned(),
        })
    }

    /// The mesh file, resolved against the scene file's folder. It may lie anywhere
    /// (absolute, or `..` out of the folder): the scene is the user's own file, and the
    /// folder rule applies to what the mesh names in turn.
    pub fn mesh_path(&self) -> PathBuf {
        let dir = self.path.parent().unwrap_or_else(|| Path::new(""));
        dir.join(&self.scene.mesh.path)
    }

    /// Loads the mesh, checks the memory limit, subdivides and returns the simulation
    /// at time 0.
    pub fn build(&self) -> Result<BuiltScene> {
        self.build_with(&LoadOptions::default())
    }

    /// [`LoadedScene::build`] with the mesh read under `options`; the memory limit also
    /// caps the triangles read (see [`LoadOptions::max_triangles`]).
    pub fn build_with(&self, options: &LoadOptions) -> Result<BuiltScene> {
        build::build(self, options)
    }
}
