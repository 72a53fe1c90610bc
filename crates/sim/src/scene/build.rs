//! From a scene file to a simulation at time 0.

use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec3;

use super::{
    BallSpec, BombSpec, GroundSpec, LoadedScene, MassSpec, PhysicsSpec, Scene, Subdivision,
};
use crate::ball_contact::Ball;
use crate::bomb::Bomb;
use crate::error::{Result, SimError};
use crate::fragments::bytes_per_fragment;
use crate::mesh::{LoadOptions, LoadReport, Mesh};
use crate::physics::{Ground, Mass, Physics};
use crate::simulation::Simulation;
use crate::spatial_order;
use crate::subdivide::look::look_bytes_per_fragment;
use crate::subdivide::{
    Look, SubdivisionPlan, fragments_per_triangle, plan_adaptive, subdivide, subdivide_look,
};

/// The default of `simulation.memory_limit_mib`: 4 GiB of fragment state
/// (about 70 million fragments).
pub const DEFAULT_MEMORY_LIMIT_MIB: u64 = 4096;

/// What building a scene produces.
#[derive(Clone, Debug)]
pub struct BuiltScene {
    /// The mesh after validation (and normalisation when asked), not subdivided.
    pub mesh: Mesh,
    /// What loading the mesh found.
    pub report: LoadReport,
    /// The resolved mesh file.
    pub mesh_path: PathBuf,
    /// The simulation at time 0.
    pub simulation: Simulation,
    /// The source's look per fragment corner (texture coordinates, normals, materials)
    /// for renderers and exporters; `None` when the mesh has none of them.
    pub look: Option<Arc<Look>>,
    /// How each mesh triangle was cut: its level and its fragments (the fragment →
    /// triangle map, [`SubdivisionPlan::triangle_of`]).
    pub plan: SubdivisionPlan,
}

impl BuiltScene {
    /// The mean rest area of a fragment: the mesh's area over the fragment count (a
    /// triangle's fragments add up to its area), 0 without fragments. The renderer's
    /// size ramp (`[render] color_by = "size"`) is centred on it, so two cuts of one
    /// mesh with the same count colour alike.
    pub fn mean_fragment_area(&self) -> f32 {
        let area: f64 = crate::subdivide::adaptive::areas(&self.mesh).iter().sum();
        match self.plan.fragment_count() {
            0 => 0.0,
            n => (area / n as f64) as f32,
        }
    }
}

pub(super) fn build(loaded: &LoadedScene, options: &LoadOptions) -> Result<BuiltScene> {
    let scene = &loaded.scene;
    let mesh_path = loaded.mesh_path();
    let mut budget = MemoryBudget {
        scene: loaded,
        // An adaptive plan cuts every triangle at least once (docs/model.md §7); its
        // exact count is checked once planned, before any fragment is built.
        per_triangle: scene
            .mesh
            .subdivision
            .uniform_level()
            .map_or(1, fragments_per_triangle),
        look_per_fragment: 0.0,
    };
    let triangles = budget.max_triangles();
    let options = LoadOptions {
        max_triangles: options.max_triangles.min(triangles),
        ..options.clone()
    };
    let (mut mesh, mut report) = match Mesh::load_with(&mesh_path, &options) {
        Err(SimError::TriangleLimit { at_least, .. }) if at_least > triangles => {
            return Err(budget.error(at_least));
        }
        r => r?,
    };
    let surface = &mesh.surface;
    budget.look_per_fragment =
        look_bytes_per_fragment(surface.uv.is_some(), surface.normal.is_some()) as f64;
    if !budget.fits(report.triangles as u64) {
        return Err(budget.error(report.triangles as u64));
    }
    if scene.mesh.normalize {
        mesh.normalize();
    }
    let (plan, warning) = scene.plan(&mesh);
    let fragments = plan.fragment_count() as u64;
    if !budget.fits_fragments(fragments) {
        return Err(budget.fragments_error(fragments));
    }
    report.warnings.extend(warning);
    let frags = subdivide(&mesh, &plan);
    let look = subdivide_look(&mesh, &plan).map(Arc::new);
    let (bombs, ball) = scene.dynamics();
    let colliders = loaded.colliders(&options)?;
    Ok(BuiltScene {
        mesh,
        report,
        mesh_path,
        simulation: Simulation::new(frags, bombs, ball, scene.step_size())
            .with_colliders(colliders)
            .with_physics(scene.physics()),
        look,
        plan,
    })
}

impl Scene {
    /// How `mesh` (normalised as the scene asks) is cut: every triangle at `n`, or the
    /// adaptive plan of docs/model.md §7 from the scene's `[[bomb]]`s (a ball's bombs
    /// do not exist yet), with its warning when the mesh alone is over the budget.
    pub fn plan(&self, mesh: &Mesh) -> (SubdivisionPlan, Option<String>) {
        let Some(params) = self.mesh.adaptive() else {
            let n = self.mesh.subdivision.uniform_level().unwrap_or(1);
            return (SubdivisionPlan::uniform(mesh.triangles.len(), n), None);
        };
        let bombs: Vec<Bomb> = self.bombs.iter().map(BombSpec::to_bomb).collect();
        let planned = plan_adaptive(mesh, &bombs, &params);
        let warning = planned.warning(&params);
        (planned.plan, warning)
    }
}

/// The fragments' share of `simulation.memory_limit_mib`, counted in mesh triangles so
/// that a mesh too big for it is refused before it is decoded and subdivided.
struct MemoryBudget<'a> {
    scene: &'a LoadedScene,
    /// Fragments per triangle before planning: `n²`, or 1 for an adaptive scene.
    per_triangle: u64,
    /// Host bytes per fragment of the look (known once the mesh is loaded).
    look_per_fragment: f64,
}

