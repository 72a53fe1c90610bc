//! The base mesh beside a point cache (same stem): `OUT.obj` with every fragment's three
//! corners unwelded in the cache's point order (vertex `3i + j` is corner `j` of
//! fragment `i`) at frame 0, `vt`/`vn` per corner where the source has them and `usemtl`
//! per run of fragments; `OUT.mtl` with the source's materials (`Kd`, `d`, `map_Kd`);
//! and each base colour texture copied beside them as `OUT_<k>.png|jpg`, its encoded
//! bytes as read (docs/decisions.md, "Point caches").

use std::io::Write;
use std::path::{Path, PathBuf};

use exploder_sim::Fragments;
use exploder_sim::subdivide::Look;

use super::look::Materials;

/// Estimated bytes of a `v`/`vn` line, a `vt` line and an `f` line: shortest
/// round-trip floats are rarely longer; only `--max-size` uses them.
const V_LINE: u64 = 48;
const VT_LINE: u64 = 32;
const F_LINE: u64 = 64;

/// The name given to fragments without a material when others have one (OBJ has no
/// way back to "no material" after a `usemtl`).
const NO_MATERIAL: &str = "exploder_default";

/// What the base mesh holds and where it goes.
pub struct BaseMesh<'a> {
    /// `OUT.obj`.
    pub obj: PathBuf,
    /// `OUT.mtl`.
    pub mtl: PathBuf,
    /// One file per distinct base colour texture, in [`Materials::images`] order.
    pub textures: Vec<PathBuf>,
    materials: Materials,
    /// MTL-safe unique names, in `materials.materials` order.
    names: Vec<String>,
    uv: Option<&'a [[f32; 2]]>,
    normal: Option<&'a [[f32; 3]]>,
    fragments: usize,
    /// The cache's file name, for the OBJ's comment.
    cache_name: String,
}

