//! glTF 2.0 (`.gltf` with external or data-URI buffers, and `.glb`) loading through `gltf`.
//!
//! The `gltf` crate parses and validates the document, but several of its paths panic on
//! files that are merely broken (a GLB header length below 12, a POSITION accessor index out
//! of range during validation, a relative URI whose percent-decoding is not UTF-8, accessors
//! with a wrong type or stride, float index accessors, zero counts). Those cases are checked
//! here first, and accessor data is decoded here with bounds-checked slices instead of through
//! `gltf`'s reader.

use std::path::Path;

use glam::{Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::mesh::Mode;

use super::Mesh;
use super::files::{FileRef, LoadOptions};
use super::gltf_look::GltfLook;
use crate::error::{Result, SimError};

/// Size of the GLB file header: magic, version, length.
const GLB_HEADER: usize = 12;

/// Node instances visited at most, against exponential blow-up in (invalid) node DAGs.
const MAX_NODE_VISITS: usize = 1 << 20;

/// Reads the files a glTF names (its external buffers and images), already checked by the
/// folder rule.
pub(super) type ReadFile<'a> = dyn FnMut(&FileRef) -> Result<Vec<u8>> + 'a;

/// Loads every triangle primitive of every mesh reachable from the default scene (or the
/// first scene, or else all root nodes) with node transforms applied, from the `.gltf` or
/// `.glb` bytes of `model`. Returns the mesh and how many primitive instances contributed
/// triangles.
pub(super) fn parse(
    bytes: &[u8],
    model: &Path,
    options: &LoadOptions,
    read: &mut ReadFile<'_>,
) -> Result<super::Parsed> {
    let err = |reason: String| SimError::mesh(model, reason);

    check_glb_header(bytes).map_err(err)?;
    let gltf = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| err(format!("invalid glTF: {e}")))?;
    let gltf::Gltf { document, mut blob } = gltf;
    check_before_validation(document.as_json()).map_err(err)?;
    let document =
        gltf::Document::from_json(document.into_json()).map_err(|e| err(format!("{e}")))?;

    // A model naming a file outside its folder is refused even for images no material
    // uses (those are never read). Other schemes and undecodable names stay harmless
    // unless a material uses them. The JSON is read directly: `gltf::Image::source`
    // panics on an image with neither URI nor MIME type.
    for (i, image) in document.as_json().images.iter().enumerate() {
        if let Some(uri) = &image.uri
            && let Err(e @ SimError::OutsideFolder { .. }) =
                external(model, format!("image {i}"), uri, options)
        {
            return Err(e);
        }
    }
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let data = buffer_data(&buffer, model, options, &mut blob, read)?;
        if data.len() < buffer.length() {
            return Err(err(format!(
                "buffer {} holds {} bytes but the file says it has {}",
                buffer.index(),
                data.len(),
                buffer.length()
            )));
        }
        buffers.push(data);
    }

    let roots = roots(&document);
    let mut look = GltfLook::new(&document, &buffers, model, options, read);
    let mut walk = Walk {
        buffers: &buffers,
        look: &mut look,
        mesh: Mesh::default(),
        objects: 0,
        on_path: vec![false; document.nodes().len()],
        visits: 0,
        triangles: 0,
        max_triangles: options.max_triangles,
        model,
    };
    for node in roots {
        walk.node(&node, Mat4::IDENTITY)?;
    }
    let (mut mesh, objects) = (walk.mesh, walk.objects);
    let (surface, warnings) = look.surface.finish();
    mesh.surface = surface;
    Ok(super::Parsed {
        mesh,
        objects,
        warnings,
    })
}

/// The nodes to start from: the default scene's, or the first scene's, or else every node
/// that is no other node's child.
fn roots(document: &gltf::Document) -> Vec<gltf::Node<'_>> {
    match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; document.nodes().len()];
            for node in document.nodes() {
                for child in node.children() {
                    if let Some(c) = is_child.get_mut(child.index()) {
                        *c = true;
                    }
                }
            }
            document
                .nodes()
                .filter(|n| !is_child.get(n.index()).copied().unwrap_or(false))
                .collect()
        }
    }
}

