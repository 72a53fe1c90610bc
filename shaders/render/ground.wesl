// The ground plane of docs/model.md §5.5 (`[ground]`, the plane y = height): one square of two
// triangles around the mesh (wide: debris lands far away), lit like the fragments, with grid lines drawn per pixel
// (anti-aliased by their screen-space width) and faded out toward the edge so the
// square has no visible border. Premultiplied alpha.

import package::render::common::{frame, shade_shadowed};

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
};

// Draw 6 vertices: the square of half side `frame.ground.w` around `frame.ground.xyz`.
@vertex
fn vs_ground(@builtin(vertex_index) vi: u32) -> GroundOut {
    var corners = array<vec2<f32>, 6>(
        vec2<f32>(-1.0, -1.0),
        vec2<f32>(1.0, -1.0),
        vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0),
        vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, 1.0),
    );
    let c = corners[vi % 6u] * frame.ground.w;
    let p = frame.ground.xyz + vec3<f32>(c.x, 0.0, c.y);
    var out: GroundOut;
    out.world = p;
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    return out;
}

@fragment
fn fs_ground(in: GroundOut) -> @location(0) vec4<f32> {
    let lit = shade_shadowed(frame.ground_color.rgb, vec3<f32>(0.0, 1.0, 0.0), in.world, 0.0);
    // Distance to the nearest grid line in units of its screen-space width.
    let cell = (in.world.xz - frame.ground.xz) / frame.ground_params.x;
    let fw = max(fwidth(cell), vec2<f32>(1e-6));
    let d = abs(fract(cell - vec2<f32>(0.5)) - vec2<f32>(0.5)) / fw;
    // Lines fade out where a cell gets narrower than about two pixels (no moiré).
    let lod = clamp(1.0 - 2.0 * max(fw.x, fw.y), 0.0, 1.0);
    let line = (1.0 - clamp(min(d.x, d.y), 0.0, 1.0)) * lod;
    let rgb = mix(lit, lit * frame.ground_params.z, line * frame.ground_params.y);
    let r = length(in.world.xz - frame.ground.xz) / frame.ground.w;
    let a = frame.ground_color.a * (1.0 - smoothstep(0.25, 1.0, r));
    return vec4<f32>(rgb * a, a);
}
