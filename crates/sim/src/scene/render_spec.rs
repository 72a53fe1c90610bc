//! `[render]`: image size, colours, the grid, what colours the fragments (`color_by`)
//! and motion blur (`motion_blur_samples`, `shutter`). Read by the renderer only; the simulation never looks at it.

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

impl Default for RenderSpec {
    fn default() -> Self {
        Self {
            width: default_width(),
            height: default_height(),
            background: default_background(),
            color: default_color(),
            grid: false,
            color_by: ColorBy::default(),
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
