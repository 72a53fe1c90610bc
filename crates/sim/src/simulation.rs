//! A running simulation: fragments, bombs (given and spawned), the optional ball and
//! the step loop of docs/model.md §3–4.

use crate::ball_contact::{Ball, ball_contact};
use crate::bomb::Bomb;
use crate::collider::Collider;
use crate::collider_contact::{ColliderState, PassCounts, collider_contact};
use crate::fragments::Fragments;
use crate::ground_contact::{GroundStep, ground_contact};
use crate::physics::Physics;
use crate::rigid_window::{rigid_window, step_consts};
use crate::rk4_window::rk4_window;
use crate::spatial_order::SpatialOrder;
use crate::stage::StageTimes;
use crate::window_plan::StageBombs;

/// Fragments and everything that pushes them, advanced by fixed RK4 steps.
#[derive(Clone, Debug)]
pub struct Simulation {
    /// All fragments with their state.
    pub fragments: Fragments,
    /// Given bombs first, then bombs spawned by the ball in the order they appeared.
    bombs: Vec<Bomb>,
    given_bombs: usize,
    ball: Option<Ball>,
    /// Colliders of any shape (docs/model.md §8), each with its hit flags.
    colliders: Vec<ColliderState>,
    /// What the collider passes have done since time 0.
    collider_counts: PassCounts,
    step_size: f32,
    steps: u64,
    stage: StageBombs,
    /// The §5 extensions; paper mode unless set ([`Simulation::set_physics`]).
    physics: Physics,
    /// Whether blocks sum only the bombs that can reach them ([`Simulation::set_cull`]).
    cull: bool,
    /// The fragments in the order culled steps run them, made on the first one.
    spatial: Option<SpatialOrder>,
}

impl Simulation {
    /// A simulation at time 0 with step `h = step_size`.
    pub fn new(fragments: Fragments, bombs: Vec<Bomb>, ball: Option<Ball>, step_size: f32) -> Self {
        Self {
            fragments,
            given_bombs: bombs.len(),
            bombs,
            ball,
            colliders: Vec::new(),
            collider_counts: PassCounts::default(),
            step_size,
            steps: 0,
            stage: StageBombs::default(),
            physics: Physics::default(),
            cull: true,
            spatial: None,
        }
    }

    /// This simulation with `colliders` (docs/model.md §8), back at time 0.
    pub fn with_colliders(mut self, colliders: Vec<Collider>) -> Self {
        self.set_colliders(colliders);
        self
    }

    /// Replaces the colliders (the viewer's edits), back at time 0.
    pub fn set_colliders(&mut self, colliders: Vec<Collider>) {
        let n = self.fragments.len();
        self.colliders = colliders
            .into_iter()
            .map(|c| ColliderState::new(c, n))
            .collect();
        self.reset();
    }

    /// The colliders without their hit flags (to carry them into a new simulation).
    pub fn collider_list(&self) -> Vec<Collider> {
        self.colliders.iter().map(|c| c.collider.clone()).collect()
    }

    /// The colliders with their hit flags, in scene order.
    pub fn colliders(&self) -> &[ColliderState] {
        &self.colliders
    }

    /// What the collider passes have done since time 0 (tests, BVH nodes visited, hits,
    /// spawned bombs), summed over colliders.
    pub fn collider_counts(&self) -> PassCounts {
        self.collider_counts
    }

    /// Whether anything can spawn bombs during the run (a ball or a collider): then
    /// steps are taken one at a time.
    pub fn has_contacts(&self) -> bool {
        self.ball.is_some() || !self.colliders.is_empty()
    }

    /// Whether each block of fragments sums only the bombs whose reach can contain one
    /// of its vertices (on by default; the same bits either way, [`crate::reach_grid`]).
    /// Off is kept for the tests that prove it.
    pub fn set_cull(&mut self, cull: bool) {
        self.cull = cull;
        if !cull {
            self.spatial = None;
        }
    }

    /// Whether bombs are culled per block ([`Simulation::set_cull`]).
    pub fn cull(&self) -> bool {
        self.cull
    }

    /// This simulation with the extensions `physics` (docs/model.md §5), back at time 0.
    pub fn with_physics(mut self, physics: Physics) -> Self {
        self.set_physics(physics);
        self
    }

    /// Turns the extensions `physics` on or off (docs/model.md §5): the fragments get the state
    /// and constants they need, and the simulation goes back to time 0.
    pub fn set_physics(&mut self, physics: Physics) {
        self.physics = physics;
        self.fragments.set_physics(&physics);
        self.spatial = None;
        self.reset();
    }

    /// The §5 extensions in force.
    pub fn physics(&self) -> &Physics {
        &self.physics
    }

