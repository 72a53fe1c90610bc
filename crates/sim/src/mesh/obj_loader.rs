//! Wavefront OBJ loading through `tobj`.
//!
//! `tobj` 4 is lenient in ways that would let a broken file through or crash on it: it
//! loses line numbers, turns `f 1 2` (and `l` polylines) into zero-area triangles, silently
//! skips unparsable vertex colours and unknown statements, and can overflow (a panic in debug
//! builds) on far out-of-range relative texture-coordinate indices. So the file is first
//! checked here, line by line, and `tobj` is then fed a clean copy that holds only positions
//! (`v x y z`, with any `w` already applied), texture coordinates and normals (all first),
//! faces as absolute indices (every face in one form: a corner without `vt` or `vn` in a
//! file that has them refers to an added `vt 0 1` or `vn 0 0 0`), the `o`/`g` statements
//! that split the file into models, `usemtl`, and `mtllib` by number (the `.mtl` files are
//! read here, see `obj_mtl`). `tobj` triangulates (quads and polygons as fans from the
//! first vertex, keeping the winding) and splits models; every model is used.

use std::fmt::Write as _;
use std::path::Path;

use glam::{Vec2, Vec3};

use super::Mesh;
use super::files::{FileRef, LoadOptions};
use super::obj_mtl;
use super::surface::SurfaceBuilder;
use crate::error::{Result, SimError};

/// Statements of the OBJ format that carry nothing a triangle mesh needs; they are skipped.
const IGNORED_STATEMENTS: &[&str] = &[
    "s",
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

/// Statements that name other files (material and texture libraries). They must stay
/// inside the model's folder; `mtllib` files are read for models on disk.
const FILE_STATEMENTS: &[&str] = &["mtllib", "maplib"];

/// Loads every model of the OBJ text `bytes` of the file `path` into one mesh, reading its
/// `.mtl` files (and their textures) when it is `on_disk`. Returns the mesh and how many
/// models (split by `o`/`g` statements) contributed triangles.
pub(super) fn parse(
    bytes: &[u8],
    path: &Path,
    options: &LoadOptions,
    on_disk: bool,
) -> Result<super::Parsed> {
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
    let mut mtllibs = Vec::new();
    for (lineno, keyword, name) in files {
        let what = format!("line {lineno}: {keyword}");
        let file = FileRef::resolve(path, what, name, name, options)?;
        if keyword == "mtllib" {
            mtllibs.push((lineno, file));
        }
    }
    let mut surface = SurfaceBuilder::default();
    let mut libraries: Vec<obj_mtl::Library> = Vec::new();
    if on_disk {
        for (lineno, file) in &mtllibs {
            let lib = obj_mtl::read_library(path, *lineno, file, options, &mut surface.warnings)?;
            libraries.push(Ok(lib));
        }
    }

    let tobj_options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ignore_points: true,
        ignore_lines: true,
    };
    // `mtllib k` in the clean copy is the k-th `mtllib` name of the file.
    let (models, found) = tobj::load_obj_buf(&mut clean.as_bytes(), &tobj_options, |lib| {
        let k = lib.to_str().and_then(|k| k.parse::<usize>().ok());
        k.and_then(|k| libraries.get(k).cloned())
            .unwrap_or_else(|| Ok(Default::default()))
    })
    .map_err(|e| SimError::mesh(path, format!("OBJ parse error: {e}")))?;
    let found = found.map_err(|e| SimError::mesh(path, format!("MTL error: {e}")))?;
    for m in obj_mtl::materials(path, &mtllibs, &found, options, &mut surface.warnings)? {
        surface.add_material(m);
    }

    let mut mesh = Mesh::default();
    let mut objects = 0;
    let has = (total.vt > 0, total.vn > 0);
    for model in &models {
        if add_model(&mut mesh, &mut surface, model, has, found.len())
            .map_err(|reason| SimError::mesh(path, format!("OBJ parse error: {reason}")))?
        {
            objects += 1;
        }
    }
    let (surface, warnings) = surface.finish();
    mesh.surface = surface;
    Ok(super::Parsed {
        mesh,
        objects,
        warnings,
    })
}

