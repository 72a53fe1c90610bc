//! Engine selection shared by `simulate`, `render` and `bench`: the CPU reference or the
//! GPU compute engine, behind one small interface.

use std::sync::Arc;

use exploder_gpu::{AdapterSummary, BackendChoice, GpuContext, GpuSimulation};
use exploder_sim::Simulation;

/// Which engine runs a simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum EngineKind {
    /// The GPU when an adapter exists, else the CPU (with a notice).
    Auto,
    /// The CPU reference (rayon).
    Cpu,
    /// WGSL compute shaders through wgpu.
    Gpu,
}

/// A mistake in the command-line arguments (exit code 2, like bad input files).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Parses `--backend`; `None` means "automatic" (`WGPU_BACKEND`, then the best).
pub fn backend_choice(backend: Option<&str>) -> anyhow::Result<BackendChoice> {
    match backend {
        None => Ok(BackendChoice::Auto),
        Some(s) => s.parse().map_err(|_| {
            UsageError(format!(
                "--backend: expected auto, vulkan, gl, metal or dx12, got {s:?}"
            ))
            .into()
        }),
    }
}

/// Opens a GPU context for `kind`: `Some` for gpu, `None` for cpu, and for auto
/// whichever works (printing a notice when it falls back to the CPU).
pub fn open_gpu(
    kind: EngineKind,
    backend: Option<&str>,
) -> anyhow::Result<Option<Arc<GpuContext>>> {
    let choice = backend_choice(backend)?;
    match kind {
        EngineKind::Cpu => Ok(None),
        EngineKind::Gpu => Ok(Some(Arc::new(GpuContext::new(choice)?))),
        EngineKind::Auto => match GpuContext::new(choice) {
            Ok(ctx) => Ok(Some(Arc::new(ctx))),
            Err(e) => {
                eprintln!("note: using the CPU engine: {e}");
                Ok(None)
            }
        },
    }
}

/// A simulation on the CPU or on the GPU.
pub struct Engine {
    /// The CPU simulation (the state itself with the CPU engine; time 0 and the scene's
    /// bombs with the GPU engine, refreshed by [`Engine::download`]).
    cpu: Simulation,
    gpu: Option<(Arc<GpuContext>, GpuSimulation)>,
}

impl Engine {
    /// Starts an engine of `kind` on a copy of `sim`.
    pub fn new(
        kind: EngineKind,
        backend: Option<&str>,
        sim: &Simulation,
    ) -> anyhow::Result<Engine> {
        let ctx = open_gpu(kind, backend)?;
        Self::with_context(ctx, sim)
    }

    /// Starts the GPU engine on `ctx`, or the CPU one when `ctx` is `None`.
    pub fn with_context(ctx: Option<Arc<GpuContext>>, sim: &Simulation) -> anyhow::Result<Engine> {
        let gpu = match ctx {
            Some(ctx) => {
                let g = GpuSimulation::new(&ctx, sim)?;
                Some((ctx, g))
            }
            None => None,
        };
        Ok(Engine {
            cpu: sim.clone(),
            gpu,
        })
    }

    /// `"cpu"` or `"gpu"`.
    pub fn name(&self) -> &'static str {
        if self.gpu.is_some() { "gpu" } else { "cpu" }
    }

    /// The GPU adapter, with the GPU engine.
    pub fn adapter(&self) -> Option<&AdapterSummary> {
        self.gpu.as_ref().map(|(ctx, _)| &ctx.summary)
    }

    /// The GPU context and simulation, with the GPU engine.
    pub fn gpu(&self) -> Option<(&Arc<GpuContext>, &GpuSimulation)> {
        self.gpu.as_ref().map(|(c, g)| (c, g))
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        match &self.gpu {
            Some((_, g)) => g.steps(),
            None => self.cpu.steps(),
        }
    }

    /// Takes `n` RK4 steps (with the ball contact pass after each).
    pub fn run_steps(&mut self, n: u64) -> anyhow::Result<()> {
        match &mut self.gpu {
            Some((_, g)) => g.run_steps(n)?,
            None => self.cpu.run_steps(n),
        }
        Ok(())
    }

    /// Steps until `steps() == target` (never backwards).
    pub fn advance_to_step(&mut self, target: u64) -> anyhow::Result<()> {
        let now = self.steps();
        if target > now {
            self.run_steps(target - now)?;
        }
        Ok(())
    }

    /// Waits until the GPU has finished everything submitted (no-op on the CPU).
    pub fn finish(&self) -> anyhow::Result<()> {
        if let Some((ctx, _)) = &self.gpu {
            ctx.wait_idle()?;
        }
        Ok(())
    }

    /// Bombs spawned by the ball so far.
    pub fn spawned_bomb_count(&self) -> anyhow::Result<usize> {
        Ok(match &self.gpu {
            Some((_, g)) => g.spawned_bomb_count()?,
            None => self.cpu.spawned_bombs().len(),
        })
    }

    /// The current state as a CPU simulation (reads the GPU state back with the GPU
    /// engine).
    pub fn download(&mut self) -> anyhow::Result<&Simulation> {
        if let Some((_, g)) = &self.gpu {
            g.read_state(&mut self.cpu)?;
        }
        Ok(&self.cpu)
    }

    /// The CPU simulation (with the GPU engine: as of the last [`Engine::download`]).
    pub fn cpu(&self) -> &Simulation {
        &self.cpu
    }
}
