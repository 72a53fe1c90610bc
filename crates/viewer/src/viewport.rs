//! The 3D view: the shared renderer draws into its offscreen target on eframe's own
//! wgpu device, and the target is shown as a native egui texture. The mouse orbits,
//! pans and zooms the camera, clicks the mesh to place bombs and drags markers.
//!
//! A frame is drawn only when something it shows changed (camera, size, state,
//! markers), so an idle viewer costs nothing.

use egui::{PointerButton, Rect, Sense, TextureId, Vec2 as EVec2, pos2};
use exploder_gpu::GpuSimulation;
use exploder_render::look::LookRef;
use exploder_render::motion_blur::Accumulator;
use exploder_render::{
    ChunkBinding, CornerBuffer, CpuFragments, DrawPath, RenderTarget, Renderer, View,
};
use exploder_sim::Fragments;
use glam::{Vec2, Vec3};

mod blur;
mod overlays;
mod source;

pub use blur::{Frame, SubFrames};
pub use overlays::Overlays;
use overlays::{ColliderKey, DrawKey};
use source::drawn_chunks;

use crate::camera::OrbitCamera;
use crate::display::Display;
use crate::pick::{Ray, ray_sphere};

/// Where the fragments to draw come from.
pub enum DrawSource<'a> {
    /// CPU state, uploaded when `version` changes (a new `key` means other fragments).
    Cpu {
        /// The fragments.
        fragments: &'a Fragments,
        /// Identifies the fragment set (changes when the scene is rebuilt).
        key: u64,
        /// Changes whenever the state changes.
        version: u64,
    },
    /// The GPU simulation's own buffers (`generation` changes when they are replaced).
    Gpu {
        /// The simulation on the device.
        sim: &'a GpuSimulation,
        /// Identifies the buffers.
        generation: u64,
        /// Changes whenever the state changes.
        version: u64,
    },
}

/// What the mouse asked for in the view this frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ViewAction {
    /// A click that hit no marker: place a bomb where this ray meets the mesh.
    Place(Ray),
    /// A marker was clicked or grabbed.
    Select(usize),
    /// The grabbed marker moved to this point (in the view plane through it).
    Move(usize, Vec3),
}

/// A marker the mouse can grab: bomb index, centre, pick radius.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Marker {
    /// The bomb.
    pub index: usize,
    /// Its centre.
    pub centre: Vec3,
    /// How close a ray must pass to grab it.
    pub radius: f32,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    Orbit,
    Pan,
    Bomb {
        index: usize,
        point: Vec3,
        normal: Vec3,
    },
}

/// GPU resources of the view.
struct Gpu {
    state: egui_wgpu::RenderState,
    renderer: Renderer,
    /// The render target and the copy of it that egui shows.
    target: Option<(RenderTarget, Display)>,
    /// The motion blur sum of `target`'s size, made on the first blurred frame.
    sum: Option<Accumulator>,
    texture: Option<TextureId>,
    cpu: Option<(u64, CpuFragments)>,
    gpu: Option<(u64, Vec<ChunkBinding>)>,
    /// The fragments' corners, on the vertex-buffer path (`renderer.path()`).
    corners: CornerBuffer,
    uploaded: Option<(u64, u64)>,
    /// The look the draw buffers were given.
    look: Option<LookRef>,
    last: Option<DrawKey>,
}

/// The 3D view with its camera.
pub struct Viewport {
    /// The camera.
    pub camera: OrbitCamera,
    gpu: Option<Gpu>,
    drag: Option<Drag>,
    rect: Rect,
    error: Option<String>,
    renders: u64,
}

impl std::fmt::Debug for Viewport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Viewport")
            .field("camera", &self.camera)
            .field("gpu", &self.gpu.is_some())
            .field("rect", &self.rect)
            .finish_non_exhaustive()
    }
}

impl Viewport {
    /// A view drawing with `state` (eframe's wgpu device), or without a renderer.
    /// `samples` per pixel: `None` picks 4 (when supported) on a hardware GPU and 1 on
    /// a software adapter, where multisampling costs most of the frame.
    pub fn new(
        state: Option<egui_wgpu::RenderState>,
        camera: OrbitCamera,
        samples: Option<u32>,
    ) -> Viewport {
        let mut error = None;
        let gpu = state.and_then(|state| {
            let supported = exploder_render::supported_sample_count(&state.adapter);
            let software = state.adapter.get_info().device_type == wgpu::DeviceType::Cpu;
            let samples = match samples {
                Some(n) if n > 1 => supported,
                Some(_) => 1,
                None if software => 1,
                None => supported,
            };
            // Where the vertex stage cannot read storage buffers (WebGL2), fragments are
            // drawn from their corners computed on the CPU.
            let path = DrawPath::for_device(&state.adapter, &state.device);
            let scope = state.device.push_error_scope(wgpu::ErrorFilter::Validation);
            let renderer = Renderer::with_path(&state.device, samples, path);
            if let Some(e) = crate::platform::scope_error(scope.pop()) {
                error = Some(format!("the renderer could not be created: {e}"));
                return None;
            }
            Some(Gpu {
                state,
                renderer,
                target: None,
                sum: None,
                texture: None,
                cpu: None,
                gpu: None,
                corners: CornerBuffer::new(),
                uploaded: None,
                look: None,
                last: None,
            })
        });
        if gpu.is_none() && error.is_none() {
            error = Some("no wgpu device: the 3D view is not drawn".into());
        }
        Viewport {
            camera,
            gpu,
            drag: None,
            rect: Rect::NOTHING,
            error,
            renders: 0,
        }
    }

