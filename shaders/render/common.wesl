// Shared by every render pipeline: the per-frame uniforms and the lighting model.

// Keep in sync with `FrameUniforms` in crates/render/src/uniforms.rs.
struct Frame {
    view_proj: mat4x4<f32>,
    // xyz: camera position.
    eye: vec4<f32>,
    // xyz: unit direction toward the key light; w: its strength.
    key_light: vec4<f32>,
    // xyz: unit direction toward the fill light; w: its strength.
    fill_light: vec4<f32>,
    // rgb: ambient term (already scaled).
    ambient: vec4<f32>,
    // rgb: fragment colour (linear); a: specular strength of fragments.
    fragment_color: vec4<f32>,
    // rgb: grid line colour (linear); a: line opacity.
    grid_color: vec4<f32>,
    // xyz: grid centre (y is the ground height); w: half the side of the grid square.
    grid_centre: vec4<f32>,
    // x: line spacing (informative: the lines are geometry); yzw: unused.
    grid_params: vec4<f32>,
    // xyz: centre of the ground square (y = the ground height); w: its half side.
    ground: vec4<f32>,
    // rgb: ground colour (linear); a: its opacity at the centre.
    ground_color: vec4<f32>,
    // x: grid line spacing; y: line strength; z: line brightness relative to the ground.
    ground_params: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;

// Two-sided Blinn-Phong: the normal is flipped toward the camera, then a key light,
// a fill light and an ambient term light `base`.
fn shade(base: vec3<f32>, normal: vec3<f32>, world: vec3<f32>, specular: f32) -> vec3<f32> {
    let v = normalize(frame.eye.xyz - world);
    var n = normal;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    return light(base, n, v, specular);
}

// The lighting of `shade` for a unit normal `n` already on the camera's side; `v` is the
// unit direction toward the camera.
fn light(base: vec3<f32>, n: vec3<f32>, v: vec3<f32>, specular: f32) -> vec3<f32> {
    let key_dot = dot(n, frame.key_light.xyz);
    let key = max(key_dot, 0.0) * frame.key_light.w;
    let fill = max(dot(n, frame.fill_light.xyz), 0.0) * frame.fill_light.w;
    let h = normalize(frame.key_light.xyz + v);
    let spec = select(0.0, pow(max(dot(n, h), 0.0), 40.0) * specular, key_dot > 0.0);
    return base * (frame.ambient.rgb + vec3<f32>(key + fill)) + vec3<f32>(spec);
}
