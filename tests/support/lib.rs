//! test support

pub mod cli;
pub mod files;
pub mod glb;
pub mod gpu;
pub mod js;
pub mod random_scene;
