//! The numbers a scene must reject (docs/model.md §6), each named by its key.

use std::path::Path;

use super::{Falloff, Scene, Subdivision};
use crate::error::{Result, SimError};

/// The most sub-frames a frame may average (`render.motion_blur_samples`, `render
/// --motion-blur`): each costs a whole frame's raster work.
pub const MAX_MOTION_BLUR_SAMPLES: u32 = 64;

struct Check<'a> {
    path: &'a Path,
}

impl Check<'_> {
    fn err(&self, key: &str, reason: impl Into<String>) -> SimError {
        SimError::value(self.path, key, reason)
    }

    fn finite(&self, key: &str, v: f32) -> Result<()> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(self.err(key, format!("must be a finite number, got {v}")))
        }
    }

    fn finite3(&self, key: &str, v: [f32; 3]) -> Result<()> {
        for (c, x) in ["x", "y", "z"].iter().zip(v) {
            if !x.is_finite() {
                return Err(self.err(key, format!("{c} must be a finite number, got {x}")));
            }
        }
        Ok(())
    }

    fn positive(&self, key: &str, v: f32) -> Result<()> {
        self.finite(key, v)?;
        if v > 0.0 {
            Ok(())
        } else {
            Err(self.err(key, format!("must be > 0, got {v}")))
        }
    }

    fn non_negative(&self, key: &str, v: f32) -> Result<()> {
        self.finite(key, v)?;
        if v >= 0.0 {
            Ok(())
        } else {
            Err(self.err(key, format!("must be ≥ 0, got {v}")))
        }
    }

    /// `> 0`, `+inf` allowed (`p`, `max_angular_speed`).
    fn positive_or_inf(&self, key: &str, v: f32) -> Result<()> {
        if v == f32::INFINITY {
            return Ok(());
        }
        if v.is_nan() || v == f32::NEG_INFINITY {
            return Err(self.err(key, format!("must be > 0 or inf, got {v}")));
        }
        self.positive(key, v)
    }

    /// The falloff of table `key` (`bomb[1]`, `ball`).
    fn falloff(&self, key: &str, f: &Falloff) -> Result<()> {
        self.non_negative(&format!("{key}.a"), f.a)?;
        self.non_negative(&format!("{key}.b"), f.b)?;
        self.non_negative(&format!("{key}.c"), f.c)?;
        if f.c == 0.0 {
            return Err(self.err(
                &format!("{key}.c"),
                "must be > 0 (the denominator a·d² + b·d + c would vanish at the centre)",
            ));
        }
        self.positive_or_inf(&format!("{key}.expansion"), f.expansion)
    }

    fn color(&self, key: &str, v: [f32; 3]) -> Result<()> {
        self.finite3(key, v)?;
        if v.iter().any(|c| !(0.0..=1.0).contains(c)) {
            return Err(self.err(key, format!("components must lie in 0..1, got {v:?}")));
        }
        Ok(())
    }
}

impl Scene {
    /// `mesh.subdivision` and the adaptive keys (docs/model.md §7), which only an
    /// adaptive scene may set.
    fn validate_subdivision(&self, ck: &Check) -> Result<()> {
        let mesh = &self.mesh;
        if mesh.subdivision == Subdivision::Uniform(0) {
            return Err(ck.err("mesh.subdivision", "must be ≥ 1, got 0"));
        }
        if mesh.subdivision != Subdivision::Adaptive {
            if let Some(key) = mesh.adaptive_keys_set().first() {
                return Err(ck.err(key, "needs mesh.subdivision = \"adaptive\""));
            }
            return Ok(());
        }
        if mesh.max_fragments == Some(0) {
            return Err(ck.err("mesh.max_fragments", "must be ≥ 1, got 0"));
        }
        if mesh.max_subdivision == Some(0) {
            return Err(ck.err("mesh.max_subdivision", "must be ≥ 1, got 0"));
        }
        if let Some(g) = mesh.adaptive_exponent {
            if !g.is_finite() {
                return Err(ck.err(
                    "mesh.adaptive_exponent",
                    format!("must be a finite number, got {g}"),
                ));
            }
            if g < 0.0 {
                return Err(ck.err("mesh.adaptive_exponent", format!("must be ≥ 0, got {g}")));
            }
        }
        Ok(())
    }

