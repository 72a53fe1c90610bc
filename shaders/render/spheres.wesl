// Spheres: the ball and the bomb markers, instanced from one unit-sphere mesh.
// Output is premultiplied by alpha (markers fade when their bomb is spent).

import package::render::common::{frame, shade, shade_shadowed};

struct SphereIn {
    // Unit-sphere vertex (also its normal).
    @location(0) unit: vec3<f32>,
    // Instance: xyz centre, w radius.
    @location(1) centre_radius: vec4<f32>,
    // Instance: rgb colour (linear), a opacity.
    @location(2) color: vec4<f32>,
    // Instance: x how much of the colour is emitted rather than lit; y specular;
    // z opacity of the part hidden behind other geometry (markers inside the mesh);
    // w 1 when it casts and receives the key light's shadow (the ball, not markers).
    @location(3) params: vec4<f32>,
};

struct SphereOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) params: vec4<f32>,
};

@vertex
fn vs_spheres(in: SphereIn) -> SphereOut {
    var out: SphereOut;
    let p = in.centre_radius.xyz + in.unit * in.centre_radius.w;
    out.world = p;
    out.normal = in.unit;
    out.color = in.color;
    out.params = in.params;
    out.clip = frame.view_proj * vec4<f32>(p, 1.0);
    return out;
}

@fragment
fn fs_spheres(in: SphereOut) -> @location(0) vec4<f32> {
    var lit = shade(in.color.rgb, normalize(in.normal), in.world, in.params.y);
    if in.params.w > 0.5 {
        lit = shade_shadowed(in.color.rgb, normalize(in.normal), in.world, in.params.y);
    }
    let rgb = mix(lit, in.color.rgb, in.params.x);
    return vec4<f32>(rgb * in.color.a, in.color.a);
}

// The shadow pass: a sphere that casts (the host draws only those).
@vertex
fn vs_spheres_depth(in: SphereIn) -> @builtin(position) vec4<f32> {
    let p = in.centre_radius.xyz + in.unit * in.centre_radius.w;
    return frame.light_view_proj * vec4<f32>(p, 1.0);
}

// The hidden part of a sphere, drawn where it lies behind what is already drawn (depth
// test "greater", no depth write): markers inside the mesh stay visible as a ghost.
@fragment
fn fs_spheres_hidden(in: SphereOut) -> @location(0) vec4<f32> {
    let a = in.color.a * in.params.z;
    if a <= 0.0 {
        discard;
    }
    return vec4<f32>(in.color.rgb * a, a);
}
