//! [`Lanes`] as one AVX register, for x86-64 CPUs with AVX2: every operation is one
//! 256-bit instruction, where the compiler splits part of the portable [`super::F8`]
//! code into 128-bit halves.
//!
//! The same IEEE operation per lane as `F8` (a masked lane becomes `+0.0` exactly as
//! `F8::keep_where_in` makes it), so both give the same bits; the tests compare the
//! dispatched path with the portable one and the scalar reference.
//!
//! Soundness: [`Avx8`] is private to this module and only named by [`run`], which
//! needs AVX2 to be called. So an `Avx8` operation only ever runs on a CPU with AVX2,
//! which is what its `unsafe` intrinsic calls require. The operations are
//! `#[inline(always)]`, so they are compiled inside `run` with its target features.
#![allow(
    unsafe_code,
    reason = "AVX intrinsics behind the proof that AVX2 exists"
)]

use std::arch::x86_64::{
    __m256, _CMP_GT_OQ, _CMP_LE_OQ, _CMP_LT_OQ, _mm256_add_ps, _mm256_and_ps, _mm256_blendv_ps,
    _mm256_cmp_ps, _mm256_div_ps, _mm256_max_ps, _mm256_min_ps, _mm256_movemask_ps, _mm256_mul_ps,
    _mm256_set1_ps, _mm256_sqrt_ps, _mm256_sub_ps,
};
use std::ops::{Add, AddAssign, Div, Mul, Sub};

use super::LANES;
use super::{LaneKernel, Lanes, Real};

/// Eight `f32` lanes in one AVX register. Exists only inside [`run`].
#[derive(Clone, Copy)]
struct Avx8(__m256);

/// Runs `kernel` with [`Avx8`] lanes, compiled with AVX2 enabled.
#[target_feature(enable = "avx2")]
pub(super) fn run<K: LaneKernel>(kernel: K) -> K::Output {
    kernel.run::<Avx8>()
}

macro_rules! binary {
    ($trait:ident, $method:ident, $intrinsic:ident) => {
        impl $trait for Avx8 {
            type Output = Avx8;
            #[inline(always)]
            fn $method(self, o: Avx8) -> Avx8 {
                // SAFETY: an `Avx8` exists only on a CPU with AVX2 (module docs).
                Avx8(unsafe { $intrinsic(self.0, o.0) })
            }
        }
    };
}

binary!(Add, add, _mm256_add_ps);
binary!(Sub, sub, _mm256_sub_ps);
binary!(Mul, mul, _mm256_mul_ps);
binary!(Div, div, _mm256_div_ps);

impl AddAssign for Avx8 {
    #[inline(always)]
    fn add_assign(&mut self, o: Avx8) {
        *self = *self + o;
    }
}

impl Real for Avx8 {
    #[inline(always)]
    fn splat(v: f32) -> Avx8 {
        // SAFETY: an `Avx8` is only made on a CPU with AVX2 (module docs).
        Avx8(unsafe { _mm256_set1_ps(v) })
    }

    #[inline(always)]
    fn sqrt(self) -> Avx8 {
        // SAFETY: an `Avx8` exists only on a CPU with AVX2 (module docs).
        Avx8(unsafe { _mm256_sqrt_ps(self.0) })
    }

    #[inline(always)]
    fn min(self, o: Avx8) -> Avx8 {
        // SAFETY: an `Avx8` exists only on a CPU with AVX2 (module docs). `minps`
        // returns its second operand unless the first is strictly less: `Real::min`.
        Avx8(unsafe { _mm256_min_ps(self.0, o.0) })
    }

    #[inline(always)]
    fn max(self, o: Avx8) -> Avx8 {
        // SAFETY: as `min`; `maxps` returns its second operand unless the first is
        // strictly greater: `Real::max`.
        Avx8(unsafe { _mm256_max_ps(self.0, o.0) })
    }

    #[inline(always)]
    fn any_above(self, v: f32) -> bool {
        // SAFETY: an `Avx8` exists only on a CPU with AVX2 (module docs).
        unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(self.0, _mm256_set1_ps(v))) != 0 }
    }

    #[inline(always)]
    fn select_above(self, v: f32, then: Avx8, otherwise: Avx8) -> Avx8 {
        // SAFETY: an `Avx8` exists only on a CPU with AVX2 (module docs). `blendv` takes
        // `then` where the mask lane's sign bit is set: where `self > v` (ordered).
        Avx8(unsafe {
            let mask = _mm256_cmp_ps::<_CMP_GT_OQ>(self.0, _mm256_set1_ps(v));
            _mm256_blendv_ps(otherwise.0, then.0, mask)
        })
    }
}

impl Lanes for Avx8 {
    #[inline(always)]
    fn from_row(row: [f32; LANES]) -> Avx8 {
        Avx8(bytemuck::cast(row))
    }

    #[inline(always)]
    fn to_row(self) -> [f32; LANES] {
        bytemuck::cast(self.0)
    }

    #[inline(always)]
    fn keep_where_in(self, d: Avx8, lo: f32, hi: f32) -> Avx8 {
        // SAFETY: an `Avx8` exists only on a CPU with AVX2 (module docs).
        Avx8(unsafe {
            let keep = _mm256_and_ps(
                _mm256_cmp_ps::<_CMP_GT_OQ>(d.0, _mm256_set1_ps(lo)),
                _mm256_cmp_ps::<_CMP_LE_OQ>(d.0, _mm256_set1_ps(hi)),
            );
            _mm256_and_ps(self.0, keep)
        })
    }

    #[inline(always)]
    fn below_mask(self, v: f32) -> u8 {
        // SAFETY: an `Avx8` exists only on a CPU with AVX2 (module docs).
        let m =
            unsafe { _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(self.0, _mm256_set1_ps(v))) };
        m as u8
    }
}
