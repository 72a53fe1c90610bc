//! How long the viewer's CPU timeline takes to scrub and to re-simulate after an edit,
//! on the two-bombs scene at a chosen subdivision (a measurement, not a test):
//!
//! ```text
//! cargo run --release -p exploder-viewer --example resim_bench -- [n ...]
//! ```
//!
//! `n = 5` gives 91 850 fragments and `n = 6` 132 264 (the bunny has 3 674 triangles).

use std::path::Path;
use std::time::Instant;

use exploder_sim::LoadedScene;
use exploder_viewer::keyframes::DEFAULT_KEYFRAME_BUDGET;
use exploder_viewer::timeline::Timeline;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

fn main() -> Result<(), String> {
    let levels: Vec<u32> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let levels = if levels.is_empty() {
        vec![5, 6]
    } else {
        levels
    };
    let path = exploder_viewer::default_scene_path();
    let Ok(mut loaded) = LoadedScene::load(Path::new(&path)) else {
        eprintln!("cannot load {}", path.display());
        return Ok(());
    };
    println!("threads: {}", rayon::current_num_threads());
    for n in levels {
        loaded.scene.mesh.subdivision = n.into();
        let Ok(built) = loaded.build() else {
            eprintln!("cannot build n = {n}");
            return Ok(());
        };
        let scene = &loaded.scene;
        let frames = scene.frame_count();
        let last = frames - 1;
        let mut tl = Timeline::new(
            built.simulation,
            scene.simulation.substeps,
            frames,
            DEFAULT_KEYFRAME_BUDGET,
        );
        println!(
            "n = {n}: {} fragments, {frames} frames, keyframe every {} frame(s), {:.1} MiB each",
            tl.simulation().fragments.len(),
            tl.keyframes().interval(),
            tl.keyframes().at_or_before(0).map_or(0, |k| k.1.bytes()) as f64 / 1048576.0
        );
        let t = Instant::now();
        tl.seek(last)?;
        println!(
            "  first run to the end ({last} frames): {:.0} ms, RK4 step {:.2} ms",
            ms(t),
            tl.step_time().map_or(0.0, |d| d.as_secs_f64() * 1e3)
        );
        println!(
            "  keyframes: {} holding {:.0} MiB",
            tl.keyframes().len(),
            tl.keyframes().memory() as f64 / 1048576.0
        );
        scrub_and_edit(&mut tl, scene, last)?;
    }
    Ok(())
}

/// Scrubs `tl` to a few frames, then times the re-simulation after edits of the
/// bombs' durations while viewing the last frame (`last`) and a middle one.
fn scrub_and_edit(tl: &mut Timeline, scene: &exploder_sim::Scene, last: u64) -> Result<(), String> {
    let mut worst = 0.0f64;
    let mut sum = 0.0;
    let targets = [90, 30, 150, 5, 179, 0, 120, 61];
    for &f in &targets {
        let t = Instant::now();
        tl.seek(f.min(last))?;
        let m = ms(t);
        worst = worst.max(m);
        sum += m;
    }
    println!(
        "  scrub to {} frames: mean {:.1} ms, worst {:.1} ms",
        targets.len(),
        sum / targets.len() as f64,
        worst
    );
    // Edits while looking at the last frame.
    tl.seek(last)?;
    let (mut bombs, ball) = scene.dynamics();
    for (i, what) in [
        (1, "second bomb (t = 0.9 s)"),
        (0, "first bomb (t = 0.2 s)"),
    ] {
        bombs[i].duration *= 1.1;
        let t = Instant::now();
        let back = tl.set_dynamics(bombs.clone(), ball)?;
        tl.seek(last)?;
        println!(
            "  change ε of the {what} at frame {last}: back to frame {back}, re-simulated in {:.0} ms",
            ms(t)
        );
    }
    let mid = 72;
    tl.seek(mid)?;
    bombs[0].duration *= 1.1;
    let t = Instant::now();
    tl.set_dynamics(bombs.clone(), ball)?;
    tl.seek(mid)?;
    println!(
        "  change ε of the first bomb, view at frame {mid} (t = 1.2 s): {:.0} ms",
        ms(t)
    );
    Ok(())
}
