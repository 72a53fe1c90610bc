//! The collider BVH walk (`shaders/probe/collider_probe.wesl`) run directly on a list of
//! segments, for the walk's oracles.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use wgpu::util::DeviceExt;

use exploder_sim::collider::bvh::Bvh;
use exploder_sim::geometry::Shear;

use crate::context::GpuContext;
use crate::error::GpuError;
use crate::kernels::alone;
use crate::readback::read_pod;

/// Keep in sync with `struct ColliderProbeParams` in shaders/probe/collider_probe.wesl.
#[derive(Clone, Copy, Debug, Default, Pod, Zeroable)]
#[repr(C)]
struct ColliderProbeParams {
    inv: [f32; 4],
    shear: [f32; 4],
    axes: [u32; 4],
    count: u32,
    pad: [u32; 3],
}

/// What the GPU walk found for one segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProbeWalk {
    /// The first entry (triangle index in the collider mesh, `σ`), if any.
    pub entry: Option<(u32, f32)>,
    /// Nodes whose box was tested.
    pub visited: u32,
}

/// `collider_walk` of `bvh` for each segment `o + σ·d` (`sh` the shear of `d`) on the
/// GPU. Blocks until the result is read back.
pub fn probe_collider_walk(
    ctx: &GpuContext,
    bvh: &Bvh,
    sh: &Shear,
    origins: &[Vec3],
) -> Result<Vec<ProbeWalk>, GpuError> {
    if origins.is_empty() {
        return Ok(Vec::new());
    }
    let groups = (origins.len() as u64).div_ceil(64);
    if groups > u64::from(ctx.limits().max_compute_workgroups_per_dimension) {
        return Err(GpuError::Limits(format!(
            "{} segments are too many for one probe dispatch",
            origins.len()
        )));
    }
    let params = ColliderProbeParams {
        inv: [sh.inv[0], sh.inv[1], sh.inv[2], 0.0],
        shear: [sh.s[0], sh.s[1], sh.s[2], 0.0],
        axes: [sh.axes[0] as u32, sh.axes[1] as u32, sh.axes[2] as u32, 0],
        count: origins.len() as u32,
        pad: [0; 3],
    };
    let data: Vec<[f32; 4]> = origins.iter().map(|o| [o.x, o.y, o.z, 0.0]).collect();
    let out = ctx.scoped(|| dispatch(ctx, bvh, &data, params, groups as u32))?;
    let raw: Vec<[u32; 4]> = read_pod(&ctx.device, &ctx.queue, &ctx.errors, &out, 0, data.len())?;
    Ok(raw
        .into_iter()
        .map(|[found, sigma, triangle, visited]| ProbeWalk {
            entry: (found != 0).then(|| (triangle, f32::from_bits(sigma))),
            visited,
        })
        .collect())
}

fn dispatch(
    ctx: &GpuContext,
    bvh: &Bvh,
    origins: &[[f32; 4]],
    params: ColliderProbeParams,
    groups: u32,
) -> wgpu::Buffer {
    let device = &ctx.device;
    let (layout, pipeline) = alone(device, exploder_shaders::COLLIDER_PROBE);
    let storage = wgpu::BufferUsages::STORAGE;
    let init = |label, contents: &[u8], usage| {
        device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents,
            usage,
        })
    };
    let nodes = init("probe nodes", bytemuck::cast_slice(&bvh.nodes), storage);
    let tris = init(
        "probe triangles",
        bytemuck::cast_slice(&bvh.triangles),
        storage,
    );
    let o = init("probe origins", bytemuck::cast_slice(origins), storage);
    let uniform = init(
        "probe params",
        bytemuck::bytes_of(&params),
        wgpu::BufferUsages::UNIFORM,
    );
    let out = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("probe walks"),
        size: origins.len() as u64 * 16,
        usage: storage | wgpu::BufferUsages::COPY_SRC,
        mapped_at_creation: false,
    });
    let bind = layout.bind(
        device,
        &[
            ("origins", &o),
            ("walks", &out),
            ("probe", &uniform),
            ("bvh_nodes", &nodes),
            ("bvh_triangles", &tris),
        ],
    );
    crate::probe::submit_once(ctx, "collider_probe", &pipeline, &bind, groups);
    out
}