    /// The view's rectangle in points, as laid out last frame.
    pub fn rect(&self) -> Rect {
        self.rect
    }

    /// Width / height of the view.
    pub fn aspect(&self) -> f32 {
        if self.rect.height() > 0.0 {
            self.rect.width() / self.rect.height()
        } else {
            16.0 / 9.0
        }
    }

    /// A renderer problem to show, if any.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// What the view leaves out on its draw path (the vertex-buffer path's missing
    /// features), if anything.
    pub fn notice(&self) -> Option<&'static str> {
        self.gpu.as_ref()?.renderer.path().limitations()
    }

    /// Frames drawn so far (for stats).
    pub fn renders(&self) -> u64 {
        self.renders
    }

    /// The wgpu device the view draws on, if any.
    pub fn render_state(&self) -> Option<&egui_wgpu::RenderState> {
        self.gpu.as_ref().map(|g| &g.state)
    }

    /// The ray through a screen position (points), for the current layout.
    pub fn ray_at(&self, bounds: (Vec3, Vec3), pos: egui::Pos2) -> Ray {
        let r = self.rect;
        let ndc = Vec2::new(
            2.0 * (pos.x - r.min.x) / r.width().max(1.0) - 1.0,
            1.0 - 2.0 * (pos.y - r.min.y) / r.height().max(1.0),
        );
        self.camera.ray(bounds, self.aspect(), ndc)
    }

    /// Where a world point appears on screen (points), if in front of the camera.
    pub fn screen_pos(&self, bounds: (Vec3, Vec3), p: Vec3) -> Option<egui::Pos2> {
        let ndc = self.camera.project(bounds, self.aspect(), p)?;
        let r = self.rect;
        Some(pos2(
            r.min.x + (ndc.x + 1.0) * 0.5 * r.width(),
            r.min.y + (1.0 - ndc.y) * 0.5 * r.height(),
        ))
    }

    /// Lays out the view in all of `ui`'s remaining space, handles the mouse and
    /// draws. `markers` are the grabbable bombs; `view`, `scene` and `frame` say
    /// what to draw.
    pub fn ui(
        &mut self,
        ui: &mut egui::Ui,
        view: &View,
        scene: Overlays<'_>,
        frame: Frame<'_>,
        markers: &[Marker],
    ) -> Vec<ViewAction> {
        let size = ui.available_size().max(EVec2::splat(16.0));
        let (rect, response) = ui.allocate_exact_size(size, Sense::click_and_drag());
        self.rect = rect;
        let actions = self.handle_mouse(ui, &response, view.bounds, markers);
        self.draw(ui, rect, view, scene, frame);
        actions
    }

    fn grab(&self, bounds: (Vec3, Vec3), pos: egui::Pos2, markers: &[Marker]) -> Option<usize> {
        let ray = self.ray_at(bounds, pos);
        markers
            .iter()
            .filter_map(|m| ray_sphere(&ray, m.centre, m.radius).map(|s| (m.index, s)))
            .min_by(|a, b| a.1.total_cmp(&b.1))
            .map(|(i, _)| i)
    }

    fn handle_mouse(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        bounds: (Vec3, Vec3),
        markers: &[Marker],
    ) -> Vec<ViewAction> {
        let mut out = Vec::new();
        let (shift, press_origin) = ui.input(|i| (i.modifiers.shift, i.pointer.press_origin()));
        if response.drag_started() {
            let pan = shift
                || response.dragged_by(PointerButton::Middle)
                || response.dragged_by(PointerButton::Secondary);
            let grabbed = if pan {
                None
            } else {
                press_origin.and_then(|p| self.grab(bounds, p, markers))
            };
            self.drag = Some(match grabbed {
                Some(index) => {
                    out.push(ViewAction::Select(index));
                    let point = markers
                        .iter()
                        .find(|m| m.index == index)
                        .map_or(Vec3::ZERO, |m| m.centre);
                    Drag::Bomb {
                        index,
                        point,
                        normal: self.camera.forward(),
                    }
                }
                None if pan => Drag::Pan,
                None => Drag::Orbit,
            });
        }
        if response.dragged() {
            let delta = response.drag_delta();
            match self.drag {
                Some(Drag::Orbit) => self.camera.orbit(Vec2::new(delta.x, delta.y)),
                Some(Drag::Pan) => self
                    .camera
                    .pan(Vec2::new(delta.x, delta.y), self.rect.height()),
                Some(Drag::Bomb {
                    index,
                    point,
                    normal,
                }) => {
                    if let Some(pos) = response.interact_pointer_pos() {
                        let ray = self.ray_at(bounds, pos);
                        if let Some(s) = ray.plane(point, normal) {
                            out.push(ViewAction::Move(index, ray.at(s)));
                        }
                    }
                }
                None => {}
            }
        }
        if response.drag_stopped() {
            self.drag = None;
        }
        if response.clicked()
            && let Some(pos) = response.interact_pointer_pos()
        {
            match self.grab(bounds, pos, markers) {
                Some(i) => out.push(ViewAction::Select(i)),
                None => out.push(ViewAction::Place(self.ray_at(bounds, pos))),
            }
        }
        if response.hovered() {
            let scroll = ui.input(|i| i.smooth_scroll_delta.y + (i.zoom_delta() - 1.0) * 200.0);
            if scroll != 0.0 {
                self.camera.zoom(scroll);
            }
        }
        out
    }

    fn draw(
        &mut self,
        ui: &egui::Ui,
        rect: Rect,
        view: &View,
        scene: Overlays<'_>,
        frame: Frame<'_>,
    ) {
        let painter = ui.painter_at(rect);
        let Some(gpu) = self.gpu.as_mut() else {
            painter.rect_filled(rect, 0.0, egui::Color32::from_gray(24));
            return;
        };
        let ppp = ui.pixels_per_point();
        let px = [
            ((rect.width() * ppp).round() as u32).max(1),
            ((rect.height() * ppp).round() as u32).max(1),
        ];
        match gpu.render(view, scene, px, frame) {
            Ok(true) => self.renders += 1,
            Ok(false) => {}
            Err(e) => self.error = Some(e),
        }
        if let Some(id) = gpu.texture {
            let uv = Rect::from_min_max(pos2(0.0, 0.0), pos2(1.0, 1.0));
            painter.image(id, rect, uv, egui::Color32::WHITE);
        }
    }
}

