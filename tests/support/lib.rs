//! test support

pub mod files;
pub mod gpu;
pub mod random_scene;
