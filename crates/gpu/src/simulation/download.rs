//! Reading a [`GpuSimulation`] back: bombs, state, rotational state, hit flags (each
//! call waits for the GPU).

use exploder_sim::fragments::{Fragments, LANES, SpinBlock, StateBlock};
use exploder_sim::{Bomb, Simulation};

use super::GpuSimulation;
use crate::error::GpuError;
use crate::layout::{CULL_GRID, Control, CullHeader};
use crate::readback::read_pod;

impl GpuSimulation {
    pub(super) fn check_capacity(&self) -> Result<u64, GpuError> {
        let count = self.bomb_count()?;
        if count > self.limits.bomb_capacity {
            return Err(GpuError::SpawnCapacity {
                needed: count,
                max: self.limits.bomb_capacity,
            });
        }
        Ok(count)
    }

    /// Given plus spawned bombs as the GPU counts them (a 16-byte readback).
    fn bomb_count(&self) -> Result<u64, GpuError> {
        let c: Vec<Control> = read_pod(
            &self.device,
            &self.queue,
            &self.errors,
            &self.buffers.control,
            0,
            1,
        )?;
        Ok(c.first().map_or(0, |c| u64::from(c.bomb_count)))
    }

    /// The reach grid's header as the last GPU-planned ball step left it (waits for
    /// the GPU; tests and benchmarks): its `mode` says whether that step was culled.
    pub fn download_cull_header(&self) -> Result<CullHeader, GpuError> {
        let h: Vec<CullHeader> = read_pod(
            &self.device,
            &self.queue,
            &self.errors,
            &self.buffers.cull.lists,
            0,
            1,
        )?;
        Ok(h.first().copied().unwrap_or_default())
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
        let h = self.download_cull_header()?;
        let Some((starts, entries)) = &self.buffers.cull.cells else {
            return Ok(Vec::new());
        };
        if h.mode != CULL_GRID {
            return Ok(Vec::new());
        }
        let cells = h.cells as usize;
        let read = |buf, n| read_pod::<u32>(&self.device, &self.queue, &self.errors, buf, 0, n);
        let starts = read(starts, cells + 1)?;
        let entries = read(entries, starts[cells] as usize)?;
        Ok(starts
            .windows(2)
            .map(|w| {
                let list = entries.get(w[0] as usize..w[1] as usize);
                list.map(<[u32]>::to_vec).unwrap_or_default()
            })
            .collect())
    }

    /// Bombs spawned so far (waits for the GPU). An error if more were spawned than
    /// the buffer holds.
    pub fn spawned_bomb_count(&self) -> Result<usize, GpuError> {
        Ok((self.check_capacity()? as usize).saturating_sub(self.given_bombs))
    }

    /// Every bomb, given then spawned, in order (waits for the GPU).
    pub fn download_bombs(&self) -> Result<Vec<Bomb>, GpuError> {
        let count = self.check_capacity()? as usize;
        read_pod(
            &self.device,
            &self.queue,
            &self.errors,
            &self.buffers.bombs,
            0,
            count,
        )
    }

    /// The state of every fragment block, in fragment order (waits for the GPU).
    pub fn download_state(&self) -> Result<Vec<StateBlock>, GpuError> {
        let mut out = Vec::new();
        for c in &self.buffers.chunks {
            out.extend(read_pod::<StateBlock>(
                &self.device,
                &self.queue,
                &self.errors,
                &c.state,
                0,
                c.blocks as usize,
            )?);
        }
        Ok(out)
    }

    /// The rotational state of every fragment block, in fragment order (waits for the
    /// GPU); empty without rotation.
    pub fn download_spin(&self) -> Result<Vec<SpinBlock>, GpuError> {
        let mut out = Vec::new();
        for c in &self.buffers.chunks {
            if let Some(spin) = &c.spin {
                out.extend(read_pod::<SpinBlock>(
                    &self.device,
                    &self.queue,
                    &self.errors,
                    spin,
                    0,
                    c.blocks as usize,
                )?);
            }
        }
        Ok(out)
    }

    /// How many times the angular speed cap or the turn limit acted so far, summed over
    /// every fragment (docs/model.md §5.6; waits for the GPU, reading the spin blocks). 0 without
    /// rotation. [`Fragments::capped_spin_steps`] on the CPU counts the same.
    pub fn capped_spin_steps(&self) -> Result<u64, GpuError> {
        let spin = self.download_spin()?;
        Ok((0..self.fragments)
            .map(|i| {
                spin.get(i / LANES)
                    .map_or(0, |b| b.capped[i % LANES] as u64)
            })
            .sum())
    }

    /// The hit flags by block, as the CPU stores them (bit `lane` per fragment).
    pub fn download_hit(&self) -> Result<Vec<u8>, GpuError> {
        let mut out = Vec::new();
        for c in &self.buffers.chunks {
            let words: Vec<u32> = read_pod(
                &self.device,
                &self.queue,
                &self.errors,
                &c.hit,
                0,
                c.blocks as usize,
            )?;
            out.extend(words.into_iter().map(|w| (w & 0xff) as u8));
        }
        Ok(out)
    }

    /// Each collider's hit flags by block, in scene order, as the CPU's
    /// `ColliderState::hit` (waits for the GPU).
    pub fn download_collider_hits(&self) -> Result<Vec<Vec<u8>>, GpuError> {
        self.buffers
            .colliders
            .iter()
            .map(|d| {
                let mut out = Vec::new();
                for (cc, c) in d.chunks.iter().zip(&self.buffers.chunks) {
                    let words: Vec<u32> = read_pod(
                        &self.device,
                        &self.queue,
                        &self.errors,
                        &cc.hit,
                        0,
                        c.blocks as usize,
                    )?;
                    out.extend(words.into_iter().map(|w| (w & 0xff) as u8));
                }
                Ok(out)
            })
            .collect()
    }

    /// BVH nodes whose box the collider passes tested so far, over every collider
    /// (the CPU's `PassCounts::nodes`; waits for the GPU).
    pub fn collider_nodes_visited(&self) -> Result<u64, GpuError> {
        let mut total = 0u64;
        for d in &self.buffers.colliders {
            for cc in &d.chunks {
                let w: Vec<u32> =
                    read_pod(&self.device, &self.queue, &self.errors, &cc.contacts, 0, 2)?;
                total += u64::from(w[0]) | (u64::from(w[1]) << 32);
            }
        }
        Ok(total)
    }

    /// State blocks and the spawned bombs, in order (waits for the GPU).
    pub fn download(&self) -> Result<(Vec<StateBlock>, Vec<Bomb>), GpuError> {
        let state = self.download_state()?;
        let mut bombs = self.download_bombs()?;
        bombs.drain(..self.given_bombs.min(bombs.len()));
        Ok((state, bombs))
    }

    /// Makes `into` (the simulation this one was created from, or a copy) equal to the
    /// GPU's: fragment state, hit flags, spawned bombs and step count. Waits for the GPU.
    pub fn read_state(&self, into: &mut Simulation) -> Result<(), GpuError> {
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
        let (state, spawned) = self.download()?;
        let hit = self.download_hit()?;
        let spin = self.download_spin()?;
        let collider_hits = self.download_collider_hits()?;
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

    /// Copies the GPU's fragment state and hit flags into `into` (same fragment count).
    pub fn read_fragments(&self, into: &mut Fragments) -> Result<(), GpuError> {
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
        into.state = self.download_state()?;
        into.hit = self.download_hit()?;
        into.spin = self.download_spin()?;
        Ok(())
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
