// Test kernel of crates/gpu/tests/contact.rs, appended to the linked `ground_contact`
// kernel (which holds `contact_impulse` of shaders/shared/contact.wesl and what it
// needs): one contact per invocation, read from and written to `probe_io`, CASE_FLOATS
// f32 per case. In: r0, r1, r2, x, u, q, ℓ, s, J⁻¹ (xx, yy, zz), (xy, xz, yz), the
// contact point r, the normal n, the depth, e, μ, v_b, τ, ω_cap. Out (from 41): x, u,
// ℓ, the cap count.

const CASE_FLOATS: u32 = 52u;

@group(0) @binding(12) var<storage, read_write> probe_io: array<f32>;

fn probe3(i: u32) -> vec3<f32> {
    return vec3<f32>(probe_io[i], probe_io[i + 1u], probe_io[i + 2u]);
}

fn probe_put3(i: u32, v: vec3<f32>) {
    probe_io[i] = v.x;
    probe_io[i + 1u] = v.y;
    probe_io[i + 2u] = v.z;
}

@compute @workgroup_size(1)
fn contact_probe(@builtin(workgroup_id) wid: vec3<u32>) {
    let at = wid.x * CASE_FLOATS;
    let x = probe3(at + 9u);
    let u = probe3(at + 12u);
    let q = vec4<f32>(probe3(at + 15u), probe_io[at + 18u]);
    let f = Lane(probe3(at), probe3(at + 3u), probe3(at + 6u), x, u);
    let b = body_of(f, BodyConsts(probe_io[at + 22u], probe3(at + 23u), probe3(at + 26u)));
    let y = Rigid(x, u, q, probe3(at + 19u), 0.0);
    let s = Surface(probe_io[at + 36u], probe_io[at + 37u], probe_io[at + 38u], probe_io[at + 39u], probe_io[at + 40u]);
    let out = contact_impulse(b, place(b, y), y, probe3(at + 29u), probe3(at + 32u), probe_io[at + 35u], s);
    probe_put3(at + 41u, out.x);
    probe_put3(at + 44u, out.u);
    probe_put3(at + 47u, out.l);
    probe_io[at + 50u] = out.capped;
}
