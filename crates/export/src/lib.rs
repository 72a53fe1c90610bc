//! The glTF 2.0 export of an Exploder run as bytes, with no file system: what
//! `exploder export` writes and the web build's `exportGltf` returns, byte for byte.
//!
//! One node per fragment with its triangle (or prism) in its rest frame and LINEAR
//! translation (and, with docs/model.md §5.3 rotation, rotation) keys at every frame,
//! times in seconds; each collider a mesh node of its own with translation keys
//! ([`colliders`]). Frame `k` is the state `render` draws as `frame_k.png` (step
//! `steps_until(k / fps)`). [`GltfPlan`] fixes the document and its size before anything
//! is simulated; its [`bin::Bin`] takes the frames; [`glb`] joins the two.

pub mod bin;
pub mod colliders;
pub mod document;
pub mod frames;
pub mod layout;
pub mod look;
pub mod plan;
pub mod prism;

pub use frames::{DEFAULT_MAX_FRAMES, FrameRange, FramesError, Timing};
pub use plan::{DEFAULT_MAX_SIZE_MIB, GltfError, GltfOptions, GltfPlan, TooLarge, bin_uri, glb};
