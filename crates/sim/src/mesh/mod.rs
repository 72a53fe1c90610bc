//! Triangle meshes: loading (OBJ, glTF/GLB), validation and normalisation (docs/model.md §1).

pub(crate) mod files;
mod gltf_loader;
mod gltf_look;
pub mod memory;
mod obj_loader;
mod obj_mtl;
pub mod surface;

use std::path::{Path, PathBuf};

use glam::Vec3;

use crate::error::{Result, SimError};

pub use surface::{Material, NO_MATERIAL, Surface, Texture};

pub use files::{
    DEFAULT_MAX_FILE_BYTES, FileRef, LoadOptions, lexically_inside, read_capped, read_model,
    read_ref,
};
pub use memory::MemoryFiles;

/// The name in errors of a mesh loaded from memory.
pub const IN_MEMORY: &str = "<memory>";

/// The mesh formats, chosen by file extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Wavefront `.obj`.
    Obj,
    /// glTF 2.0, `.gltf` or `.glb`.
    Gltf,
}

impl Format {
    /// The format of `path` by its extension, or the error that names the file.
    pub fn of(path: &Path) -> Result<Format> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        match ext.as_str() {
            "obj" => Ok(Format::Obj),
            "gltf" | "glb" => Ok(Format::Gltf),
            _ => Err(SimError::mesh(
                path,
                format!("unsupported mesh format {ext:?}: expected .obj, .gltf or .glb"),
            )),
        }
    }
}

/// Loads OBJ text from memory (named [`IN_MEMORY`] in errors), as [`Mesh::load`] does.
/// `mtllib` names are checked by the folder rule of `options` and never read (no
/// materials).
pub fn load_obj_bytes(bytes: &[u8], options: &LoadOptions) -> Result<(Mesh, LoadReport)> {
    let path = Path::new(IN_MEMORY);
    obj_loader::parse(bytes, path, options, false)?.validated(path)
}

/// Loads a `.gltf` or `.glb` from memory (named [`IN_MEMORY`] in errors), as
/// [`Mesh::load`] does; external buffers come from `files`, which gets each path after the
/// folder rule of `options` (relative and without `..` when inside) and returns its bytes,
/// or `None` for a missing file.
pub fn load_gltf_bytes(
    bytes: &[u8],
    options: &LoadOptions,
    files: &dyn Fn(&Path) -> Option<Vec<u8>>,
) -> Result<(Mesh, LoadReport)> {
    let path = Path::new(IN_MEMORY);
    let mut read = |file: &FileRef| {
        files(&file.path).ok_or_else(|| SimError::Io {
            path: PathBuf::from(&file.path),
            source: std::io::ErrorKind::NotFound.into(),
        })
    };
    gltf_loader::parse(bytes, path, options, &mut read)?.validated(path)
}

/// An indexed triangle mesh in world space.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<Vec3>,
    /// Triangles as indices into `positions`, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
    /// Texture coordinates, normals and materials per triangle, when the source has them.
    pub surface: Surface,
}

/// What loading a mesh found.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadReport {
    /// Triangles kept (after triangulation and after dropping degenerate ones).
    pub triangles: usize,
    /// Zero-area triangles that were dropped.
    pub degenerate_dropped: usize,
    /// Objects (OBJ models, glTF primitives) that contributed triangles.
    pub objects: usize,
    /// Bounds of the kept positions before normalisation: (min, max).
    pub bounds: (Vec3, Vec3),
    /// What of the source's look could not be loaded (a missing or undecodable `.mtl` or
    /// texture, each naming the file); the mesh loads without it.
    pub warnings: Vec<String>,
}

/// What a loader read, before validation.
pub(crate) struct Parsed {
    pub(crate) mesh: Mesh,
    /// Objects (OBJ models, glTF primitive instances) that contributed triangles.
    pub(crate) objects: usize,
    pub(crate) warnings: Vec<String>,
}

