//! The byte layouts of the point caches, as Blender's Mesh Cache modifier reads them
//! (`source/blender/modifiers/intern/MOD_meshcache_pc2.cc` and `MOD_meshcache_mdd.cc`
//! in blender/blender; docs/decisions.md, "Point caches"):
//!
//! - **PC2**, little-endian: `"POINTCACHE2\0"`, int32 version 1, int32 points, f32
//!   start frame, f32 sampling 1, int32 samples (32 bytes), then per sample f32 xyz per
//!   point. The reader checks the magic, points == the mesh's vertices and samples > 0.
//! - **MDD**, big-endian: int32 frames, int32 points, frames × f32 times in seconds,
//!   then per frame f32 xyz per point; exactly one block per time (the reader seeks
//!   `frames × 4` past the header, then `index × points × 12`).
//!
//! Point `3i + j` is corner `j` of fragment `i`, world space, as `--dump-obj` writes it.

use exploder_sim::Fragments;
use rayon::prelude::*;

use super::format::CacheKind;

/// Bytes of one point (three f32).
pub const POINT_BYTES: u64 = 12;

/// The header of a cache of `points` points and the frames `range` at `fps`; `None`
/// when a count does not fit the formats' int32.
pub fn header(
    kind: CacheKind,
    points: u64,
    range: std::ops::Range<u64>,
    fps: f32,
) -> Option<Vec<u8>> {
    let points = i32::try_from(points).ok()?;
    let frames = i32::try_from(range.end - range.start).ok()?;
    Some(match kind {
        CacheKind::Pc2 => {
            let mut h = Vec::with_capacity(32);
            h.extend_from_slice(b"POINTCACHE2\0");
            h.extend_from_slice(&1i32.to_le_bytes());
            h.extend_from_slice(&points.to_le_bytes());
            h.extend_from_slice(&(range.start as f32).to_le_bytes());
            h.extend_from_slice(&1.0f32.to_le_bytes());
            h.extend_from_slice(&frames.to_le_bytes());
            h
        }
        CacheKind::Mdd => {
            let mut h = Vec::with_capacity(8 + 4 * frames as usize);
            h.extend_from_slice(&frames.to_be_bytes());
            h.extend_from_slice(&points.to_be_bytes());
            for k in range {
                // The glTF export's key times: frame k at k / fps.
                h.extend_from_slice(&(k as f32 / fps).to_be_bytes());
            }
            h
        }
    })
}

/// Bytes of the header for `frames` frames.
pub fn header_len(kind: CacheKind, frames: u64) -> u64 {
    match kind {
        CacheKind::Pc2 => 32,
        CacheKind::Mdd => 8 + 4 * frames,
    }
}

/// Encodes every fragment's current corners into `out` (resized to one frame's block):
/// 36 bytes per fragment, in the cache's byte order.
pub fn encode_frame(kind: CacheKind, frags: &Fragments, out: &mut Vec<u8>) {
    out.resize(frags.len() * 3 * POINT_BYTES as usize, 0);
    let put: fn(f32) -> [u8; 4] = match kind {
        CacheKind::Pc2 => f32::to_le_bytes,
        CacheKind::Mdd => f32::to_be_bytes,
    };
    out.par_chunks_mut(3 * POINT_BYTES as usize)
        .enumerate()
        .for_each(|(i, block)| {
            let values = frags.vertices(i).map(|v| v.to_array());
            for (slot, value) in block.chunks_exact_mut(4).zip(values.iter().flatten()) {
                slot.copy_from_slice(&put(*value));
            }
        });
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn headers_have_the_readers_fields_in_their_byte_order() {
        let pc2 = header(CacheKind::Pc2, 9, 30..40, 60.0).unwrap();
        assert_eq!(pc2.len() as u64, header_len(CacheKind::Pc2, 10));
        assert_eq!(&pc2[..12], b"POINTCACHE2\0");
        assert_eq!(pc2[12..16], 1i32.to_le_bytes());
        assert_eq!(pc2[16..20], 9i32.to_le_bytes());
        assert_eq!(pc2[20..24], 30.0f32.to_le_bytes());
        assert_eq!(pc2[24..28], 1.0f32.to_le_bytes());
        assert_eq!(pc2[28..32], 10i32.to_le_bytes());
        let mdd = header(CacheKind::Mdd, 9, 3..5, 2.0).unwrap();
        assert_eq!(mdd.len() as u64, header_len(CacheKind::Mdd, 2));
        assert_eq!(mdd[..8], [0, 0, 0, 2, 0, 0, 0, 9]);
        assert_eq!(mdd[8..12], 1.5f32.to_be_bytes());
        assert_eq!(mdd[12..16], 2.0f32.to_be_bytes());
        assert_eq!(header(CacheKind::Pc2, 1 << 31, 0..1, 1.0), None);
    }
}
