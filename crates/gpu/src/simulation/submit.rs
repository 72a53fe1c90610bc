//! Recording steps: which kernel runs which steps, and one submission per batch.

use super::GpuSimulation;
use super::buffers::PLAN_SLOTS;
use super::window::ARGS_PER_CHUNK;

use crate::chunk::{FragmentChunk, dispatch_dims};
use crate::collider::{ColliderParams, DeviceCollider};
use crate::kernels::{Kernels, RigidKernels, RotatedContact, WindowKernel};
use crate::layout::StepParams;
use crate::plan::StepPlan;

/// Workgroups of `cull_sort` (256 threads each, a cell per thread in turn).
const CULL_SORT_GROUPS: u32 = 4;

/// One dispatch of a batch.
pub(super) enum Dispatch {
    /// `rk4_window` over `plan.steps` steps.
    Plan(StepPlan),
    /// `rk4_step` (and the contact pass when the ball is on).
    Step(StepParams),
}

impl Dispatch {
    pub(super) fn steps(&self) -> u64 {
        match self {
            Dispatch::Plan(p) => u64::from(p.steps),
            Dispatch::Step(_) => 1,
        }
    }
}

impl GpuSimulation {
    /// Splits steps `first..first + batch` into dispatches: runs of `rk4_window` while
    /// the host knows every bomb and the ball is off, single steps otherwise. May cover
    /// fewer steps than asked (when the plan slots run out, or the single steps reach
    /// `steps_per_submit`); never none.
    pub(super) fn plan_batch(&mut self, first: u64, batch: u64) -> Vec<Dispatch> {
        let h = self.step_size;
        let end = first + batch;
        let mut work = Vec::new();
        let mut plans = 0;
        let mut singles = 0;
        let mut s = first;
        while s < end {
            if singles == self.limits.steps_per_submit {
                break;
            }
            let params = StepParams::of_step(s, h, self.ball.as_ref());
            let contacts = self.contact_step(&params);
            if !contacts
                && self.limits.max_fused_steps > 0
                && let Some(bombs) = &self.host_bombs
            {
                if plans == PLAN_SLOTS {
                    break;
                }
                let quiet =
                    |t: u64| !self.contact_step(&StepParams::of_step(t, h, self.ball.as_ref()));
                let mut n = 1;
                while n < self.limits.max_fused_steps
                    && s + u64::from(n) < end
                    && quiet(s + u64::from(n))
                {
                    n += 1;
                }
                if let Some(plan) = StepPlan::new(bombs, s, h, n) {
                    s += u64::from(plan.steps);
                    plans += 1;
                    work.push(Dispatch::Plan(plan));
                    continue;
                }
            }
            if contacts {
                // The contact passes may spawn bombs that only the GPU knows.
                self.host_bombs = None;
            }
            work.push(Dispatch::Step(params));
            singles += 1;
            s += 1;
        }
        work
    }

    /// Whether the step of `p` runs a contact pass: the ball exists at `t + h`, or a
    /// collider sweeps.
    fn contact_step(&self, p: &StepParams) -> bool {
        p.ball_on != 0
            || self
                .buffers
                .colliders
                .iter()
                .any(|c| collider_params(c, p).is_some())
    }

