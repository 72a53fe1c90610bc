//! The per-frame uniform block shared by every render pipeline.

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

use exploder_sim::scene::ColorBy;

use crate::camera::Camera;
use crate::grid::{grid_placement, ground_placement};
use crate::renderer::View;
use crate::shadow::{light_view_projection, shadow_params};

/// Keep in sync with `struct Frame` in `shaders/render/common.wesl`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
#[repr(C)]
pub struct FrameUniforms {
    /// World to clip space, column major.
    pub view_proj: [[f32; 4]; 4],
    /// xyz: camera position.
    pub eye: [f32; 4],
    /// xyz: unit direction toward the key light; w: strength.
    pub key_light: [f32; 4],
    /// xyz: unit direction toward the fill light; w: strength.
    pub fill_light: [f32; 4],
    /// rgb: ambient term.
    pub ambient: [f32; 4],
    /// rgb: fragment colour; a: fragment specular strength.
    pub fragment_color: [f32; 4],
    /// rgb: grid line colour; a: line opacity.
    pub grid_color: [f32; 4],
    /// xyz: grid centre (y = ground height); w: half side of the grid square.
    pub grid_centre: [f32; 4],
    /// x: line spacing (informative; the lines are geometry).
    pub grid_params: [f32; 4],
    /// xyz: centre of the ground square (y = ground height); w: half side (0: none).
    pub ground: [f32; 4],
    /// rgb: ground colour; a: its opacity at the centre.
    pub ground_color: [f32; 4],
    /// x: grid line spacing on the ground; y: line strength; z: line brightness.
    pub ground_params: [f32; 4],
    /// x: 1 to colour fragments by rest area; y: log2 of the ramp's middle area; z: ramp
    /// per unit of log2 area.
    pub color_by: [f32; 4],
    /// World to the key light's shadow-map clip space, column major.
    pub light_view_proj: [[f32; 4]; 4],
    /// x: 1 with shadows; y: filter radius (texels); z: 1 / map side; w: normal offset.
    pub shadow: [f32; 4],
    /// x: fragment thickness (scene units; 0: flat triangles).
    pub thickness: [f32; 4],
}

/// The size ramp (`color_by = "size"`) spans this many factors of 2 in area either side
/// of the mean fragment: one level of subdivision (n doubled or halved) each way, wide
/// enough for an adaptive cut's gradation and a uniform cut's spread of triangle sizes.
pub const SIZE_RAMP_OCTAVES: f32 = 2.0;

impl FrameUniforms {
    /// The uniforms for `view` on an image of `aspect` = width / height: its camera and
    /// style, the grid under its bounds (the rest mesh's min and max), the size ramp
    /// centred on its mean fragment area (on area 1 when that is not positive), and the
    /// key light's shadow map of `shadow_side` texels a side.
    pub fn new(view: &View, aspect: f32, shadow_side: u32) -> FrameUniforms {
        let (camera, style, bounds) = (&view.camera, &view.style, view.bounds);
        let [key, fill] = light_directions(camera);
        let (centre, half, spacing) = grid_placement(bounds);
        let [r, g, b] = style.fragment_color;
        let [gr, gg, gb] = style.grid_color;
        let amb = style.ambient;
        let ground = style.ground.map(|h| ground_placement(bounds, h));
        let (g_centre, g_half, g_spacing) = ground.unwrap_or((Vec3::ZERO, 0.0, 1.0));
        let [sr, sg, sb] = style.ground_color;
        FrameUniforms {
            view_proj: camera.view_projection(aspect).to_cols_array_2d(),
            eye: camera.eye.extend(1.0).to_array(),
            key_light: key.extend(style.key_light).to_array(),
            fill_light: fill.extend(style.fill_light).to_array(),
            ambient: [amb, amb, amb * 1.08, 0.0],
            fragment_color: [r, g, b, style.fragment_specular],
            grid_color: [gr, gg, gb, 0.45],
            grid_centre: [centre.x, centre.y, centre.z, half],
            grid_params: [spacing, 0.0, 0.0, 0.0],
            ground: [g_centre.x, g_centre.y, g_centre.z, g_half],
            ground_color: [sr, sg, sb, 1.0],
            ground_params: [g_spacing, 0.6, 1.6, 0.0],
            light_view_proj: light_view_projection(key, bounds).to_cols_array_2d(),
            shadow: shadow_params(style.shadows, style.shadow_softness, shadow_side, bounds),
            color_by: [
                f32::from(u8::from(style.color_by == ColorBy::Size)),
                if view.fragment_area > 0.0 && view.fragment_area.is_finite() {
                    view.fragment_area.log2()
                } else {
                    0.0
                },
                0.5 / SIZE_RAMP_OCTAVES,
                0.0,
            ],
            thickness: [style.thickness, 0.0, 0.0, 0.0],
        }
    }
}

/// The unit directions toward the key and the fill light for `camera`. Lights are placed
/// relative to the camera, so every camera sees a lit front: the key from the upper left,
/// the fill from the lower right and behind.
pub fn light_directions(camera: &Camera) -> [Vec3; 2] {
    let forward = (camera.target - camera.eye).normalize_or_zero();
    let up = camera.up();
    let right = forward.cross(up).normalize_or_zero();
    let up = right.cross(forward);
    let key = (-forward * 0.55 + up * 0.65 - right * 0.55).normalize_or_zero();
    let fill = (-forward * 0.2 - up * 0.3 + right * 0.8).normalize_or_zero();
    [key, fill]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn uniform_block_is_sixteen_byte_aligned() {
        assert_eq!(std::mem::size_of::<FrameUniforms>() % 16, 0);
        assert_eq!(std::mem::size_of::<FrameUniforms>(), 64 + 13 * 16 + 64 + 16);
    }
}
