//! Renders a scene at a few times with the CPU engine and writes PNGs: a quick look at
//! the renderer without the command line.
//!
//! `cargo run -p exploder-render --example snapshot -- SCENE OUT_DIR WxH T1 T2 ...`

use std::path::PathBuf;

use exploder_gpu::{BackendChoice, GpuContext};
use exploder_render::output::write_png;
use exploder_render::{CpuFragments, Offscreen, View, frame_spheres};
use exploder_sim::LoadedScene;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let usage = "usage: snapshot SCENE OUT_DIR WxH T1 [T2 ...]";
    let scene_path = PathBuf::from(args.next().ok_or(usage)?);
    let out = PathBuf::from(args.next().ok_or(usage)?);
    let size = args.next().ok_or(usage)?;
    let (w, h) = size.split_once('x').ok_or(usage)?;
    let (w, h): (u32, u32) = (w.parse()?, h.parse()?);
    let times: Vec<f32> = args.map(|t| t.parse()).collect::<Result<_, _>>()?;
    let loaded = LoadedScene::load(&scene_path)?;
    let built = loaded.build()?;
    let ctx = GpuContext::new(BackendChoice::Auto)?;
    println!("adapter {}", ctx.summary);
    let bounds = built.mesh.bounds();
    let view = View {
        fragment_area: built.mean_fragment_area(),
        ..View::for_scene(&loaded.scene, bounds, w as f32 / h as f32)
    };
    let mut off = Offscreen::new(&ctx.adapter, &ctx.device, w, h, view, 1)?;
    let mut sim = built.simulation;
    let frags = CpuFragments::new(&ctx.device, &off.renderer, &sim.fragments);
    std::fs::create_dir_all(&out)?;
    for t in times {
        let target = loaded.scene.steps_until(t);
        sim.run_steps(target.saturating_sub(sim.steps()));
        frags.upload_state(&ctx.queue, &sim.fragments);
        let spheres = frame_spheres(
            &off.view.style,
            off.view.scale(),
            sim.time(),
            sim.given_bombs(),
            |i| loaded.scene.bomb_color(i),
            sim.spawned_bombs(),
            sim.ball(),
        );
        let start = std::time::Instant::now();
        let image = off.render(&ctx.device, &ctx.queue, frags.bindings(), &spheres)?;
        let path = out.join(format!("t{t:.2}.png"));
        write_png(&image, &path)?;
        println!(
            "{} ({:.1} ms)",
            path.display(),
            start.elapsed().as_secs_f64() * 1e3
        );
    }
    Ok(())
}