    /// Records `work` in one compute pass and submits it.
    pub(super) fn submit_batch(&self, work: &[Dispatch]) -> wgpu::SubmissionIndex {
        let offsets = self.write_slots(work);
        let mut enc = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("steps"),
            });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("steps"),
                timestamp_writes: None,
            });
            for (d, &offset) in work.iter().zip(&offsets) {
                match d {
                    Dispatch::Plan(plan) => self.record_plan(&mut pass, plan, offset),
                    Dispatch::Step(p) => self.record_step(&mut pass, p, offset),
                }
            }
        }
        self.queue.submit(std::iter::once(enc.finish()))
    }

    /// Writes each dispatch's step parameters or plan into its slot; returns the slots'
    /// dynamic offsets, in order.
    fn write_slots(&self, work: &[Dispatch]) -> Vec<u32> {
        let stride = self.limits.param_stride as usize;
        let plan_stride = self.limits.plan_stride as usize;
        let steps = work
            .iter()
            .filter(|d| matches!(d, Dispatch::Step(_)))
            .count();
        let mut param_bytes = vec![0u8; stride * steps];
        let colliders = self.buffers.colliders.len();
        let mut collider_bytes =
            vec![0u8; self.limits.collider_stride as usize * colliders * steps];
        let (mut step_slots, mut plan_slots) = (0, 0);
        let mut offsets = Vec::with_capacity(work.len());
        for d in work {
            match d {
                Dispatch::Step(p) => {
                    let at = step_slots * stride;
                    param_bytes[at..at + size_of::<StepParams>()]
                        .copy_from_slice(bytemuck::bytes_of(p));
                    self.write_collider_slots(&mut collider_bytes, step_slots, p);
                    offsets.push(at as u32);
                    step_slots += 1;
                }
                Dispatch::Plan(plan) => {
                    // Only the header and the listed bombs: the kernels read no further
                    // (the subgroup sums give bombs past the count weight 0).
                    let at = plan_slots * plan_stride;
                    let mut bytes = vec![0u8; plan.byte_len()];
                    plan.write_to(&mut bytes);
                    self.queue
                        .write_buffer(&self.buffers.plans, at as u64, &bytes);
                    offsets.push(at as u32);
                    plan_slots += 1;
                }
            }
        }
        if !param_bytes.is_empty() {
            self.queue
                .write_buffer(&self.buffers.params, 0, &param_bytes);
        }
        if !collider_bytes.is_empty() {
            self.queue
                .write_buffer(&self.buffers.collider_params, 0, &collider_bytes);
        }
        offsets
    }

    /// Writes the `ColliderParams` of step `p` (single step number `slot` of the
    /// submission) into `bytes`, one slot per collider; a collider that sweeps nothing
    /// keeps zeros (its pass is not recorded).
    fn write_collider_slots(&self, bytes: &mut [u8], slot: usize, p: &StepParams) {
        let stride = self.limits.collider_stride as usize;
        let n = self.buffers.colliders.len();
        for (k, c) in self.buffers.colliders.iter().enumerate() {
            if let Some(cp) = collider_params(c, p) {
                let at = (slot * n + k) * stride;
                bytes[at..at + size_of::<ColliderParams>()]
                    .copy_from_slice(bytemuck::bytes_of(&cp));
            }
        }
    }

    /// The kernels of a step: the paper's, or with any §5 extension on the rigid ones.
    fn step_kernels(&self) -> StepKernels<'_> {
        StepKernels {
            kernels: &self.kernels,
            rigid: (!self.physics.is_paper())
                .then(|| self.kernels.rigid(&self.device, self.physics.rotation)),
        }
    }

    /// The windowed kernel over a host-made plan, chunk by chunk (`rigid_window`, with
    /// the ground contact after each step, with §5 extensions).
    fn record_plan(&self, pass: &mut wgpu::ComputePass<'_>, plan: &StepPlan, offset: u32) {
        let k = self.step_kernels();
        let count = self.kernels.variant.window_count(plan.unrolled());
        pass.set_pipeline(k.window().pipeline(&self.device, count));
        // Plans exist only when `max_fused_steps > 0`, and then so do the bind groups.
        for c in &self.buffers.chunks {
            if let Some((_, Some((host_plans, _)))) = k.binds(c) {
                pass.set_bind_group(0, host_plans, &[offset]);
                let (x, y) = dispatch_dims(c.window_groups(k.four_lanes()), self.limits.max_dim);
                pass.dispatch_workgroups(x, y, 1);
            }
        }
    }

    /// One step: the step kernel for every chunk (planned on the GPU where it can: the
    /// windowed kernel over the GPU's plan, or the culled step), then the contact pass
    /// when the ball is on (on the rotated triangle with rotation), then with a ground
    /// (§5.5) the ground contact.
    fn record_step(&self, pass: &mut wgpu::ComputePass<'_>, p: &StepParams, offset: u32) {
        let k = self.step_kernels();
        // Indexed among all chunks, as `window_args` and the culled bind groups are.
        let chunks = self
            .buffers
            .chunks
            .iter()
            .enumerate()
            .filter_map(|(i, c)| Some((i, c, k.binds(c)?)));
        match &self.buffers.window_bind {
            Some(window) if p.step_index != u32::MAX => {
                // The GPU plans the step over every bomb it holds, then each chunk runs
                // whichever kernel the plan picked.
                pass.set_pipeline(&self.kernels.window_plan);
                pass.set_bind_group(0, window, &[offset]);
                pass.dispatch_workgroups(1, 1, 1);
                let culled = self
                    .record_grid(pass)
                    .map(|steps| (k.culled(&self.device), steps));
                let fused = k.window().pipeline(&self.device, None);
                for (i, _, (step, windows)) in chunks {
                    let args = ARGS_PER_CHUNK * i as u64;
                    if let Some((culled, binds)) = culled {
                        pass.set_pipeline(culled);
                        pass.set_bind_group(0, &binds[i], &[offset]);
                        pass.dispatch_workgroups_indirect(&self.buffers.window_args, args + 24);
                    }
                    if let Some((_, gpu_plan)) = windows {
                        pass.set_pipeline(fused);
                        pass.set_bind_group(0, gpu_plan, &[0]);
                        pass.dispatch_workgroups_indirect(&self.buffers.window_args, args);
                    }
                    pass.set_pipeline(k.step());
                    pass.set_bind_group(0, step, &[offset]);
                    pass.dispatch_workgroups_indirect(&self.buffers.window_args, args + 12);
                }
            }
            _ => {
                pass.set_pipeline(k.step());
                for (_, c, (step, _)) in chunks {
                    pass.set_bind_group(0, step, &[offset]);
                    let (x, y) = dispatch_dims(c.rk4_groups(), self.limits.max_dim);
                    pass.dispatch_workgroups(x, y, 1);
                }
            }
        }
        if p.ball_on != 0 {
            self.record_contact(pass, k, offset);
        }
        let slot = offset as u64 / self.limits.param_stride;
        self.record_colliders(pass, p, slot);
        if let Some(rigid) = k.rigid
            && self.physics.ground.is_some()
        {
            self.record_ground(pass, rigid);
        }
    }

    /// When culling is on, the reach grid's fill passes after `window_plan` (each
    /// returns at once unless the step reads the grid); returns the culled step's bind
    /// groups, one per chunk.
    fn record_grid(&self, pass: &mut wgpu::ComputePass<'_>) -> Option<&[wgpu::BindGroup]> {
        let (grid, steps) = self.buffers.cull.binds.as_ref()?;
        let kernels = self.kernels.cull(&self.device);
        let [clear, count, scan, scatter] = &kernels.grid;
        let groups = self.buffers.cull.stride_groups();
        pass.set_bind_group(0, grid, &[]);
        for (p, g) in [
            (clear, groups),
            (count, groups),
            (scan, 1),
            (scatter, groups),
        ] {
            pass.set_pipeline(p);
            pass.dispatch_workgroups(g, 1, 1);
        }
        pass.set_pipeline(&kernels.sort);
        pass.dispatch_workgroups(CULL_SORT_GROUPS, 1, 1);
        Some(steps)
    }

    /// The contact pass chunk by chunk, so the scan of chunk k starts from the count
    /// that chunks 0..k left: bombs come out in global fragment order.
    fn record_contact(&self, pass: &mut wgpu::ComputePass<'_>, k: StepKernels<'_>, offset: u32) {
        let (count, scatter) = k.contact();
        for c in &self.buffers.chunks {
            let Some(bind) = k.contact_bind(c) else {
                continue;
            };
            let (x, y) = dispatch_dims(c.contact_groups(), self.limits.max_dim);
            pass.set_pipeline(count);
            pass.set_bind_group(0, bind, &[offset]);
            pass.dispatch_workgroups(x, y, 1);
            pass.set_pipeline(&self.kernels.scan);
            pass.set_bind_group(0, &c.scan_bind, &[]);
            pass.dispatch_workgroups(1, 1, 1);
            pass.set_pipeline(scatter);
            pass.set_bind_group(0, bind, &[offset]);
            pass.dispatch_workgroups(x, y, 1);
        }
    }

    /// Each collider's contact pass (docs/model.md §8) that sweeps in step `p` (single
    /// step number `slot`), in scene order, chunk by chunk: its bombs follow the ball's,
    /// in fragment order.
    fn record_colliders(&self, pass: &mut wgpu::ComputePass<'_>, p: &StepParams, slot: u64) {
        let colliders = &self.buffers.colliders;
        if colliders.is_empty() {
            return;
        }
        let kernels = self.kernels.collider(&self.device, self.physics.rotation);
        let n = colliders.len() as u64;
        for (k, c) in colliders.iter().enumerate() {
            if collider_params(c, p).is_none() {
                continue;
            }
            let offset = ((slot * n + k as u64) * self.limits.collider_stride) as u32;
            for (cc, chunk) in c.chunks.iter().zip(&self.buffers.chunks) {
                let (x, y) = dispatch_dims(chunk.contact_groups(), self.limits.max_dim);
                pass.set_pipeline(&kernels.count);
                pass.set_bind_group(0, &cc.count, &[offset]);
                pass.dispatch_workgroups(x, y, 1);
                pass.set_pipeline(&self.kernels.scan);
                pass.set_bind_group(0, &cc.scan, &[]);
                pass.dispatch_workgroups(1, 1, 1);
                pass.set_pipeline(&kernels.scatter);
                pass.set_bind_group(0, &cc.scatter, &[offset]);
                pass.dispatch_workgroups(x, y, 1);
            }
        }
    }

    /// `ground_contact` (docs/model.md §5.5) over every chunk.
    fn record_ground(&self, pass: &mut wgpu::ComputePass<'_>, rigid: &RigidKernels) {
        pass.set_pipeline(&rigid.ground);
        for c in &self.buffers.chunks {
            if let Some(binds) = &c.rigid {
                pass.set_bind_group(0, &binds.ground, &[]);
                let (x, y) = dispatch_dims(c.rk4_groups(), self.limits.max_dim);
                pass.dispatch_workgroups(x, y, 1);
            }
        }
    }
}

