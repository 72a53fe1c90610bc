//! `[render]`: image size, colours, the grid, what colours the fragments (`color_by`),
//! how thick they are drawn (`thickness`), the key light's shadows and motion blur
//! (`motion_blur_samples`, `shutter`). Read by the renderer only; the simulation never
//! looks at it.

use serde::{Deserialize, Serialize};

/// `[render]`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RenderSpec {
    /// Image width in pixels.
    #[serde(default = "default_width")]
    pub width: u32,
    /// Image height in pixels.
    #[serde(default = "default_height")]
    pub height: u32,
    /// Background colour (linear RGB, 0–1).
    #[serde(default = "default_background")]
    pub background: [f32; 3],
    /// Fragment colour (linear RGB, 0–1).
    #[serde(default = "default_color")]
    pub color: [f32; 3],
    /// Draw a ground grid under the mesh.
    #[serde(default)]
    pub grid: bool,
    /// What gives each fragment its base colour; written only when not the default, so
    /// saved scenes stay as they were.
    #[serde(default, skip_serializing_if = "ColorBy::is_material")]
    pub color_by: ColorBy,
    /// The key light casts shadows from fragments, the ball and colliders (a shadow map).
    #[serde(default = "default_shadows", skip_serializing_if = "is_true")]
    pub shadows: bool,
    /// Side of the square shadow map in texels: a power of two in
    /// [`SHADOW_RESOLUTIONS`].
    #[serde(
        default = "default_shadow_resolution",
        skip_serializing_if = "is_default_shadow_resolution"
    )]
    pub shadow_resolution: u32,
    /// Radius of the shadow filter in shadow-map texels: 0 is one hard (bilinear) tap,
    /// larger is a wider, softer edge; at most [`MAX_SHADOW_SOFTNESS`].
    #[serde(
        default = "default_shadow_softness",
        skip_serializing_if = "is_default_shadow_softness"
    )]
    pub shadow_softness: f32,
    /// Each fragment drawn as a prism this thick (scene units) along its face normal,
    /// centred on its plane; 0 draws flat triangles. Written only when not 0.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub thickness: f32,
    /// Sub-frames averaged into each frame (motion blur); 0 and 1 mean off. Written only
    /// when not the default, so saved scenes stay as they were.
    #[serde(
        default = "default_motion_blur_samples",
        skip_serializing_if = "is_default_motion_blur_samples"
    )]
    pub motion_blur_samples: u32,
    /// How long the shutter is open, as a fraction of the output frame interval, centred
    /// on the frame's time (used only with motion blur). Written only when not the default.
    #[serde(
        default = "default_shutter",
        skip_serializing_if = "is_default_shutter"
    )]
    pub shutter: f32,
}

/// The shadow map sizes allowed: powers of two from 256 to 8192 texels a side.
pub const SHADOW_RESOLUTIONS: std::ops::RangeInclusive<u32> = 256..=8192;

/// The widest shadow filter, in texels.
pub const MAX_SHADOW_SOFTNESS: f32 = 8.0;

impl Default for RenderSpec {
    fn default() -> Self {
        Self {
            width: default_width(),
            height: default_height(),
            background: default_background(),
            color: default_color(),
            grid: false,
            color_by: ColorBy::default(),
            shadows: default_shadows(),
            shadow_resolution: default_shadow_resolution(),
            shadow_softness: default_shadow_softness(),
            thickness: 0.0,
            motion_blur_samples: default_motion_blur_samples(),
            shutter: default_shutter(),
        }
    }
}

/// `render.color_by`: the base colour of a fragment, lit the same way in either case.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase", try_from = "String")]
pub enum ColorBy {
    /// Its material's colour and texture, `render.color` where it has none.
    #[default]
    Material,
    /// Its rest area on a colour ramp (small dark blue, large yellow), over any material.
    Size,
}

impl ColorBy {
    /// Every value, as written in a scene.
    pub const NAMES: [&'static str; 2] = ["material", "size"];

    fn is_material(&self) -> bool {
        *self == ColorBy::Material
    }
}

impl TryFrom<String> for ColorBy {
    type Error = String;

    /// The message names the key and the values allowed (TOML adds the line).
    fn try_from(name: String) -> Result<ColorBy, String> {
        match name.as_str() {
            "material" => Ok(ColorBy::Material),
            "size" => Ok(ColorBy::Size),
            _ => Err(format!(
                "render.color_by: unknown value {name:?}, expected one of \"{}\"",
                ColorBy::NAMES.join("\", \"")
            )),
        }
    }
}

impl RenderSpec {
    /// The shadow keys' own rules, each error naming its key (as `(key, reason)`).
    pub(crate) fn check_shadows(&self) -> Result<(), (&'static str, String)> {
        let r = self.shadow_resolution;
        if !r.is_power_of_two() || !SHADOW_RESOLUTIONS.contains(&r) {
            return Err((
                "render.shadow_resolution",
                format!(
                    "must be a power of two from {} to {}, got {r}",
                    SHADOW_RESOLUTIONS.start(),
                    SHADOW_RESOLUTIONS.end()
                ),
            ));
        }
        let s = self.shadow_softness;
        if !(0.0..=MAX_SHADOW_SOFTNESS).contains(&s) {
            return Err((
                "render.shadow_softness",
                format!("must lie in 0..={MAX_SHADOW_SOFTNESS} (texels), got {s}"),
            ));
        }
        Ok(())
    }
}

fn default_shadows() -> bool {
    true
}
fn is_true(v: &bool) -> bool {
    *v
}
fn default_shadow_resolution() -> u32 {
    2048
}
fn is_default_shadow_resolution(v: &u32) -> bool {
    *v == default_shadow_resolution()
}
fn default_shadow_softness() -> f32 {
    1.5
}
fn is_default_shadow_softness(v: &f32) -> bool {
    *v == default_shadow_softness()
}
fn is_zero(v: &f32) -> bool {
    *v == 0.0
}

fn default_width() -> u32 {
    1280
}
fn default_height() -> u32 {
    720
}
fn default_background() -> [f32; 3] {
    [0.08, 0.08, 0.1]
}
fn default_color() -> [f32; 3] {
    [0.85, 0.8, 0.7]
}

/// Off: blur multiplies the render cost and changes what a frame shows, so scenes ask for it.
fn default_motion_blur_samples() -> u32 {
    1
}
fn is_default_motion_blur_samples(n: &u32) -> bool {
    *n == default_motion_blur_samples()
}
/// Half a frame, like a film camera's 180° shutter.
fn default_shutter() -> f32 {
    0.5
}
fn is_default_shutter(s: &f32) -> bool {
    s.to_bits() == default_shutter().to_bits()
}
