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
    // x: 1 to colour fragments by rest area (`[render] color_by = "size"`), 0 by
    // material; y: log2 of the ramp's middle area; z: ramp per unit of log2 area.
    color_by: vec4<f32>,
    // World to the key light's shadow-map clip space (orthographic, depth 0–1).
    light_view_proj: mat4x4<f32>,
    // x: 1 with shadows; y: filter radius in texels; z: 1 / map side in texels;
    // w: how far a receiver is pushed toward the light before the lookup (world units).
    shadow: vec4<f32>,
    // x: fragment thickness (`[render] thickness`, scene units; 0: flat); yzw: unused.
    thickness: vec4<f32>,
};

@group(0) @binding(0) var<uniform> frame: Frame;
// The key light's depth from its shadow pass; the depth passes bind group 0 without
// these (a texture cannot be written and sampled in one pass).
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

// The terms of the lighting before the key light's visibility is known: the key's
// diffuse and specular parts scale by it, the fill and the ambient do not.
struct Lit {
    base: vec3<f32>,
    key: f32,
    fill: f32,
    spec: f32,
};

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

// `shade` with the key light's shadow at `world` (the normal, once on the camera's side,
// also sets which way the lookup is pushed off the surface).
fn shade_shadowed(base: vec3<f32>, normal: vec3<f32>, world: vec3<f32>, specular: f32) -> vec3<f32> {
    let v = normalize(frame.eye.xyz - world);
    var n = normal;
    if dot(n, v) < 0.0 {
        n = -n;
    }
    return lit(light_terms(base, n, v, specular), key_visibility(world, n));
}

// The lighting of `shade` for a unit normal `n` already on the camera's side; `v` is the
// unit direction toward the camera.
fn light(base: vec3<f32>, n: vec3<f32>, v: vec3<f32>, specular: f32) -> vec3<f32> {
    return lit(light_terms(base, n, v, specular), 1.0);
}

fn light_terms(base: vec3<f32>, n: vec3<f32>, v: vec3<f32>, specular: f32) -> Lit {
    let key_dot = dot(n, frame.key_light.xyz);
    let key = max(key_dot, 0.0) * frame.key_light.w;
    let fill = max(dot(n, frame.fill_light.xyz), 0.0) * frame.fill_light.w;
    let h = normalize(frame.key_light.xyz + v);
    let spec = select(0.0, pow(max(dot(n, h), 0.0), 40.0) * specular, key_dot > 0.0);
    return Lit(base, key, fill, spec);
}

// The colour of `l` with the key light seen by a share `vis` of the point (1: lit).
// With vis = 1 this is exactly the unshadowed formula.
fn lit(l: Lit, vis: f32) -> vec3<f32> {
    return l.base * (frame.ambient.rgb + vec3<f32>(l.key * vis + l.fill)) + vec3<f32>(l.spec * vis);
}

// The share of the key light reaching `world` (a point of a surface with unit normal
// `n`): 1 without shadows or outside the shadow map, else the mean of 3×3 bilinear
// depth comparisons spread over the filter radius (percentage-closer filtering). The
// point is pushed off the surface along its light-facing normal first, so a surface does
// not shadow itself where the map's texels are coarser than its slope.
fn key_visibility(world: vec3<f32>, n: vec3<f32>) -> f32 {
    if frame.shadow.x < 0.5 {
        return 1.0;
    }
    let toward = select(n, -n, dot(n, frame.key_light.xyz) < 0.0);
    let p = frame.light_view_proj * vec4<f32>(world + toward * frame.shadow.w, 1.0);
    let uv = vec2<f32>(p.x * 0.5 + 0.5, 0.5 - p.y * 0.5);
    if any(uv < vec2<f32>(0.0)) || any(uv > vec2<f32>(1.0)) || p.z > 1.0 {
        return 1.0;
    }
    let step = frame.shadow.y * frame.shadow.z;
    var sum = 0.0;
    for (var i = -1; i <= 1; i++) {
        for (var j = -1; j <= 1; j++) {
            let o = vec2<f32>(f32(i), f32(j)) * step;
            sum += textureSampleCompareLevel(shadow_map, shadow_sampler, uv + o, p.z);
        }
    }
    return sum / 9.0;
}

// True when fragments take the size ramp's colour instead of their material's.
fn by_size() -> bool {
    return frame.color_by.x > 0.5;
}

// The base colour of a fragment of rest area `area` (world units²) under
// `color_by = "size"`: viridis at t = 0.5 + z·(log2(area) − y), clamped to [0, 1], so
// small fragments are dark blue and large ones yellow. Linear RGB, as every base colour.
fn size_color(area: f32) -> vec3<f32> {
    // A degenerate fragment (area 0) sits at the small end instead of log2(0).
    let t = clamp(0.5 + (log2(max(area, 1e-30)) - frame.color_by.y) * frame.color_by.z, 0.0, 1.0);
    return srgb_to_linear(viridis(t));
}

// Viridis (matplotlib's perceptually uniform ramp) as sRGB, from the degree-6 polynomial
// fit of Matt Zucker (CC0), within about 0.01 of the table.
fn viridis(t: f32) -> vec3<f32> {
    let c0 = vec3<f32>(0.2777273272234177, 0.005407344544966578, 0.3340998053353061);
    let c1 = vec3<f32>(0.1050930431085774, 1.404613529898575, 1.384590162594685);
    let c2 = vec3<f32>(-0.3308618287255563, 0.214847559468213, 0.09509516302823659);
    let c3 = vec3<f32>(-4.634230498983486, -5.799100973351585, -19.33244095627987);
    let c4 = vec3<f32>(6.228269936347081, 14.17993336680509, 56.69055260068105);
    let c5 = vec3<f32>(4.776384997670288, -13.74514537774601, -65.35303263337234);
    let c6 = vec3<f32>(-5.435455855934631, 4.645852612178535, 26.3124352495832);
    let c = c0 + t * (c1 + t * (c2 + t * (c3 + t * (c4 + t * (c5 + t * c6)))));
    return clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
}

// The sRGB transfer function undone: the target encodes linear colour as sRGB.
fn srgb_to_linear(c: vec3<f32>) -> vec3<f32> {
    let lo = c / 12.92;
    let hi = pow((c + vec3<f32>(0.055)) / 1.055, vec3<f32>(2.4));
    return select(hi, lo, c <= vec3<f32>(0.04045));
}
