//! Evaluating the force seam's acceleration (`shaders/probe/accel_probe.wesl`) directly, for the docs/model.md §3 oracles
//! and for tools: `A_i(t, x_i)` of a list of fragments against a list of bombs.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use wgpu::util::DeviceExt;

use exploder_sim::Bomb;

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::kernels::alone;
use crate::readback::read_pod;

/// Keep in sync with `struct ProbeParams` in shaders/probe/accel_probe.wesl.
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
#[repr(C)]
struct ProbeParams {
    t: f32,
    count: u32,
    bomb_count: u32,
    pad: u32,
}

/// `A(t, x)` of docs/model.md §2 on the GPU for each fragment `(rest vertices, displacement)`.
/// Blocks until the result is read back.
pub fn probe_acceleration(
    ctx: &GpuContext,
    bombs: &[Bomb],
    t: f32,
    fragments: &[([Vec3; 3], Vec3)],
) -> Result<Vec<Vec3>, GpuError> {
    if fragments.is_empty() {
        return Ok(Vec::new());
    }
    let groups = (fragments.len() as u64).div_ceil(64);
    if groups > u64::from(ctx.limits().max_compute_workgroups_per_dimension) {
        return Err(GpuError::Limits(format!(
            "{} fragments are too many for one probe dispatch",
            fragments.len()
        )));
    }
    let device = &ctx.device;
    let data: Vec<f32> = fragments
        .iter()
        .flat_map(|(r, x)| {
            [r[0], r[1], r[2], *x]
                .into_iter()
                .flat_map(|v| v.to_array())
        })
        .collect();
    // A zero-length storage binding is not allowed: pad the bomb list.
    let bomb_data: Vec<Bomb> = if bombs.is_empty() {
        vec![Bomb::default()]
    } else {
        bombs.to_vec()
    };
    let params = ProbeParams {
        t,
        count: fragments.len() as u32,
        bomb_count: bombs.len() as u32,
        pad: 0,
    };
    let out = ctx.scoped(|| dispatch_probe(ctx, &data, &bomb_data, params, groups as u32))?;
    let v: Vec<[f32; 4]> = read_pod(device, &ctx.queue, &ctx.errors, &out, 0, fragments.len())?;
    Ok(v.into_iter().map(|a| Vec3::new(a[0], a[1], a[2])).collect())
}

/// Records and submits one `accel_probe` dispatch of `groups` workgroups over the
/// packed fragments `data`; returns the output buffer (one `vec4` per fragment).
fn dispatch_probe(
    ctx: &GpuContext,
    data: &[f32],
    bombs: &[Bomb],
    params: ProbeParams,
    groups: u32,
) -> wgpu::Buffer {
    let device = &ctx.device;
    let (layout, pipeline) = alone(device, exploder_shaders::ACCEL_PROBE);
    let storage = wgpu::BufferUsages::STORAGE;
    let init = |label, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
    };
    let tris = init("probe fragments", bytemuck::cast_slice(data), storage);
    let bomb_buf = init("probe bombs", bytemuck::cast_slice(bombs), storage);
    let uniform = init(
        "probe params",
        bytemuck::bytes_of(&params),
        wgpu::BufferUsages::UNIFORM,
    );
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe out"),
        size: u64::from(params.count) * 16,
        usage: storage | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let bind = layout.bind(
        device,
        &[
            ("tris", &tris),
            ("out", &out),
            ("bombs", &bomb_buf),
            ("params", &uniform),
        ],
    );
    submit_once(ctx, "accel_probe", &pipeline, &bind, groups);
    out
}

/// Records one dispatch of `groups` workgroups of `pipeline` with `bind` and submits it
/// (the probe kernels run once per call, for tests and tools).
pub(crate) fn submit_once(
    ctx: &GpuContext,
    label: &str,
    pipeline: &wgpu::ComputePipeline,
    bind: &wgpu::BindGroup,
    groups: u32,
) {
    let mut enc = ctx
        .device
        .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(label) });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
            label: Some(label),
            timestamp_writes: None,
        });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.dispatch_workgroups(groups, 1, 1);
    }
    ctx.queue.submit(std::iter::once(enc.finish()));
}
