//! The lane vocabulary of the CPU's hot loops: [`Lanes`], eight `f32` lanes with the
//! IEEE operations the physics needs, and [`LaneVec3`], a vector of three lane rows.
//!
//! A SIMD body is written once, generic over `L: Lanes`, as a [`LaneKernel`], and run
//! by [`run_dispatched`]: on x86-64 CPUs with AVX2 with one 256-bit instruction per
//! operation (the private `avx2` module), elsewhere with the portable [`F8`], whose
//! operations are fixed loops over 8 lanes that the compiler vectorises. Every
//! implementation computes in each lane exactly the IEEE operation the scalar code
//! would, so every path gives the same bits as the scalar reference.
#![expect(
    clippy::needless_range_loop,
    reason = "indexed lane loops are what the vectoriser reads best, like GPU shader code"
)]

use std::ops::{Add, AddAssign, Div, Mul, Sub};

#[cfg(target_arch = "x86_64")]
mod avx2;

/// Fragments per block. 8 × f32 fills one AVX register and two NEON/SSE registers.
pub const LANES: usize = 8;

/// A number the physics is written over once: `f32` for the scalar references and
/// every [`Lanes`] for the SIMD bodies, so a formula written generic over `Real` is the
/// same IEEE operations in the same order on both (docs/model.md §5.3's rigid math).
pub trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + AddAssign
{
    /// `v` (in every lane).
    fn splat(v: f32) -> Self;
    /// IEEE square root (lane-wise).
    fn sqrt(self) -> Self;
    /// `if self < o { self } else { o }` (lane-wise): `o` when either is NaN, as x86's
    /// `minps` computes it, so every path gives the same bits.
    fn min(self, o: Self) -> Self;
    /// `if self > o { self } else { o }` (lane-wise), as x86's `maxps`.
    fn max(self, o: Self) -> Self;
    /// Whether some lane is `> v` (false for NaN): lets a body skip work no lane needs.
    fn any_above(self, v: f32) -> bool;
    /// `then` where `self > v`, else `otherwise` (lane-wise; `otherwise` for NaN).
    fn select_above(self, v: f32, then: Self, otherwise: Self) -> Self;
}

impl Real for f32 {
    #[inline(always)]
    fn splat(v: f32) -> f32 {
        v
    }

    #[inline(always)]
    fn sqrt(self) -> f32 {
        f32::sqrt(self)
    }

    #[inline(always)]
    fn min(self, o: f32) -> f32 {
        if self < o { self } else { o }
    }

    #[inline(always)]
    fn max(self, o: f32) -> f32 {
        if self > o { self } else { o }
    }

    #[inline(always)]
    fn any_above(self, v: f32) -> bool {
        self > v
    }

    #[inline(always)]
    fn select_above(self, v: f32, then: f32, otherwise: f32) -> f32 {
        if self > v { then } else { otherwise }
    }
}

/// Eight `f32` lanes with element-wise IEEE `+ − × ÷ √` ([`Real`]) and a blend.
/// Implementations must compute exactly the scalar operation in each lane (no FMA
/// contraction, no approximate reciprocals), so that every SIMD path equals the scalar
/// reference.
pub trait Lanes: Real {
    /// The lanes of one row of a block.
    fn from_row(row: [f32; LANES]) -> Self;
    /// The lanes as one row of a block.
    fn to_row(self) -> [f32; LANES];
    /// `self` where `lo < d ≤ hi` (lane-wise on `d`; false for NaN), else `+0.0`: a
    /// blend, not a branch.
    fn keep_where_in(self, d: Self, lo: f32, hi: f32) -> Self;
    /// Bit `i` set where lane `i` is `< v` (false for NaN): which lanes need a scalar
    /// look (the ground contact's test `q.y < y_g`).
    fn below_mask(self, v: f32) -> u8;
}

/// A body over lanes, written once and run with the widest lanes the CPU has
/// ([`run_dispatched`]) or with the portable ones ([`run_portable`]).
pub trait LaneKernel {
    /// What the body returns.
    type Output;
    /// The body. Implementations should be `#[inline(always)]`, so that it is compiled
    /// inside the dispatching function with that function's target features.
    fn run<L: Lanes>(self) -> Self::Output;
}

/// Runs `kernel` with AVX2 lanes where the CPU has AVX2, else with the portable [`F8`].
#[inline]
pub fn run_dispatched<K: LaneKernel>(kernel: K) -> K::Output {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx2") {
        #[allow(unsafe_code)]
        // SAFETY: the CPU supports AVX2, checked on the line above.
        return unsafe { avx2::run(kernel) };
    }
    run_portable(kernel)
}

/// Runs `kernel` with the portable [`F8`] lanes, compiled for several SIMD widths and
/// picked at run time. Only the instruction selection differs between them: IEEE
/// `+ − × ÷ √` give the same bits on every version (Rust does not contract to FMA).
/// Public so that tests can check that the portable path equals the dispatched one.
#[multiversion::multiversion(targets("x86_64+avx2+fma", "x86_64+avx", "aarch64+neon"))]
pub fn run_portable<K: LaneKernel>(kernel: K) -> K::Output {
    kernel.run::<F8>()
}

