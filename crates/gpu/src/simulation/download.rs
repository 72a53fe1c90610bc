//! Reading a [`GpuSimulation`] back: bombs, state, rotational state, hit flags. Each
//! read is one `async fn` (`…_async`, for the web); the blocking form of the same name
//! without the suffix waits for it ([`platform::wait`], native targets).

use exploder_sim::fragments::{Fragments, LANES, SpinBlock, StateBlock};
use exploder_sim::{Bomb, Simulation};

use super::GpuSimulation;
use crate::error::GpuError;
use crate::layout::{CULL_GRID, Control, CullHeader};
use crate::platform::{self, wait};
use crate::readback::read_pod_async;

/// The bomb count in `control` (given plus spawned), an error past `capacity`: of a
/// simulation's own buffer or of a snapshot's copy (`snapshot.rs`).
pub(super) async fn bomb_count(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    errors: &std::sync::Arc<crate::context::ErrorSink>,
    control: &wgpu::Buffer,
    capacity: u64,
) -> Result<u64, GpuError> {
    let c: Vec<Control> = read_pod_async(device, queue, errors, control, 0, 1).await?;
    let count = c.first().map_or(0, |c| u64::from(c.bomb_count));
    if count > capacity {
        return Err(GpuError::SpawnCapacity {
            needed: count,
            max: capacity,
        });
    }
    Ok(count)
}

impl GpuSimulation {
    /// `count` values at the start of `buf`.
    async fn read<T: bytemuck::Pod>(
        &self,
        buf: &wgpu::Buffer,
        count: usize,
    ) -> Result<Vec<T>, GpuError> {
        read_pod_async(&self.device, &self.queue, &self.errors, buf, 0, count).await
    }

    /// Given plus spawned bombs as the GPU counts them, an error past the capacity.
    pub(super) async fn check_capacity_async(&self) -> Result<u64, GpuError> {
        let b = &self.buffers;
        let (device, queue, errors) = (&self.device, &self.queue, &self.errors);
        bomb_count(device, queue, errors, &b.control, self.limits.bomb_capacity).await
    }

    /// [`GpuSimulation::check_capacity_async`], waited for.
    pub(super) fn check_capacity(&self) -> Result<u64, GpuError> {
        wait("check_capacity", self.check_capacity_async())
    }

    /// The reach grid's header as the last GPU-planned ball step left it (tests and
    /// benchmarks): its `mode` says whether that step was culled.
    pub async fn download_cull_header_async(&self) -> Result<CullHeader, GpuError> {
        let h: Vec<CullHeader> = self.read(&self.buffers.cull.lists, 1).await?;
        Ok(h.first().copied().unwrap_or_default())
    }

    /// [`GpuSimulation::download_cull_header_async`], waited for.
    pub fn download_cull_header(&self) -> Result<CullHeader, GpuError> {
        wait("download_cull_header", self.download_cull_header_async())
    }

    /// Ball steps so far whose reach grid would not have fitted its buffers, so they
    /// summed every pushing bomb: the same bits, far slower (waits for the GPU). 0 with
    /// culling off.
    pub fn grid_fallback_steps(&self) -> Result<u32, GpuError> {
        Ok(self.download_cull_header()?.fallbacks)
    }

    /// The reach grid of the last planned step (waits for the GPU): per cell its
    /// list of bomb indices, as `rk4_step_culled` read them (tests check that they
    /// are ascending and miss no bomb). Empty when culling is off or the step did not
    /// read the grid.
    pub fn download_cull_cells(&self) -> Result<Vec<Vec<u32>>, GpuError> {
        wait("download_cull_cells", async {
            let h = self.download_cull_header_async().await?;
            let Some((starts, entries)) = &self.buffers.cull.cells else {
                return Ok(Vec::new());
            };
            if h.mode != CULL_GRID {
                return Ok(Vec::new());
            }
            let cells = h.cells as usize;
            let starts = self.read::<u32>(starts, cells + 1).await?;
            let entries = self.read::<u32>(entries, starts[cells] as usize).await?;
            Ok(starts
                .windows(2)
                .map(|w| {
                    let list = entries.get(w[0] as usize..w[1] as usize);
                    list.map(<[u32]>::to_vec).unwrap_or_default()
                })
                .collect())
        })
    }

    /// Bombs spawned so far. An error if more were spawned than the buffer holds.
    pub async fn spawned_bomb_count_async(&self) -> Result<usize, GpuError> {
        Ok((self.check_capacity_async().await? as usize).saturating_sub(self.given_bombs))
    }

