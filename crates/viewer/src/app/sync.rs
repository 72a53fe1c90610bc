//! Keeping the engine equal to the edited scene: building, re-simulating what changed,
//! advancing toward the target frame within the frame's budget.

use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use crate::platform::Instant;

use exploder_engine::{EngineKind, decide};
use exploder_gpu::{AdapterSummary, GpuContext};
use exploder_render::look::LookRef;
use exploder_sim::mesh::LoadOptions;
use exploder_sim::scene::{ColliderSpec, MeshSpec, SimulationSpec, Subdivision};
use exploder_sim::{Ball, Bomb, LoadedScene, Physics, Scene, Simulation};
use glam::Vec3;

use super::ExploderApp;
use crate::camera::OrbitCamera;
use crate::document::{absolute_lexical, with_mesh};
use crate::panels::mesh::{MeshEdit, MeshFacts};
use crate::pending::Pending;
use crate::timeline::Timeline;

/// What the engine was built from: compared with the edited scene every frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Applied {
    /// The mesh settings.
    pub mesh: MeshSpec,
    /// The mesh file, absolute.
    pub mesh_file: PathBuf,
    /// Triangles of the mesh (before subdivision).
    pub triangles: usize,
    /// Fragments the mesh was cut into.
    pub fragments: usize,
    /// The scene's bombs when the mesh was cut: an adaptive plan (docs/model.md §7)
    /// follows them, so moving one makes the plan stale until Apply.
    pub planned_bombs: Vec<Bomb>,
    /// Bounds of the rest mesh.
    pub bounds: (Vec3, Vec3),
    /// The mean rest area of a fragment (the size ramp's middle).
    pub fragment_area: f32,
    /// Frame rate, substeps, duration.
    pub simulation: SimulationSpec,
    /// Bombs and ball as simulated.
    pub dynamics: (Vec<Bomb>, Option<Ball>),
    /// The colliders as simulated (docs/model.md §8).
    pub colliders: Vec<ColliderSpec>,
    /// The docs/model.md §5 extensions as simulated.
    pub physics: Physics,
    /// The mesh's look (texture coordinates, normals, materials), when it has one.
    pub look: Option<LookRef>,
}

impl Applied {
    /// The mesh panel's view of these settings.
    pub fn mesh_edit(&self) -> MeshEdit {
        MeshEdit::of(&self.mesh, &self.mesh_file)
    }

    /// What the mesh panel shows of the mesh in use, with `scene`'s current bombs.
    pub fn mesh_facts(&self, scene: &Scene) -> MeshFacts {
        MeshFacts {
            triangles: self.triangles,
            fragments: self.fragments,
            stale_plan: self.mesh.subdivision == Subdivision::Adaptive
                && scene.dynamics().0 != self.planned_bombs,
        }
    }
}

/// A built scene: the engine and what it was built from.
pub(super) struct Built {
    pub engine: Timeline,
    pub applied: Applied,
    /// What of the source's look could not be loaded (`LoadReport::warnings`).
    pub warnings: Vec<String>,
}