impl Gpu {
    /// Draws if anything changed; true when a frame was drawn.
    fn render(
        &mut self,
        view: &View,
        scene: Overlays<'_>,
        px: [u32; 2],
        frame: Frame<'_>,
    ) -> Result<bool, String> {
        let device = self.state.device.clone();
        let queue = self.state.queue.clone();
        let (version, blurred, mut frame) = match frame {
            Frame::Sharp(source) => {
                let v = self.sync_source(&device, &queue, source, view.look.as_ref());
                (v, false, None)
            }
            Frame::Blurred(frames) => (frames.version(), true, Some(frames)),
        };
        let key = DrawKey {
            view: view.clone(),
            spheres: scene.spheres.to_vec(),
            colliders: scene.colliders.iter().map(ColliderKey::of).collect(),
            px,
            version,
            blurred,
        };
        if self.last.as_ref() == Some(&key) {
            return Ok(false);
        }
        let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
        if self
            .target
            .as_ref()
            .is_none_or(|(t, _)| [t.width(), t.height()] != px)
        {
            let target = self
                .renderer
                .create_target(&device, px[0], px[1])
                .map_err(|e| e.to_string())?;
            let gl = self.state.adapter.get_info().backend == wgpu::Backend::Gl;
            let display = Display::new(&device, &target, gl && crate::platform::GL_COPY_VIA_BUFFER);
            let mut egui_renderer = self.state.renderer.write();
            match self.texture {
                Some(id) => egui_renderer.update_egui_texture_from_wgpu_texture(
                    &device,
                    display.view(),
                    wgpu::FilterMode::Nearest,
                    id,
                ),
                None => {
                    self.texture = Some(egui_renderer.register_native_texture(
                        &device,
                        display.view(),
                        wgpu::FilterMode::Nearest,
                    ))
                }
            }
            self.target = Some((target, display));
            self.sum = None;
        }
        let drawn = match frame.as_mut() {
            Some(frames) => self.draw_blurred(view, scene, &mut **frames),
            None => {
                self.draw_sharp(view, scene, version);
                Ok(())
            }
        };
        // Popped before any error returns: the scope must not outlive this frame.
        if let Some(e) = crate::platform::scope_error(scope.pop()) {
            return Err(format!("drawing the 3D view failed: {e}"));
        }
        drawn?;
        self.last = Some(key);
        Ok(true)
    }
}
