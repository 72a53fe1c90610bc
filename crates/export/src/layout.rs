//! The binary buffer of an export, laid out before anything is simulated so that its
//! size is known (and refused when too large) up front: key times, then per fragment
//! its three rest-frame corners (and any per-corner attributes), then per fragment its
//! translations over all frames, then per fragment its rotations, then per collider
//! its corners and its translations over all frames, then the encoded texture images (each from a multiple of 4 bytes). Animation outputs are
//! fragment-major because a glTF sampler's output accessor must be tightly packed.

use std::ops::Range;

/// Bytes of one `f32`.
const F32: u64 = 4;

/// Which optional per-corner attributes the export carries (the materials seam: each
/// one adds a region to the buffer and an accessor per fragment).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CornerKinds {
    /// `NORMAL`: a unit vec3 per corner, in the fragment's rest frame.
    pub normals: bool,
    /// `TEXCOORD_0`: a vec2 per corner.
    pub texcoords: bool,
}

/// What is exported: sizes that fix the layout.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shape {
    /// Fragments (one node and one mesh each).
    pub fragments: u64,
    /// Frames sampled (key times).
    pub frames: u64,
    /// A rotation channel per fragment (docs/model.md §5.3 rotation on).
    pub rotation: bool,
    /// Per-corner attributes besides the position.
    pub corners: CornerKinds,
    /// Triangles per fragment: 1, or 8 for a prism (`render.thickness`).
    pub triangles: u64,
}

/// Byte ranges of each region of the buffer (all multiples of 4 bytes).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The shape laid out.
    pub shape: Shape,
    /// `frames` key times, f32 seconds.
    pub times: Range<u64>,
    /// Per fragment `triangles` × 3 corners × vec3.
    pub positions: Range<u64>,
    /// Per fragment `triangles` × 3 corners × vec3, when [`CornerKinds::normals`].
    pub normals: Option<Range<u64>>,
    /// Per fragment `triangles` × 3 corners × vec2, when [`CornerKinds::texcoords`].
    pub texcoords: Option<Range<u64>>,
    /// Per fragment `frames` × vec3.
    pub translations: Range<u64>,
    /// Per fragment `frames` × vec4 (x, y, z, w), with rotation.
    pub rotations: Option<Range<u64>>,
    /// Per collider, its regions.
    pub colliders: Vec<ColliderRegions>,
    /// The encoded bytes of each embedded image, as they were read.
    pub images: Vec<Range<u64>>,
    /// Total bytes.
    pub len: u64,
}

/// Where one collider's data is.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ColliderRegions {
    /// Its triangles' corners, 3 × vec3 each, in its frame.
    pub positions: Range<u64>,
    /// `frames` × vec3 centres.
    pub translations: Range<u64>,
}

impl Layout {
    /// Lays `shape`, colliders of `collider_triangles` triangles and images of
    /// `image_lens` bytes out; `None` when the size overflows 64 bits.
    pub fn new(shape: Shape, collider_triangles: &[u64], image_lens: &[u64]) -> Option<Layout> {
        let Shape {
            fragments,
            frames: f,
            triangles,
            ..
        } = shape;
        // Per-corner regions hold every triangle; the tracks one per fragment.
        let t = fragments.checked_mul(triangles.max(1))?;
        let n = fragments;
        let mut at = 0u64;
        let mut region = |bytes: Option<u64>| -> Option<Range<u64>> {
            let start = at;
            at = at.checked_add(bytes?)?;
            Some(start..at)
        };
        let times = region(f.checked_mul(F32))?;
        let positions = region(t.checked_mul(9 * F32))?;
        let normals = match shape.corners.normals {
            true => Some(region(t.checked_mul(9 * F32))?),
            false => None,
        };
        let texcoords = match shape.corners.texcoords {
            true => Some(region(t.checked_mul(6 * F32))?),
            false => None,
        };
        let translations = region(n.checked_mul(f)?.checked_mul(3 * F32))?;
        let rotations = match shape.rotation {
            true => Some(region(n.checked_mul(f)?.checked_mul(4 * F32))?),
            false => None,
        };
        let mut colliders = Vec::with_capacity(collider_triangles.len());
        for &t in collider_triangles {
            colliders.push(ColliderRegions {
                positions: region(t.checked_mul(9 * F32))?,
                translations: region(f.checked_mul(3 * F32))?,
            });
        }
        let mut images = Vec::with_capacity(image_lens.len());
        for &bytes in image_lens {
            at = at.checked_next_multiple_of(F32)?;
            let start = at;
            at = at.checked_add(bytes)?;
            images.push(start..at);
        }
        Some(Layout {
            shape,
            times,
            positions,
            normals,
            texcoords,
            translations,
            rotations,
            colliders,
            images,
            len: at,
        })
    }

