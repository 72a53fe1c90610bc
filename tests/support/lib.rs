//! test support

pub mod cli;
pub mod files;
pub mod glb;
pub mod gpu;
pub mod js;
pub mod point_cache;
pub mod random_scene;
pub mod usd;
pub mod web;
pub mod web_site;
