//! The entry points of the fuzz targets in `fuzz/`, as library functions so that the
//! corpora also run as plain tests on the stable toolchain (`tests/fuzz_corpus.rs`).
//!
//! Each takes arbitrary bytes and must return, never panic, hang or allocate without
//! bound: `Ok` with a count when the input is accepted, the typed error otherwise.

use std::path::Path;

use crate::error::Result;
use crate::mesh::{LoadOptions, load_gltf_bytes, load_obj_bytes};
use crate::scene::Scene;
use crate::subdivide::{SubdivisionPlan, subdivide};

/// Separates a glTF input from the one external file it may bring along: every file the
/// glTF names reads as the bytes after the marker (or is missing without one).
pub const FILE_MARKER: &[u8] = b"\n--exploder-fuzz-file--\n";

/// The most fragments a fuzz input may make subdivision produce, so that memory stays
/// bounded whatever the input claims.
pub const MAX_FUZZ_FRAGMENTS: u64 = 1 << 16;

/// OBJ text; returns the triangles kept.
pub fn obj(bytes: &[u8]) -> Result<usize> {
    load_obj_bytes(bytes, &LoadOptions::default()).map(|(_, r)| r.triangles)
}

/// A `.gltf` or `.glb`, optionally followed by [`FILE_MARKER`] and the bytes of the file
/// its buffers name; returns the triangles kept.
pub fn gltf(bytes: &[u8]) -> Result<usize> {
    let (model, file) = split_file(bytes);
    let files = |_: &Path| file.map(<[u8]>::to_vec);
    load_gltf_bytes(model, &LoadOptions::default(), &files).map(|(_, r)| r.triangles)
}

/// A scene file, parsed and validated; returns the number of bombs.
pub fn scene(bytes: &[u8]) -> Result<usize> {
    let text = String::from_utf8_lossy(bytes);
    Scene::from_toml_str(&text, Path::new(crate::mesh::IN_MEMORY)).map(|s| s.bombs.len())
}

/// Subdivision of whatever loads: the first byte picks the format (even: OBJ, odd: glTF)
/// and the level `n` (1 to 4), the rest is the mesh; triangles are capped so that the
/// fragments stay under [`MAX_FUZZ_FRAGMENTS`]. Returns the fragments made.
pub fn subdivision(bytes: &[u8]) -> Result<usize> {
    let Some((&head, rest)) = bytes.split_first() else {
        return Ok(0);
    };
    let n = u32::from(head >> 1) % 4 + 1;
    let options = LoadOptions {
        max_triangles: MAX_FUZZ_FRAGMENTS / u64::from(n * n),
        ..LoadOptions::default()
    };
    let (mut mesh, _) = if head & 1 == 0 {
        load_obj_bytes(rest, &options)?
    } else {
        let (model, file) = split_file(rest);
        load_gltf_bytes(model, &options, &|_: &Path| file.map(<[u8]>::to_vec))?
    };
    mesh.normalize();
    let fragments = subdivide(&mesh, &SubdivisionPlan::uniform(mesh.triangles.len(), n));
    Ok(fragments.len())
}

/// The model and, after [`FILE_MARKER`], the external file.
fn split_file(bytes: &[u8]) -> (&[u8], Option<&[u8]>) {
    match bytes
        .windows(FILE_MARKER.len())
        .position(|w| w == FILE_MARKER)
    {
        Some(at) => (&bytes[..at], Some(&bytes[at + FILE_MARKER.len()..])),
        None => (bytes, None),
    }
}
