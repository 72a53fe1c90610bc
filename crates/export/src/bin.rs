//! The binary buffer itself, filled in place: the key times, the rest geometry and the
//! colliders' meshes and keys at once (and the embedded images), then each sampled frame's poses into every
//! fragment's tracks.

use exploder_sim::Fragments;
use rayon::prelude::*;

use super::colliders::ColliderTrack;
use super::document::Geometry;
use super::layout::Layout;

/// The buffer of an export, `layout.len` bytes, little-endian f32.
pub struct Bin {
    /// The bytes, laid out as [`Bin::layout`].
    pub bytes: Vec<u8>,
    /// Where each region is.
    pub layout: Layout,
}

/// Writes `values` as little-endian f32 from `at`.
pub(super) fn put(bytes: &mut [u8], at: usize, values: &[f32]) {
    for (j, v) in values.iter().enumerate() {
        bytes[at + 4 * j..at + 4 * j + 4].copy_from_slice(&v.to_le_bytes());
    }
}

/// `q·(1/|q|)` as (x, y, z, w), `|q|²` summed as `(x² + z²) + (y² + w²)`: the order of
/// glam's SSE2 `Quat::length`, written out so that wasm (glam's scalar path, another
/// order) gives the native file's bytes.
fn unit(q: glam::Quat) -> [f32; 4] {
    let [x, y, z, w] = q.to_array();
    let inv = 1.0 / ((x * x + z * z) + (y * y + w * w)).sqrt();
    [x * inv, y * inv, z * inv, w * inv]
}

impl Bin {
    /// The buffer with its times and geometry written and every pose zero.
    /// `layout.len` must fit in memory (the size limit is checked before).
    pub fn new(
        layout: Layout,
        geometry: &Geometry,
        colliders: &[ColliderTrack],
        times: &[f32],
    ) -> Bin {
        let mut bytes = vec![0u8; layout.len as usize];
        put(&mut bytes, layout.times.start as usize, times);
        // Fragment `i`'s `n` floats of a per-corner region.
        let corners = |start: u64, i: usize, n: usize| start as usize + 4 * n * i;
        for (i, c) in geometry.corners.iter().enumerate() {
            let at = corners(layout.positions.start, i, 9);
            put(&mut bytes, at, &c.map(|v| v.to_array()).concat());
        }
        if let (Some(r), Some(normals)) = (&layout.normals, &geometry.attributes.normals) {
            for (i, c) in normals.iter().enumerate() {
                put(
                    &mut bytes,
                    corners(r.start, i, 9),
                    &c.map(|v| v.to_array()).concat(),
                );
            }
        }
        if let (Some(r), Some(uvs)) = (&layout.texcoords, &geometry.attributes.texcoords) {
            for (i, c) in uvs.iter().enumerate() {
                put(
                    &mut bytes,
                    corners(r.start, i, 6),
                    &c.map(|v| v.to_array()).concat(),
                );
            }
        }
        super::colliders::write(&mut bytes, &layout, colliders);
        for (r, t) in layout.images.iter().zip(&geometry.materials.images) {
            bytes[r.start as usize..r.end as usize].copy_from_slice(&t.encoded);
        }
        Bin { bytes, layout }
    }

    /// Records the poses of `frags` as key `k`: the centroid `c_i = m_i + x_i` and,
    /// with rotation, `q̂_i = q_i·(1/|q_i|)` as (x, y, z, w).
    pub fn record(&mut self, k: u64, frags: &Fragments) {
        let l = &self.layout;
        let (k, n) = (k as usize, l.shape.fragments as usize);
        let rest = &mut self.bytes[l.translations.start as usize..];
        let (translations, rotations) =
            rest.split_at_mut((l.translations.end - l.translations.start) as usize);
        translations
            .par_chunks_mut(l.translation_track() as usize)
            .take(n)
            .enumerate()
            .for_each(|(i, track)| put(track, 12 * k, &frags.centroid(i).to_array()));
        if l.rotations.is_some() {
            rotations
                .par_chunks_mut(l.rotation_track() as usize)
                .take(n)
                .enumerate()
                .for_each(|(i, track)| put(track, 16 * k, &unit(frags.orientation(i))));
        }
    }
}

// On x86-64 glam's `Quat::length` is its SSE2 one.
#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
    use glam::Quat;

    use super::unit;

    /// `unit` is bit for bit what the exporter wrote before it spelled the order out.
    #[test]
    fn unit_is_glams_sse2_normalisation_bit_for_bit() {
        let mut seed = 0x2545_f491_u32;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 17;
            seed ^= seed << 5;
            seed as f32 / u32::MAX as f32 * 2.0 - 1.0
        };
        for _ in 0..10_000 {
            let q = Quat::from_xyzw(next(), next(), next(), next());
            let glam = (q * (1.0 / q.length())).to_array();
            assert_eq!(unit(q).map(f32::to_bits), glam.map(f32::to_bits), "{q}");
        }
    }
}