/// Makes the timeline on the engine `kind` resolves to on the window's adapter
/// ([`decide`]: `auto` takes it when it is a hardware GPU) for `start` (a simulation at
/// time 0).
fn make_engine(
    kind: EngineKind,
    start: Simulation,
    sim: &SimulationSpec,
    frames: u64,
    render_state: Option<&egui_wgpu::RenderState>,
    budget: usize,
) -> Result<Timeline, String> {
    let computes = render_state.is_some_and(|rs| {
        let flags = rs.adapter.get_downlevel_capabilities().flags;
        flags.contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
            && rs.device.limits().max_storage_buffers_per_shader_stage
                >= exploder_gpu::simulation::STORAGE_BUFFERS_NEEDED
    });
    let ctx = match (kind, render_state) {
        (EngineKind::Gpu, _) if !crate::platform::GPU_ENGINE => {
            return Err("the GPU engine is not in this build: it runs on the CPU".into());
        }
        (EngineKind::Gpu, Some(_)) if !computes => {
            return Err(
                "the GPU engine needs compute shaders, which this device lacks (WebGL 2): \
                 it runs on the CPU"
                    .into(),
            );
        }
        (EngineKind::Cpu, _) | (EngineKind::Auto, None) => None,
        (EngineKind::Auto, Some(_)) if !crate::platform::GPU_ENGINE || !computes => None,
        (EngineKind::Gpu, None) => {
            return Err("the GPU engine needs the window's wgpu device".into());
        }
        (_, Some(rs)) => {
            let adapter = AdapterSummary::of(&rs.adapter.get_info());
            let decision = decide(kind, Ok(&adapter)).map_err(|e| e.to_string())?;
            decision.announce();
            decision.gpu.then(|| {
                Arc::new(GpuContext::from_existing(
                    rs.instance.clone(),
                    rs.adapter.clone(),
                    rs.device.clone(),
                    rs.queue.clone(),
                ))
            })
        }
    };
    Timeline::on(ctx, start, sim.substeps, frames, budget).map_err(|e| format!("GPU engine: {e}"))
}

/// Validates, loads (under `options`) and subdivides `loaded` and makes its engine.
pub(super) fn build(
    loaded: &LoadedScene,
    kind: EngineKind,
    render_state: Option<&egui_wgpu::RenderState>,
    budget: usize,
    options: &LoadOptions,
) -> Result<Built, String> {
    let scene = &loaded.scene;
    scene.validate(&loaded.path).map_err(|e| e.to_string())?;
    let built = loaded.build_with(options).map_err(|e| e.to_string())?;
    let applied = Applied {
        mesh: scene.mesh.clone(),
        mesh_file: absolute_lexical(&built.mesh_path),
        triangles: built.report.triangles,
        fragments: built.plan.fragment_count(),
        planned_bombs: scene.dynamics().0,
        bounds: built.mesh.bounds(),
        fragment_area: built.mean_fragment_area(),
        simulation: scene.simulation.clone(),
        dynamics: scene.dynamics(),
        colliders: scene.colliders.clone(),
        physics: scene.physics(),
        look: built.look.clone().map(LookRef),
    };
    let engine = make_engine(
        kind,
        built.simulation,
        &scene.simulation,
        scene.frame_count(),
        render_state,
        budget,
    )?;
    Ok(Built {
        engine,
        applied,
        warnings: built.report.warnings.clone(),
    })
}

/// The camera a scene starts with: its `[camera]`, else framed on the mesh.
pub(super) fn initial_camera(scene: &Scene, bounds: (Vec3, Vec3), aspect: f32) -> OrbitCamera {
    OrbitCamera::from_camera(&exploder_render::Camera::for_scene(
        scene.camera.as_ref(),
        bounds,
        aspect,
    ))
}

/// The load warnings as one message, `None` when there are none.
pub(super) fn load_warning(warnings: &[String]) -> Option<String> {
    (!warnings.is_empty()).then(|| format!("loaded without: {}", warnings.join("; ")))
}

/// How often a long re-simulation shows its intermediate state.
const SHOW_EVERY: Duration = Duration::from_millis(250);

impl ExploderApp {
    /// Re-simulates whatever the edited scene changed since the last frame.
    pub(super) fn sync(&mut self) {
        let scene = &self.doc.scene;
        let spec = &scene.simulation;
        let old = &self.applied.simulation;
        if spec.fps != old.fps || spec.substeps != old.substeps {
            if let Err(e) = scene.validate(&self.doc.path) {
                self.error = Some(e.to_string());
                return;
            }
            let time = self.target as f64 / old.fps as f64;
            self.rebuild_engine(self.engine.kind());
            self.set_target_frame((time * self.doc.scene.simulation.fps as f64).round() as u64);
        } else if spec.duration != old.duration {
            let frames = scene.frame_count();
            if let Err(e) = self.engine.set_frame_count(frames) {
                self.error = Some(e);
            }
            self.applied.simulation = spec.clone();
            self.set_target_frame(self.target);
        }
        self.sync_physics();
        self.sync_colliders();
        let dynamics = self.doc.scene.dynamics();
        if dynamics != self.applied.dynamics {
            if let Err(e) = self.doc.scene.validate(&self.doc.path) {
                self.error = Some(e.to_string());
                return;
            }
            let (bombs, ball) = dynamics.clone();
            match self.engine.set_dynamics(bombs, ball) {
                Ok(_) => {
                    self.applied.dynamics = dynamics;
                    self.epoch += 1;
                }
                Err(e) => self.error = Some(e),
            }
        }
    }