    /// Each `[[collider]]` (docs/model.md §8); its mesh is checked when it is loaded.
    fn validate_colliders(&self, ck: &Check) -> Result<()> {
        for (i, c) in self.colliders.iter().enumerate() {
            let key = format!("collider[{i}]");
            if c.path.as_os_str().is_empty() {
                return Err(ck.err(&format!("{key}.path"), "must name a mesh file"));
            }
            ck.positive(&format!("{key}.radius"), c.radius)?;
            ck.finite3(&format!("{key}.position"), c.position)?;
            ck.finite3(&format!("{key}.velocity"), c.velocity)?;
            ck.finite(&format!("{key}.start"), c.start)?;
            ck.non_negative(&format!("{key}.k"), c.k)?;
            ck.positive(&format!("{key}.duration"), c.duration)?;
            ck.falloff(&key, &c.falloff)?;
            if let Some(col) = c.color {
                ck.color(&format!("{key}.color"), col)?;
            }
        }
        Ok(())
    }

    /// Checks every value against docs/model.md §6; the error names the key, e.g.
    /// `bomb[1].duration` (bombs counted from 0, in file order).
    pub fn validate(&self, path: &Path) -> Result<()> {
        let ck = Check { path };
        self.validate_subdivision(&ck)?;
        let sim = &self.simulation;
        ck.positive("simulation.fps", sim.fps)?;
        if sim.substeps == 0 {
            return Err(ck.err("simulation.substeps", "must be ≥ 1, got 0"));
        }
        ck.non_negative("simulation.duration", sim.duration)?;
        if sim.memory_limit_mib == 0 {
            return Err(ck.err("simulation.memory_limit_mib", "must be ≥ 1"));
        }
        for (i, b) in self.bombs.iter().enumerate() {
            let key = format!("bomb[{i}]");
            ck.finite3(&format!("{key}.position"), b.position)?;
            ck.finite(&format!("{key}.start"), b.start)?;
            ck.positive(&format!("{key}.duration"), b.duration)?;
            ck.falloff(&key, &b.falloff)?;
            if let Some(c) = b.color {
                ck.color(&format!("{key}.color"), c)?;
            }
        }
        if let Some(ball) = &self.ball {
            ck.finite3("ball.position", ball.position)?;
            ck.finite3("ball.velocity", ball.velocity)?;
            ck.positive("ball.radius", ball.radius)?;
            ck.finite("ball.start", ball.start)?;
            ck.non_negative("ball.k", ball.k)?;
            ck.positive("ball.duration", ball.duration)?;
            ck.falloff("ball", &ball.falloff)?;
        }
        self.validate_colliders(&ck)?;
        if let Some(p) = &self.physics {
            ck.finite3("physics.gravity", p.gravity)?;
            ck.non_negative("physics.drag", p.drag)?;
            ck.non_negative("physics.angular_drag", p.angular_drag)?;
            ck.positive_or_inf("physics.max_angular_speed", p.max_angular_speed)?;
        }
        if let Some(g) = &self.ground {
            ck.finite("ground.height", g.height)?;
            ck.finite("ground.restitution", g.restitution)?;
            if !(0.0..=1.0).contains(&g.restitution) {
                return Err(ck.err(
                    "ground.restitution",
                    format!("must lie in [0, 1], got {}", g.restitution),
                ));
            }
            ck.non_negative("ground.friction", g.friction)?;
        }
        if let Some(cam) = &self.camera {
            ck.finite3("camera.eye", cam.eye)?;
            ck.finite3("camera.target", cam.target)?;
            ck.finite("camera.fov_y_degrees", cam.fov_y_degrees)?;
            if !(cam.fov_y_degrees > 0.0 && cam.fov_y_degrees < 180.0) {
                return Err(ck.err(
                    "camera.fov_y_degrees",
                    format!(
                        "must lie strictly between 0 and 180, got {}",
                        cam.fov_y_degrees
                    ),
                ));
            }
            if cam.eye == cam.target {
                return Err(ck.err("camera.eye", "must differ from camera.target"));
            }
        }
        if let Some(r) = &self.render {
            for (key, v) in [("render.width", r.width), ("render.height", r.height)] {
                if !(1..=16384).contains(&v) {
                    return Err(ck.err(key, format!("must lie in 1..=16384, got {v}")));
                }
            }
            ck.color("render.background", r.background)?;
            ck.color("render.color", r.color)?;
            r.check_shadows().map_err(|(key, why)| ck.err(key, why))?;
            ck.non_negative("render.thickness", r.thickness)?;
            if r.motion_blur_samples > MAX_MOTION_BLUR_SAMPLES {
                return Err(ck.err(
                    "render.motion_blur_samples",
                    format!(
                        "must lie in 0..={MAX_MOTION_BLUR_SAMPLES} (0 and 1 mean off), got {}",
                        r.motion_blur_samples
                    ),
                ));
            }
            ck.finite("render.shutter", r.shutter)?;
            if !(r.shutter > 0.0 && r.shutter <= 1.0) {
                return Err(ck.err(
                    "render.shutter",
                    format!(
                        "must lie in (0, 1] (a fraction of a frame), got {}",
                        r.shutter
                    ),
                ));
            }
        }
        Ok(())
    }
}
