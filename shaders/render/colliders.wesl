// Colliders (docs/model.md §8): each collider's triangles in its own frame, one
// non-indexed vertex buffer per shape with the face normal at every corner, placed at
// the collider's centre by one instance each. Flat shaded with the usual lighting.

import package::render::common::{frame, shade_shadowed};

struct ColliderIn {
    // Corner in the collider's frame.
    @location(0) position: vec3<f32>,
    // The triangle's outward unit normal (the same at its three corners).
    @location(1) normal: vec3<f32>,
    // Instance: xyz the collider's centre at the frame's time.
    @location(2) centre: vec4<f32>,
    // Instance: rgb colour (linear), a specular strength.
    @location(3) color: vec4<f32>,
};

struct ColliderOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) @interpolate(flat, either) normal: vec3<f32>,
    @location(2) @interpolate(flat, either) color: vec4<f32>,
};

@vertex
fn vs_colliders(in: ColliderIn) -> ColliderOut {
    var out: ColliderOut;
    let p = in.centre.xyz + in.position;
    out.world = p;
    out.normal = in.normal;
    out.color = in.color;
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    return out;
}

@fragment
fn fs_colliders(in: ColliderOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade_shadowed(in.color.rgb, in.normal, in.world, in.color.a), 1.0);
}

// The shadow pass: the collider seen from the key light.
@vertex
fn vs_colliders_depth(in: ColliderIn) -> @builtin(position) vec4<f32> {
    return frame.light_view_proj * vec4<f32>(in.centre.xyz + in.position, 1.0);
}
