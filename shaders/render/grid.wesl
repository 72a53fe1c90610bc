// The ground grid: line segments at the ground height (built on the CPU, see
// crates/render/src/grid.rs), each vertex carrying its fade toward the grid's edge.
// Lines cover few pixels, which keeps the grid cheap on software rasterisers.
// Premultiplied alpha.

import package::render::common::frame;

struct GridIn {
    // xyz: position; w: fade (1 at the centre, 0 at the edge).
    @location(0) position_fade: vec4<f32>,
};

struct GridOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) fade: f32,
};

@vertex
fn vs_grid(in: GridIn) -> GridOut {
    var out: GridOut;
    out.fade = in.position_fade.w;
    out.clip = frame.view_proj * vec4<f32>(in.position_fade.xyz, 1.0);
    return out;
}

@fragment
fn fs_grid(in: GridOut) -> @location(0) vec4<f32> {
    let a = clamp(in.fade * frame.grid_color.a, 0.0, 1.0);
    return vec4<f32>(frame.grid_color.rgb * a, a);
}
