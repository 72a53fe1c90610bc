//! What the user does: keys, dropped files, the Files section, the mouse in the view.

use std::path::Path;
use std::sync::Arc;

use egui::{Color32, Key, Modifiers, Stroke};
use exploder_gpu::GpuContext;
use exploder_render::{Style, View, frame_colliders, frame_spheres};

use super::ExploderApp;
use super::blur::TimelineSubFrames;
use crate::document::{FileKind, moved_to, with_mesh, write_scene};
use crate::export::{ExportJob, ExportSpec};
use crate::panels::bombs::{color32, remove_bomb};
use crate::panels::files::FileAction;
use crate::pending::Pending;
use crate::viewport::{DrawSource, Frame, Marker, Overlays, ViewAction};

/// Pick radius of a marker, as a multiple of its drawn radius.
const GRAB_SCALE: f32 = 1.8;

impl ExploderApp {
    /// Space, arrows, R, F, Delete — unless a text field has the keyboard.
    pub(super) fn handle_keys(&mut self, ctx: &egui::Context) {
        if ctx.egui_wants_keyboard_input() {
            return;
        }
        let pressed = |key| ctx.input_mut(|i| i.consume_key(Modifiers::NONE, key));
        if pressed(Key::Space) {
            self.toggle_play();
        }
        if pressed(Key::ArrowRight) {
            self.step_frames(1);
        }
        if pressed(Key::ArrowLeft) {
            self.step_frames(-1);
        }
        if pressed(Key::R) {
            self.reset_time();
        }
        if pressed(Key::F) {
            let aspect = self.viewport.aspect();
            self.viewport.camera.frame(self.applied.bounds, aspect);
        }
        if (pressed(Key::Delete) || pressed(Key::Backspace))
            && let Some(s) = self.selected
        {
            remove_bomb(&mut self.doc.scene, &mut self.selected, s);
        }
    }

    /// Opens the last file dropped on the window.
    pub(super) fn handle_dropped_files(&mut self, ctx: &egui::Context) {
        let dropped = ctx.input(|i| i.raw.dropped_files.clone());
        if dropped.is_empty() {
            return;
        }
        // A browser gives names and bytes, not paths: read them, then open as a page does.
        if let Some(read) = crate::platform::read_dropped(&dropped) {
            self.dropped_read = Some(read);
            self.receive_reads();
            return;
        }
        if let Some(path) = dropped.last().map(|f| f.path().to_owned()) {
            self.files.open = path.display().to_string();
            self.open(&path);
        }
    }

    /// Play / pause; playing from the last frame starts over.
    pub fn toggle_play(&mut self) {
        let last = self.doc.scene.frame_count().saturating_sub(1);
        if !self.playing && self.target >= last {
            self.target = 0;
        }
        self.playing = !self.playing;
        self.play_accum = 0.0;
    }

    /// Back to time 0, paused.
    pub fn reset_time(&mut self) {
        self.playing = false;
        self.target = 0;
    }

    /// Steps `n` frames (negative: back), paused.
    pub fn step_frames(&mut self, n: i64) {
        self.playing = false;
        let f = (self.target as i64 + n).max(0) as u64;
        self.set_target_frame(f);
    }

    /// Opens a scene (`.toml`) or a mesh (keeping the bombs); a failure is shown and
    /// the current scene stays.
    pub fn open(&mut self, path: &Path) -> bool {
        match FileKind::of(path) {
            Ok(FileKind::Scene) => match exploder_sim::LoadedScene::load(path) {
                Ok(loaded) => {
                    self.files.save = path.display().to_string();
                    self.selected = None;
                    let ok = self.try_replace(loaded, &path.display().to_string(), true);
                    if ok {
                        self.selected = (!self.doc.scene.bombs.is_empty()).then_some(0);
                    }
                    ok
                }
                Err(e) => {
                    self.error = Some(format!(
                        "could not open {} (kept the previous scene): {e}",
                        path.display()
                    ));
                    false
                }
            },
            Ok(FileKind::Mesh) => {
                let candidate = with_mesh(&self.doc, path);
                self.try_replace(candidate, &path.display().to_string(), true)
            }
            Err(e) => {
                self.error = Some(e);
                false
            }
        }
    }