/// Eight lanes of `f32`, the portable [`Lanes`].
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

impl Real for F8 {
    #[inline(always)]
    fn splat(v: f32) -> F8 {
        F8([v; LANES])
    }

    #[inline(always)]
    fn sqrt(self) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = self.0[i].sqrt();
        }
        F8(r)
    }

    #[inline(always)]
    fn min(self, o: F8) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = if self.0[i] < o.0[i] {
                self.0[i]
            } else {
                o.0[i]
            };
        }
        F8(r)
    }

    #[inline(always)]
    fn max(self, o: F8) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = if self.0[i] > o.0[i] {
                self.0[i]
            } else {
                o.0[i]
            };
        }
        F8(r)
    }

    #[inline(always)]
    fn any_above(self, v: f32) -> bool {
        let mut any = false;
        for i in 0..LANES {
            any |= self.0[i] > v;
        }
        any
    }

    #[inline(always)]
    fn select_above(self, v: f32, then: F8, otherwise: F8) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            r[i] = if self.0[i] > v {
                then.0[i]
            } else {
                otherwise.0[i]
            };
        }
        F8(r)
    }
}

impl Lanes for F8 {
    #[inline(always)]
    fn from_row(row: [f32; LANES]) -> F8 {
        F8(row)
    }

    #[inline(always)]
    fn to_row(self) -> [f32; LANES] {
        self.0
    }

    #[inline(always)]
    fn keep_where_in(self, d: F8, lo: f32, hi: f32) -> F8 {
        let mut r = [0.0; LANES];
        for i in 0..LANES {
            let keep = (d.0[i] > lo) & (d.0[i] <= hi);
            r[i] = if keep { self.0[i] } else { 0.0 };
        }
        F8(r)
    }

    #[inline(always)]
    fn below_mask(self, v: f32) -> u8 {
        let mut m = 0u8;
        for i in 0..LANES {
            m |= u8::from(self.0[i] < v) << i;
        }
        m
    }
}

/// A 3-vector of lanes: the x, y and z rows of [`LANES`] vectors.
///
/// Its operations, like everything a SIMD body calls, are `#[inline(always)]` and use
/// no closures: a closure is compiled as a function of its own unless the optimiser
/// chooses to inline it, and outside the dispatching function it would lack the target
/// features.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LaneVec3<L>(pub [L; 3]);

impl<L: Real> LaneVec3<L> {
    /// All lanes zero.
    #[inline(always)]
    pub fn zero() -> Self {
        Self([L::splat(0.0); 3])
    }

    /// `(x, y, z)` in every lane.
    #[inline(always)]
    pub fn splat(v: [f32; 3]) -> Self {
        Self([L::splat(v[0]), L::splat(v[1]), L::splat(v[2])])
    }

    /// Every component times `s`.
    #[inline(always)]
    pub fn scale(self, s: L) -> Self {
        let [x, y, z] = self.0;
        Self([x * s, y * s, z * s])
    }

    /// `self · o = (x·x' + y·y') + z·z'`.
    #[inline(always)]
    pub fn dot(self, o: Self) -> L {
        let [a, b] = [self.0, o.0];
        a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
    }

    /// `self × o = (y·z' − z·y', z·x' − x·z', x·y' − y·x')`.
    #[inline(always)]
    pub fn cross(self, o: Self) -> Self {
        let [a, b] = [self.0, o.0];
        Self([
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ])
    }
}

impl<L: Lanes> LaneVec3<L> {
    /// The lanes of three rows of a block (x, y, z).
    #[inline(always)]
    pub fn from_rows(rows: &[[f32; LANES]; 3]) -> Self {
        Self([
            L::from_row(rows[0]),
            L::from_row(rows[1]),
            L::from_row(rows[2]),
        ])
    }

    /// The lanes as three rows of a block.
    #[inline(always)]
    pub fn to_rows(self) -> [[f32; LANES]; 3] {
        let [x, y, z] = self.0;
        [x.to_row(), y.to_row(), z.to_row()]
    }
}

impl<L: Real> Add for LaneVec3<L> {
    type Output = Self;
    #[inline(always)]
    fn add(self, o: Self) -> Self {
        let [a, b] = [self.0, o.0];
        Self([a[0] + b[0], a[1] + b[1], a[2] + b[2]])
    }
}

impl<L: Real> Sub for LaneVec3<L> {
    type Output = Self;
    #[inline(always)]
    fn sub(self, o: Self) -> Self {
        let [a, b] = [self.0, o.0];
        Self([a[0] - b[0], a[1] - b[1], a[2] - b[2]])
    }
}

impl<L: Real> Mul<f32> for LaneVec3<L> {
    type Output = Self;
    #[inline(always)]
    fn mul(self, s: f32) -> Self {
        let s = L::splat(s);
        let [x, y, z] = self.0;
        Self([x * s, y * s, z * s])
    }
}
