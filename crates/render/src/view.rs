//! [`View`]: what stays the same for a whole animation (camera, style, the rest mesh's
//! bounds, the look).

use glam::Vec3;

use crate::camera::{Camera, bounds_radius};
use crate::look::LookRef;
use crate::style::Style;

/// What stays the same for a whole animation: camera, style and the rest mesh's bounds
/// (they place the grid and size the markers).
#[derive(Clone, Debug, PartialEq)]
pub struct View {
    /// The camera.
    pub camera: Camera,
    /// Colours and sizes.
    pub style: Style,
    /// Bounds (min, max) of the rest mesh.
    pub bounds: (Vec3, Vec3),
    /// The source's look (texture coordinates, normals, materials), when it has one;
    /// chunks are given it with [`Renderer::attach_look`].
    pub look: Option<LookRef>,
    /// The mean rest area of a fragment ([`exploder_sim::scene::BuiltScene::mean_fragment_area`]):
    /// the middle of the size ramp (`[render] color_by = "size"`); 0 when not known.
    pub fragment_area: f32,
}

impl View {
    /// The view of a scene: its `[camera]` (or a framing of `bounds` for `aspect`) and
    /// its `[render]` style.
    pub fn for_scene(scene: &exploder_sim::Scene, bounds: (Vec3, Vec3), aspect: f32) -> View {
        View {
            camera: Camera::for_scene(scene.camera.as_ref(), bounds, aspect),
            style: Style::of_scene(scene),
            bounds,
            look: None,
            fragment_area: 0.0,
        }
    }

    /// The view of a built scene: [`View::for_scene`] with its rest bounds, its look
    /// and its mean fragment area.
    pub fn for_built(
        scene: &exploder_sim::Scene,
        built: &exploder_sim::scene::BuiltScene,
        aspect: f32,
    ) -> View {
        View {
            fragment_area: built.mean_fragment_area(),
            ..View::for_scene(scene, built.mesh.bounds(), aspect).with_look(built.look.clone())
        }
    }

    /// This view with the source's look of a built scene
    /// ([`exploder_sim::scene::BuiltScene::look`]).
    pub fn with_look(self, look: Option<std::sync::Arc<exploder_sim::subdivide::Look>>) -> View {
        View {
            look: look.map(LookRef),
            ..self
        }
    }

    /// The mesh's bounding radius (markers are sized relative to it).
    pub fn scale(&self) -> f32 {
        bounds_radius(self.bounds)
    }
}
