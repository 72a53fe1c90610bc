//! What the picture looks like: colours from the scene's `[render]`, lights, marker sizes.

use exploder_sim::Scene;
use exploder_sim::scene::{ColorBy, RenderSpec};

/// Colours and sizes of everything drawn. Colours are linear RGB in 0–1.
#[derive(Clone, Debug, PartialEq)]
pub struct Style {
    /// Clear colour.
    pub background: [f32; 3],
    /// Colour of every fragment without a material.
    pub fragment_color: [f32; 3],
    /// Fragments in their material's colour, or by rest area on the size ramp (which
    /// replaces materials and textures).
    pub color_by: ColorBy,
    /// Draw the ground grid under the mesh.
    pub grid: bool,
    /// Colour of the grid lines.
    pub grid_color: [f32; 3],
    /// Height of the scene's ground plane (`[ground]`, docs/model.md §5.5), drawn when present
    /// (instead of the grid).
    pub ground: Option<f32>,
    /// Colour of the ground plane.
    pub ground_color: [f32; 3],
    /// Colour of the ball.
    pub ball_color: [f32; 3],
    /// Colour of the markers of bombs spawned by the ball.
    pub spawned_color: [f32; 3],
    /// Draw markers for bombs spawned by the ball (while active and fading).
    pub show_spawned: bool,
    /// Radius of a given bomb's marker, as a fraction of the mesh's bounding radius.
    pub marker_radius: f32,
    /// Radius of a spawned bomb's marker, as a fraction of the mesh's bounding radius.
    pub spawned_marker_radius: f32,
    /// Opacity of the part of a marker hidden behind fragments (a bomb inside the mesh).
    pub hidden_marker_alpha: f32,
    /// Seconds over which a spent bomb's marker fades out.
    pub fade_seconds: f32,
    /// Strength of the key light.
    pub key_light: f32,
    /// Strength of the fill light (from the other side).
    pub fill_light: f32,
    /// Strength of the ambient term.
    pub ambient: f32,
    /// Strength of the fragments' specular highlight.
    pub fragment_specular: f32,
    /// The key light casts shadows.
    pub shadows: bool,
    /// Side of the shadow map in texels (a power of two).
    pub shadow_resolution: u32,
    /// Radius of the shadow filter in shadow-map texels.
    pub shadow_softness: f32,
    /// Fragments drawn as prisms this thick along their face normal (scene units),
    /// centred on their plane; 0: flat triangles.
    pub thickness: f32,
}

impl Default for Style {
    fn default() -> Self {
        Self::from_spec(&RenderSpec::default())
    }
}

impl Style {
    /// The style of a scene's `[render]` table (its defaults when absent).
    pub fn from_spec(spec: &RenderSpec) -> Style {
        Style {
            background: spec.background,
            fragment_color: spec.color,
            color_by: spec.color_by,
            grid: spec.grid,
            grid_color: [0.55, 0.57, 0.62],
            ground: None,
            ground_color: [0.2, 0.21, 0.23],
            ball_color: [0.55, 0.58, 0.65],
            spawned_color: [1.0, 0.55, 0.1],
            show_spawned: true,
            marker_radius: 0.045,
            spawned_marker_radius: 0.01,
            hidden_marker_alpha: 0.4,
            fade_seconds: 0.5,
            key_light: 0.75,
            fill_light: 0.2,
            ambient: 0.14,
            fragment_specular: 0.12,
            shadows: spec.shadows,
            shadow_resolution: spec.shadow_resolution,
            shadow_softness: spec.shadow_softness,
            thickness: spec.thickness,
        }
    }

    /// The style of an optional `[render]` table.
    pub fn for_scene(spec: Option<&RenderSpec>) -> Style {
        spec.map(Style::from_spec).unwrap_or_default()
    }

    /// The style of `scene`: its `[render]` table and its ground plane.
    pub fn of_scene(scene: &Scene) -> Style {
        Style {
            ground: scene.ground.as_ref().map(|g| g.height),
            ..Style::for_scene(scene.render.as_ref())
        }
    }
}
