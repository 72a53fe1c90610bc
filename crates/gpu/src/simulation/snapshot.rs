//! Device snapshots: a [`GpuSimulation`]'s progress copied into buffers of its own on
//! the same device, buffer to buffer. Taking one and putting it back never waits for
//! the GPU, so a timeline can keep keyframes and seek where the host may not block (the
//! web), and without a readback per keyframe elsewhere.
//!
//! A snapshot holds what [`GpuSimulation::upload`] writes: fragment state, rotational
//! state, hit flags, each collider's hit flags and node count, the spawned bombs and the
//! step count. It is put back into a simulation of the same fragments, physics and
//! colliders, whose given bombs may differ (partial re-simulation after an edit).

use std::sync::Arc;

use exploder_sim::fragments::{Fragments, SpinBlock, StateBlock};
use exploder_sim::{Bomb, Physics};

use super::GpuSimulation;
use super::download::bomb_count;
use crate::collider::CONTACTS_HEADER_BYTES;
use crate::context::{ErrorSink, scoped};
use crate::error::GpuError;
use crate::layout::Control;
use crate::readback::read_pod_async;

const BOMB_BYTES: u64 = size_of::<Bomb>() as u64;

/// A copy of one device buffer's first `size` bytes.
#[derive(Debug)]
struct Copy {
    buffer: wgpu::Buffer,
    size: u64,
}

/// One fragment chunk's mutable buffers.
#[derive(Debug)]
struct ChunkCopy {
    blocks: usize,
    state: Copy,
    spin: Option<Copy>,
    hit: Copy,
}

/// The spawned bombs: listed when the host knew every bomb on the device, else the
/// device's bomb buffer and count as they were (a contact pass may have spawned some).
#[derive(Debug)]
enum Spawned {
    Known(Vec<Bomb>),
    Device { bombs: Copy, control: Copy },
}

/// A [`GpuSimulation`]'s progress held on its device ([`GpuSimulation::snapshot`]).
#[derive(Debug)]
pub struct GpuSnapshot {
    device: wgpu::Device,
    queue: wgpu::Queue,
    errors: Arc<ErrorSink>,
    chunks: Vec<ChunkCopy>,
    /// Per collider, per chunk: hit flags and the node-count header.
    colliders: Vec<Vec<(Copy, Copy)>>,
    spawned: Spawned,
    given_bombs: usize,
    fragments: usize,
    physics: Physics,
    steps: u64,
}

impl GpuSnapshot {
    /// Steps taken when it was taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Whether it can be put back behind `given` given bombs: always, unless spawned
    /// bombs are on the device, which then must follow as many given bombs as before.
    pub fn fits_given(&self, given: usize) -> bool {
        matches!(self.spawned, Spawned::Known(_)) || self.given_bombs == given
    }

    /// Device memory it holds, in bytes.
    pub fn bytes(&self) -> usize {
        let chunks = self
            .chunks
            .iter()
            .map(|c| c.state.size + c.hit.size + c.spin.as_ref().map_or(0, |s| s.size));
        let colliders = self
            .colliders
            .iter()
            .flatten()
            .map(|(h, c)| h.size + c.size);
        let spawned = match &self.spawned {
            Spawned::Known(b) => b.len() as u64 * BOMB_BYTES,
            Spawned::Device { bombs, control } => bombs.size + control.size,
        };
        (chunks.sum::<u64>() + colliders.sum::<u64>() + spawned) as usize
    }

    /// `count` values at the start of `c`.
    async fn read<T: bytemuck::Pod>(&self, c: &Copy, count: usize) -> Result<Vec<T>, GpuError> {
        read_pod_async(&self.device, &self.queue, &self.errors, &c.buffer, 0, count).await
    }

    /// The fragments as they were: `into` (the simulation's fragments, whose state is
    /// replaced) with this snapshot's state, rotational state and hit flags.
    pub async fn fragments_async(&self, mut into: Fragments) -> Result<Fragments, GpuError> {
        if into.len() != self.fragments {
            return Err(GpuError::Readback(format!(
                "snapshot of {} fragments read into {}",
                self.fragments,
                into.len()
            )));
        }
        let (mut state, mut spin, mut hit) = (Vec::new(), Vec::new(), Vec::new());
        for c in &self.chunks {
            state.extend(self.read::<StateBlock>(&c.state, c.blocks).await?);
            if let Some(s) = &c.spin {
                spin.extend(self.read::<SpinBlock>(s, c.blocks).await?);
            }
            let words: Vec<u32> = self.read(&c.hit, c.blocks).await?;
            hit.extend(words.iter().map(|&w| w as u8));
        }
        if spin.len() != into.spin.len() {
            return Err(GpuError::Readback(
                "snapshot read into fragments with other physics".into(),
            ));
        }
        (into.state, into.spin, into.hit) = (state, spin, hit);
        Ok(into)
    }

