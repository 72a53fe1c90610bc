//! Wavefront OBJ loading through `tobj`.
//!
//! `tobj` 4 is lenient in ways that would let a broken file through or crash on it: it
//! loses line numbers, turns `f 1 2` (and `l` polylines) into zero-area triangles, silently
//! skips unparsable vertex colours and unknown statements, and can overflow (a panic in debug
//! builds) on far out-of-range relative texture-coordinate indices. So the file is first
//! checked here, line by line, and `tobj` is then fed a clean copy that holds only positions
//! (`v x y z`, with any `w` already applied, all first), faces as absolute position indices, and the
//! `o`/`g` statements that split the file into models. `tobj` triangulates (quads and
//! polygons as fans from the first vertex, keeping the winding) and splits models; every model
//! is used.

use std::fmt::Write as _;
use std::path::Path;

use glam::Vec3;

use super::Mesh;
use super::files::{FileRef, LoadOptions};
use crate::error::{Result, SimError};

/// Statements of the OBJ format that carry nothing a triangle mesh needs; they are skipped.
const IGNORED_STATEMENTS: &[&str] = &[
    "s",
    "usemtl",
    "vp",
    "l",
    "p",
    "cstype",
    "deg",
    "bmat",
    "step",
    "curv",
    "curv2",
    "surf",
    "parm",
    "trim",
    "hole",
    "scrv",
    "sp",
    "end",
    "con",
    "mg",
    "lod",
    "ctech",
    "stech",
    "bevel",
    "c_interp",
    "d_interp",
    "shadow_obj",
    "trace_obj",
    "usemap",
    "call",
    "csh",
];

/// Statements that name other files (material and texture libraries). They are never
/// read, but must stay inside the model's folder all the same.
const FILE_STATEMENTS: &[&str] = &["mtllib", "maplib"];

/// Loads every model of the OBJ text `bytes` of the file `path` into one mesh. Returns the
/// mesh and how many models (split by `o`/`g` statements) contributed triangles.
pub(super) fn parse(bytes: &[u8], path: &Path, options: &LoadOptions) -> Result<(Mesh, usize)> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        SimError::mesh(
            path,
            format!(
                "not an OBJ text file: invalid UTF-8 at byte {}",
                e.valid_up_to()
            ),
        )
    })?;
    let (total, triangles) = count(text);
    if triangles > options.max_triangles {
        return Err(SimError::TriangleLimit {
            path: path.to_owned(),
            at_least: triangles,
            limit: options.max_triangles,
        });
    }
    let (clean, files) = sanitize(text, total).map_err(|reason| SimError::mesh(path, reason))?;
    for (lineno, keyword, name) in files {
        let what = format!("line {lineno}: {keyword}");
        FileRef::resolve(path, what, name, name, options)?;
    }

    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    let (models, _materials) = tobj::load_obj_buf(&mut clean.as_bytes(), &options, |_| {
        Ok((Vec::new(), Default::default()))
    })
    .map_err(|e| SimError::mesh(path, format!("OBJ parse error: {e}")))?;

    let mut mesh = Mesh::default();
    let mut objects = 0;
    for model in &models {
        let m = &model.mesh;
        if m.indices.len() < 3 {
            continue;
        }
        if m.positions.len() % 3 != 0 || m.indices.len() % 3 != 0 {
            return Err(SimError::mesh(
                path,
                format!(
                    "OBJ parse error: object '{}' is not a triangle list",
                    model.name
                ),
            ));
        }
        let offset = u32::try_from(mesh.positions.len())
            .map_err(|_| SimError::mesh(path, "more than 2^32 vertices"))?;
        let local = m.positions.len() / 3;
        mesh.positions.extend(
            m.positions
                .chunks_exact(3)
                .map(|c| Vec3::new(c[0], c[1], c[2])),
        );
        for t in m.indices.chunks_exact(3) {
            let mut tri = [0u32; 3];
            for (out, &i) in tri.iter_mut().zip(t) {
                if i as usize >= local {
                    return Err(SimError::mesh(
                        path,
                        format!(
                            "OBJ parse error: object '{}' refers to vertex {} of {local}",
                            model.name,
                            i as u64 + 1
                        ),
                    ));
                }
                *out = offset + i;
            }
            mesh.triangles.push(tri);
        }
        objects += 1;
    }
    Ok((mesh, objects))
}

/// Counts of the indexable elements of an OBJ file.
#[derive(Clone, Copy, Default)]
struct Counts {
    v: usize,
    vt: usize,
    vn: usize,
}

/// The indexable elements of the file, and the triangles its faces make (one per face
/// vertex past the second), counted before anything is built.
fn count(text: &str) -> (Counts, u64) {
    let mut total = Counts::default();
    let mut triangles = 0u64;
    for line in text.lines() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => total.v += 1,
            Some("vt") => total.vt += 1,
            Some("vn") => total.vn += 1,
            Some("f") => triangles += words.count().saturating_sub(2) as u64,
            _ => {}
        }
    }
    (total, triangles)
}

/// A file named by a statement: line number, keyword, file name.
type NamedFile<'t> = (usize, &'t str, &'t str);