    /// Applies the Physics panel's edits: the extensions act from time 0, so the
    /// timeline re-simulates from frame 0 (keyframes are dropped) toward the same frame.
    fn sync_physics(&mut self) {
        let physics = self.doc.scene.physics();
        if physics == self.applied.physics {
            return;
        }
        if let Err(e) = self.doc.scene.validate(&self.doc.path) {
            self.error = Some(e.to_string());
            return;
        }
        match self.engine.set_physics(physics) {
            Ok(_) => {
                self.applied.physics = physics;
                self.epoch += 1;
            }
            Err(e) => self.error = Some(e),
        }
    }

    /// A new engine of `kind` from the current fragments and the edited scene's timing
    /// and dynamics (no mesh reload).
    pub(super) fn rebuild_engine(&mut self, kind: EngineKind) {
        let scene = &self.doc.scene;
        let (bombs, ball) = scene.dynamics();
        let mut fragments = self.engine.start().fragments.clone();
        fragments.reset_state();
        let start = Simulation::new(fragments, bombs, ball, scene.step_size())
            .with_colliders(self.engine.start().collider_list())
            .with_physics(self.applied.physics);
        let rs = self.viewport.render_state().cloned();
        match make_engine(
            kind,
            start,
            &scene.simulation,
            scene.frame_count(),
            rs.as_ref(),
            self.config.keyframe_budget,
        ) {
            Ok(engine) => {
                self.engine = engine;
                self.applied.simulation = scene.simulation.clone();
                self.applied.dynamics = scene.dynamics();
                self.scene_key += 1;
            }
            Err(e) => {
                self.error = Some(e);
                // Keep the previous timing so the engine and the panel agree.
                self.doc.scene.simulation = self.applied.simulation.clone();
            }
        }
    }

    /// Picks another engine.
    pub(super) fn switch_engine(&mut self, kind: EngineKind) {
        self.rebuild_engine(kind);
        if self.engine.kind() == kind {
            self.info = Some(format!(
                "{} engine in use",
                crate::panels::simulation::label(kind)
            ));
        }
    }

    /// Replaces the scene by `candidate` if it builds; otherwise shows why and keeps
    /// the current one. `what` names it in messages.
    pub(super) fn try_replace(
        &mut self,
        candidate: LoadedScene,
        what: &str,
        new_camera: bool,
    ) -> bool {
        let options = self.config.load.clone();
        self.try_replace_with(candidate, options, what, new_camera)
    }

    /// [`Self::try_replace`] reading the files under `options`, which the app keeps
    /// when the scene builds.
    pub(super) fn try_replace_with(
        &mut self,
        candidate: LoadedScene,
        options: LoadOptions,
        what: &str,
        new_camera: bool,
    ) -> bool {
        let rs = self.viewport.render_state().cloned();
        let budget = self.config.keyframe_budget;
        let built = build(
            &candidate,
            self.engine.kind(),
            rs.as_ref(),
            budget,
            &options,
        )
        .or_else(|e| {
            if self.engine.kind() == EngineKind::Gpu {
                // Retry on the CPU before giving up: the GPU may be what failed.
                build(&candidate, EngineKind::Cpu, rs.as_ref(), budget, &options).map_err(|_| e)
            } else {
                Err(e)
            }
        });
        match built {
            Ok(b) => {
                self.config.load = options;
                if new_camera {
                    self.viewport.camera =
                        initial_camera(&candidate.scene, b.applied.bounds, self.viewport.aspect());
                }
                self.doc = candidate;
                self.engine = b.engine;
                self.applied = b.applied;
                self.physics_first = !self.applied.physics.is_paper();
                self.colliders_first = !self.applied.colliders.is_empty();
                self.mesh_edit = self.applied.mesh_edit();
                self.scene_key += 1;
                self.selected = self.selected.filter(|&s| s < self.doc.scene.bombs.len());
                self.set_target_frame(if new_camera { 0 } else { self.target });
                self.error = None;
                self.info = Some(format!("Opened {what}"));
                self.warning = load_warning(&b.warnings);
                true
            }
            Err(e) => {
                self.error = Some(format!(
                    "could not open {what} (kept the previous scene): {e}"
                ));
                false
            }
        }
    }

