//! [`ExploderApp`]: the whole viewer state and its frame.
//!
//! The edited scene (`doc`) is the single source of truth: panels and the mouse edit
//! it, and every frame [`ExploderApp::ui`] compares it with what the engine was built
//! from and re-simulates what changed (see `sync.rs`). Nothing here needs a window:
//! tests build the app with `egui_kittest` and drive it through its widgets.

mod blur;
mod colliders;
mod embed;
mod input;
mod layout;
mod messages;
mod reads;
mod sync;
mod timing;

use std::path::Path;
use std::time::Duration;

use crate::platform::Instant;

use exploder_sim::mesh::LoadOptions;
use exploder_sim::{Fragments, LoadedScene, Scene};
use glam::Vec3;

use crate::camera::OrbitCamera;
use exploder_engine::EngineKind;

use crate::export::ExportJob;
use crate::keyframes::DEFAULT_KEYFRAME_BUDGET;
use crate::panels::files::FileFields;
use crate::panels::mesh::MeshEdit;
use crate::pending::Pending;
use crate::timeline::Timeline;
use crate::viewport::Viewport;

pub(crate) use reads::DroppedBytes;
pub use sync::Applied;
pub use timing::Timing;

/// How the app runs (beyond the scene).
#[derive(Clone, Debug, PartialEq)]
pub struct AppConfig {
    /// Close the window after drawing this many frames (CI smoke runs).
    pub exit_after_frames: Option<u64>,
    /// Start playing at once.
    pub autoplay: bool,
    /// Memory for the CPU engine's keyframes, in bytes.
    pub keyframe_budget: usize,
    /// Simulation time allowed per UI frame (at least; up to the frame time when
    /// frames are slower); longer re-simulations continue over the next frames.
    pub sim_budget: Duration,
    /// The engine to start with (`auto`: the GPU engine on a hardware GPU, else the
    /// CPU engine, as everywhere).
    pub engine: EngineKind,
    /// Print frame-time statistics to stderr when the window closes.
    pub print_stats: bool,
    /// Samples per pixel of the 3D view (1 or 4); `None`: 4 on a hardware GPU, 1 on
    /// a software adapter.
    pub msaa: Option<u32>,
    /// Start over at the end of the animation.
    pub looping: bool,
    /// How the mesh and colliders are read: from disk, or from the files a page handed
    /// in ([`LoadOptions::files`]). Kept for every rebuild (the Mesh section's Apply,
    /// colliders); opening another scene from memory replaces it.
    pub load: LoadOptions,
}

impl Default for AppConfig {
    fn default() -> Self {
        Self {
            exit_after_frames: None,
            autoplay: false,
            keyframe_budget: DEFAULT_KEYFRAME_BUDGET,
            sim_budget: Duration::from_millis(25),
            engine: if crate::platform::GPU_ENGINE {
                EngineKind::Auto
            } else {
                EngineKind::Cpu
            },
            print_stats: false,
            msaa: None,
            looping: false,
            load: LoadOptions::default(),
        }
    }
}