/// Checks the whole file and returns the clean copy that `tobj` reads (see the module docs)
/// and the files it names, or what is wrong, starting with the line number. Positive
/// indices may refer forward, so `total` counts the whole file first.
fn sanitize(
    text: &str,
    total: Counts,
) -> std::result::Result<(String, Vec<NamedFile<'_>>), String> {
    let mut files = Vec::new();
    let mut seen = Counts::default();
    // All positions go first: `tobj` keeps one position list for the whole file, and faces
    // are rewritten with absolute indices, so this keeps forward references working.
    let mut positions = String::with_capacity(text.len() / 2);
    let mut out = String::with_capacity(text.len() / 2);
    for (n, line) in text.lines().enumerate() {
        let lineno = n + 1;
        let at = |msg: String| format!("line {lineno}: {msg}");
        let mut words = line.split_whitespace();
        let Some(keyword) = words.next() else {
            continue;
        };
        let args: Vec<&str> = words.collect();
        match keyword {
            k if k.starts_with('#') => {}
            "v" => {
                seen.v += 1;
                let p = parse_vertex(&args, seen.v).map_err(at)?;
                // `Display` of f32 is the shortest text that reads back exactly.
                let _ = writeln!(positions, "v {} {} {}", p.x, p.y, p.z);
            }
            "vt" | "vn" => {
                let (name, want) = if keyword == "vt" {
                    seen.vt += 1;
                    ("texture coordinate", 1)
                } else {
                    seen.vn += 1;
                    ("normal", 3)
                };
                if args.len() < want {
                    return Err(at(format!(
                        "{name} needs at least {want} number(s), found {}",
                        args.len()
                    )));
                }
                if let Some(bad) = args.iter().find(|a| a.parse::<f32>().is_err()) {
                    return Err(at(format!("{name} has {bad:?}, which is not a number")));
                }
            }
            "f" => {
                if args.len() < 3 {
                    return Err(at(format!(
                        "face has {} vertex index(es); a face needs at least 3",
                        args.len()
                    )));
                }
                out.push('f');
                for word in &args {
                    let v = parse_face_vertex(word, seen, total).map_err(at)?;
                    let _ = write!(out, " {v}");
                }
                out.push('\n');
            }
            "o" | "g" => {
                out.push_str(line.trim_start());
                out.push('\n');
            }
            k if FILE_STATEMENTS.contains(&k) => {
                files.extend(args.iter().map(|name| (lineno, k, *name)));
            }
            k if IGNORED_STATEMENTS.contains(&k) => {}
            other => {
                return Err(at(format!(
                    "unknown statement {other:?} (is this an OBJ file?)"
                )));
            }
        }
    }
    positions.push_str(&out);
    Ok((positions, files))
}

/// Parses the arguments of a `v` statement: `x y z`, optionally followed by a weight `w`
/// (the position is divided by it) or by an RGB colour (ignored).
fn parse_vertex(args: &[&str], number: usize) -> std::result::Result<Vec3, String> {
    let nums = args
        .iter()
        .map(|a| {
            a.parse::<f32>()
                .map_err(|_| format!("vertex {number} has {a:?}, which is not a number"))
        })
        .collect::<std::result::Result<Vec<f32>, String>>()?;
    let p = match nums.as_slice() {
        [x, y, z] | [x, y, z, _, _, _] => Vec3::new(*x, *y, *z),
        [x, y, z, w] => {
            if *w == 0.0 {
                return Err(format!("vertex {number} has weight w = 0"));
            }
            Vec3::new(*x, *y, *z) / *w
        }
        _ => {
            return Err(format!(
                "vertex {number} has {} numbers; expected x y z, optionally followed by w or by r g b",
                nums.len()
            ));
        }
    };
    if !nums.iter().all(|c| c.is_finite()) || !p.is_finite() {
        return Err(format!("vertex {number} has a non-finite position {p}"));
    }
    Ok(p)
}

/// Parses one `v`, `v/vt`, `v//vn` or `v/vt/vn` word of a face, checks all its indices and
/// returns the absolute, 1-based position index.
fn parse_face_vertex(
    word: &str,
    seen: Counts,
    total: Counts,
) -> std::result::Result<usize, String> {
    let parts: Vec<&str> = word.split('/').collect();
    if parts.len() > 3 {
        return Err(format!(
            "face vertex {word:?} has more than three '/'-separated parts"
        ));
    }
    let kinds = [
        ("vertex", "vertices", seen.v, total.v),
        (
            "texture coordinate",
            "texture coordinates",
            seen.vt,
            total.vt,
        ),
        ("normal", "normals", seen.vn, total.vn),
    ];
    let mut position = 0;
    for (k, (part, (one, many, so_far, all))) in parts.iter().zip(kinds).enumerate() {
        if part.is_empty() {
            if k == 0 {
                return Err(format!("face vertex {word:?} has no vertex index"));
            }
            continue;
        }
        let i: i64 = part
            .parse()
            .map_err(|_| format!("face vertex {word:?}: {part:?} is not an index"))?;
        let absolute = match i {
            0 => return Err(format!("face refers to {one} 0; OBJ indices start at 1")),
            i if i > 0 => i.unsigned_abs(),
            // Relative: -1 is the latest one defined so far.
            i => (so_far as u64 + 1)
                .checked_sub(i.unsigned_abs())
                .filter(|&a| a >= 1)
                .ok_or_else(|| {
                    format!("face refers to {one} {i} but only {so_far} {many} precede it")
                })?,
        };
        if absolute > all as u64 {
            return Err(format!(
                "face refers to {one} {absolute} but the file has {all} {many}"
            ));
        }
        if k == 0 {
            position = absolute as usize;
        }
    }
    Ok(position)
}
