//! The renderer with docs/model.md §5: rigid fragments are drawn from their rotated vertices
//! (`c + R(q̂)(r_j − m)`) and lit by their rotated normals, and the ground plane is
//! drawn where a scene has `[ground]` and nowhere else; a rigid frame drawn from the
//! GPU simulation's buffers is the CPU engine's picture.
//!
//! Without a GPU adapter these tests print a notice and pass, except in CI (`CI=true`)
//! where they fail.
#![allow(clippy::unwrap_used, missing_docs)]

use exploder_gpu::{GpuContext, GpuSimulation};
use exploder_render::compare::{Tolerance, diff};
use exploder_render::{CpuFragments, Image, Offscreen, View, gpu_bindings};
use exploder_sim::fragments::LANES;
use exploder_sim::scene::{GroundSpec, MassSpec, PhysicsSpec};
use exploder_sim::{Fragments, LoadedScene, Simulation};
use exploder_tests::gpu::{gpu, repo_root};
use glam::{Quat, Vec3};

const WIDTH: u32 = 160;
const HEIGHT: u32 = 120;

/// The golden tests' tolerance: mean channel difference ≤ 0.1 of 255, at most 5 pixels
/// differing by more than 24.
const SAME: Tolerance = Tolerance {
    mean_abs: 0.1,
    threshold: 24,
    over_fraction: 5.5 / (WIDTH * HEIGHT) as f64,
};

/// The two-bombs scene's bunny, unsubdivided, with `physics` and `ground`.
fn scene(
    physics: Option<PhysicsSpec>,
    ground: Option<GroundSpec>,
) -> (LoadedScene, Simulation, (Vec3, Vec3)) {
    let mut loaded = LoadedScene::load(&repo_root().join("assets/scenes/two_bombs.toml")).unwrap();
    loaded.scene.mesh.subdivision = 1.into();
    loaded.scene.physics = physics;
    loaded.scene.ground = ground;
    let built = loaded.build().unwrap();
    (loaded, built.simulation, built.mesh.bounds())
}

fn offscreen(ctx: &GpuContext, loaded: &LoadedScene, bounds: (Vec3, Vec3)) -> Offscreen {
    let view = View::for_scene(&loaded.scene, bounds, WIDTH as f32 / HEIGHT as f32);
    Offscreen::new(&ctx.adapter, &ctx.device, WIDTH, HEIGHT, view, 1).unwrap()
}

fn draw(ctx: &GpuContext, off: &mut Offscreen, fragments: &Fragments) -> Image {
    let frags = CpuFragments::new(&ctx.device, &off.renderer, fragments);
    off.render(&ctx.device, &ctx.queue, frags.bindings(), &[])
        .unwrap()
}

#[test]
fn a_rotated_fragment_is_drawn_as_its_rotated_triangle() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let rigid = PhysicsSpec {
        rotation: true,
        ..PhysicsSpec::default()
    };
    let (loaded, mut sim, bounds) = scene(Some(rigid), None);
    let f = &mut sim.fragments;
    assert!(f.rotates());
    // Every fragment turned about its own axis by its own angle (stored unnormalised,
    // as RK4 leaves it between steps), and moved a little.
    for i in 0..f.len() {
        let k = i as f32;
        let axis = Vec3::new(k.sin(), 1.0, (0.7 * k).cos()).normalize();
        let q = Quat::from_axis_angle(axis, 0.5 + (k * 0.37) % 2.5) * 1.2;
        let x = Vec3::new(0.02 * (k * 0.11).sin(), 0.0, 0.0);
        f.set_state(i, x, Vec3::ZERO);
        f.set_spin(i, q, Vec3::ZERO);
    }
    let turned: Vec<[Vec3; 3]> = (0..f.len()).map(|i| f.vertices(i)).collect();
    let mut off = offscreen(ctx, &loaded, bounds);
    let rotated = draw(ctx, &mut off, &sim.fragments);
    // The same triangles as paper-mode fragments at rest.
    let reference = draw(ctx, &mut off, &Fragments::from_triangles(&turned));
    let d = diff(&rotated, &reference, SAME.threshold).unwrap();
    assert!(
        SAME.accepts(&d),
        "rotated draw differs from its triangles: {d:?}"
    );
    // And it is not the unrotated mesh (the spin buffer was used).
    let mut still = sim.fragments.clone();
    still.spin.fill(Default::default());
    let unrotated = draw(ctx, &mut off, &still);
    let d = diff(&rotated, &unrotated, SAME.threshold).unwrap();
    assert!(d.over_fraction > 0.02, "rotation changed too little: {d:?}");
}

