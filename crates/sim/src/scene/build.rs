//! From a scene file to a simulation at time 0.

use std::path::PathBuf;

use glam::Vec3;

use super::{BallSpec, BombSpec, LoadedScene, Scene};
use crate::ball_contact::Ball;
use crate::bomb::Bomb;
use crate::error::{Result, SimError};
use crate::fragments::BYTES_PER_FRAGMENT;
use crate::mesh::{LoadReport, Mesh};
use crate::simulation::Simulation;
use crate::subdivide::{fragments_per_triangle, subdivide};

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
}

pub(super) fn build(loaded: &LoadedScene) -> Result<BuiltScene> {
    let scene = &loaded.scene;
    let mesh_path = loaded.mesh_path();
    let (mut mesh, report) = Mesh::load(&mesh_path)?;
    let fragments = report.triangles as u64 * fragments_per_triangle(scene.mesh.subdivision);
    let needed = fragments as f64 * BYTES_PER_FRAGMENT;
    let limit = scene.simulation.memory_limit_mib;
    if needed > (limit as f64) * 1024.0 * 1024.0 {
        return Err(SimError::MemoryLimit {
            path: loaded.path.clone(),
            fragments,
            needed_mib: needed / (1024.0 * 1024.0),
            limit_mib: limit,
        });
    }
    if scene.mesh.normalize {
        mesh.normalize();
    }
    let frags = subdivide(&mesh, scene.mesh.subdivision);
    let (bombs, ball) = scene.dynamics();
    Ok(BuiltScene {
        mesh,
        report,
        mesh_path,
        simulation: Simulation::new(frags, bombs, ball, scene.step_size()),
    })
}

impl BombSpec {
    /// The simulation's bomb for this scene bomb.
    pub fn to_bomb(&self) -> Bomb {
        Bomb {
            origin: self.position,
            start: self.start,
            duration: self.duration,
            a: self.a,
            b: self.b,
            c: self.c,
            expansion: self.expansion,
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
            abc: [self.a, self.b, self.c],
            expansion: self.expansion,
        }
    }
}

impl Scene {
    /// The bombs and ball as the simulation takes them (what [`LoadedScene::build`]
    /// gives the simulation, without loading the mesh).
    pub fn dynamics(&self) -> (Vec<Bomb>, Option<Ball>) {
        (
            self.bombs.iter().map(BombSpec::to_bomb).collect(),
            self.ball.as_ref().map(BallSpec::to_ball),
        )
    }
}
