//! Times the renderer alone (no simulation, no PNG): a scene at time 0 drawn `N`
//! times at `WxH`, with readback.
//!
//! `cargo run --release -p exploder-render --example bench_render -- SCENE WxH N`

use std::path::PathBuf;
use std::time::Instant;

use exploder_gpu::{BackendChoice, GpuContext};
use exploder_render::{CpuFragments, Offscreen, View, frame_spheres};
use exploder_sim::LoadedScene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: bench_render SCENE WxH N";
    let loaded = LoadedScene::load(&PathBuf::from(args.next().ok_or(usage)?))?;
    let size = args.next().ok_or(usage)?;
    let (w, h) = size.split_once('x').ok_or(usage)?;
    let (w, h): (u32, u32) = (w.parse()?, h.parse()?);
    let n: u32 = args.next().ok_or(usage)?.parse()?;
    let built = loaded.build()?;
    let ctx = GpuContext::new(BackendChoice::Auto)?;
    let view = View {
        fragment_area: built.mean_fragment_area(),
        ..View::for_scene(&loaded.scene, built.mesh.bounds(), w as f32 / h as f32)
    };
    let mut off = match std::env::var("SAMPLES").ok().and_then(|s| s.parse().ok()) {
        Some(samples) => Offscreen::with_samples(&ctx.device, samples, w, h, view, 1)?,
        None => Offscreen::new(&ctx.adapter, &ctx.device, w, h, view, 1)?,
    };
    let sim = built.simulation;
    let frags = CpuFragments::new(&ctx.device, &off.renderer, &sim.fragments);
    let spheres = frame_spheres(
        &off.view.style,
        off.view.scale(),
        0.0,
        sim.given_bombs(),
        |i| loaded.scene.bomb_color(i),
        &[],
        sim.ball(),
    );
    off.render(&ctx.device, &ctx.queue, frags.bindings(), &spheres)?;
    let start = Instant::now();
    for _ in 0..n {
        frags.upload_state(&ctx.queue, &sim.fragments);
        off.render(&ctx.device, &ctx.queue, frags.bindings(), &spheres)?;
    }
    let ms = start.elapsed().as_secs_f64() * 1e3 / n.max(1) as f64;
    println!(
        "{} fragments, {w}×{h}, {} samples, {}: {ms:.1} ms/frame",
        sim.fragments.len(),
        off.renderer.samples(),
        ctx.summary
    );
    Ok(())
}