    /// The step `h`.
    pub fn step_size(&self) -> f32 {
        self.step_size
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time `s·h` (a product, docs/model.md §3).
    pub fn time(&self) -> f32 {
        self.steps as f32 * self.step_size
    }

    /// Every bomb: given ones, then spawned ones.
    pub fn bombs(&self) -> &[Bomb] {
        &self.bombs
    }

    /// The bombs of the scene.
    pub fn given_bombs(&self) -> &[Bomb] {
        &self.bombs[..self.given_bombs]
    }

    /// The bombs the ball has spawned so far, in order.
    pub fn spawned_bombs(&self) -> &[Bomb] {
        &self.bombs[self.given_bombs..]
    }

    /// The ball, if the scene has one.
    pub fn ball(&self) -> Option<&Ball> {
        self.ball.as_ref()
    }

    /// One step from `t` to `t + h`: RK4 for every fragment, then the ball contact pass,
    /// then each collider's (docs/model.md §8), then (§5.5) the ground contact. Returns the number of bombs spawned in this
    /// step. Paper mode takes the §3–4 path unchanged.
    pub fn step(&mut self) -> usize {
        let st = StageTimes::of_step(self.steps, self.step_size);
        self.stage.prepare_culled(&self.bombs, &st, self.cull);
        let ground = GroundStep::of(&self.physics, st.h);
        // Without contacts the ground contact follows each block's RK4 in registers.
        let contacts = self.has_contacts();
        let fused = if contacts { None } else { ground };
        let (stage, physics) = (&self.stage, &self.physics);
        let window = |frags: &mut Fragments| {
            if physics.is_paper() {
                rk4_window(frags, stage, &st);
            } else {
                rigid_window(frags, step_consts(stage, &st, physics, fused));
            }
        };
        if stage.culled() {
            spatial_order(&mut self.spatial, &self.fragments).run(&mut self.fragments, window);
        } else {
            window(&mut self.fragments);
        }
        let mut spawned = match &self.ball {
            Some(ball) => ball_contact(&mut self.fragments, ball, st.t1, &mut self.bombs),
            None => 0,
        };
        for c in &mut self.colliders {
            let counts = collider_contact(&mut self.fragments, c, &st, &mut self.bombs);
            spawned += counts.spawned as usize;
            let total = &mut self.collider_counts;
            total.tests += counts.tests;
            total.nodes += counts.nodes;
            total.hits += counts.hits;
            total.spawned += counts.spawned;
        }
        if let (Some(gs), true) = (&ground, contacts) {
            ground_contact(&mut self.fragments, gs);
        }
        self.steps += 1;
        spawned
    }

    /// The order culled steps run the fragments in ([`crate::spatial_order`]), once the
    /// first culled step has made it.
    pub fn spatial_order_made(&self) -> Option<&SpatialOrder> {
        self.spatial.as_ref().filter(|o| o.fits(&self.fragments))
    }

    /// Takes `n` steps.
    pub fn run_steps(&mut self, n: u64) {
        for _ in 0..n {
            self.step();
        }
    }

    /// Replaces the progress of the simulation with state computed elsewhere (the GPU
    /// engine's readback, a saved keyframe): fragment state by block, the rotational
    /// state (with rotation on), the bombs spawned so far and the number of steps taken.
    /// Hit flags are kept unless given.
    pub fn overwrite(
        &mut self,
        state: &[crate::fragments::StateBlock],
        spin: &[crate::fragments::SpinBlock],
        hit: Option<&[u8]>,
        spawned: &[Bomb],
        steps: u64,
    ) {
        self.fragments.state.copy_from_slice(state);
        self.fragments.spin.copy_from_slice(spin);
        if let Some(hit) = hit {
            self.fragments.hit.copy_from_slice(hit);
        }
        self.bombs.truncate(self.given_bombs);
        self.bombs.extend_from_slice(spawned);
        self.steps = steps;
    }

    /// Replaces the hit flags of collider `k` (the GPU engine's readback).
    pub fn overwrite_collider_hits(&mut self, k: usize, hit: &[u8]) {
        self.colliders[k].hit.copy_from_slice(hit);
    }

    /// Back to time 0: state zero, nothing hit, spawned bombs forgotten.
    pub fn reset(&mut self) {
        self.fragments.reset_state();
        let n = self.fragments.len();
        for c in &mut self.colliders {
            c.reset(n);
        }
        self.collider_counts = PassCounts::default();
        self.bombs.truncate(self.given_bombs);
        self.steps = 0;
    }
}

/// The order culled steps pack `frags` into blocks ([`crate::spatial_order`]), made the
/// first time it is needed and again when the fragments change shape.
fn spatial_order<'a>(
    order: &'a mut Option<SpatialOrder>,
    frags: &Fragments,
) -> &'a mut SpatialOrder {
    if !order.as_ref().is_some_and(|o| o.fits(frags)) {
        *order = Some(SpatialOrder::new(frags));
    }
    order.as_mut().expect("made above")
}