/// `c`'s parameters over the step of `p`, or `None` when it sweeps nothing then.
fn collider_params(c: &DeviceCollider, p: &StepParams) -> Option<ColliderParams> {
    ColliderParams::of_step(&c.collider, p.t0, p.t1, p.h)
}

/// The kernels a step runs and which of each chunk's bind groups they take: the
/// paper's, or the rigid twins with any §5 extension on (`rigid`).
#[derive(Clone, Copy)]
struct StepKernels<'a> {
    kernels: &'a Kernels,
    rigid: Option<&'a RigidKernels>,
}

/// A chunk's bind groups of the step kernel and of the windowed kernel (over the host's
/// plans, then over the GPU's; `None` when no window may run).
type StepBinds<'a> = (
    &'a wgpu::BindGroup,
    Option<&'a (wgpu::BindGroup, wgpu::BindGroup)>,
);

impl<'a> StepKernels<'a> {
    /// `rk4_step` or `rigid_step`.
    fn step(self) -> &'a wgpu::ComputePipeline {
        self.rigid.map_or(&self.kernels.rk4, |r| &r.step)
    }

    /// `rk4_window` or `rigid_window`.
    fn window(self) -> &'a WindowKernel {
        self.rigid.map_or(&self.kernels.window, |r| &r.window)
    }

    /// Whether the windowed kernel takes four fragment lanes per thread (the rigid
    /// kernels take one).
    fn four_lanes(self) -> bool {
        self.rigid.is_none() && self.kernels.variant.four_lanes
    }

    /// `rk4_step_culled` or `rigid_step_culled`, compiled the first time it is asked for.
    fn culled(self, device: &wgpu::Device) -> &'a wgpu::ComputePipeline {
        match self.rigid {
            Some(r) => &r.culled(device).1,
            None => &self.kernels.cull(device).step,
        }
    }

    /// `c`'s bind groups of [`Self::step`] and [`Self::window`]; `None` where it has no
    /// rigid ones.
    fn binds(self, c: &'a FragmentChunk) -> Option<StepBinds<'a>> {
        match self.rigid {
            Some(_) => c.rigid.as_ref().map(|r| (&r.step, r.windows.as_ref())),
            None => Some((&c.rk4_bind, c.steps_bind.as_ref())),
        }
    }

    /// The contact kernels on the rotated triangle, with rotation on.
    fn rotated(self) -> Option<&'a RotatedContact> {
        self.rigid.and_then(|r| r.contact.as_ref())
    }

    /// `ball_contact_count` and `ball_contact_scatter`.
    fn contact(self) -> (&'a wgpu::ComputePipeline, &'a wgpu::ComputePipeline) {
        match self.rotated() {
            Some((_, count, scatter)) => (count, scatter),
            None => (&self.kernels.count, &self.kernels.scatter),
        }
    }

    /// `c`'s bind group of [`Self::contact`].
    fn contact_bind(self, c: &'a FragmentChunk) -> Option<&'a wgpu::BindGroup> {
        match self.rotated() {
            Some(_) => c.rigid.as_ref()?.contact.as_ref(),
            None => Some(&c.contact_bind),
        }
    }
}
