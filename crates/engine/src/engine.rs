//! [`Engine`]: one simulation on the CPU or on the GPU, and opening it for an
//! [`EngineKind`] through the one rule, [`decide`].

use std::borrow::Cow;
use std::sync::Arc;

use exploder_gpu::platform::wait;
use exploder_gpu::{
    AdapterSummary, BackendChoice, GpuContext, GpuError, GpuSimulation, GpuSnapshot,
};
use exploder_sim::{Ball, Bomb, Collider, Fragments, Physics, Simulation};

use crate::kind::{EngineKind, decide};

/// The GPU context `kind` runs on with backend `choice`: `None` for the CPU engine.
/// `auto` falls back to the CPU engine with a notice on stderr ([`decide`]).
/// [`open_context_async`], waited for (native targets).
pub fn open_context(
    kind: EngineKind,
    choice: BackendChoice,
) -> Result<Option<Arc<GpuContext>>, GpuError> {
    wait("open_context", open_context_async(kind, choice))
}

/// [`open_context`] for the web, where the adapter and device arrive asynchronously.
pub async fn open_context_async(
    kind: EngineKind,
    choice: BackendChoice,
) -> Result<Option<Arc<GpuContext>>, GpuError> {
    if kind == EngineKind::Cpu {
        return Ok(None);
    }
    let ctx = GpuContext::new_async(choice).await;
    let decision = decide(kind, ctx.as_ref().map(|c| &c.summary))?;
    decision.announce();
    Ok(match ctx {
        Ok(ctx) if decision.gpu => Some(Arc::new(ctx)),
        _ => None,
    })
}

/// [`open_context`] where a context exists anyway (the renderer's, the viewer's
/// window): `ctx` itself for the GPU engine, `None` for the CPU engine.
pub fn select_context(kind: EngineKind, ctx: &Arc<GpuContext>) -> Option<Arc<GpuContext>> {
    match decide(kind, Ok(&ctx.summary)) {
        Ok(d) => {
            d.announce();
            d.gpu.then(|| ctx.clone())
        }
        Err(_) => None,
    }
}

/// The three corners of every fragment of `f`, flat for a JS `Float32Array`: 9 floats
/// per fragment (x, y, z of each corner, in `Fragments::vertices` order), in order.
pub fn corners(f: &Fragments) -> Vec<f32> {
    (0..f.len())
        .flat_map(|i| f.vertices(i))
        .flat_map(|v| v.to_array())
        .collect()
}

/// A simulation on the CPU or on the GPU.
#[derive(Debug)]
pub struct Engine {
    /// The CPU simulation: the state itself with the CPU engine; with the GPU engine
    /// the scene's fragments and bombs, with the state of the last readback
    /// ([`Engine::download`]) or restore ([`Engine::restore`]).
    cpu: Simulation,
    gpu: Option<(Arc<GpuContext>, GpuSimulation)>,
    /// Bumped whenever the GPU buffers are replaced (bind groups must be redone).
    generation: u64,
}

impl Engine {
    /// Opens the engine `kind` resolves to on backend `choice` ([`open_context`]) and
    /// starts it on a copy of `sim`.
    pub fn new(
        kind: EngineKind,
        choice: BackendChoice,
        sim: &Simulation,
    ) -> Result<Engine, GpuError> {
        let ctx = open_context(kind, choice)?;
        Self::with_context(ctx, sim)
    }

    /// [`Engine::new`] for the web ([`open_context_async`]).
    pub async fn new_async(
        kind: EngineKind,
        choice: BackendChoice,
        sim: &Simulation,
    ) -> Result<Engine, GpuError> {
        let ctx = open_context_async(kind, choice).await?;
        Self::with_context(ctx, sim)
    }

    /// The CPU engine on `sim`.
    pub fn cpu_engine(sim: Simulation) -> Engine {
        Engine {
            cpu: sim,
            gpu: None,
            generation: 0,
        }
    }

