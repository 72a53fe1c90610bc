//! The renderer: per-frame preparation (uniforms, sphere instances) and the one render
//! pass that draws fragments, grid and spheres into a [`RenderTarget`], and the
//! [`ChunkBinding`]s it draws fragments from.

use std::ops::Range;

use glam::Vec3;
use wgpu::util::DeviceExt;

pub use crate::chunk::ChunkBinding;
use crate::colliders::{COLLIDER_BUFFERS, ColliderDraw, ColliderMeshes};
use crate::corners::{CornerBuffer, DrawPath};
pub use crate::corners::{VERTEX_STORAGE_BUFFERS, unsupported};
use crate::frame::Sphere;
use crate::grid::grid_lines;
use crate::pipelines::{Pipelines, SPHERE_BUFFERS, SPHERE_INSTANCE_BYTES, TexturedPipelines};
use crate::shadow::{ShadowMap, ShadowPipelines};
use crate::sphere_mesh::SphereMesh;
use crate::style::Style;
use crate::target::RenderTarget;
use crate::uniforms::FrameUniforms;
pub use crate::view::View;

/// Spheres smaller than this fraction of the mesh's bounding radius use the coarse mesh.
const SMALL_SPHERE: f32 = 0.02;

/// Pipelines and per-frame buffers on one device. Draws into any [`RenderTarget`] made
/// with the same sample count.
#[derive(Debug)]
pub struct Renderer {
    samples: u32,
    pipelines: Pipelines,
    /// Built by the first [`Renderer::attach_look`].
    textured: std::sync::OnceLock<TexturedPipelines>,
    uniforms: wgpu::Buffer,
    /// Group 0 of the frame's pass: uniforms, shadow map, sampler (rebuilt with the map).
    frame_bind: wgpu::BindGroup,
    /// The shadow pass's pipelines and its group 0 (the uniforms alone); `None` on the
    /// vertex-buffer path, which draws no shadows.
    shadow_pass: Option<(ShadowPipelines, wgpu::BindGroup)>,
    shadow_map: ShadowMap,
    /// Whether this frame draws the shadow pass (the style's `shadows`).
    shadows: bool,
    /// For the ball and the scene's bombs.
    sphere_fine: SphereMesh,
    /// For the many small markers of spawned bombs.
    sphere_coarse: SphereMesh,
    instances: wgpu::Buffer,
    instance_capacity: u64,
    /// Instances are ordered: markers with a hidden part, other large spheres, small
    /// spheres, then again those that cast shadows; these are the ends of the first two
    /// groups, the end of the drawn spheres and the end of the casters.
    instance_groups: [u32; 4],
    clear: wgpu::Color,
    /// Grid line vertices, for the bounds they were built for; `None` without a grid.
    grid: Option<((Vec3, Vec3), wgpu::Buffer, u32)>,
    /// Draw the ground plane (its placement is in the uniforms).
    ground: bool,
    /// The colliders of the frame (kept until [`Renderer::set_colliders`] changes them).
    colliders: ColliderMeshes,
    /// Draw vertices per fragment of the frame's style ([`vertices_per_fragment`]).
    per_fragment: u32,
}

/// Draw vertices per fragment for a style's `thickness`: 24 for a prism (two caps and
/// three side quads), 3 for a flat triangle. Keep in sync with `vertices_per_fragment`
/// in shaders/render/prism.wesl.
pub fn vertices_per_fragment(thickness: f32) -> u32 {
    if thickness > 0.0 { 24 } else { 3 }
}

impl Renderer {
    /// Builds the pipelines of the storage-buffer path for `samples` samples per pixel
    /// (see [`crate::supported_sample_count`]).
    pub fn new(device: &wgpu::Device, samples: u32) -> Renderer {
        Renderer::with_path(device, samples, DrawPath::StorageBuffers)
    }