#[test]
fn rotation_on_at_rest_draws_the_paper_image() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (paper_scene, paper, bounds) = scene(None, None);
    let rigid = PhysicsSpec {
        rotation: true,
        ..PhysicsSpec::default()
    };
    let (_, rigid, _) = scene(Some(rigid), None);
    let mut off = offscreen(ctx, &paper_scene, bounds);
    let a = draw(ctx, &mut off, &paper.fragments);
    let b = draw(ctx, &mut off, &rigid.fragments);
    let d = diff(&a, &b, SAME.threshold).unwrap();
    assert!(SAME.accepts(&d), "identity spin changes the picture: {d:?}");
}

#[test]
fn the_ground_is_drawn_where_the_scene_has_one() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let (plain_scene, plain, bounds) = scene(None, None);
    let ground = GroundSpec {
        height: bounds.0.y,
        ..GroundSpec::default()
    };
    let (ground_scene, _, _) = scene(None, Some(ground));
    let mut plain_off = offscreen(ctx, &plain_scene, bounds);
    let mut ground_off = offscreen(ctx, &ground_scene, bounds);
    assert_eq!(ground_off.view.style.ground, Some(bounds.0.y));
    let without = draw(ctx, &mut plain_off, &plain.fragments);
    let with = draw(ctx, &mut ground_off, &plain.fragments);
    // The camera looks down on the bunny: the bottom rows show the floor in front of
    // it, lighter than the background; the top rows (sky) do not change.
    let luma = |img: &Image, x: u32, y: u32| {
        let p = &img.rgba[((y * img.width + x) * 4) as usize..][..3];
        p.iter().map(|&c| u32::from(c)).sum::<u32>()
    };
    let (x, y) = (WIDTH / 2, HEIGHT - 4);
    assert!(
        luma(&with, x, y) > luma(&without, x, y) + 30,
        "no floor under the bunny: {} vs {}",
        luma(&with, x, y),
        luma(&without, x, y)
    );
    for x in (0..WIDTH).step_by(7) {
        assert_eq!(luma(&with, x, 1), luma(&without, x, 1), "sky at x = {x}");
    }
}

/// The two-bombs bunny with rotation, mass ∝ area, gravity and drag, 1.2 s in (both
/// bombs have pushed), drawn
/// from the GPU simulation's own buffers and from the CPU engine's state: the same
/// picture (the engines agree to 1e-4 of the radius, under a pixel here), while the
/// frame with every fragment unrotated differs.
#[test]
fn gpu_and_cpu_rigid_frames_are_the_same_picture() {
    let Some(lock) = gpu() else { return };
    let ctx: &GpuContext = &lock;
    let rigid = PhysicsSpec {
        rotation: true,
        mass: MassSpec::Area,
        gravity: [0.0, -0.5, 0.0],
        drag: 0.1,
        angular_drag: 0.1,
        ..PhysicsSpec::default()
    };
    let (loaded, sim, bounds) = scene(Some(rigid), None);
    let steps = loaded.scene.steps_until(1.2);
    let mut gpu_sim = GpuSimulation::new(ctx, &sim).unwrap();
    gpu_sim.run_steps(steps).unwrap();
    gpu_sim.wait_idle().unwrap();
    let mut cpu = sim.clone();
    cpu.run_steps(steps);
    let mut off = offscreen(ctx, &loaded, bounds);
    let bindings = gpu_bindings(&ctx.device, &off.renderer, &gpu_sim);
    let from_gpu = off.render(&ctx.device, &ctx.queue, &bindings, &[]).unwrap();
    let from_cpu = draw(ctx, &mut off, &cpu.fragments);
    // Edge pixels may flip where a vertex moved by a rounding error: a few more than
    // the golden tolerance allows.
    let close = Tolerance {
        mean_abs: 0.5,
        threshold: 48,
        over_fraction: 0.005,
    };
    let d = diff(&from_gpu, &from_cpu, close.threshold).unwrap();
    assert!(close.accepts(&d), "GPU and CPU frames differ: {d:?}");
    // The same positions with every orientation reset to the identity.
    let mut still = cpu.fragments.clone();
    for block in &mut still.spin {
        block.q = [[0.0; LANES], [0.0; LANES], [0.0; LANES], [1.0; LANES]];
    }
    let unrotated = draw(ctx, &mut off, &still);
    let d = diff(&from_cpu, &unrotated, close.threshold).unwrap();
    assert!(!close.accepts(&d), "the fragments barely turned: {d:?}");
}