/// Adds the triangles of one `tobj` model (and, for files with `vt` / `vn` as `has` says,
/// their texture coordinates and normals, and their material); false when it has none.
fn add_model(
    mesh: &mut Mesh,
    surface: &mut SurfaceBuilder,
    model: &tobj::Model,
    (has_uv, has_normal): (bool, bool),
    materials: usize,
) -> std::result::Result<bool, String> {
    let m = &model.mesh;
    let name = &model.name;
    if m.indices.len() < 3 {
        return Ok(false);
    }
    if !m.positions.len().is_multiple_of(3) || !m.indices.len().is_multiple_of(3) {
        return Err(format!("object '{name}' is not a triangle list"));
    }
    let offset = u32::try_from(mesh.positions.len()).map_err(|_| "more than 2^32 vertices")?;
    let local = m.positions.len() / 3;
    mesh.positions.extend(
        m.positions
            .chunks_exact(3)
            .map(|c| Vec3::new(c[0], c[1], c[2])),
    );
    // OBJ `v` points up from the image's bottom; the surface keeps glTF's convention.
    let uv_at = |k: usize| {
        let i = *m.texcoord_indices.get(k)? as usize;
        let c = m.texcoords.get(2 * i..2 * i + 2)?;
        Some(Vec2::new(c[0], 1.0 - c[1]))
    };
    let normal_at = |k: usize| {
        let i = *m.normal_indices.get(k)? as usize;
        let c = m.normals.get(3 * i..3 * i + 3)?;
        Some(Vec3::new(c[0], c[1], c[2]).normalize_or_zero())
    };
    let material = m.material_id.filter(|&i| i < materials).map(|i| i as u32);
    for (t, corners) in m.indices.chunks_exact(3).enumerate() {
        let mut tri = [0u32; 3];
        for (out, &i) in tri.iter_mut().zip(corners) {
            if i as usize >= local {
                return Err(format!(
                    "object '{name}' refers to vertex {} of {local}",
                    i as u64 + 1
                ));
            }
            *out = offset + i;
        }
        mesh.triangles.push(tri);
        let k = [3 * t, 3 * t + 1, 3 * t + 2];
        let uv = has_uv.then(|| k.map(|k| uv_at(k).unwrap_or_default()));
        let normal = has_normal.then(|| k.map(|k| normal_at(k).unwrap_or_default()));
        surface.push(uv, normal, material);
    }
    Ok(true)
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
    let mut files: Vec<NamedFile<'_>> = Vec::new();
    let mut seen = Counts::default();
    // All positions, texture coordinates and normals go first: `tobj` keeps one list of
    // each for the whole file, and faces are rewritten with absolute indices, so this
    // keeps forward references working.
    let mut positions = String::with_capacity(text.len() / 2);
    let mut attributes = String::new();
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
                let [x, y, z] = parse_attribute(&args, name, want).map_err(at)?;
                let _ = match keyword {
                    "vt" => writeln!(attributes, "vt {x} {y}"),
                    _ => writeln!(attributes, "vn {x} {y} {z}"),
                };
            }
            "f" => write_face(&mut out, &args, seen, total).map_err(at)?,
            "o" | "g" => {
                out.push_str(line.trim_start());
                out.push('\n');
            }
            "usemtl" => {
                if let Some(name) = line.trim().split_once(char::is_whitespace) {
                    let _ = writeln!(out, "usemtl {}", name.1.trim());
                }
            }
            k if FILE_STATEMENTS.contains(&k) => {
                for name in &args {
                    if k == "mtllib" {
                        let number = files.iter().filter(|f| f.1 == "mtllib").count();
                        let _ = writeln!(out, "mtllib {number}");
                    }
                    files.push((lineno, k, *name));
                }
            }
            k if IGNORED_STATEMENTS.contains(&k) => {}
            other => {
                return Err(at(format!(
                    "unknown statement {other:?} (is this an OBJ file?)"
                )));
            }
        }
    }
    if total.vt > 0 {
        attributes.push_str("vt 0 1\n");
    }
    if total.vn > 0 {
        attributes.push_str("vn 0 0 0\n");
    }
    positions.push_str(&attributes);
    positions.push_str(&out);
    Ok((positions, files))
}

/// Parses the arguments of a `vt` or `vn` statement (`name`, at least `want` numbers):
/// up to 3 numbers, the missing ones and any that is not finite 0.
fn parse_attribute(
    args: &[&str],
    name: &str,
    want: usize,
) -> std::result::Result<[f32; 3], String> {
    if args.len() < want {
        return Err(format!(
            "{name} needs at least {want} number(s), found {}",
            args.len()
        ));
    }
    let mut nums = [0.0f32; 3];
    for (k, a) in args.iter().enumerate() {
        let x = a
            .parse::<f32>()
            .map_err(|_| format!("{name} has {a:?}, which is not a number"))?;
        if let Some(slot) = nums.get_mut(k) {
            *slot = if x.is_finite() { x } else { 0.0 };
        }
    }
    Ok(nums)
}

/// Writes an `f` statement with absolute indices to `out`; `seen` counts the elements
/// before it, `total` those of the whole file.
fn write_face(
    out: &mut String,
    args: &[&str],
    seen: Counts,
    total: Counts,
) -> std::result::Result<(), String> {
    if args.len() < 3 {
        return Err(format!(
            "face has {} vertex index(es); a face needs at least 3",
            args.len()
        ));
    }
    out.push('f');
    for word in args {
        let [v, vt, vn] = parse_face_vertex(word, seen, total)?;
        let _ = write!(out, " {}", v.unwrap_or_default());
        // A corner without them refers to the stand-ins added after the lists.
        match (total.vt > 0, total.vn > 0) {
            (false, false) => Ok(()),
            (true, false) => write!(out, "/{}", vt.unwrap_or(total.vt + 1)),
            (false, true) => write!(out, "//{}", vn.unwrap_or(total.vn + 1)),
            (true, true) => write!(
                out,
                "/{}/{}",
                vt.unwrap_or(total.vt + 1),
                vn.unwrap_or(total.vn + 1)
            ),
        }
        .ok();
    }
    out.push('\n');
    Ok(())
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
/// returns the absolute, 1-based position, texture coordinate and normal indices.
fn parse_face_vertex(
    word: &str,
    seen: Counts,
    total: Counts,
) -> std::result::Result<[Option<usize>; 3], String> {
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
    let mut found = [None; 3];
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
        found[k] = Some(absolute as usize);
    }
    Ok(found)
}