    /// The GPU engine on `ctx` (uploads a copy of `sim`), or the CPU one when `ctx` is
    /// `None`.
    pub fn with_context(
        ctx: Option<Arc<GpuContext>>,
        sim: &Simulation,
    ) -> Result<Engine, GpuError> {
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
            generation: 0,
        })
    }

    /// [`EngineKind::Cpu`] or [`EngineKind::Gpu`] (never `Auto`).
    pub fn kind(&self) -> EngineKind {
        if self.gpu.is_some() {
            EngineKind::Gpu
        } else {
            EngineKind::Cpu
        }
    }

    /// `"cpu"` or `"gpu"`.
    pub fn name(&self) -> &'static str {
        self.kind().name()
    }

    /// The GPU adapter, with the GPU engine.
    pub fn adapter(&self) -> Option<&AdapterSummary> {
        self.gpu.as_ref().map(|(ctx, _)| &ctx.summary)
    }

    /// The GPU context and simulation, with the GPU engine.
    pub fn gpu(&self) -> Option<(&Arc<GpuContext>, &GpuSimulation)> {
        self.gpu.as_ref().map(|(c, g)| (c, g))
    }

    /// Changes whenever the GPU simulation's buffers are replaced.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        match &self.gpu {
            Some((_, g)) => g.steps(),
            None => self.cpu.steps(),
        }
    }

    /// Takes `n` RK4 steps (with the ball contact pass after each).
    pub fn run_steps(&mut self, n: u64) -> Result<(), GpuError> {
        match &mut self.gpu {
            Some((_, g)) => g.run_steps(n)?,
            None => self.cpu.run_steps(n),
        }
        Ok(())
    }

    /// Steps until `steps() == target` (never backwards).
    pub fn advance_to_step(&mut self, target: u64) -> Result<(), GpuError> {
        let now = self.steps();
        if target > now {
            self.run_steps(target - now)?;
        }
        Ok(())
    }

    /// Waits until the GPU has finished everything submitted (no-op on the CPU; on the
    /// web it only reports errors so far: readbacks wait by themselves there).
    pub fn finish(&self) -> Result<(), GpuError> {
        if let Some((ctx, _)) = &self.gpu {
            ctx.wait_idle()?;
        }
        Ok(())
    }

    /// Bombs spawned by the ball and the colliders so far (a readback with the GPU
    /// engine).
    pub async fn spawned_bomb_count_async(&self) -> Result<usize, GpuError> {
        Ok(match &self.gpu {
            Some((_, g)) => g.spawned_bomb_count_async().await?,
            None => self.cpu.spawned_bombs().len(),
        })
    }

    /// [`Engine::spawned_bomb_count_async`], waited for.
    pub fn spawned_bomb_count(&self) -> Result<usize, GpuError> {
        wait("spawned_bomb_count", self.spawned_bomb_count_async())
    }

    /// How many times the angular speed cap or the turn limit acted so far (docs/model.md §5.6;
    /// a readback of the spin blocks with the GPU engine).
    pub async fn capped_spin_steps_async(&self) -> Result<u64, GpuError> {
        match &self.gpu {
            Some((_, g)) => g.capped_spin_steps_async().await,
            None => Ok(self.cpu.fragments.capped_spin_steps()),
        }
    }

    /// [`Engine::capped_spin_steps_async`], waited for.
    pub fn capped_spin_steps(&self) -> Result<u64, GpuError> {
        wait("capped_spin_steps", self.capped_spin_steps_async())
    }

    /// BVH nodes whose box the collider passes tested so far (docs/model.md §8), over
    /// every collider: the CPU's `PassCounts::nodes`, or the GPU's count (a readback).
    pub async fn collider_nodes_visited_async(&self) -> Result<u64, GpuError> {
        match &self.gpu {
            Some((_, g)) => g.collider_nodes_visited_async().await,
            None => Ok(self.cpu.collider_counts().nodes),
        }
    }

    /// [`Engine::collider_nodes_visited_async`], waited for.
    pub fn collider_nodes_visited(&self) -> Result<u64, GpuError> {
        wait(
            "collider_nodes_visited",
            self.collider_nodes_visited_async(),
        )
    }

    /// The bombs spawned by the ball and the colliders so far (read back from the GPU
    /// only when the scene has contacts).
    pub async fn spawned_bombs_async(&self) -> Result<Vec<Bomb>, GpuError> {
        match &self.gpu {
            Some((_, g)) if self.cpu.has_contacts() => {
                let mut all = g.download_bombs_async().await?;
                all.drain(..self.cpu.given_bombs().len().min(all.len()));
                Ok(all)
            }
            Some(_) => Ok(Vec::new()),
            None => Ok(self.cpu.spawned_bombs().to_vec()),
        }
    }

    /// [`Engine::spawned_bombs_async`], waited for.
    pub fn spawned_bombs(&self) -> Result<Vec<Bomb>, GpuError> {
        wait("spawned_bombs", self.spawned_bombs_async())
    }

    /// The current state as a CPU simulation (reads the GPU state back with the GPU
    /// engine).
    pub async fn download_async(&mut self) -> Result<&Simulation, GpuError> {
        if let Some((_, g)) = &self.gpu {
            g.read_state_async(&mut self.cpu).await?;
        }
        Ok(&self.cpu)
    }

    /// [`Engine::download_async`], waited for.
    pub fn download(&mut self) -> Result<&Simulation, GpuError> {
        wait("download", self.download_async())
    }

    /// The fragments as they are now (a readback with the GPU engine).
    pub async fn fragments_async(&self) -> Result<Cow<'_, Fragments>, GpuError> {
        match &self.gpu {
            Some((_, g)) => {
                let mut f = self.cpu.fragments.clone();
                g.read_fragments_async(&mut f).await?;
                Ok(Cow::Owned(f))
            }
            None => Ok(Cow::Borrowed(&self.cpu.fragments)),
        }
    }

    /// [`Engine::fragments_async`], waited for.
    pub fn fragments(&self) -> Result<Cow<'_, Fragments>, GpuError> {
        wait("fragments", self.fragments_async())
    }

    /// The three corners of every fragment as they are now, flat for a JS
    /// `Float32Array`: 9 floats per fragment (x, y, z of each corner, in
    /// `Fragments::vertices` order), fragments in order (a readback with the GPU engine).
    pub async fn corners_async(&self) -> Result<Vec<f32>, GpuError> {
        Ok(corners(&*self.fragments_async().await?))
    }

    /// [`Engine::corners_async`], waited for.
    pub fn corners(&self) -> Result<Vec<f32>, GpuError> {
        wait("corners", self.corners_async())
    }

    /// The CPU simulation (with the GPU engine: as of the last [`Engine::download`]
    /// or [`Engine::restore`]).
    pub fn cpu(&self) -> &Simulation {
        &self.cpu
    }

    /// With the GPU engine, the progress so far copied on the device (nothing waits:
    /// [`GpuSimulation::snapshot`]); `None` with the CPU engine, whose keyframes are
    /// [`Engine::cpu`] itself.
    pub fn snapshot(&self) -> Result<Option<GpuSnapshot>, GpuError> {
        self.gpu.as_ref().map(|(_, g)| g.snapshot()).transpose()
    }

    /// Puts a [`Engine::snapshot`] back, with this engine's given bombs (a GPU engine
    /// of the same fragments, physics and colliders).
    pub fn restore_snapshot(&mut self, snap: &GpuSnapshot) -> Result<(), GpuError> {
        match &mut self.gpu {
            Some((_, g)) => g.restore_snapshot(snap, self.cpu.given_bombs()),
            None => Err(GpuError::Limits(
                "a GPU snapshot cannot be put into the CPU engine".into(),
            )),
        }
    }

    /// The fragments as they are now, as a future that owns what it reads: with the
    /// GPU engine a device copy made now, resolved once the device has answered (on
    /// the web after the page's event loop has run), so it may outlive `&self`.
    pub fn fragments_later(
        &self,
    ) -> Result<impl Future<Output = Result<Fragments, GpuError>> + 'static + use<>, GpuError> {
        let snap = self.snapshot()?;
        let fragments = self.cpu.fragments.clone();
        Ok(async move {
            match snap {
                Some(s) => s.fragments_async(fragments).await,
                None => Ok(fragments),
            }
        })
    }

    /// [`Engine::spawned_bombs`] as a future that owns what it reads
    /// ([`Engine::fragments_later`]).
    pub fn spawned_bombs_later(
        &self,
    ) -> Result<impl Future<Output = Result<Vec<Bomb>, GpuError>> + 'static + use<>, GpuError> {
        let snap = match &self.gpu {
            Some((_, g)) if self.cpu.has_contacts() => Some(g.spawned_snapshot()?),
            _ => None,
        };
        let now = match &self.gpu {
            Some(_) => Vec::new(),
            None => self.cpu.spawned_bombs().to_vec(),
        };
        Ok(async move {
            match snap {
                Some(s) => s.spawned_bombs_async().await,
                None => Ok(now),
            }
        })
    }

    /// Calls `done` once the device has finished everything submitted so far (at once
    /// with the CPU engine; with the GPU engine from the device's callback, which on
    /// native targets runs inside [`Engine::finish`]).
    pub fn on_work_done(&self, done: impl FnOnce() + Send + 'static) {
        match &self.gpu {
            Some((ctx, _)) => ctx.queue.on_submitted_work_done(done),
            None => done(),
        }
    }

    /// Sets the state through `f` (a saved state put back, for example) and, with the
    /// GPU engine, uploads it to the device.
    pub fn restore(&mut self, f: impl FnOnce(&mut Simulation)) -> Result<(), GpuError> {
        f(&mut self.cpu);
        if let Some((_, g)) = &mut self.gpu {
            g.upload(&self.cpu)?;
        }
        Ok(())
    }

    /// New bombs and ball, back at time 0, the colliders kept (the GPU engine gets new
    /// buffers: the bomb buffer's size depends on the bombs).
    pub fn set_dynamics(&mut self, bombs: Vec<Bomb>, ball: Option<Ball>) -> Result<(), GpuError> {
        let h = self.cpu.step_size();
        let mut fragments = std::mem::take(&mut self.cpu.fragments);
        fragments.reset_state();
        let physics = *self.cpu.physics();
        let colliders = self.cpu.collider_list();
        self.cpu = Simulation::new(fragments, bombs, ball, h)
            .with_colliders(colliders)
            .with_physics(physics);
        if let Some((ctx, g)) = &mut self.gpu {
            *g = GpuSimulation::new(ctx, &self.cpu)?;
            self.generation += 1;
        }
        Ok(())
    }

    /// New colliders (docs/model.md §8), back at time 0 with the same bombs and ball.
    pub fn set_colliders(&mut self, colliders: Vec<Collider>) -> Result<(), GpuError> {
        self.cpu.set_colliders(colliders);
        if let Some((ctx, g)) = &mut self.gpu {
            *g = GpuSimulation::new(ctx, &self.cpu)?;
            self.generation += 1;
        }
        Ok(())
    }

    /// New §5 extensions (the viewer's Physics panel), back at time 0; the GPU engine
    /// gets new buffers (the rotational state exists only with rotation on).
    pub fn set_physics(&mut self, physics: Physics) -> Result<(), GpuError> {
        self.cpu.set_physics(physics);
        if let Some((ctx, g)) = &mut self.gpu {
            *g = GpuSimulation::new(ctx, &self.cpu)?;
            self.generation += 1;
        }
        Ok(())
    }
}
