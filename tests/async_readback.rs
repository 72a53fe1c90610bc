//! The async readbacks (what the web awaits) give the same bytes as the blocking ones
//! (what native code calls), with the CPU engine and the GPU engine, and a raw buffer
//! read the same way both ways: the blocking forms wait for the async definitions.
#![allow(clippy::unwrap_used, missing_docs)]

use std::sync::{Arc, Mutex, OnceLock};

use exploder_engine::Engine;
use exploder_gpu::platform::wait;
use exploder_gpu::readback::{read_buffer, read_buffer_async};
use exploder_gpu::{BackendChoice, GpuContext, GpuError};
use exploder_sim::fragments::Fragments;
use exploder_sim::{Bomb, LoadedScene, Simulation};
use exploder_tests::gpu::{in_ci, repo_root};

/// Simulated time: the ball of `ball_collision.toml` reaches the bunny and spawns
/// bombs before it.
const SECONDS: f32 = 0.6;

/// What one engine reads back, as bytes.
#[derive(Debug, PartialEq)]
struct Readback {
    state: Vec<u8>,
    hit: Vec<u8>,
    corners: Vec<u8>,
    spawned: usize,
    bombs: Vec<u8>,
    downloaded_steps: u64,
    downloaded_state: Vec<u8>,
}

fn state_bytes(f: &Fragments) -> Vec<u8> {
    f.state
        .iter()
        .flat_map(|s| {
            s.x.iter()
                .chain(&s.u)
                .flatten()
                .flat_map(|v| v.to_le_bytes())
        })
        .collect()
}

fn bomb_bytes(bombs: &[Bomb]) -> Vec<u8> {
    bombs
        .iter()
        .flat_map(|b| {
            b.origin
                .into_iter()
                .chain([b.start, b.duration, b.a, b.b, b.c, b.expansion])
                .flat_map(f32::to_le_bytes)
        })
        .collect()
}

fn f32_bytes(v: &[f32]) -> Vec<u8> {
    v.iter().flat_map(|x| x.to_le_bytes()).collect()
}

fn read_blocking(engine: &mut Engine) -> Readback {
    let f = engine.fragments().unwrap();
    let (state, hit) = (state_bytes(&f), f.hit.clone());
    drop(f);
    let corners = f32_bytes(&engine.corners().unwrap());
    let spawned = engine.spawned_bomb_count().unwrap();
    let bombs = bomb_bytes(&engine.spawned_bombs().unwrap());
    let sim = engine.download().unwrap();
    Readback {
        state,
        hit,
        corners,
        spawned,
        bombs,
        downloaded_steps: sim.steps(),
        downloaded_state: state_bytes(&sim.fragments),
    }
}

async fn read_async(engine: &mut Engine) -> Result<Readback, GpuError> {
    let f = engine.fragments_async().await?;
    let (state, hit) = (state_bytes(&f), f.hit.clone());
    drop(f);
    let corners = f32_bytes(&engine.corners_async().await?);
    let spawned = engine.spawned_bomb_count_async().await?;
    let bombs = bomb_bytes(&engine.spawned_bombs_async().await?);
    let sim = engine.download_async().await?;
    Ok(Readback {
        state,
        hit,
        corners,
        spawned,
        bombs,
        downloaded_steps: sim.steps(),
        downloaded_state: state_bytes(&sim.fragments),
    })
}

fn scene() -> (Simulation, u64) {
    let path = repo_root().join("assets/scenes/ball_collision.toml");
    let loaded = LoadedScene::load(&path).unwrap();
    (
        loaded.build().unwrap().simulation,
        loaded.scene.steps_until(SECONDS),
    )
}

