//! `--dump-obj`: fragments as OBJ, three `v` lines and one `f` line per fragment, in
//! fragment order, so anyone can check positions; each collider's centre at the dumped
//! time is a comment line (it is not a fragment, and OBJ readers skip comments).

use std::io::Write;
use std::path::Path;

use anyhow::Context;
use exploder_sim::Fragments;
use exploder_sim::collider_contact::ColliderState;

/// The comment lines of `colliders` at time `t`: `collider i centre x y z`, or
/// `collider i not yet (starts at t₀ s)` before it appears.
pub fn collider_comments(colliders: &[ColliderState], t: f32) -> Vec<String> {
    colliders
        .iter()
        .enumerate()
        .map(|(i, c)| match c.collider.centre(t) {
            Some(p) => format!("collider {i} centre {} {} {}", p.x, p.y, p.z),
            None => format!("collider {i} not yet (starts at {} s)", c.collider.start),
        })
        .collect()
}

/// Writes the current fragment triangles to `path` (through a temporary file, renamed
/// at the end, so a failed run leaves no partial file), after the comment lines
/// `comment`, the fragment count and `notes`.
pub fn write_obj(
    path: &Path,
    frags: &Fragments,
    comment: &str,
    notes: &[String],
) -> anyhow::Result<()> {
    let tmp = exploder_render::output::temp_path_for(path);
    let write = || -> std::io::Result<()> {
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp)?);
        writeln!(w, "# {comment}")?;
        writeln!(w, "# {} fragments", frags.len())?;
        for note in notes {
            writeln!(w, "# {note}")?;
        }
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
