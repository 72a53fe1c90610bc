//! One scene in a page: built from its text and in-memory files exactly as the command
//! line builds it from disk, and stepped on the native engines, so a page's numbers are
//! the command line's (docs/web.md).

use std::path::Path;
use std::sync::Arc;

use exploder_engine::Engine;
use exploder_gpu::GpuContext;
use exploder_sim::mesh::{LoadOptions, MemoryFiles};
use exploder_sim::scene::{BuiltScene, MAX_SCENE_BYTES};
use exploder_sim::{LoadedScene, SimError};

/// What a page is told when something fails: the message the command line prints after
/// `error: `, with the file's key where the command line names its path.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct WebError {
    message: String,
}

impl WebError {
    /// An error in words.
    pub fn new(message: impl Into<String>) -> Self {
        Self {
            message: message.into(),
        }
    }

    /// `e` and its causes on one line, each cause only where the message does not
    /// already contain it (the command line's rule).
    pub fn of(e: &dyn std::error::Error) -> Self {
        let mut message = e.to_string();
        let mut cause = e.source();
        while let Some(c) = cause {
            let text = c.to_string();
            if !message.contains(&text) {
                message = format!("{message}: {text}");
            }
            cause = c.source();
        }
        Self { message }
    }
}

impl From<SimError> for WebError {
    fn from(e: SimError) -> Self {
        Self::of(&e)
    }
}

impl From<exploder_gpu::GpuError> for WebError {
    fn from(e: exploder_gpu::GpuError) -> Self {
        Self::of(&e)
    }
}

/// Fragment corners, 9 floats per fragment (three corners of x, y, z), in the vertex
/// order of `exploder simulate --dump-obj`.
pub type Positions = Vec<f32>;

/// A scene built for a page, with its CPU engine kept where it last stopped so that
/// asking for later times steps on from there.
#[derive(Debug)]
pub struct WebScene {
    loaded: LoadedScene,
    built: BuiltScene,
    cpu: Option<Engine>,
    gpu: Option<Engine>,
}

impl WebScene {
    /// Parses, validates and builds the scene `text`, named `name` (its mesh path is
    /// relative to `name`'s folder), reading the mesh and what it names from `files`.
    pub fn load(text: &str, name: &str, files: MemoryFiles) -> Result<WebScene, WebError> {
        let path = Path::new(name);
        if text.len() as u64 > MAX_SCENE_BYTES {
            return Err(WebError::new(format!(
                "{name}: the file has {} bytes, over the limit of {MAX_SCENE_BYTES} bytes for scene files",
                text.len()
            )));
        }
        let loaded = LoadedScene::from_text(text, path)?;
        let options = LoadOptions {
            files: Some(Arc::new(files)),
            ..LoadOptions::default()
        };
        let built = loaded.build_with(&options)?;
        Ok(WebScene {
            loaded,
            built,
            cpu: None,
            gpu: None,
        })
    }

    /// The scene as loaded.
    pub fn loaded(&self) -> &LoadedScene {
        &self.loaded
    }

    /// The built scene (mesh, look, the simulation at time 0).
    pub fn built(&self) -> &BuiltScene {
        &self.built
    }

    /// The number of fragments.
    pub fn fragments(&self) -> usize {
        self.built.simulation.fragments.len()
    }

    /// The steps to time `t` (seconds), as `simulate --until t` counts them.
    pub fn steps_until(&self, t: f64) -> Result<u64, WebError> {
        if !t.is_finite() || t < 0.0 {
            return Err(WebError::new(format!(
                "t: must be a time ≥ 0 in seconds, got {t}"
            )));
        }
        Ok(self.loaded.scene.steps_until(t as f32))
    }

    /// The corners at time `t` on the CPU engine (single-threaded in wasm).
    pub async fn cpu_positions(&mut self, t: f64) -> Result<Positions, WebError> {
        let steps = self.steps_until(t)?;
        let engine = match self.cpu.take() {
            Some(e) if e.steps() <= steps => e,
            _ => Engine::cpu_engine(self.built.simulation.clone()),
        };
        let engine = self.cpu.insert(engine);
        engine.advance_to_step(steps)?;
        Ok(engine.corners_async().await?)
    }

    /// The corners at time `t` on the GPU engine on `ctx` (the same WGSL kernels as on
    /// native); the readback is awaited, so it never blocks a page.
    pub async fn gpu_positions(
        &mut self,
        ctx: &Arc<GpuContext>,
        t: f64,
    ) -> Result<Positions, WebError> {
        let steps = self.steps_until(t)?;
        let engine = match self.gpu.take() {
            Some(e) if e.steps() <= steps => e,
            _ => Engine::with_context(Some(ctx.clone()), &self.built.simulation)?,
        };
        let engine = self.gpu.insert(engine);
        engine.advance_to_step(steps)?;
        Ok(engine.corners_async().await?)
    }
}