/// The bytes of one buffer: the GLB's binary chunk, a `data:` URI, or a file inside the
/// model's folder.
fn buffer_data(
    buffer: &gltf::Buffer<'_>,
    model: &Path,
    options: &LoadOptions,
    blob: &mut Option<Vec<u8>>,
    read: &mut ReadFile<'_>,
) -> Result<Vec<u8>> {
    let i = buffer.index();
    let source = buffer.source();
    if let gltf::buffer::Source::Uri(uri) = source
        && let Some(file) = external(model, format!("buffer {i}"), uri, options)?
    {
        return read(&file).map_err(|e| match e {
            SimError::OutsideFolder { .. } => e,
            e => SimError::mesh(model, format!("buffer {i} ({uri:?}): {e}")),
        });
    }
    // With no folder given, `gltf` decodes `data:` URIs and takes the binary chunk, and
    // never touches the file system.
    gltf::buffer::Data::from_source_and_blob(source, None, blob)
        .map(|d| d.0)
        .map_err(|e| SimError::mesh(model, format!("buffer {i}: {e}")))
}

/// The file a URI names, resolved by the folder rule; `None` for a `data:` URI. Relative
/// URIs are percent-decoded (as `gltf` does), `file:` URIs too.
pub(super) fn external(
    model: &Path,
    what: String,
    uri: &str,
    options: &LoadOptions,
) -> Result<Option<FileRef>> {
    if uri.starts_with("data:") {
        return Ok(None);
    }
    let encoded = if uri.contains(':') {
        let Some(rest) = uri
            .strip_prefix("file://")
            .or_else(|| uri.strip_prefix("file:"))
        else {
            return Err(SimError::mesh(
                model,
                format!("{what}: URI {uri:?} has an unsupported scheme (only data: and files)"),
            ));
        };
        rest
    } else {
        uri
    };
    let Some(path) = percent_decode(encoded) else {
        return Err(SimError::mesh(
            model,
            format!("{what}: URI {uri:?} does not decode to a UTF-8 file name"),
        ));
    };
    FileRef::resolve(model, what, uri, &path, options).map(Some)
}

/// A GLB's header must be whole and its length must fit the file; `gltf` would otherwise
/// underflow (a panic in debug builds) or give a vague message.
fn check_glb_header(bytes: &[u8]) -> std::result::Result<(), String> {
    if !bytes.starts_with(b"glTF") {
        return Ok(());
    }
    let Some(header) = bytes.get(..GLB_HEADER) else {
        return Err(format!(
            "truncated GLB: the file has {} bytes, less than the {GLB_HEADER}-byte header",
            bytes.len()
        ));
    };
    let word =
        |i: usize| u32::from_le_bytes([header[i], header[i + 1], header[i + 2], header[i + 3]]);
    let (version, length) = (word(4), word(8) as usize);
    if version != 2 {
        return Err(format!("GLB version {version} is not supported (only 2)"));
    }
    if length < GLB_HEADER {
        return Err(format!(
            "invalid GLB: the header gives a total length of {length} bytes"
        ));
    }
    if length > bytes.len() {
        return Err(format!(
            "truncated GLB: the header says {length} bytes but the file has {}",
            bytes.len()
        ));
    }
    Ok(())
}

/// What `gltf`'s own validation would index without checking.
fn check_before_validation(root: &gltf::json::Root) -> std::result::Result<(), String> {
    for (m, mesh) in root.meshes.iter().enumerate() {
        for (p, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, accessor) in &prim.attributes {
                if accessor.value() >= root.accessors.len() {
                    let semantic = semantic.to_string();
                    return Err(format!(
                        "invalid glTF: meshes[{m}].primitives[{p}].attributes: {semantic} \
                         refers to accessor {} but the file has {}",
                        accessor.value(),
                        root.accessors.len()
                    ));
                }
            }
        }
    }
    Ok(())
}