/// A device made through the async path (`GpuContext::new_async`), one test at a time;
/// `None` with a notice when there is no adapter outside CI.
fn context() -> Option<(Arc<GpuContext>, std::sync::MutexGuard<'static, ()>)> {
    static TURN: Mutex<()> = Mutex::new(());
    static CTX: OnceLock<Option<Arc<GpuContext>>> = OnceLock::new();
    let turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
    let ctx = CTX.get_or_init(
        || match wait("test", GpuContext::new_async(BackendChoice::Auto)) {
            Ok(ctx) => {
                eprintln!("GPU tests on {}", ctx.summary);
                Some(Arc::new(ctx))
            }
            Err(e) if in_ci() => panic!("CI=true and no GPU adapter: {e}"),
            Err(e) => {
                eprintln!("SKIPPED: no GPU adapter ({e})");
                None
            }
        },
    );
    ctx.clone().map(|c| (c, turn))
}

/// Both forms agree byte for byte, and what they read is the run's: corners as
/// `Fragments::vertices` gives them, bombs spawned, the steps taken.
fn check_both_ways(mut engine: Engine, sim: &Simulation, steps: u64) {
    engine.run_steps(steps).unwrap();
    let blocking = read_blocking(&mut engine);
    let asynchronous = wait("test", read_async(&mut engine)).unwrap();
    assert!(
        blocking == asynchronous,
        "{} engine: async readback differs",
        engine.name()
    );
    let n = sim.fragments.len();
    assert!(n > 0);
    assert_eq!(blocking.corners.len(), n * 9 * 4);
    assert_eq!(blocking.downloaded_steps, steps);
    assert_eq!(blocking.downloaded_state, blocking.state);
    assert!(
        blocking.spawned > 0,
        "the ball spawned no bombs in {SECONDS} s"
    );
    assert_eq!(blocking.bombs.len(), blocking.spawned * 9 * 4);
    let f = engine.fragments().unwrap();
    let expected: Vec<f32> = (0..n)
        .flat_map(|i| f.vertices(i))
        .flat_map(|v| v.to_array())
        .collect();
    assert_eq!(blocking.corners, f32_bytes(&expected));
    assert_ne!(blocking.state, state_bytes(&sim.fragments), "nothing moved");
}

#[test]
fn cpu_engine_reads_the_same_bytes_async_and_blocking() {
    let (sim, steps) = scene();
    check_both_ways(Engine::cpu_engine(sim.clone()), &sim, steps);
}

#[test]
fn gpu_engine_reads_the_same_bytes_async_and_blocking() {
    let Some((ctx, _turn)) = context() else {
        return;
    };
    let (sim, steps) = scene();
    let engine = Engine::with_context(Some(ctx), &sim).unwrap();
    assert_eq!(engine.name(), "gpu");
    check_both_ways(engine, &sim, steps);
}

#[test]
fn a_buffer_reads_the_same_bytes_async_and_blocking() {
    let Some((ctx, _turn)) = context() else {
        return;
    };
    let pattern: Vec<u8> = (0..=255u8).collect();
    let buf = ctx.device.create_buffer(&wgpu_desc(pattern.len() as u64));
    ctx.queue.write_buffer(&buf, 0, &pattern);
    let (d, q, e) = (&ctx.device, &ctx.queue, &ctx.errors);
    let blocking = read_buffer(d, q, e, &buf, 8, 64).unwrap();
    let asynchronous = wait("test", read_buffer_async(d, q, e, &buf, 8, 64)).unwrap();
    assert_eq!(blocking, pattern[8..72]);
    assert_eq!(asynchronous, pattern[8..72]);
    let unaligned = wait("test", read_buffer_async(d, q, e, &buf, 2, 64));
    assert!(
        matches!(unaligned, Err(GpuError::Readback(_))),
        "{unaligned:?}"
    );
    assert_eq!(read_buffer(d, q, e, &buf, 2, 64), unaligned);
}

fn wgpu_desc(size: u64) -> wgpu::BufferDescriptor<'static> {
    wgpu::BufferDescriptor {
        label: Some("async readback test"),
        size,
        usage: wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    }
}
