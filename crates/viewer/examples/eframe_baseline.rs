//! What an empty eframe window costs on this machine: one label, repainted 200 times
//! at 1280×720 (or `SIZE` pixels wide, 16:9), on the same wgpu setup as the viewer.
//! The viewer's frame time cannot beat this; on a software adapter it is most of it.
//!
//! ```text
//! cargo run --release -p exploder-viewer --example eframe_baseline
//! ```

use std::process::ExitCode;
use std::time::{Duration, Instant};

struct Baseline {
    frames: u32,
    last: Instant,
    total: Duration,
}

/// Frames measured (after 10 to warm up).
const FRAMES: u32 = 200;

impl eframe::App for Baseline {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let now = Instant::now();
        if self.frames > 10 {
            self.total += now - self.last;
        }
        self.last = now;
        self.frames += 1;
        egui::CentralPanel::default().show(ui, |ui| ui.label(format!("frame {}", self.frames)));
        ui.ctx().request_repaint();
        if self.frames == FRAMES {
            let mean = self.total.as_secs_f64() / f64::from(FRAMES - 11);
            eprintln!(
                "empty eframe window: mean frame {:.1} ms ({:.1} fps)",
                mean * 1e3,
                1.0 / mean
            );
            ui.ctx().send_viewport_cmd(egui::ViewportCommand::Close);
        }
    }
}

fn main() -> ExitCode {
    let width: f32 = std::env::var("SIZE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1280.0);
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default().with_inner_size([width, width * 0.5625]),
        ..Default::default()
    };
    let app = Baseline {
        frames: 0,
        last: Instant::now(),
        total: Duration::ZERO,
    };
    match eframe::run_native("eframe baseline", native, Box::new(|_| Ok(Box::new(app)))) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