    /// Applies the mesh panel's settings.
    pub(super) fn apply_mesh_edit(&mut self) {
        let edit = self.mesh_edit.clone();
        let mut candidate = if edit.path == self.applied.mesh_edit().path {
            self.doc.clone()
        } else {
            with_mesh(&self.doc, std::path::Path::new(edit.path.trim()))
        };
        edit.apply_to(&mut candidate.scene.mesh);
        let new_file = edit.path != self.applied.mesh_edit().path;
        if !self.try_replace(candidate, &format!("mesh {}", edit.path.trim()), new_file) {
            // Keep the edit so it can be corrected.
            self.mesh_edit = edit;
        }
    }

    /// Advances the playing clock and the engine, within the frame's budget.
    pub(super) fn advance(&mut self, ctx: &egui::Context) {
        let last = self.doc.scene.frame_count().saturating_sub(1);
        if self.playing {
            if self.engine.frame() == self.target {
                let dt = ctx.input(|i| i.stable_dt).min(0.1) as f64;
                self.play_accum += dt * self.doc.scene.simulation.fps as f64;
                let n = self.play_accum.floor();
                self.play_accum -= n;
                self.target = (self.target + n as u64).min(last);
            } else {
                self.play_accum = 0.0;
            }
            if self.target >= last && self.engine.frame() == last {
                if self.looping {
                    self.target = 0;
                } else {
                    self.playing = false;
                }
            }
        }
        // When frames are slow anyway (a software GPU), the simulation may take as long
        // as a frame: re-simulation then catches up in a few frames, not dozens.
        let frame = self
            .timing
            .frame
            .unwrap_or_default()
            .min(Duration::from_millis(150));
        self.advance_until(Instant::now() + self.config.sim_budget.max(frame), true);
    }

    /// Simulates toward the target until `deadline`; true once there.
    /// `paced`: where the host cannot wait for the device, submit no more than it has
    /// finished ([`Timeline::advance_toward`]); else queue every frame now.
    pub(super) fn advance_until(&mut self, deadline: Instant, paced: bool) -> bool {
        let advanced = match paced {
            true => self.engine.advance_toward(self.target, deadline),
            false => self.engine.advance_unpaced(self.target, deadline),
        };
        let done = match advanced {
            Ok(done) => done,
            Err(e) => {
                self.error = Some(format!("simulation failed: {e}"));
                self.playing = false;
                self.target = self.engine.frame();
                true
            }
        };
        let now = (self.engine.frame(), self.scene_key, self.epoch);
        // While catching up, show progress now and then, but never a step back in time
        // (after an edit the engine restarts from an earlier keyframe).
        let progress = self.last_shown.elapsed() >= SHOW_EVERY && now.0 >= self.shown.0;
        if now != self.shown && (done || progress) {
            self.shown = now;
            self.show_state();
        }
        done
    }

    /// Marks the engine's state as the one to draw.
    fn show_state(&mut self) {
        self.version += 1;
        self.last_shown = Instant::now();
        match self.engine.spawned_bombs_later() {
            Ok(fut) => self.spawned_read = Some(Pending::new(fut)),
            Err(e) => self.error = Some(e),
        }
        self.receive_reads();
    }
}