/// The viewer: edited scene, engine, view, panels' state.
pub struct ExploderApp {
    config: AppConfig,
    doc: LoadedScene,
    applied: Applied,
    engine: Timeline,
    viewport: Viewport,
    selected: Option<usize>,
    playing: bool,
    looping: bool,
    target: u64,
    play_accum: f64,
    mesh_edit: MeshEdit,
    files: FileFields,
    error: Option<String>,
    info: Option<String>,
    /// What the last load could not read (a texture, a material library).
    warning: Option<String>,
    export: Option<ExportJob>,
    timing: Timing,
    frames_drawn: u64,
    /// Changes whenever the displayed fragment state changes.
    version: u64,
    /// Sub-frames drawn by the blurred view (`app/blur.rs`).
    sub_frames_drawn: u64,
    last_shown: Instant,
    /// Changes whenever the fragment set is rebuilt.
    scene_key: u64,
    /// Changes whenever the engine restarts with new bombs or ball.
    epoch: u64,
    /// (frame, scene_key, epoch) of the state drawn.
    shown: (u64, u64, u64),
    /// Bombs the ball has spawned up to the state drawn.
    spawned: Vec<exploder_sim::Bomb>,
    /// Those bombs on their way from the device.
    spawned_read: Option<Pending<Result<Vec<exploder_sim::Bomb>, String>>>,
    /// A click that places a bomb, waiting for the fragments it hits.
    pick: Option<reads::Pick>,
    /// Files dropped in a browser, being read.
    dropped_read: Option<reads::DroppedBytes>,
    /// The Physics section comes right after Bombs, open (the opened scene uses docs/model.md
    /// §5), or last and folded (paper scenes: the sections users need most stay in
    /// view). Set when a scene is opened, so the section never jumps while edited.
    physics_first: bool,
    /// Colliders likewise: after Bombs when the opened scene has some, else last.
    colliders_first: bool,
}

impl std::fmt::Debug for ExploderApp {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ExploderApp")
            .field("scene", &self.doc.path)
            .field("engine", &self.engine.kind())
            .field("frame", &self.engine.frame())
            .field("selected", &self.selected)
            .finish_non_exhaustive()
    }
}

impl ExploderApp {
    /// The viewer on `loaded`, drawing with `render_state` (eframe's wgpu device;
    /// `None` runs without a 3D view). Fails when the scene cannot be built.
    pub fn new(
        render_state: Option<egui_wgpu::RenderState>,
        loaded: LoadedScene,
        config: AppConfig,
    ) -> Result<ExploderApp, String> {
        let built = sync::build(
            &loaded,
            config.engine,
            render_state.as_ref(),
            config.keyframe_budget,
            &config.load,
        )?;
        let camera = sync::initial_camera(&loaded.scene, built.applied.bounds, 16.0 / 9.0);
        let viewport = Viewport::new(render_state, camera, config.msaa);
        let mesh_edit = built.applied.mesh_edit();
        let mut app = ExploderApp {
            playing: config.autoplay,
            looping: config.looping,
            config,
            files: FileFields {
                open: String::new(),
                save: loaded.path.display().to_string(),
                export_dir: "frames".into(),
                collider: String::new(),
            },
            doc: loaded,
            applied: built.applied,
            engine: built.engine,
            viewport,
            selected: None,
            target: 0,
            play_accum: 0.0,
            mesh_edit,
            error: None,
            info: None,
            warning: sync::load_warning(&built.warnings),
            export: None,
            timing: Timing::default(),
            frames_drawn: 0,
            version: 0,
            sub_frames_drawn: 0,
            last_shown: Instant::now(),
            scene_key: 1,
            epoch: 0,
            shown: (0, 0, 0),
            spawned: Vec::new(),
            spawned_read: None,
            pick: None,
            dropped_read: None,
            physics_first: false,
            colliders_first: false,
        };
        app.physics_first = !app.applied.physics.is_paper();
        app.colliders_first = !app.applied.colliders.is_empty();
        app.selected = (!app.doc.scene.bombs.is_empty()).then_some(0);
        Ok(app)
    }

    /// The viewer for eframe: uses the window's wgpu device.
    pub fn from_creation_context(
        cc: &eframe::CreationContext<'_>,
        loaded: LoadedScene,
        config: AppConfig,
    ) -> Result<ExploderApp, String> {
        Self::new(cc.wgpu_render_state.clone(), loaded, config)
    }

    /// The edited scene.
    pub fn scene(&self) -> &Scene {
        &self.doc.scene
    }

    /// The edited scene with its file.
    pub fn loaded_scene(&self) -> &LoadedScene {
        &self.doc
    }

    /// Mutable access to the edited scene (changes are simulated on the next frame).
    pub fn scene_mut(&mut self) -> &mut Scene {
        &mut self.doc.scene
    }

