//! One glTF export from a built scene to its bytes: the rest geometry (prisms with a
//! thickness), the colliders' tracks, the [`Layout`] and the document, all fixed before
//! anything is simulated so that the size is known (and refused when too large) up
//! front; then [`GltfPlan::bin`] takes each sampled frame's poses.

use std::ops::Range;

use exploder_sim::Scene;
use exploder_sim::scene::BuiltScene;

use crate::bin::Bin;
use crate::colliders::{self, ColliderTrack};
use crate::document::{self, Geometry};
use crate::layout::{Layout, Shape, glb_len};
use crate::prism;

/// The largest export written unless `--max-size` allows more, in MiB: the whole
/// buffer is held in memory, a GLB cannot exceed 4 GiB (32-bit lengths), and
/// three.js reads a file into one `ArrayBuffer`.
pub const DEFAULT_MAX_SIZE_MIB: u64 = 2048;

/// An export larger than its limit, in the command line's words.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error(
    "the export would be {} MiB ({fragments} fragments × {frames} frames), more than \
     --max-size {limit_mib} MiB; pass --max-size {} (or more), or export fewer frames \
     (--frames, --fps, --start-frame/--end-frame)",
    bytes.div_ceil(1 << 20), bytes.div_ceil(1 << 20)
)]
pub struct TooLarge {
    /// Bytes the export would have.
    pub bytes: u64,
    /// The limit in MiB.
    pub limit_mib: u64,
    /// Fragments.
    pub fragments: u64,
    /// Frames.
    pub frames: u64,
}

/// Why a glTF export cannot be planned.
#[derive(Debug, thiserror::Error)]
pub enum GltfError {
    /// The export would be larger than the limit.
    #[error(transparent)]
    TooLarge(#[from] TooLarge),
    /// The glTF JSON could not be serialised.
    #[error("cannot serialise the glTF document: {0}")]
    Json(String),
}

/// What to export of a run: the frames and how.
#[derive(Debug, Clone, PartialEq)]
pub struct GltfOptions {
    /// Keys per second (frame `k` at time `k / fps`).
    pub fps: f32,
    /// The frames of the run to export.
    pub range: Range<u64>,
    /// Each fragment a prism this thick (`None`: the scene's `[render] thickness`).
    pub thickness: Option<f32>,
    /// The buffer's URI in a `.gltf` (`None`: one `.glb`, the buffer its binary chunk).
    pub bin_uri: Option<String>,
    /// The largest export allowed, in MiB.
    pub max_size_mib: u64,
}

/// A planned export: the document is final, the buffer waits for the frames.
#[derive(Debug, Clone)]
pub struct GltfPlan {
    /// The rest geometry (prisms when [`GltfPlan::thickness`] > 0).
    pub geometry: Geometry,
    /// One track per collider.
    pub tracks: Vec<ColliderTrack>,
    /// The key times, seconds: `k / fps` for each frame `k` of the range.
    pub times: Vec<f32>,
    /// The frames exported.
    pub range: Range<u64>,
    /// The sizes that fix the layout.
    pub shape: Shape,
    /// The prism thickness (0: flat triangles).
    pub thickness: f32,
    /// The document as JSON.
    pub json: Vec<u8>,
    /// Bytes of the export: the `.glb`, or the `.gltf` and `.bin` together.
    pub bytes: u64,
    layout: Layout,
}

impl GltfPlan {
    /// Plans the export of `built` (built from `scene`) as `options` say.
    pub fn new(
        scene: &Scene,
        built: &BuiltScene,
        options: &GltfOptions,
    ) -> Result<GltfPlan, GltfError> {
        let frags = &built.simulation.fragments;
        let range = options.range.clone();
        let thickness = options
            .thickness
            .unwrap_or_else(|| scene.render.as_ref().map_or(0.0, |r| r.thickness));
        let mut geometry = Geometry::of(frags, built.look.as_deref());
        if thickness > 0.0 {
            geometry = prism::thicken(geometry, thickness);
        }
        let shape = Shape {
            fragments: frags.len() as u64,
            frames: range.end - range.start,
            rotation: frags.rotates(),
            corners: geometry.kinds(),
            triangles: geometry.triangles as u64,
        };
        let times: Vec<f32> = range.clone().map(|k| k as f32 / options.fps).collect();
        let tracks = colliders::tracks(built.simulation.colliders(), &times, |i| {
            scene.collider_color(i)
        });
        let too_large = |bytes: u64| TooLarge {
            bytes,
            limit_mib: options.max_size_mib,
            fragments: shape.fragments,
            frames: shape.frames,
        };
        let counts = colliders::triangle_counts(&tracks);
        let layout = Layout::new(shape, &counts, &geometry.materials.image_lens())
            .ok_or_else(|| too_large(u64::MAX))?;
        let binary = options.bin_uri.is_none();
        let root = document::build(&geometry, &tracks, &layout, &times, options.bin_uri.clone());
        let json = root.to_vec().map_err(|e| GltfError::Json(e.to_string()))?;
        let bytes = match binary {
            false => json.len() as u64 + layout.len,
            true => glb_len(json.len() as u64, layout.len),
        };
        if bytes > options.max_size_mib.saturating_mul(1 << 20) {
            return Err(too_large(bytes).into());
        }
        Ok(GltfPlan {
            geometry,
            tracks,
            times,
            range,
            shape,
            thickness,
            json,
            bytes,
            layout,
        })
    }

    /// The buffer with its times and geometry written, ready for
    /// [`Bin::record`] of each frame (key `k − range.start` for frame `k`).
    pub fn bin(&self) -> Bin {
        Bin::new(
            self.layout.clone(),
            &self.geometry,
            &self.tracks,
            &self.times,
        )
    }
}

/// The GLB of `json` and its buffer `bin` (`to_writer` or `to_vec` it).
pub fn glb<'a>(json: &'a [u8], bin: &'a [u8]) -> gltf::binary::Glb<'a> {
    gltf::binary::Glb {
        header: gltf::binary::Header {
            magic: *b"glTF",
            version: 2,
            length: glb_len(json.len() as u64, bin.len() as u64) as u32,
        },
        json: json.into(),
        bin: Some(bin.into()),
    }
}

/// `name` (a `.bin`'s file name) as a `.gltf` names its buffer: percent-encoded
/// except for RFC 3986's unreserved characters.
pub fn bin_uri(name: &str) -> String {
    let mut uri = String::new();
    for b in name.bytes() {
        match b {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => {
                uri.push(b as char)
            }
            _ => uri.push_str(&format!("%{b:02X}")),
        }
    }
    uri
}