    /// Saves the scene, with the current camera, as TOML at `path`; mesh paths are
    /// rewritten relative to the new file.
    pub fn save(&mut self, path: &Path) -> bool {
        let mut moved = moved_to(&self.doc, path);
        moved.scene.camera = Some(self.viewport.camera.spec());
        let result = moved
            .scene
            .validate(path)
            .map_err(|e| e.to_string())
            .and_then(|()| write_scene(&moved));
        match result {
            Ok(()) => {
                // The same colliders, their paths now relative to the new file.
                if self.applied.colliders == self.doc.scene.colliders {
                    self.applied.colliders = moved.scene.colliders.clone();
                }
                self.doc = moved;
                self.files.save = path.display().to_string();
                self.error = None;
                self.info = Some(format!("Saved {}", path.display()));
                true
            }
            Err(e) => {
                self.error = Some(format!("could not save: {e}"));
                false
            }
        }
    }

    pub(super) fn file_action(&mut self, action: FileAction, ctx: &egui::Context) {
        match action {
            FileAction::Open(p) => {
                self.open(&p);
            }
            FileAction::Save(p) => {
                self.save(&p);
            }
            FileAction::Export(dir) => self.start_export(dir, false, Some(ctx.clone())),
            FileAction::ExportReplacing(dir) => self.start_export(dir, true, Some(ctx.clone())),
            FileAction::CancelExport => {
                if let Some(e) = &self.export {
                    e.cancel();
                }
            }
        }
    }

    /// Starts exporting every frame as PNG into `dir` on a background thread; frames
    /// that exist there are replaced only when `overwrite`.
    pub fn start_export(
        &mut self,
        dir: std::path::PathBuf,
        overwrite: bool,
        repaint: Option<egui::Context>,
    ) {
        let scene = &self.doc.scene;
        let render = scene.render.clone().unwrap_or_default();
        let bounds = self.applied.bounds;
        let view = View {
            camera: self.viewport.camera.to_camera(bounds),
            style: Style {
                ground: scene.ground.as_ref().map(|g| g.height),
                ..Style::from_spec(&render)
            },
            bounds,
            look: self.applied.look.clone(),
            fragment_area: self.applied.fragment_area,
        };
        let mut start = self.engine.start().clone();
        start.reset();
        let spec = ExportSpec {
            dir,
            size: [render.width, render.height],
            frames: scene.frame_count(),
            scene: scene.clone(),
            start,
            view,
            device: self.viewport.render_state().map(|r| {
                Arc::new(GpuContext::from_existing(
                    r.instance.clone(),
                    r.adapter.clone(),
                    r.device.clone(),
                    r.queue.clone(),
                ))
            }),
            overwrite,
        };
        self.info = Some(format!(
            "Exporting {} frames to {}",
            spec.frames,
            spec.dir.display()
        ));
        self.export = Some(ExportJob::start(spec, repaint));
    }

    /// The running or last export.
    pub fn export_job(&self) -> Option<&ExportJob> {
        self.export.as_ref()
    }

    /// The 3D view and what the mouse did in it.
    pub(super) fn central(&mut self, ui: &mut egui::Ui) {
        let bounds = self.applied.bounds;
        let scene = &self.doc.scene;
        let view = View {
            camera: self.viewport.camera.to_camera(bounds),
            style: Style::of_scene(scene),
            bounds,
            look: self.applied.look.clone(),
            fragment_area: self.applied.fragment_area,
        };
        let time = self.engine.frame() as f32 / scene.simulation.fps;
        let (given, ball) = &self.applied.dynamics;
        let spheres = frame_spheres(
            &view.style,
            view.scale(),
            time,
            given,
            |i| scene.bomb_color(i),
            &self.spawned,
            ball.as_ref(),
        );
        let marker_radius = view.style.marker_radius * view.scale() * GRAB_SCALE;
        let mut markers: Vec<Marker> = scene
            .bombs
            .iter()
            .enumerate()
            .map(|(index, b)| Marker {
                index,
                centre: glam::Vec3::from_array(b.position),
                radius: marker_radius,
            })
            .collect();
        markers.extend(self.collider_markers());
        let blur = self.view_blur();
        let colliders = self.engine.start().colliders().iter();
        let colliders = frame_colliders(time, colliders.map(|c| &c.collider), |i| {
            scene.collider_color(i)
        });
        let overlays = Overlays {
            spheres: &spheres,
            colliders: &colliders,
        };
        let actions = match blur {
            Some(blur) => {
                let ids = (self.scene_key, self.version);
                let mut subs = TimelineSubFrames::new(
                    scene,
                    &mut self.engine,
                    blur,
                    ids,
                    &mut self.sub_frames_drawn,
                );
                let frame = Frame::Blurred(&mut subs);
                self.viewport.ui(ui, &view, overlays, frame, &markers)
            }
            None => {
                let engine = self.engine.engine();
                let source = match engine.gpu() {
                    None => DrawSource::Cpu {
                        fragments: &engine.cpu().fragments,
                        key: self.scene_key,
                        version: self.version,
                    },
                    Some((_, g)) => DrawSource::Gpu {
                        sim: g,
                        generation: (self.scene_key << 20) ^ engine.generation(),
                        version: self.version,
                    },
                };
                let frame = Frame::Sharp(Some(source));
                self.viewport.ui(ui, &view, overlays, frame, &markers)
            }
        };
        self.overlay(ui, &markers);
        for a in actions {
            self.view_action(a);
        }
    }

