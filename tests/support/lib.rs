//! test support

pub mod files;
pub mod gpu;
pub mod js;
pub mod random_scene;
