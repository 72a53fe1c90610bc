//! `--engine` and `--backend`, flattened into the subcommands that simulate, and how
//! they become an [`Engine`]. They are two groups, not one, so that each subcommand's
//! `--help` keeps listing them where it always did.

use std::sync::Arc;

use exploder_engine::{Engine, EngineKind, select_context};
use exploder_gpu::{BackendChoice, GpuContext};
use exploder_sim::Simulation;

use crate::usage::UsageError;

/// `--engine` (a subcommand may say more about it with `mut_arg("engine", …)`).
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct EngineArgs {
    /// Which engine runs the simulation (auto: the GPU engine on a hardware GPU, the
    /// CPU engine on a software adapter or none).
    #[arg(long, value_enum, default_value_t = EngineKind::Auto)]
    pub engine: EngineKind,
}

/// `--backend` (a subcommand may say more about it with `mut_arg("backend", …)`).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct BackendArgs {
    /// Graphics backend for the GPU engine: vulkan, gl, metal or dx12.
    #[arg(long)]
    pub backend: Option<String>,
}

impl BackendArgs {
    /// The backend asked for; none given means "automatic" (`WGPU_BACKEND`, then the
    /// best).
    pub fn choice(&self) -> Result<BackendChoice, UsageError> {
        match &self.backend {
            None => Ok(BackendChoice::Auto),
            Some(s) => s.parse().map_err(|_| {
                UsageError(format!(
                    "--backend: expected auto, vulkan, gl, metal or dx12, got {s:?}"
                ))
            }),
        }
    }
}

impl EngineArgs {
    /// The engine these flags ask for, on a GPU context of its own when it is the GPU's.
    pub fn open(&self, backend: &BackendArgs, sim: &Simulation) -> anyhow::Result<Engine> {
        Ok(Engine::new(self.engine, backend.choice()?, sim)?)
    }

    /// The engine these flags ask for, sharing `ctx` (the renderer's) when it is the GPU's.
    pub fn open_on(&self, ctx: &Arc<GpuContext>, sim: &Simulation) -> anyhow::Result<Engine> {
        Ok(Engine::with_context(select_context(self.engine, ctx), sim)?)
    }
}