    /// The bombs spawned by the ball and the colliders up to the snapshot.
    pub async fn spawned_bombs_async(&self) -> Result<Vec<Bomb>, GpuError> {
        match &self.spawned {
            Spawned::Known(b) => Ok(b.clone()),
            Spawned::Device { bombs, control } => {
                let (device, queue, errors) = (&self.device, &self.queue, &self.errors);
                let capacity = bombs.size / BOMB_BYTES;
                let count = bomb_count(device, queue, errors, &control.buffer, capacity).await?;
                let mut all: Vec<Bomb> = self.read(bombs, count as usize).await?;
                all.drain(..self.given_bombs.min(all.len()));
                Ok(all)
            }
        }
    }
}

impl GpuSimulation {
    /// A buffer for a copy of `size` bytes (at least 4: wgpu refuses empty copies).
    fn copy_of(&self, enc: &mut wgpu::CommandEncoder, src: &wgpu::Buffer, size: u64) -> Copy {
        let buffer = self.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("snapshot"),
            size: size.max(4),
            usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        if size > 0 {
            enc.copy_buffer_to_buffer(src, 0, &buffer, 0, size);
        }
        Copy { buffer, size }
    }

    /// The progress so far, copied on the device (ordered after every step submitted;
    /// nothing is waited for).
    pub fn snapshot(&self) -> Result<GpuSnapshot, GpuError> {
        self.snapshot_of(true)
    }

    /// The spawned bombs so far, copied on the device, to read later
    /// ([`GpuSnapshot::spawned_bombs_async`]); it cannot be restored.
    pub fn spawned_snapshot(&self) -> Result<GpuSnapshot, GpuError> {
        self.snapshot_of(false)
    }