    fn view_action(&mut self, action: ViewAction) {
        match action {
            // Markers past the bombs are the colliders' ([`Self::collider_markers`]).
            ViewAction::Select(i) if i < self.doc.scene.bombs.len() => self.select_bomb(Some(i)),
            ViewAction::Select(_) => {}
            ViewAction::Move(i, p) => {
                let bombs = self.doc.scene.bombs.len();
                match self.doc.scene.bombs.get_mut(i) {
                    Some(b) => b.position = p.to_array(),
                    None => self.move_collider(i - bombs, p),
                }
            }
            ViewAction::Place(ray) => match self.engine.fragments_later() {
                Ok(fut) => {
                    self.pick = Some(super::reads::Pick {
                        ray,
                        now: self.engine.frame() as f32 / self.doc.scene.simulation.fps,
                        fragments: Pending::new(fut),
                    });
                    self.place_when_read();
                }
                Err(e) => self.error = Some(format!("could not read the fragments back: {e}")),
            },
        }
    }

    /// Rings around the markers (bombs inside the mesh stay findable), the selected
    /// one highlighted; the help line; the renderer's error or its draw path's notice; a
    /// drop hint.
    fn overlay(&self, ui: &egui::Ui, markers: &[Marker]) {
        let rect = self.viewport.rect();
        let painter = ui.painter_at(rect);
        let bounds = self.applied.bounds;
        for m in markers {
            let Some(c) = self.viewport.screen_pos(bounds, m.centre) else {
                continue;
            };
            let edge = self.viewport.camera.eye() - m.centre;
            let side = edge.cross(glam::Vec3::Y).normalize_or(glam::Vec3::X) * m.radius;
            let r = self
                .viewport
                .screen_pos(bounds, m.centre + side)
                .map_or(8.0, |e| (e - c).length())
                .clamp(5.0, 80.0);
            let color = color32(self.marker_color(m.index));
            if self.selected == Some(m.index) {
                painter.circle_stroke(c, r + 3.0, Stroke::new(2.5, Color32::WHITE));
            }
            painter.circle_stroke(c, r, Stroke::new(1.5, color));
        }
        let help = "Click the mesh: add a bomb · drag a marker: move it · drag: orbit · Shift/middle-drag: pan · \
                    wheel: zoom · F: frame · Space: play · Left/Right: step · R: reset";
        let font = egui::FontId::proportional(13.0);
        let galley = painter.layout(
            help.to_owned(),
            font.clone(),
            Color32::from_gray(210),
            rect.width() - 16.0,
        );
        let help_rect = egui::Rect::from_min_size(rect.min + egui::vec2(8.0, 6.0), galley.size());
        painter.rect_filled(help_rect.expand(3.0), 3.0, Color32::from_black_alpha(110));
        painter.galley(help_rect.min, galley, Color32::from_gray(210));
        let pos = egui::pos2(rect.min.x + 8.0, help_rect.max.y + 8.0);
        if let Some(e) = self.viewport.error() {
            painter.text(
                pos,
                egui::Align2::LEFT_TOP,
                e,
                font,
                ui.visuals().error_fg_color,
            );
        } else if let Some(notice) = self.viewport.notice() {
            painter.text(
                pos,
                egui::Align2::LEFT_TOP,
                notice,
                font,
                ui.visuals().warn_fg_color,
            );
        }
        if ui.input(|i| !i.raw.hovered_files.is_empty()) {
            painter.rect_filled(rect, 0.0, Color32::from_black_alpha(140));
            painter.text(
                rect.center(),
                egui::Align2::CENTER_CENTER,
                "Drop a scene (.toml) or a mesh to open it",
                egui::FontId::proportional(22.0),
                Color32::WHITE,
            );
        }
    }
}