    /// The scene file (or `<scene>`).
    pub fn scene_path(&self) -> &Path {
        &self.doc.path
    }

    /// The selected bomb.
    pub fn selected_bomb(&self) -> Option<usize> {
        self.selected
    }

    /// Selects a bomb (or none).
    pub fn select_bomb(&mut self, i: Option<usize>) {
        self.selected = i.filter(|&i| i < self.doc.scene.bombs.len());
    }

    /// The error shown, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The last success message shown, if any.
    pub fn info(&self) -> Option<&str> {
        self.info.as_deref()
    }

    /// What the last load of a mesh could not read, shown as a warning.
    pub fn warning(&self) -> Option<&str> {
        self.warning.as_deref()
    }

    /// The 3D view.
    pub fn viewport(&self) -> &Viewport {
        &self.viewport
    }

    /// The orbit camera.
    pub fn camera_mut(&mut self) -> &mut OrbitCamera {
        &mut self.viewport.camera
    }

    /// The engine.
    pub fn engine(&self) -> &Timeline {
        &self.engine
    }

    /// Bounds of the rest mesh (normalised when the scene says so).
    pub fn mesh_bounds(&self) -> (Vec3, Vec3) {
        self.applied.bounds
    }

    /// The frame asked for (the engine may still be on its way).
    pub fn target_frame(&self) -> u64 {
        self.target
    }

    /// Jumps to a frame (clamped).
    pub fn set_target_frame(&mut self, frame: u64) {
        self.target = frame.min(self.doc.scene.frame_count().saturating_sub(1));
    }

    /// Whether the animation plays.
    pub fn is_playing(&self) -> bool {
        self.playing
    }

    /// The fragments at the engine's current frame.
    pub fn current_fragments(&self) -> Result<std::borrow::Cow<'_, Fragments>, String> {
        self.engine.current_fragments()
    }

    /// Frame timings so far.
    pub fn timing(&self) -> &Timing {
        &self.timing
    }

    /// Applies every pending change and simulates to the target frame without a time
    /// limit (for tests and measurements).
    pub fn settle(&mut self) {
        self.sync();
        let far = Instant::now() + Duration::from_secs(3600);
        while !self.advance_until(far, false) {}
    }

    /// One frame of the viewer in `ui` (the whole window).
    pub fn ui(&mut self, ui: &mut egui::Ui) {
        let started = Instant::now();
        self.timing.begin(started);
        let ctx = ui.ctx().clone();
        self.handle_dropped_files(&ctx);
        self.handle_keys(&ctx);
        self.receive_reads();
        egui::Panel::left("exploder controls")
            .resizable(true)
            .default_size(350.0)
            .show(ui, |ui| {
                egui::ScrollArea::vertical()
                    .auto_shrink([false, false])
                    .show(ui, |ui| self.side_panel(ui));
            });
        egui::Panel::bottom("exploder timeline").show(ui, |ui| self.timeline_bar(ui));
        self.sync();
        self.advance(&ctx);
        egui::CentralPanel::no_frame().show(ui, |ui| self.central(ui));
        self.timing.end(started.elapsed());
        self.frames_drawn += 1;
        let busy = self.playing
            || self.pending_frames() > 0
            || self.spawned_read.is_some()
            || self.pick.is_some()
            || self.dropped_read.is_some()
            || self.engine.busy()
            || self.export.as_ref().is_some_and(|e| !e.progress().finished)
            || self.config.exit_after_frames.is_some();
        if busy {
            ctx.request_repaint();
        }
        if let Some(n) = self.config.exit_after_frames
            && self.frames_drawn >= n
        {
            ctx.send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }

    /// Frames the engine still has to simulate to show the target.
    pub fn pending_frames(&self) -> u64 {
        self.target.abs_diff(self.engine.frame())
    }
}

impl eframe::App for ExploderApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        ExploderApp::ui(self, ui);
    }

    fn on_exit(&mut self) {
        self.report();
    }
}
