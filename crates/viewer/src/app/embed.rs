//! What a page embedding the viewer (or a script) asks of it: scenes and meshes from
//! files held in memory, the scene's TOML to download, seeking to a time, the engine
//! and adapter in use.

use std::path::Path;
use std::sync::Arc;

use exploder_sim::mesh::{LoadOptions, MemoryFiles};

use super::ExploderApp;

impl ExploderApp {
    /// Opens scene `text`, named `path` (in messages, and as the folder its files are
    /// relative to), reading its mesh and colliders from `files` (a page's files: see
    /// [`exploder_sim::mesh::MemoryFiles`]); a failure is shown and the current scene,
    /// with its files, stays.
    pub fn open_text(&mut self, text: &str, path: &Path, files: Arc<MemoryFiles>) -> bool {
        let what = path.display().to_string();
        let loaded = match exploder_sim::LoadedScene::from_text(text, path) {
            Ok(l) => l,
            Err(e) => {
                self.error = Some(format!(
                    "could not open {what} (kept the previous scene): {e}"
                ));
                return false;
            }
        };
        let options = LoadOptions {
            files: Some(files),
            ..self.config.load.clone()
        };
        self.selected = None;
        let ok = self.try_replace_with(loaded, options, &what, true);
        if ok {
            self.files.save = what;
            self.selected = (!self.doc.scene.bombs.is_empty()).then_some(0);
        }
        ok
    }

    /// Replaces the mesh by `mesh` (a path relative to the scene's folder) read from
    /// `files`, which join the files held (the colliders' stay); keeps the bombs.
    pub fn replace_mesh(&mut self, mesh: &Path, files: &MemoryFiles) -> bool {
        let mut held = self
            .config
            .load
            .files
            .as_deref()
            .cloned()
            .unwrap_or_default();
        for key in files.keys() {
            if let Some(bytes) = files.get(Path::new(key)) {
                held.insert(key, bytes.to_vec());
            }
        }
        let options = LoadOptions {
            files: Some(Arc::new(held)),
            ..self.config.load.clone()
        };
        let mut candidate = self.doc.clone();
        candidate.scene.mesh.path = mesh.to_owned();
        self.try_replace_with(candidate, options, &mesh.display().to_string(), true)
    }

    /// The scene with the current camera as the TOML `exploder` reads (what Save writes;
    /// a page offers it as a download).
    pub fn scene_toml(&self) -> String {
        let mut scene = self.doc.scene.clone();
        scene.camera = Some(self.viewport.camera.spec());
        scene.to_toml_string()
    }

    /// UI frames drawn so far.
    pub fn frames_drawn(&self) -> u64 {
        self.frames_drawn
    }

    /// How the scene's files are read.
    pub fn load_options(&self) -> &LoadOptions {
        &self.config.load
    }

    /// Plays the animation from the frame shown (`true`) or pauses it, as the timeline's
    /// play button does: while playing, the engine advances within each UI frame's
    /// budget.
    pub fn set_playing(&mut self, on: bool) {
        self.playing = on;
        self.play_accum = 0.0;
        if !on {
            self.target = self.engine.frame();
        }
    }

    /// The frame the engine is at (what the 3D view shows once drawn).
    pub fn frame(&self) -> u64 {
        self.engine.frame()
    }

    /// Pauses at the frame nearest `seconds` (clamped to the animation) and simulates
    /// to it without a time limit; returns that frame (for scripted screenshots).
    pub fn seek(&mut self, seconds: f64) -> u64 {
        self.playing = false;
        let fps = self.doc.scene.simulation.fps as f64;
        self.set_target_frame((seconds.max(0.0) * fps).round() as u64);
        self.settle();
        self.engine.frame()
    }

    /// The engine in use and what draws: `"cpu engine; adapter <name> (<backend>)"`, with
    /// why the 3D view is not drawn when it is not, and what the draw path leaves out
    /// (WebGL2's vertex-buffer path).
    pub fn backend_summary(&self) -> String {
        let engine = crate::panels::simulation::label(self.engine.kind()).to_lowercase();
        let adapter = match (self.viewport.render_state(), self.viewport.error()) {
            (Some(rs), _) => {
                // Browsers may leave the WebGPU adapter's name empty.
                let i = rs.adapter.get_info();
                match i.name.as_str() {
                    "" => format!("adapter ({:?})", i.backend),
                    name => format!("adapter {name} ({:?})", i.backend),
                }
            }
            (None, Some(e)) => format!("no 3D view: {e}"),
            (None, None) => "no 3D view".to_owned(),
        };
        match self.viewport.notice() {
            Some(notice) => format!("{engine} engine; {adapter}; {notice}"),
            None => format!("{engine} engine; {adapter}"),
        }
    }
}
