//! Helpers shared by the integration tests.

use glam::Vec3;

/// A deterministic pseudo-random generator for the tests (no dependency).
pub struct Lcg(pub u64);

impl Lcg {
    /// A number in `[0, 1)`.
    pub fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 40) as f32) / (1u64 << 24) as f32
    }

    /// A vector in the cube of side `s` around the origin.
    pub fn v(&mut self, s: f32) -> Vec3 {
        Vec3::new(self.next() - 0.5, self.next() - 0.5, self.next() - 0.5) * s
    }
}