    /// [`GpuSimulation::spawned_bomb_count_async`], waited for.
    pub fn spawned_bomb_count(&self) -> Result<usize, GpuError> {
        wait("spawned_bomb_count", self.spawned_bomb_count_async())
    }

    /// Every bomb, given then spawned, in order.
    pub async fn download_bombs_async(&self) -> Result<Vec<Bomb>, GpuError> {
        let count = self.check_capacity_async().await? as usize;
        self.read(&self.buffers.bombs, count).await
    }

    /// [`GpuSimulation::download_bombs_async`], waited for.
    pub fn download_bombs(&self) -> Result<Vec<Bomb>, GpuError> {
        wait("download_bombs", self.download_bombs_async())
    }

    /// The state of every fragment block, in fragment order.
    pub async fn download_state_async(&self) -> Result<Vec<StateBlock>, GpuError> {
        let mut out = Vec::new();
        for c in &self.buffers.chunks {
            out.extend(self.read::<StateBlock>(&c.state, c.blocks as usize).await?);
        }
        Ok(out)
    }

    /// [`GpuSimulation::download_state_async`], waited for.
    pub fn download_state(&self) -> Result<Vec<StateBlock>, GpuError> {
        wait("download_state", self.download_state_async())
    }

    /// The rotational state of every fragment block, in fragment order; empty without
    /// rotation.
    pub async fn download_spin_async(&self) -> Result<Vec<SpinBlock>, GpuError> {
        let mut out = Vec::new();
        for c in &self.buffers.chunks {
            if let Some(spin) = &c.spin {
                out.extend(self.read::<SpinBlock>(spin, c.blocks as usize).await?);
            }
        }
        Ok(out)
    }

    /// [`GpuSimulation::download_spin_async`], waited for.
    pub fn download_spin(&self) -> Result<Vec<SpinBlock>, GpuError> {
        wait("download_spin", self.download_spin_async())
    }

    /// How many times the angular speed cap or the turn limit acted so far, summed over
    /// every fragment (docs/model.md §5.6; reads the spin blocks). 0 without rotation.
    /// [`Fragments::capped_spin_steps`] on the CPU counts the same.
    pub async fn capped_spin_steps_async(&self) -> Result<u64, GpuError> {
        let spin = self.download_spin_async().await?;
        Ok((0..self.fragments)
            .map(|i| {
                spin.get(i / LANES)
                    .map_or(0, |b| b.capped[i % LANES] as u64)
            })
            .sum())
    }

    /// [`GpuSimulation::capped_spin_steps_async`], waited for.
    pub fn capped_spin_steps(&self) -> Result<u64, GpuError> {
        wait("capped_spin_steps", self.capped_spin_steps_async())
    }

    /// The hit flags by block, as the CPU stores them (bit `lane` per fragment).
    pub async fn download_hit_async(&self) -> Result<Vec<u8>, GpuError> {
        let mut out = Vec::new();
        for c in &self.buffers.chunks {
            let words: Vec<u32> = self.read(&c.hit, c.blocks as usize).await?;
            out.extend(words.into_iter().map(|w| (w & 0xff) as u8));
        }
        Ok(out)
    }

    /// [`GpuSimulation::download_hit_async`], waited for.
    pub fn download_hit(&self) -> Result<Vec<u8>, GpuError> {
        wait("download_hit", self.download_hit_async())
    }

    /// Each collider's hit flags by block, in scene order, as the CPU's
    /// `ColliderState::hit`.
    pub async fn download_collider_hits_async(&self) -> Result<Vec<Vec<u8>>, GpuError> {
        let mut all = Vec::with_capacity(self.buffers.colliders.len());
        for d in &self.buffers.colliders {
            let mut out = Vec::new();
            for (cc, c) in d.chunks.iter().zip(&self.buffers.chunks) {
                let words: Vec<u32> = self.read(&cc.hit, c.blocks as usize).await?;
                out.extend(words.into_iter().map(|w| (w & 0xff) as u8));
            }
            all.push(out);
        }
        Ok(all)
    }

    /// [`GpuSimulation::download_collider_hits_async`], waited for.
    pub fn download_collider_hits(&self) -> Result<Vec<Vec<u8>>, GpuError> {
        wait(
            "download_collider_hits",
            self.download_collider_hits_async(),
        )
    }