/// `uri` percent-decoded (as the `urlencoding` crate does it), if that gives UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| char::from(c).to_digit(16);
        if b[i] == b'%'
            && let (Some(&h), Some(&l)) = (b.get(i + 1), b.get(i + 2))
            && let (Some(h), Some(l)) = (hex(h), hex(l))
        {
            out.push((h * 16 + l) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// Depth-first traversal state.
struct Walk<'b, 'l, 'r> {
    buffers: &'b [Vec<u8>],
    /// Texture coordinates, normals and materials, triangle by triangle.
    look: &'b mut GltfLook<'l, 'r>,
    mesh: Mesh,
    objects: usize,
    on_path: Vec<bool>,
    visits: usize,
    /// Triangles declared so far (with degenerate ones), against `max_triangles`.
    triangles: u64,
    max_triangles: u64,
    model: &'b Path,
}

impl Walk<'_, '_, '_> {
    fn node(&mut self, node: &gltf::Node<'_>, parent: Mat4) -> Result<()> {
        let err = |reason: String| SimError::mesh(self.model, reason);
        let idx = node.index();
        self.visits += 1;
        if self.visits > MAX_NODE_VISITS {
            return Err(err(format!(
                "the node hierarchy has more than {MAX_NODE_VISITS} node instances"
            )));
        }
        if self.on_path.get(idx).copied().unwrap_or(false) {
            return Err(err(format!(
                "node {idx} is its own ancestor (the node hierarchy has a cycle)"
            )));
        }
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                self.count_triangles(&prim)?;
                self.primitive(&mesh, &prim, world)?;
            }
        }
        if let Some(flag) = self.on_path.get_mut(idx) {
            *flag = true;
        }
        for child in node.children() {
            self.node(&child, world)?;
        }
        if let Some(flag) = self.on_path.get_mut(idx) {
            *flag = false;
        }
        Ok(())
    }

    /// Adds the triangles `prim` declares (degenerate ones too) and refuses them, before
    /// anything is decoded, past the limit the scene's memory allows.
    fn count_triangles(&mut self, prim: &gltf::Primitive<'_>) -> Result<()> {
        let vertices = match prim.indices() {
            Some(acc) => acc.count(),
            None => prim
                .get(&gltf::Semantic::Positions)
                .map_or(0, |a| a.count()),
        };
        self.triangles = self.triangles.saturating_add(vertices as u64 / 3);
        if self.triangles > self.max_triangles {
            return Err(SimError::TriangleLimit {
                path: self.model.to_owned(),
                at_least: self.triangles,
                limit: self.max_triangles,
            });
        }
        Ok(())
    }

    fn primitive(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        prim: &gltf::Primitive<'_>,
        world: Mat4,
    ) -> Result<()> {
        let (what, positions, indices) = self
            .geometry(mesh, prim, world)
            .map_err(|reason| SimError::mesh(self.model, reason))?;
        if indices.is_empty() {
            return Ok(());
        }
        let n = positions.len();
        let attributes = self.look.attributes(&what, prim, world, n)?;
        let offset = u32::try_from(self.mesh.positions.len())
            .ok()
            .filter(|o| o.checked_add(n as u32).is_some() && n <= u32::MAX as usize)
            .ok_or_else(|| SimError::mesh(self.model, "the scene has more than 2^32 vertices"))?;
        let flip = world.determinant() < 0.0;
        self.mesh.positions.extend(positions);
        for t in indices.chunks_exact(3) {
            let t = if flip {
                [t[0], t[2], t[1]]
            } else {
                [t[0], t[1], t[2]]
            };
            self.mesh.triangles.push(t.map(|i| offset + i));
            self.look.push(&attributes, t);
        }
        self.objects += 1;
        Ok(())
    }

    /// The primitive's name in messages, its positions in world space and its vertex
    /// indices (checked: in range, a multiple of 3).
    fn geometry(
        &mut self,
        mesh: &gltf::Mesh<'_>,
        prim: &gltf::Primitive<'_>,
        world: Mat4,
    ) -> std::result::Result<(String, Vec<Vec3>, Vec<u32>), String> {
        let what = match mesh.name() {
            Some(name) => format!("mesh '{name}' primitive {}", prim.index()),
            None => format!("mesh {} primitive {}", mesh.index(), prim.index()),
        };
        let mode = prim.mode();
        if mode != Mode::Triangles {
            return Err(format!(
                "{what} uses mode {mode:?}; only triangles are supported"
            ));
        }
        let Some(pos) = prim.get(&gltf::Semantic::Positions) else {
            return Err(format!("{what} has no POSITION attribute"));
        };
        if pos.data_type() != DataType::F32 || pos.dimensions() != Dimensions::Vec3 {
            return Err(format!(
                "{what}: POSITION accessor {} is {:?} {:?}; only FLOAT VEC3 is supported",
                pos.index(),
                pos.data_type(),
                pos.dimensions()
            ));
        }
        let positions: Vec<Vec3> = elements(&pos, 12, self.buffers)
            .map_err(|e| format!("{what}: POSITION accessor {}: {e}", pos.index()))?
            .map(|b| {
                let f = |o: usize| f32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
                world.transform_point3(Vec3::new(f(0), f(4), f(8)))
            })
            .collect();
        let n = positions.len();

        let indices: Vec<u32> = match prim.indices() {
            Some(acc) => {
                let size = match (acc.data_type(), acc.dimensions()) {
                    (DataType::U8, Dimensions::Scalar) => 1,
                    (DataType::U16, Dimensions::Scalar) => 2,
                    (DataType::U32, Dimensions::Scalar) => 4,
                    (t, d) => {
                        return Err(format!(
                            "{what}: index accessor {} is {t:?} {d:?}; indices must be unsigned scalars",
                            acc.index()
                        ));
                    }
                };
                let list: Vec<u32> = elements(&acc, size, self.buffers)
                    .map_err(|e| format!("{what}: index accessor {}: {e}", acc.index()))?
                    .map(|b| match size {
                        1 => u32::from(b[0]),
                        2 => u32::from(u16::from_le_bytes([b[0], b[1]])),
                        _ => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
                    })
                    .collect();
                if let Some(&bad) = list.iter().find(|&&i| i as usize >= n) {
                    return Err(format!(
                        "{what} refers to vertex {bad} but POSITION has {n} vertices (0-based)"
                    ));
                }
                list
            }
            None => (0..n)
                .map(|i| {
                    u32::try_from(i).map_err(|_| format!("{what} has more than 2^32 vertices"))
                })
                .collect::<std::result::Result<_, _>>()?,
        };
        if !indices.len().is_multiple_of(3) {
            return Err(format!(
                "{what} has {} vertex indices, not a multiple of 3",
                indices.len()
            ));
        }
        Ok((what, positions, indices))
    }
}

