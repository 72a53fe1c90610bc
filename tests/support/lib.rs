//! test support

pub mod gpu;
pub mod random_scene;
