// Software-adapter variant (WESL feature `four_lanes`, chosen by `KernelVariant` in
// crates/gpu/src/variant.rs): `rk4_window` takes four lanes of a block (a "quad") per
// thread and reads each block row as one vec4, since on CPU drivers every load is a
// loop over the SIMD lanes whatever its width. See docs/performance.md.

import package::shared::fragments::{Lane, REST_QUADS, STATE_QUADS, rest_quads, state_quads};

// Rows 0–8 rest (r0.xyz, r1.xyz, r2.xyz), 9–14 state (x.xyz, u.xyz) of quad `q`:
// lanes 4·(q % 2) … +3 of block q / 2.
struct Quad {
    rows: array<vec4<f32>, 15>,
}

fn load_quad(q: u32) -> Quad {
    let b = q / 2u;
    let half = q % 2u;
    var out: Quad;
    for (var r = 0u; r < 9u; r++) {
        out.rows[r] = rest_quads[b * REST_QUADS + r * 2u + half];
    }
    for (var r = 0u; r < 6u; r++) {
        out.rows[9u + r] = state_quads[b * STATE_QUADS + r * 2u + half];
    }
    return out;
}

// Lane `j` (0–3) of a quad.
fn quad_lane(qd: Quad, j: u32) -> Lane {
    return Lane(
        vec3<f32>(qd.rows[0][j], qd.rows[1][j], qd.rows[2][j]),
        vec3<f32>(qd.rows[3][j], qd.rows[4][j], qd.rows[5][j]),
        vec3<f32>(qd.rows[6][j], qd.rows[7][j], qd.rows[8][j]),
        vec3<f32>(qd.rows[9][j], qd.rows[10][j], qd.rows[11][j]),
        vec3<f32>(qd.rows[12][j], qd.rows[13][j], qd.rows[14][j]),
    );
}

// Writes the state of quad `q`: `rows` as `Quad`'s rows 9–14.
fn store_quad(q: u32, rows: array<vec4<f32>, 6>) {
    let at = (q / 2u) * STATE_QUADS + q % 2u;
    for (var r = 0u; r < 6u; r++) {
        state_quads[at + r * 2u] = rows[r];
    }
}