    /// Builds the pipelines of `path` ([`DrawPath::for_device`] picks it) for `samples`
    /// samples per pixel. On [`DrawPath::VertexBuffers`], fragments are drawn with
    /// [`Renderer::encode_corners`].
    pub fn with_path(device: &wgpu::Device, samples: u32, path: DrawPath) -> Renderer {
        let pipelines = Pipelines::new(device, samples, path);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("exploder frame uniforms"),
            size: std::mem::size_of::<FrameUniforms>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let shadow_pass = pipelines.storage.as_ref().map(|storage| {
            let shadow_pipelines = ShadowPipelines::new(
                device,
                &storage.chunk_layout,
                &storage.spin_chunk_layout,
                &COLLIDER_BUFFERS,
                &SPHERE_BUFFERS,
            );
            let light_bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("exploder shadow pass uniforms"),
                layout: &shadow_pipelines.light_layout,
                entries: &[wgpu::BindGroupEntry {
                    binding: 0,
                    resource: uniforms.as_entire_binding(),
                }],
            });
            (shadow_pipelines, light_bind)
        });
        let shadow_map = ShadowMap::new(device, 1);
        let frame_bind = frame_bind_group(device, &pipelines.frame_layout, &uniforms, &shadow_map);
        let instance_capacity = 64;
        let colliders = ColliderMeshes::new(device, samples, &pipelines.frame_only);
        Renderer {
            samples,
            instances: Self::instance_buffer(device, instance_capacity),
            instance_capacity,
            instance_groups: [0; 4],
            pipelines,
            textured: std::sync::OnceLock::new(),
            uniforms,
            frame_bind,
            shadow_pass,
            shadow_map,
            shadows: false,
            sphere_fine: SphereMesh::new(device, 24, 14),
            sphere_coarse: SphereMesh::new(device, 8, 5),
            clear: wgpu::Color::BLACK,
            grid: None,
            ground: false,
            colliders,
            per_fragment: 3,
        }
    }

    fn instance_buffer(device: &wgpu::Device, capacity: u64) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("exploder sphere instances"),
            size: capacity * SPHERE_INSTANCE_BYTES,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        })
    }

    /// Samples per pixel the pipelines were built for.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// A target of this renderer's sample count.
    pub fn create_target(
        &self,
        device: &wgpu::Device,
        width: u32,
        height: u32,
    ) -> Result<RenderTarget, crate::RenderError> {
        RenderTarget::new(device, width, height, self.samples)
    }

    /// How this renderer draws fragments.
    pub fn path(&self) -> DrawPath {
        if self.pipelines.storage.is_some() {
            DrawPath::StorageBuffers
        } else {
            DrawPath::VertexBuffers
        }
    }

    /// The textured pipelines, built on first use; `None` on the vertex-buffer path.
    pub(crate) fn textured_pipelines(&self, device: &wgpu::Device) -> Option<&TexturedPipelines> {
        let storage = self.pipelines.storage.as_ref()?;
        Some(self.textured.get_or_init(|| {
            TexturedPipelines::new(device, self.samples, &self.pipelines.frame_layout, storage)
        }))
    }

    /// Group 1's layout of the storage-buffer path; `None` on the vertex-buffer path.
    pub(crate) fn chunk_layout(&self, spin: bool) -> Option<&wgpu::BindGroupLayout> {
        let storage = self.pipelines.storage.as_ref()?;
        Some(if spin {
            &storage.spin_chunk_layout
        } else {
            &storage.chunk_layout
        })
    }

    /// Writes the frame's uniforms and sphere instances (queue writes, so they apply to
    /// the next submission). `aspect` is the target's width / height.
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        view: &View,
        spheres: &[Sphere],
        aspect: f32,
    ) {
        // The vertex-buffer path has no shadow pass: its frames are lit unshadowed.
        let unshadowed;
        let view = if view.style.shadows && self.shadow_pass.is_none() {
            unshadowed = View {
                style: Style {
                    shadows: false,
                    ..view.style.clone()
                },
                ..view.clone()
            };
            &unshadowed
        } else {
            view
        };
        let style = &view.style;
        let side = ShadowMap::side_for(device, style.shadows, style.shadow_resolution);
        if side != self.shadow_map.side {
            self.shadow_map = ShadowMap::new(device, side);
            self.frame_bind = frame_bind_group(
                device,
                &self.pipelines.frame_layout,
                &self.uniforms,
                &self.shadow_map,
            );
        }
        self.shadows = style.shadows;
        let u = FrameUniforms::new(view, aspect, side);
        queue.write_buffer(&self.uniforms, 0, bytemuck::bytes_of(&u));
        let [r, g, b] = view.style.background;
        self.clear = wgpu::Color {
            r: r as f64,
            g: g as f64,
            b: b as f64,
            a: 1.0,
        };
        self.ground = view.style.ground.is_some();
        self.per_fragment = vertices_per_fragment(view.style.thickness);
        // The ground plane carries its own grid lines.
        self.grid = match self.grid.take() {
            _ if !view.style.grid || self.ground => None,
            Some(g) if g.0 == view.bounds => Some(g),
            _ => {
                let lines = grid_lines(view.bounds);
                let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("exploder grid lines"),
                    contents: bytemuck::cast_slice(&lines),
                    usage: wgpu::BufferUsages::VERTEX,
                });
                Some((view.bounds, buffer, lines.len() as u32))
            }
        };
        // Spheres under this radius are drawn with the coarse mesh (a few pixels wide).
        let small = SMALL_SPHERE * view.scale();
        let group = |s: &Sphere| {
            if s.hidden_alpha > 0.0 && s.radius >= small {
                0
            } else if s.radius >= small {
                1
            } else {
                2
            }
        };
        let mut ordered: Vec<&Sphere> = spheres.iter().collect();
        ordered.sort_by_key(|s| group(s));
        let count = |g: usize| ordered.iter().filter(|s| group(s) <= g).count() as u32;
        let [hidden, fine, drawn] = [count(0), count(1), ordered.len() as u32];
        ordered.extend(spheres.iter().filter(|s| s.casts_shadow));
        self.instance_groups = [hidden, fine, drawn, ordered.len() as u32];
        let data: Vec<[f32; 12]> = ordered
            .iter()
            .map(|s| {
                let [r, g, b] = s.color;
                [
                    s.centre.x,
                    s.centre.y,
                    s.centre.z,
                    s.radius,
                    r,
                    g,
                    b,
                    s.alpha,
                    s.emissive,
                    s.specular,
                    s.hidden_alpha,
                    f32::from(u8::from(s.casts_shadow)),
                ]
            })
            .collect();
        if data.len() as u64 > self.instance_capacity {
            self.instance_capacity = (data.len() as u64).next_power_of_two();
            self.instances = Self::instance_buffer(device, self.instance_capacity);
        }
        if !data.is_empty() {
            queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&data));
        }
    }

    /// Makes `colliders` what the next frames draw (a queue write, like
    /// [`Renderer::prepare`]'s; a shape's triangles are uploaded once).
    pub fn set_colliders(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        colliders: &[ColliderDraw],
    ) {
        self.colliders.set(device, queue, colliders);
    }

    /// Records the frame: with shadows, the shadow pass (fragments, colliders and the
    /// spheres that cast, seen from the key light); then the render pass: clear,
    /// fragments of every chunk (3 vertices each, 24 as prisms; non-indexed), the
    /// colliders, the ground or the grid, the hidden parts of spheres (faint), then the
    /// spheres; resolves into `target`'s texture.
    pub fn encode(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &RenderTarget,
        chunks: &[ChunkBinding],
    ) {
        if self.shadows {
            self.encode_shadow_pass(encoder, chunks);
        }
        self.encode_frame(encoder, target, Drawn::Chunks(chunks));
    }

    /// [`Renderer::encode`] on the vertex-buffer path: the fragments of `corners`
    /// (nothing on the storage-buffer path), no shadow pass.
    pub fn encode_corners(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &RenderTarget,
        corners: &CornerBuffer,
    ) {
        self.encode_frame(encoder, target, Drawn::Corners(corners));
    }

    /// The render pass of [`Renderer::encode`] with `fragments`.
    fn encode_frame(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &RenderTarget,
        fragments: Drawn<'_>,
    ) {
        let (color, resolve) = target.color_attachment();
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("exploder frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: color,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(self.clear),
                    store: if resolve.is_some() {
                        wgpu::StoreOp::Discard
                    } else {
                        wgpu::StoreOp::Store
                    },
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: target.depth_view(),
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(1.0),
                    store: wgpu::StoreOp::Discard,
                }),
                stencil_ops: None,
            }),
            ..Default::default()
        });
        pass.set_bind_group(0, &self.frame_bind, &[]);
        match (fragments, &self.pipelines.corners) {
            (Drawn::Chunks(chunks), _) => self.draw_fragments(&mut pass, chunks),
            (Drawn::Corners(corners), Some(pipeline)) => corners.draw(&mut pass, pipeline),
            (Drawn::Corners(_), None) => {}
        }
        // Opaque like the fragments: before the blended ground, grid and spheres.
        self.colliders.draw(&mut pass);
        if self.ground {
            pass.set_pipeline(&self.pipelines.ground);
            pass.draw(0..6, 0..1);
        }
        if let Some((_, lines, count)) = &self.grid
            && *count > 0
        {
            pass.set_pipeline(&self.pipelines.grid);
            pass.set_vertex_buffer(0, lines.slice(..));
            pass.draw(0..*count, 0..1);
        }
        let [hidden, fine, all, _] = self.instance_groups;
        if all > 0 {
            pass.set_vertex_buffer(1, self.instances.slice(..));
            // Hidden parts first (against the fragments' depth only), then the spheres.
            if hidden > 0 {
                pass.set_pipeline(&self.pipelines.hidden_spheres);
                draw_spheres(&mut pass, &self.sphere_fine, 0..hidden);
            }
            pass.set_pipeline(&self.pipelines.spheres);
            draw_spheres(&mut pass, &self.sphere_fine, 0..fine);
            draw_spheres(&mut pass, &self.sphere_coarse, fine..all);
        }
    }

    /// The shadow map's depth: every chunk's fragments (with the look or not: depth only),
    /// the colliders and the casting spheres.
    fn encode_shadow_pass(&self, encoder: &mut wgpu::CommandEncoder, chunks: &[ChunkBinding]) {
        let Some((p, light_bind)) = &self.shadow_pass else {
            return;
        };
        let mut pass = self.shadow_map.begin(encoder);
        pass.set_bind_group(0, light_bind, &[]);
        for chunk in chunks.iter().filter(|c| c.fragments() > 0) {
            pass.set_pipeline(if chunk.rotates() {
                &p.spin_fragments
            } else {
                &p.fragments
            });
            pass.set_bind_group(1, chunk.bind_group(), &[]);
            pass.draw(0..chunk.fragments() * self.per_fragment, 0..1);
        }
        self.colliders.draw_with(&mut pass, &p.colliders);
        let [_, _, drawn, casters] = self.instance_groups;
        if casters > drawn {
            pass.set_pipeline(&p.spheres);
            pass.set_vertex_buffer(1, self.instances.slice(..));
            draw_spheres(&mut pass, &self.sphere_fine, drawn..casters);
        }
    }

    /// The fragments of `chunks`, each with the pipeline of its kind (rigid or not,
    /// with the source's look or flat), one draw per material run.
    fn draw_fragments(&self, pass: &mut wgpu::RenderPass<'_>, chunks: &[ChunkBinding]) {
        let Some(storage) = &self.pipelines.storage else {
            return;
        };
        let mut pipeline = None;
        let per = self.per_fragment;
        for chunk in chunks.iter().filter(|c| c.fragments() > 0) {
            let key = (chunk.spin, chunk.look.is_some());
            if pipeline != Some(key) {
                pipeline = Some(key);
                let textured = self.textured.get().filter(|_| key.1);
                pass.set_pipeline(match (textured, chunk.spin) {
                    (Some(t), true) => &t.spin_fragments,
                    (Some(t), false) => &t.fragments,
                    (None, true) => &storage.spin_fragments,
                    (None, false) => &storage.fragments,
                });
            }
            pass.set_bind_group(1, chunk.bind_group(), &[]);
            match &chunk.look {
                Some(look) if self.textured.get().is_some() => {
                    pass.set_bind_group(2, &look.attributes, &[]);
                    for (fragments, material) in &look.runs {
                        pass.set_bind_group(3, material, &[]);
                        pass.draw(fragments.start * per..fragments.end * per, 0..1);
                    }
                }
                _ => pass.draw(0..chunk.fragments() * per, 0..1),
            }
        }
    }
}

