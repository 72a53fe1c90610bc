// Motion blur (crates/render/src/motion_blur/accumulate.rs): each sub-frame's resolved
// image, decoded to linear light by its sRGB format, is added with its weight into a
// float sum per pixel; a full-screen pass then writes the sum into the sRGB target,
// which the hardware encodes. The weights of a frame add up to 1, so a frame whose
// sub-frames are all alike writes back exactly the bytes it read.

struct Accumulate {
    // This sub-frame's weight: its samples over the frame's samples.
    weight: f32,
    // 1 for the frame's first sub-frame, which writes the sum instead of adding to it.
    first: u32,
    width: u32,
    height: u32,
};

@group(0) @binding(0) var<uniform> params: Accumulate;
// The sub-frame's resolved image (Rgba8UnormSrgb: loads come back linear).
@group(0) @binding(1) var sub_frame: texture_2d<f32>;
@group(0) @binding(2) var<storage, read_write> sum: array<vec4<f32>>;
// The resolve pass reads the sum through its own binding (fragment stages may only read
// storage buffers on every backend).
@group(0) @binding(3) var<storage, read> total: array<vec4<f32>>;

@compute @workgroup_size(8, 8)
fn cs_accumulate(@builtin(global_invocation_id) id: vec3<u32>) {
    if id.x >= params.width || id.y >= params.height {
        return;
    }
    let i = id.y * params.width + id.x;
    let c = params.weight * textureLoad(sub_frame, vec2<i32>(id.xy), 0);
    if params.first != 0u {
        sum[i] = c;
    } else {
        sum[i] = sum[i] + c;
    }
}

// One triangle covering the target.
@vertex
fn vs_resolve(@builtin(vertex_index) v: u32) -> @builtin(position) vec4<f32> {
    let uv = vec2<f32>(f32((v << 1u) & 2u), f32(v & 2u));
    return vec4<f32>(uv * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_resolve(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let xy = vec2<u32>(p.xy);
    return total[xy.y * params.width + xy.x];
}
