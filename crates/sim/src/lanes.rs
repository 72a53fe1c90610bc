//! `F8`: eight `f32` lanes with element-wise operations, the vocabulary of the CPU's
//! hot loops. Every operation is a fixed loop over 8 lanes that the compiler turns into
//! one SIMD instruction (one AVX register, two SSE/NEON registers), so the physics
//! code reads like scalar code while running 8 fragments at once. Each lane computes
//! exactly the IEEE operation the scalar code would, so results are bit-identical.
#![expect(
    clippy::needless_range_loop,
    reason = "indexed lane loops are what the vectoriser reads best, like GPU shader code"
)]

use std::ops::{Add, AddAssign, Div, Mul, Sub};

use crate::fragments::LANES;

/// Eight lanes of `f32`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[repr(C, align(32))]
pub struct F8(pub [f32; LANES]);

macro_rules! lanewise {
    ($trait:ident, $method:ident, $op:tt) => {
        impl $trait for F8 {
            type Output = F8;
            #[inline(always)]
            fn $method(self, o: F8) -> F8 {
                let mut r = [0.0; LANES];
                for i in 0..LANES {
                    r[i] = self.0[i] $op o.0[i];
                }
                F8(r)
            }
        }
        impl $trait<f32> for F8 {
            type Output = F8;
            #[inline(always)]
            fn $method(self, o: f32) -> F8 {
                let mut r = [0.0; LANES];
                for i in 0..LANES {
                    r[i] = self.0[i] $op o;
                }
                F8(r)
            }
        }
    };
}

lanewise!(Add, add, +);
lanewise!(Sub, sub, -);
lanewise!(Mul, mul, *);
lanewise!(Div, div, /);

impl AddAssign for F8 {
    #[inline(always)]
    fn add_assign(&mut self, o: F8) {
        *self = *self + o;
    }
}

impl F8 {
    /// All lanes `v`.
    #[inline(always)]
    pub fn splat(v: f32) -> F8 {
        F8([v; LANES])
    }

    /// Lane-wise square root.
    #[inline(always)]
    pub fn sqrt(self) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = self.0[i].sqrt();
        }
        F8(r)
    }

    /// `scalar / self`, lane-wise.
    #[inline(always)]
    pub fn recip_scaled(self, scalar: f32) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = scalar / self.0[i];
        }
        F8(r)
    }

    /// `self` where `lo < d ≤ hi` (lane-wise on `d`), else 0: a blend, not a branch.
    #[inline(always)]
    pub fn keep_where_in(self, d: F8, lo: f32, hi: f32) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            let keep = (d.0[i] > lo) & (d.0[i] <= hi);
            r[i] = if keep { self.0[i] } else { 0.0 };
        }
        F8(r)
    }
}

/// A vector of 8 lanes: x, y and z rows.
pub type V8 = [F8; 3];

/// `a + b·s` for each row.
#[inline(always)]
pub fn axpy(a: &V8, b: &V8, s: f32) -> V8 {
    [a[0] + b[0] * s, a[1] + b[1] * s, a[2] + b[2] * s]
}