impl MemoryBudget<'_> {
    fn per_fragment(&self) -> f64 {
        self.scene.scene.bytes_per_fragment() + self.look_per_fragment
    }

    fn limit_bytes(&self) -> f64 {
        self.scene.scene.simulation.memory_limit_mib as f64 * 1024.0 * 1024.0
    }

    fn needed_bytes(&self, triangles: u64) -> f64 {
        self.fragment_bytes(triangles.saturating_mul(self.per_triangle))
    }

    fn fragment_bytes(&self, fragments: u64) -> f64 {
        fragments as f64 * self.per_fragment()
    }

    fn fits(&self, triangles: u64) -> bool {
        self.needed_bytes(triangles) <= self.limit_bytes()
    }

    fn fits_fragments(&self, fragments: u64) -> bool {
        self.fragment_bytes(fragments) <= self.limit_bytes()
    }

    /// The most triangles that fit, by the same sum as [`MemoryBudget::fits`].
    fn max_triangles(&self) -> u64 {
        let per = self.per_triangle as f64 * self.per_fragment();
        let mut t = (self.limit_bytes() / per) as u64;
        while t > 0 && !self.fits(t) {
            t -= 1;
        }
        while t < u64::MAX && self.fits(t + 1) {
            t += 1;
        }
        t
    }

    fn error(&self, triangles: u64) -> SimError {
        self.fragments_error(triangles.saturating_mul(self.per_triangle))
    }

    fn fragments_error(&self, fragments: u64) -> SimError {
        let scene = &self.scene.scene;
        SimError::MemoryLimit {
            path: self.scene.path.clone(),
            fragments,
            needed_mib: self.fragment_bytes(fragments) / (1024.0 * 1024.0),
            limit_mib: scene.simulation.memory_limit_mib,
            lower: match scene.mesh.subdivision {
                Subdivision::Uniform(_) => "mesh.subdivision",
                Subdivision::Adaptive => "mesh.max_fragments",
            },
        }
    }
}

impl BombSpec {
    /// The simulation's bomb for this scene bomb.
    pub fn to_bomb(&self) -> Bomb {
        Bomb {
            origin: self.position,
            start: self.start,
            duration: self.duration,
            a: self.falloff.a,
            b: self.falloff.b,
            c: self.falloff.c,
            expansion: self.falloff.expansion,
        }
    }
}

impl GroundSpec {
    /// The simulation's ground for this scene ground.
    pub fn to_ground(&self) -> Ground {
        Ground {
            height: self.height,
            restitution: self.restitution,
            friction: self.friction,
        }
    }
}

impl BallSpec {
    /// The simulation's ball for this scene ball.
    pub fn to_ball(&self) -> Ball {
        Ball {
            position: Vec3::from_array(self.position),
            velocity: Vec3::from_array(self.velocity),
            radius: self.radius,
            start: self.start,
            k: self.k,
            duration: self.duration,
            abc: [self.falloff.a, self.falloff.b, self.falloff.c],
            expansion: self.falloff.expansion,
        }
    }
}

impl Scene {
    /// The §5 extensions this scene turns on (paper mode when `[physics]` and
    /// `[ground]` are absent).
    pub fn physics(&self) -> Physics {
        let p = self.physics.clone().unwrap_or_default();
        Physics {
            rotation: p.rotation,
            mass: match p.mass {
                MassSpec::Uniform => Mass::Uniform,
                MassSpec::Area => Mass::Area,
            },
            gravity: p.gravity,
            drag: p.drag,
            angular_drag: p.angular_drag,
            ground: self.ground.as_ref().map(GroundSpec::to_ground),
            max_angular_speed: p.max_angular_speed,
        }
    }

    /// Sets `[physics]` and `[ground]` from `physics` (the viewer's Physics panel);
    /// paper mode removes both tables.
    pub fn set_physics(&mut self, physics: &Physics) {
        let p = PhysicsSpec {
            rotation: physics.rotation,
            mass: match physics.mass {
                Mass::Uniform => MassSpec::Uniform,
                Mass::Area => MassSpec::Area,
            },
            gravity: physics.gravity,
            drag: physics.drag,
            angular_drag: physics.angular_drag,
            max_angular_speed: physics.max_angular_speed,
        };
        self.physics = (p != PhysicsSpec::default()).then_some(p);
        self.ground = physics.ground.map(|g| GroundSpec {
            height: g.height,
            restitution: g.restitution,
            friction: g.friction,
        });
    }

    /// The bombs and ball as the simulation takes them (what [`LoadedScene::build`]
    /// gives the simulation, without loading the mesh).
    pub fn dynamics(&self) -> (Vec<Bomb>, Option<Ball>) {
        (
            self.bombs.iter().map(BombSpec::to_bomb).collect(),
            self.ball.as_ref().map(BallSpec::to_ball),
        )
    }

    /// Host bytes of simulation state per fragment: the fragments with the state the
    /// physics needs, and, where steps can be culled, their spatially ordered copy.
    pub fn bytes_per_fragment(&self) -> f64 {
        let physics = self.physics();
        let copy = if spatial_order::may_cull(
            self.bombs.len(),
            self.ball.is_some() || !self.colliders.is_empty(),
        ) {
            spatial_order::bytes_per_fragment(&physics)
        } else {
            0.0
        };
        bytes_per_fragment(&physics) + copy
    }
}
