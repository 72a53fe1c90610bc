//! `--dump-obj`: fragments as OBJ, three `v` lines and one `f` line per fragment, in
//! fragment order, so anyone can check positions.

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use exploder_sim::Fragments;

/// Writes the current fragment triangles to `path` (through a temporary file, renamed
/// at the end, so a failed run leaves no partial file).
pub fn write_obj(path: &Path, frags: &Fragments, comment: &str) -> anyhow::Result<()> {
    let tmp = exploder_render::output::temp_path_for(path);
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        writeln!(w, "# {comment}")?;
        writeln!(w, "# {} fragments", frags.len())?;
        for i in 0..frags.len() {
            for v in frags.vertices(i) {
                writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
            }
        }
        for i in 0..frags.len() {
            writeln!(w, "f {} {} {}", 3 * i + 1, 3 * i + 2, 3 * i + 3)?;
        }
        w.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write()
        .inspect_err(|_| {
            // Best effort: the write error is what the user needs to see.
            let _ = std::fs::remove_file(&tmp);
        })
        .with_context(|| format!("{}: could not write OBJ", path.display()))
}