    /// A snapshot of the spawned bombs, and of the fragments and colliders when
    /// `fragments` is set.
    fn snapshot_of(&self, fragments: bool) -> Result<GpuSnapshot, GpuError> {
        let chunks = if fragments {
            &self.buffers.chunks[..]
        } else {
            &[]
        };
        let colliders = if fragments {
            &self.buffers.colliders[..]
        } else {
            &[]
        };
        scoped(&self.device, &self.errors, || {
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("snapshot"),
                });
            let state_bytes = size_of::<StateBlock>() as u64;
            let spin_bytes = size_of::<SpinBlock>() as u64;
            let chunks = chunks
                .iter()
                .map(|c| {
                    let blocks = u64::from(c.blocks);
                    ChunkCopy {
                        blocks: c.blocks as usize,
                        state: self.copy_of(&mut enc, &c.state, blocks * state_bytes),
                        spin: c
                            .spin
                            .as_ref()
                            .map(|s| self.copy_of(&mut enc, s, blocks * spin_bytes)),
                        hit: self.copy_of(&mut enc, &c.hit, blocks * 4),
                    }
                })
                .collect();
            let colliders = colliders
                .iter()
                .map(|d| {
                    d.chunks
                        .iter()
                        .zip(&self.buffers.chunks)
                        .map(|(cc, c)| {
                            let hit = self.copy_of(&mut enc, &cc.hit, u64::from(c.blocks) * 4);
                            let header =
                                self.copy_of(&mut enc, &cc.contacts, CONTACTS_HEADER_BYTES);
                            (hit, header)
                        })
                        .collect()
                })
                .collect();
            let spawned = match &self.host_bombs {
                Some(all) => Spawned::Known(all[self.given_bombs.min(all.len())..].to_vec()),
                None => Spawned::Device {
                    bombs: self.copy_of(&mut enc, &self.buffers.bombs, self.buffers.bombs.size()),
                    control: self.copy_of(
                        &mut enc,
                        &self.buffers.control,
                        size_of::<Control>() as u64,
                    ),
                },
            };
            self.queue.submit(std::iter::once(enc.finish()));
            GpuSnapshot {
                device: self.device.clone(),
                queue: self.queue.clone(),
                errors: self.errors.clone(),
                chunks,
                colliders,
                spawned,
                given_bombs: self.given_bombs,
                fragments: self.fragments,
                physics: self.physics,
                steps: self.steps,
            }
        })
    }

    /// Why `snap` does not fit this simulation, if it does not.
    fn misfit(&self, snap: &GpuSnapshot, given: &[Bomb]) -> Option<&'static str> {
        let chunks = &self.buffers.chunks;
        if snap.fragments != self.fragments
            || (snap.chunks.is_empty() && self.fragments > 0)
            || snap.chunks.len() != chunks.len()
            || snap
                .chunks
                .iter()
                .zip(chunks)
                .any(|(s, c)| s.blocks != c.blocks as usize)
        {
            return Some("other fragments");
        }
        if snap.physics != self.physics {
            return Some("other physics");
        }
        if snap.colliders.len() != self.buffers.colliders.len()
            || snap.colliders.iter().any(|c| c.len() != chunks.len())
        {
            return Some("other colliders");
        }
        if given.len() != self.given_bombs {
            return Some("given bombs that are not this simulation's");
        }
        if !snap.fits_given(given.len()) {
            return Some("spawned bombs behind another number of given bombs");
        }
        None
    }

    /// Puts `snap` back (copies on the device; nothing is waited for), with `given` as
    /// the given bombs (this simulation's own, which may differ from the snapshot's).
    pub fn restore_snapshot(&mut self, snap: &GpuSnapshot, given: &[Bomb]) -> Result<(), GpuError> {
        if let Some(why) = self.misfit(snap, given) {
            return Err(GpuError::Limits(format!("restoring a snapshot of {why}")));
        }
        if let Spawned::Known(spawned) = &snap.spawned {
            let needed = (given.len() + spawned.len()) as u64;
            if needed > self.limits.bomb_capacity {
                return Err(GpuError::SpawnCapacity {
                    needed,
                    max: self.limits.bomb_capacity,
                });
            }
        }
        let host_bombs = scoped(&self.device, &self.errors, || {
            let mut enc = self
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("restore snapshot"),
                });
            let back = |enc: &mut wgpu::CommandEncoder, c: &Copy, dst: &wgpu::Buffer| {
                if c.size > 0 {
                    enc.copy_buffer_to_buffer(&c.buffer, 0, dst, 0, c.size);
                }
            };
            for (s, c) in snap.chunks.iter().zip(&self.buffers.chunks) {
                back(&mut enc, &s.state, &c.state);
                back(&mut enc, &s.hit, &c.hit);
                if let (Some(s), Some(d)) = (&s.spin, &c.spin) {
                    back(&mut enc, s, d);
                }
            }
            for (s, d) in snap.colliders.iter().zip(&self.buffers.colliders) {
                for ((hit, header), cc) in s.iter().zip(&d.chunks) {
                    back(&mut enc, hit, &cc.hit);
                    back(&mut enc, header, &cc.contacts);
                }
            }
            let host_bombs = match &snap.spawned {
                Spawned::Known(spawned) => {
                    let all: Vec<Bomb> = given.iter().chain(spawned).copied().collect();
                    self.queue
                        .write_buffer(&self.buffers.bombs, 0, bytemuck::cast_slice(&all));
                    let control = Control {
                        bomb_count: all.len() as u32,
                        pad: [0; 3],
                    };
                    self.queue
                        .write_buffer(&self.buffers.control, 0, bytemuck::bytes_of(&control));
                    Some(all)
                }
                Spawned::Device { bombs, control } => {
                    // The given bombs are this simulation's; the spawned ones follow them.
                    self.queue
                        .write_buffer(&self.buffers.bombs, 0, bytemuck::cast_slice(given));
                    let skip = given.len() as u64 * BOMB_BYTES;
                    let size = bombs
                        .size
                        .min(self.buffers.bombs.size())
                        .saturating_sub(skip);
                    if size > 0 {
                        enc.copy_buffer_to_buffer(
                            &bombs.buffer,
                            skip,
                            &self.buffers.bombs,
                            skip,
                            size,
                        );
                    }
                    back(&mut enc, control, &self.buffers.control);
                    None
                }
            };
            self.queue.submit(std::iter::once(enc.finish()));
            host_bombs
        })?;
        self.host_bombs = host_bombs;
        self.steps = snap.steps;
        Ok(())
    }
}