/// The bytes of each element of a (non-sparse) accessor whose elements are `size` bytes,
/// with every range checked against its buffer view and buffer.
pub(super) fn elements<'b>(
    acc: &gltf::Accessor<'_>,
    size: usize,
    buffers: &'b [Vec<u8>],
) -> std::result::Result<impl Iterator<Item = &'b [u8]> + use<'b>, String> {
    if acc.sparse().is_some() {
        return Err("sparse accessors are not supported".into());
    }
    let Some(view) = acc.view() else {
        return Err("has no buffer view".into());
    };
    let count = acc.count();
    let stride = view.stride().unwrap_or(size);
    if stride < size {
        return Err(format!(
            "byte stride {stride} is less than the element size {size}"
        ));
    }
    let buffer = buffers
        .get(view.buffer().index())
        .ok_or_else(|| format!("buffer {} is missing", view.buffer().index()))?;
    let view_end = view.offset().checked_add(view.length());
    let view_bytes = view_end
        .and_then(|end| buffer.get(view.offset()..end))
        .ok_or_else(|| {
            format!(
                "buffer view {} (bytes {}..+{}) lies outside buffer {} of {} bytes",
                view.index(),
                view.offset(),
                view.length(),
                view.buffer().index(),
                buffer.len()
            )
        })?;
    let needed = match count {
        0 => Some(0),
        c => (c - 1)
            .checked_mul(stride)
            .and_then(|x| x.checked_add(size))
            .and_then(|x| x.checked_add(acc.offset())),
    };
    let data = needed
        .and_then(|end| view_bytes.get(acc.offset().min(end)..end))
        .ok_or_else(|| {
            format!(
                "{count} elements at offset {} with stride {stride} do not fit in buffer view {} of {} bytes",
                acc.offset(),
                view.index(),
                view.length()
            )
        })?;
    Ok((0..count).filter_map(move |i| data.get(i * stride..i * stride + size)))
}