/// The fragments of a frame's pass: storage-buffer chunks or a corner buffer.
#[derive(Clone, Copy)]
pub(crate) enum Drawn<'a> {
    Chunks(&'a [ChunkBinding]),
    Corners(&'a CornerBuffer),
}

/// Group 0 of the frame's pass over `uniforms` and `map`.
fn frame_bind_group(
    device: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    uniforms: &wgpu::Buffer,
    map: &ShadowMap,
) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("exploder frame uniforms"),
        layout,
        entries: &[
            wgpu::BindGroupEntry {
                binding: 0,
                resource: uniforms.as_entire_binding(),
            },
            wgpu::BindGroupEntry {
                binding: 1,
                resource: wgpu::BindingResource::TextureView(&map.view),
            },
            wgpu::BindGroupEntry {
                binding: 2,
                resource: wgpu::BindingResource::Sampler(&map.sampler),
            },
        ],
    })
}

/// Draws `instances` of `mesh` with the pipeline already set.
fn draw_spheres(pass: &mut wgpu::RenderPass<'_>, mesh: &SphereMesh, instances: Range<u32>) {
    if !instances.is_empty() {
        pass.set_vertex_buffer(0, mesh.vertices.slice(..));
        pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint16);
        pass.draw_indexed(0..mesh.index_count, 0, instances);
    }
}