impl Parsed {
    fn validated(self, path: &Path) -> Result<(Mesh, LoadReport)> {
        let (mesh, mut report) = self.mesh.validated(path, self.objects)?;
        report.warnings = self.warnings;
        Ok((mesh, report))
    }
}

impl Mesh {
    /// Loads an `.obj`, `.gltf` or `.glb` file (by extension) with the default
    /// [`LoadOptions`], validates it and drops degenerate triangles.
    pub fn load(path: &Path) -> Result<(Mesh, LoadReport)> {
        Self::load_with(path, &LoadOptions::default())
    }

    /// [`Mesh::load`] with the folder rule and caps of `options`: the file (and each
    /// external buffer) must be a regular file within the size limit, checked before it is
    /// opened, and files it names must stay inside its folder.
    pub fn load_with(path: &Path, options: &LoadOptions) -> Result<(Mesh, LoadReport)> {
        let format = Format::of(path)?;
        let bytes = read_model(path, options)?;
        let parsed = match format {
            Format::Obj => obj_loader::parse(&bytes, path, options, true)?,
            Format::Gltf => {
                let mut read = |file: &FileRef| read_ref(path, file, options);
                gltf_loader::parse(&bytes, path, options, &mut read)?
            }
        };
        parsed.validated(path)
    }

    /// Checks indices and positions (docs/model.md §1) and drops zero-area triangles.
    pub fn validated(mut self, path: &Path, objects: usize) -> Result<(Mesh, LoadReport)> {
        let n = self.positions.len();
        if let Some((i, p)) = self
            .positions
            .iter()
            .enumerate()
            .find(|(_, p)| !p.is_finite())
        {
            return Err(SimError::mesh(
                path,
                format!("vertex {} has a non-finite position {p}", i + 1),
            ));
        }
        for (t, tri) in self.triangles.iter().enumerate() {
            if let Some(&i) = tri.iter().find(|&&i| i as usize >= n) {
                return Err(SimError::mesh(
                    path,
                    format!(
                        "triangle {} refers to vertex {} but the mesh has {n} vertices",
                        t + 1,
                        i as u64 + 1
                    ),
                ));
            }
        }
        let before = self.triangles.len();
        let positions = &self.positions;
        let keep: Vec<bool> = self
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| positions[i as usize]);
                (b - a).cross(c - a).length_squared() > 0.0
            })
            .collect();
        let mut k = keep.iter();
        self.triangles
            .retain(|_| k.next().copied().unwrap_or(false));
        self.surface.retain(&keep);
        if self.triangles.is_empty() {
            return Err(SimError::mesh(
                path,
                "the mesh has no non-degenerate triangles",
            ));
        }
        let report = LoadReport {
            triangles: self.triangles.len(),
            degenerate_dropped: before - self.triangles.len(),
            objects,
            bounds: self.bounds(),
            warnings: Vec::new(),
        };
        Ok((self, report))
    }

    /// Axis-aligned bounds of the positions used by triangles: (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for t in &self.triangles {
            for &i in t {
                let p = self.positions[i as usize];
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }

    /// Centres the bounds at the origin and scales so the bounding radius (the largest
    /// distance of a used vertex from the centre) is 1.
    pub fn normalize(&mut self) {
        let (lo, hi) = self.bounds();
        let centre = (lo + hi) * 0.5;
        let mut radius = 0.0f32;
        for t in &self.triangles {
            for &i in t {
                radius = radius.max((self.positions[i as usize] - centre).length());
            }
        }
        let scale = if radius > 0.0 { 1.0 / radius } else { 1.0 };
        for p in &mut self.positions {
            *p = (*p - centre) * scale;
        }
    }

    /// The largest distance of a used vertex from the centre of the bounds.
    pub fn bounding_radius(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let centre = (lo + hi) * 0.5;
        self.triangles
            .iter()
            .flatten()
            .map(|&i| (self.positions[i as usize] - centre).length())
            .fold(0.0, f32::max)
    }
}