impl<'a> BaseMesh<'a> {
    /// The base mesh of the cache at `cache` for `fragments` fragments of `look`.
    pub fn plan(cache: &Path, look: Option<&'a Look>, fragments: usize) -> BaseMesh<'a> {
        let full = |v: Option<&'a Vec<[f32; 2]>>| v.filter(|v| v.len() == 3 * fragments);
        let uv = look.and_then(|l| full(l.uv.as_ref())).map(Vec::as_slice);
        let normal = look
            .and_then(|l| l.normal.as_ref())
            .filter(|v| v.len() == 3 * fragments)
            .map(Vec::as_slice);
        let materials = look.map_or_else(Materials::default, |l| {
            Materials::of(l, fragments, uv.is_some())
        });
        let textures = texture_paths(cache, &materials);
        let mut names: Vec<String> = Vec::new();
        for (k, m) in materials.materials.iter().enumerate() {
            let mut name: String = m
                .name
                .chars()
                .map(|c| if c.is_whitespace() { '_' } else { c })
                .collect();
            if name.is_empty() || name == NO_MATERIAL || names.contains(&name) {
                name = format!("{name}_{k}");
            }
            names.push(name);
        }
        BaseMesh {
            obj: cache.with_extension("obj"),
            mtl: cache.with_extension("mtl"),
            textures,
            materials,
            names,
            uv,
            normal,
            fragments,
            cache_name: file_name(cache),
        }
    }

    /// Every file, the OBJ first.
    pub fn paths(&self) -> impl Iterator<Item = &Path> {
        [self.obj.as_path(), self.mtl.as_path()]
            .into_iter()
            .chain(self.textures.iter().map(PathBuf::as_path))
    }

    /// About how many bytes the files take (for `--max-size`).
    pub fn estimated_len(&self) -> u64 {
        let per_corner = V_LINE
            + if self.uv.is_some() { VT_LINE } else { 0 }
            + if self.normal.is_some() { V_LINE } else { 0 };
        let images: u64 = self.materials.image_lens().iter().sum();
        self.fragments as u64 * (3 * per_corner + F_LINE) + images + 4096
    }

    /// The encoded bytes of texture `k`.
    pub fn texture(&self, k: usize) -> &[u8] {
        &self.materials.images[k].encoded
    }

    /// Writes the MTL: one `newmtl` per source material, plus [`NO_MATERIAL`] when
    /// some fragments have none.
    pub fn write_mtl(&self, w: &mut impl Write) -> std::io::Result<()> {
        writeln!(
            w,
            "# exploder export: materials of {}",
            file_name(&self.obj)
        )?;
        for (m, name) in self.materials.materials.iter().zip(&self.names) {
            let [r, g, b, a] = m.base_color_factor;
            writeln!(w, "\nnewmtl {name}\nKd {r} {g} {b}\nd {a}")?;
            if let Some(k) = m.image {
                writeln!(w, "map_Kd {}", file_name(&self.textures[k]))?;
            }
        }
        if self.needs_default() {
            writeln!(w, "\nnewmtl {NO_MATERIAL}\nKd 0.8 0.8 0.8\nd 1")?;
        }
        Ok(())
    }

    fn needs_default(&self) -> bool {
        !self.materials.materials.is_empty()
            && self.materials.of_fragment.iter().any(Option::is_none)
    }

    /// Writes the OBJ of `frags` (frame 0): the cache's points as `v`, then the look.
    pub fn write_obj(&self, w: &mut impl Write, frags: &Fragments) -> std::io::Result<()> {
        let n = self.fragments.min(frags.len());
        writeln!(
            w,
            "# exploder export: base mesh of {}, {n} fragments at frame 0",
            self.cache_name
        )?;
        writeln!(
            w,
            "# vertex 3i+j is corner j of fragment i, the point cache's order: import \
             without merging or splitting (docs/decisions.md)"
        )?;
        writeln!(w, "mtllib {}\no explosion", file_name(&self.mtl))?;
        for i in 0..n {
            for v in frags.vertices(i) {
                writeln!(w, "v {} {} {}", v.x, v.y, v.z)?;
            }
        }
        if let Some(uv) = self.uv {
            // The look keeps glTF's convention (v down); OBJ's v points up.
            for [u, v] in &uv[..3 * n] {
                writeln!(w, "vt {u} {}", 1.0 - v)?;
            }
        }
        if let Some(normal) = self.normal {
            for [x, y, z] in &normal[..3 * n] {
                writeln!(w, "vn {x} {y} {z}")?;
            }
        }
        writeln!(w, "s {}", if self.normal.is_some() { "1" } else { "off" })?;
        let mut current: Option<Option<usize>> = None;
        for i in 0..n {
            let m = self.materials.of_fragment.get(i).copied().flatten();
            if !self.materials.materials.is_empty() && current != Some(m) {
                let name = m.map_or(NO_MATERIAL, |k| self.names[k].as_str());
                writeln!(w, "usemtl {name}")?;
                current = Some(m);
            }
            let c = [3 * i + 1, 3 * i + 2, 3 * i + 3];
            match (self.uv.is_some(), self.normal.is_some()) {
                (false, false) => writeln!(w, "f {} {} {}", c[0], c[1], c[2])?,
                (true, false) => writeln!(w, "f {0}/{0} {1}/{1} {2}/{2}", c[0], c[1], c[2])?,
                (false, true) => writeln!(w, "f {0}//{0} {1}//{1} {2}//{2}", c[0], c[1], c[2])?,
                (true, true) => {
                    writeln!(w, "f {0}/{0}/{0} {1}/{1}/{1} {2}/{2}/{2}", c[0], c[1], c[2])?
                }
            }
        }
        Ok(())
    }
}

/// Where each of `materials`' textures is copied beside `out`: `<stem>_<k>.png|jpg`.
pub fn texture_paths(out: &Path, materials: &Materials) -> Vec<PathBuf> {
    let stem = out
        .file_stem()
        .map_or("cache".into(), |s| s.to_string_lossy().into_owned());
    materials
        .images
        .iter()
        .enumerate()
        .map(|(k, t)| {
            let ext = if t.mime == "image/jpeg" { "jpg" } else { "png" };
            out.with_file_name(format!("{stem}_{k}.{ext}"))
        })
        .collect()
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned())
}
