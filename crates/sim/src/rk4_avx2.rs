//! The RK4 block loop written with AVX intrinsics, for x86-64 CPUs that have AVX2.
//!
//! The same `f32` operations in the same order as [`crate::rk4_step`]'s portable
//! `F8` path (and so as the scalar reference): IEEE `+ − × ÷ √` give the same bits, and
//! a masked lane becomes `+0.0` exactly as `keep_where_in` makes it. It exists because
//! the compiler splits part of the portable 8-lane code into 128-bit halves; here every
//! operation is one 256-bit instruction. `block_step_equals_scalar_reference_bitwise`
//! checks it on any machine with AVX2.

use std::arch::x86_64::{
    __m256, _CMP_GT_OQ, _CMP_LE_OQ, _mm256_add_ps, _mm256_and_ps, _mm256_cmp_ps, _mm256_div_ps,
    _mm256_mul_ps, _mm256_set1_ps, _mm256_setzero_ps, _mm256_sqrt_ps, _mm256_sub_ps,
};

use crate::accel::ActiveBomb;
use crate::fragments::{RestBlock, StateBlock};
use crate::rk4_step::StageBombs;

type V = [__m256; 3];

fn load(row: &[f32; 8]) -> __m256 {
    bytemuck::cast(*row)
}

#[target_feature(enable = "avx2")]
fn axpy(a: &V, b: &V, s: f32) -> V {
    let s = _mm256_set1_ps(s);
    [0, 1, 2].map(|c| _mm256_add_ps(a[c], _mm256_mul_ps(b[c], s)))
}

#[target_feature(enable = "avx2")]
fn accel(rest: &RestBlock, x: &V, bombs: &[ActiveBomb]) -> V {
    let zero = _mm256_setzero_ps();
    let mut acc = [zero; 3];
    for j in 0..3 {
        let q = [0, 1, 2].map(|c| _mm256_add_ps(load(&rest.r[3 * j + c]), x[c]));
        let mut per_vertex = [zero; 3];
        for bomb in bombs {
            let [ox, oy, oz] = bomb.origin;
            let [a, b, c] = bomb.abc;
            let dx = _mm256_sub_ps(q[0], _mm256_set1_ps(ox));
            let dy = _mm256_sub_ps(q[1], _mm256_set1_ps(oy));
            let dz = _mm256_sub_ps(q[2], _mm256_set1_ps(oz));
            let d2 = _mm256_add_ps(
                _mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                _mm256_mul_ps(dz, dz),
            );
            let d = _mm256_sqrt_ps(d2);
            let denom = _mm256_add_ps(
                _mm256_add_ps(
                    _mm256_mul_ps(_mm256_mul_ps(d, d), _mm256_set1_ps(a)),
                    _mm256_mul_ps(d, _mm256_set1_ps(b)),
                ),
                _mm256_set1_ps(c),
            );
            let w = _mm256_div_ps(_mm256_set1_ps(bomb.fade), _mm256_mul_ps(d, denom));
            let keep = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GT_OQ>(d, zero),
                _mm256_cmp_ps::<_CMP_LE_OQ>(d, _mm256_set1_ps(bomb.reach)),
            );
            let w = _mm256_and_ps(w, keep);
            per_vertex[0] = _mm256_add_ps(per_vertex[0], _mm256_mul_ps(dx, w));
            per_vertex[1] = _mm256_add_ps(per_vertex[1], _mm256_mul_ps(dy, w));
            per_vertex[2] = _mm256_add_ps(per_vertex[2], _mm256_mul_ps(dz, w));
        }
        for c in 0..3 {
            acc[c] = _mm256_add_ps(acc[c], per_vertex[c]);
        }
    }
    let third = _mm256_set1_ps(1.0 / 3.0);
    acc.map(|v| _mm256_mul_ps(v, third))
}

#[target_feature(enable = "avx2")]
fn combine(y: &V, k1: &V, k2: &V, k3: &V, k4: &V, h6: f32) -> [[f32; 8]; 3] {
    let two = _mm256_set1_ps(2.0);
    let h6 = _mm256_set1_ps(h6);
    [0, 1, 2].map(|c| {
        let sum = _mm256_add_ps(
            _mm256_add_ps(
                _mm256_add_ps(k1[c], _mm256_mul_ps(k2[c], two)),
                _mm256_mul_ps(k3[c], two),
            ),
            k4[c],
        );
        bytemuck::cast(_mm256_add_ps(y[c], _mm256_mul_ps(sum, h6)))
    })
}

/// One RK4 step of every block in `rest`/`state`.
#[target_feature(enable = "avx2")]
pub(crate) fn rk4_blocks(rest: &[RestBlock], state: &mut [StateBlock], b: &StageBombs, h: f32) {
    let hh = 0.5 * h;
    let h6 = h / 6.0;
    for (r, s) in rest.iter().zip(state.iter_mut()) {
        let x: V = s.x.map(|row| load(&row));
        let u: V = s.u.map(|row| load(&row));
        let k1x = u;
        let k1u = accel(r, &x, &b.t0);
        let k2x = axpy(&u, &k1u, hh);
        let k2u = accel(r, &axpy(&x, &k1x, hh), &b.t_half);
        let k3x = axpy(&u, &k2u, hh);
        let k3u = accel(r, &axpy(&x, &k2x, hh), &b.t_half);
        let k4x = axpy(&u, &k3u, h);
        let k4u = accel(r, &axpy(&x, &k3x, h), &b.t1);
        s.x = combine(&x, &k1x, &k2x, &k3x, &k4x, h6);
        s.u = combine(&u, &k1u, &k2u, &k3u, &k4u, h6);
    }
}