    /// Bytes of fragment `i`'s translation track.
    pub fn translation_track(&self) -> u64 {
        self.shape.frames * 3 * F32
    }

    /// Bytes of fragment `i`'s rotation track.
    pub fn rotation_track(&self) -> u64 {
        self.shape.frames * 4 * F32
    }
}

/// Bytes of a GLB holding `json_len` bytes of JSON and `bin_len` of buffer: the
/// 12-byte header, two 8-byte chunk headers, each chunk padded to 4 bytes.
pub fn glb_len(json_len: u64, bin_len: u64) -> u64 {
    12 + 8 + json_len.next_multiple_of(4) + 8 + bin_len.next_multiple_of(4)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    #[test]
    fn regions_follow_each_other_and_add_up_to_28_bytes_per_key() {
        let shape = Shape {
            fragments: 10,
            frames: 7,
            rotation: true,
            corners: CornerKinds::default(),
            triangles: 1,
        };
        let l = Layout::new(shape, &[], &[]).unwrap();
        assert_eq!(l.times, 0..28);
        assert_eq!(l.positions, 28..28 + 360);
        assert_eq!(l.translations.start, l.positions.end);
        assert_eq!(l.rotations.clone().unwrap().start, l.translations.end);
        // Per fragment and frame: 12 bytes of translation + 16 of rotation.
        assert_eq!(l.len, 28 + 360 + 10 * 7 * 28);
        let paper = Layout::new(
            Shape {
                rotation: false,
                ..shape
            },
            &[],
            &[],
        )
        .unwrap();
        assert_eq!(paper.len, 28 + 360 + 10 * 7 * 12);
        let both = Layout::new(
            Shape {
                corners: CornerKinds {
                    normals: true,
                    texcoords: true,
                },
                ..shape
            },
            &[],
            &[],
        )
        .unwrap();
        assert_eq!(both.len, l.len + 360 + 240);
        assert_eq!(both.texcoords.unwrap().end, both.translations.start);
        let huge = Shape {
            fragments: u64::MAX / 2,
            ..shape
        };
        assert_eq!(Layout::new(huge, &[], &[]), None);
        // Images follow the keys, each from a multiple of 4 bytes, exactly their size.
        let img = Layout::new(shape, &[], &[5, 3]).unwrap();
        assert_eq!(img.images, [l.len..l.len + 5, l.len + 8..l.len + 11]);
        assert_eq!(img.len, l.len + 11);
        assert_eq!(Layout::new(shape, &[], &[u64::MAX]), None);
        // Colliders come after the fragments' keys: corners, then one key per frame.
        let c = Layout::new(shape, &[2, 1], &[5]).unwrap();
        let ends = [l.len, l.len + 72, l.len + 72 + 84, l.len + 72 + 84 + 36];
        assert_eq!(c.colliders[0].positions, ends[0]..ends[1]);
        assert_eq!(c.colliders[0].translations, ends[1]..ends[2]);
        assert_eq!(c.colliders[1].positions, ends[2]..ends[3]);
        assert_eq!(c.colliders[1].translations, ends[3]..ends[3] + 84);
        assert_eq!(c.images.len(), 1);
        assert_eq!(c.images[0], ends[3] + 84..ends[3] + 89);
        assert_eq!(glb_len(5, 6), 12 + 8 + 8 + 8 + 8);
        // Prisms: 8 triangles of corners per fragment, the tracks unchanged.
        let prism = Layout::new(
            Shape {
                triangles: 8,
                ..shape
            },
            &[],
            &[],
        )
        .unwrap();
        assert_eq!(prism.positions, 28..28 + 8 * 360);
        assert_eq!(prism.len, l.len + 7 * 360);
    }
}