    /// BVH nodes whose box the collider passes tested so far, over every collider
    /// (the CPU's `PassCounts::nodes`).
    pub async fn collider_nodes_visited_async(&self) -> Result<u64, GpuError> {
        let mut total = 0u64;
        for d in &self.buffers.colliders {
            for cc in &d.chunks {
                let w: Vec<u32> = self.read(&cc.contacts, 2).await?;
                total += u64::from(w[0]) | (u64::from(w[1]) << 32);
            }
        }
        Ok(total)
    }

    /// [`GpuSimulation::collider_nodes_visited_async`], waited for.
    pub fn collider_nodes_visited(&self) -> Result<u64, GpuError> {
        wait(
            "collider_nodes_visited",
            self.collider_nodes_visited_async(),
        )
    }

    /// State blocks and the spawned bombs, in order.
    pub async fn download_async(&self) -> Result<(Vec<StateBlock>, Vec<Bomb>), GpuError> {
        let state = self.download_state_async().await?;
        let mut bombs = self.download_bombs_async().await?;
        bombs.drain(..self.given_bombs.min(bombs.len()));
        Ok((state, bombs))
    }

    /// [`GpuSimulation::download_async`], waited for.
    pub fn download(&self) -> Result<(Vec<StateBlock>, Vec<Bomb>), GpuError> {
        wait("download", self.download_async())
    }

    /// Makes `into` (the simulation this one was created from, or a copy) equal to the
    /// GPU's: fragment state, hit flags, spawned bombs and step count.
    pub async fn read_state_async(&self, into: &mut Simulation) -> Result<(), GpuError> {
        if into.fragments.len() != self.fragments || into.given_bombs().len() != self.given_bombs {
            return Err(GpuError::Readback(format!(
                "read_state into a different simulation: {} fragments and {} given bombs here, {} and {} there",
                self.fragments,
                self.given_bombs,
                into.fragments.len(),
                into.given_bombs().len()
            )));
        }
        if into.fragments.spin.len() != self.spin_blocks() {
            return Err(GpuError::Readback(
                "read_state into a simulation with other physics".into(),
            ));
        }
        let (state, spawned) = self.download_async().await?;
        let hit = self.download_hit_async().await?;
        let spin = self.download_spin_async().await?;
        let collider_hits = self.download_collider_hits_async().await?;
        if collider_hits.len() != into.colliders().len() {
            return Err(GpuError::Readback(
                "read_state into a simulation with other colliders".into(),
            ));
        }
        into.overwrite(&state, &spin, Some(&hit), &spawned, self.steps);
        for (k, h) in collider_hits.iter().enumerate() {
            into.overwrite_collider_hits(k, h);
        }
        Ok(())
    }

    /// [`GpuSimulation::read_state_async`], waited for.
    pub fn read_state(&self, into: &mut Simulation) -> Result<(), GpuError> {
        wait("read_state", self.read_state_async(into))
    }

    /// Copies the GPU's fragment state and hit flags into `into` (same fragment count).
    pub async fn read_fragments_async(&self, into: &mut Fragments) -> Result<(), GpuError> {
        if into.len() != self.fragments {
            return Err(GpuError::Readback(format!(
                "fragment count differs: GPU {}, destination {}",
                self.fragments,
                into.len()
            )));
        }
        if into.spin.len() != self.spin_blocks() {
            return Err(GpuError::Readback(
                "read_fragments into fragments with other physics".into(),
            ));
        }
        into.state = self.download_state_async().await?;
        into.hit = self.download_hit_async().await?;
        into.spin = self.download_spin_async().await?;
        Ok(())
    }

    /// [`GpuSimulation::read_fragments_async`], waited for.
    pub fn read_fragments(&self, into: &mut Fragments) -> Result<(), GpuError> {
        wait("read_fragments", self.read_fragments_async(into))
    }

    /// Whether [`GpuSimulation::run_steps`] ends with a readback of the bomb count:
    /// when spawning may overflow a bounded buffer, and only where a readback may
    /// block (on the web the next download checks the count instead).
    pub(super) fn checks_capacity_after_steps(&self) -> bool {
        platform::CAN_BLOCK && self.limits.bounded && self.has_contacts()
    }

    /// Spin blocks on the device: one per block with rotation, else none.
    fn spin_blocks(&self) -> usize {
        self.buffers
            .chunks
            .iter()
            .filter(|c| c.spin.is_some())
            .map(|c| c.blocks as usize)
            .sum()
    }
}
