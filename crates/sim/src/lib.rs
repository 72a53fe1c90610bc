//! # exploder-sim — the CPU reference of Exploder
//!
//! A pure-Rust implementation of the explosion model of `docs/model.md` (after the paper
//! "Exploding Object via Particle System"): meshes are loaded ([`mesh`]), cut into
//! `n²` rigid fragments per triangle ([`subdivide`]), pushed by point bombs
//! ([`bomb`], [`forces`]) through a classical RK4 integrator ([`rk4_step`], run over
//! every fragment by [`rk4_window`] with the bombs of [`window_plan`]) and hit by a ball
//! that spawns explosions where it touches ([`ball_contact`]) or by a moving mesh
//! ([`collider`], [`collider_contact`]). Scenes are TOML files
//! ([`scene`]).
//!
//! Every module that has a WGSL kernel in `shaders/` carries the kernel's name and is
//! written to read like it; it never shares code with the GPU path, so parity tests
//! compare two independent implementations.

pub mod ball_contact;
pub mod blocks;
pub mod bomb;
pub mod collider;
pub mod collider_contact;
pub mod contact;
pub mod diagnostics;
pub mod error;
pub mod forces;
pub mod fragments;
pub mod fuzz_targets;
pub mod geometry;
pub mod ground_contact;
pub mod inertia;
pub mod lanes;
pub mod mesh;
pub mod physics;
pub mod pose;
pub mod reach_grid;
pub mod rigid_step;
pub mod rigid_window;
pub mod rk4_step;
pub mod rk4_window;
pub mod scene;
pub mod simulation;
pub mod spatial_order;
pub mod spin_cap;
pub mod stage;
pub mod subdivide;
pub mod synthetic;
pub mod term_counts;
pub mod window_plan;

pub use ball_contact::Ball;
pub use bomb::Bomb;
pub use collider::Collider;
pub use error::{Result, SimError};
pub use fragments::Fragments;
pub use mesh::{LoadReport, Mesh};
pub use physics::{Ground, Mass, Physics};
pub use scene::{LoadedScene, Scene};
pub use simulation::Simulation;
