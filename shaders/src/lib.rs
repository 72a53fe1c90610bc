//! Exploder's shaders: the WESL modules under `shaders/` (`shared/` modules, `sim/`
//! compute kernels, `software/` driver variant, `render/` pipelines, `probe/` test
//! kernel), linked by build.rs into one plain WGSL string per kernel and variant.
//!
//! Each kernel file holds one entry point named after the file. Each compute kernel
//! comes as a [`Kernel`]: its WGSL with the table of the buffers its entry point binds,
//! reflected from the linked WGSL at build time, from which the host builds its bind
//! group layouts and binds its buffers by name.

/// The linked WGSL of build.rs's artifact `$name`.
macro_rules! linked {
    ($name:literal) => {
        include_str!(concat!(env!("OUT_DIR"), "/", $name, ".wgsl"))
    };
}

/// What a buffer binding holds, as the kernel declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    /// `var<storage, read>` (`read_only`) or `var<storage, read_write>`.
    Storage {
        /// Whether the kernel only reads it.
        read_only: bool,
    },
    /// `var<uniform>`.
    Uniform,
}

/// One buffer binding that a kernel's entry point uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Binding {
    /// `@group`.
    pub group: u32,
    /// `@binding`.
    pub binding: u32,
    /// The WGSL variable's name: the host binds its buffers by it.
    pub name: &'static str,
    /// Storage or uniform.
    pub kind: BindingKind,
    /// Bytes of the variable's type (a runtime-sized array counted with one element):
    /// the smallest buffer range the binding accepts.
    pub min_size: u32,
}

/// One linked compute kernel with its reflected bindings.
#[derive(Clone, Copy, Debug)]
pub struct Kernel {
    /// build.rs's artifact (a variant of a module, e.g. `rigid_step_culled_rotation`).
    pub artifact: &'static str,
    /// The entry point (the module's file name).
    pub entry: &'static str,
    /// The linked WGSL.
    pub wgsl: &'static str,
    /// The buffers the entry point uses, in (group, binding) order.
    pub bindings: &'static [Binding],
}

impl Kernel {
    /// How many storage buffers the kernel binds (WebGPU's default
    /// `maxStorageBuffersPerShaderStage` is 8).
    pub const fn storage_buffers(&self) -> usize {
        let mut n = 0;
        let mut i = 0;
        while i < self.bindings.len() {
            if matches!(self.bindings[i].kind, BindingKind::Storage { .. }) {
                n += 1;
            }
            i += 1;
        }
        n
    }
}

/// build.rs's reflection of every compute kernel: one [`Kernel`] constant per artifact
/// (its name in capitals) and `ALL`.
mod reflected {
    use super::{Binding, BindingKind, Kernel};
    include!(concat!(env!("OUT_DIR"), "/kernels.rs"));
}

/// Every compute kernel and variant (the simulation's and the probe), in build.rs's
/// link order.
pub const KERNELS: &[Kernel] = &reflected::ALL;

/// The most storage buffers one kernel of [`KERNELS`] binds: what a device must allow
/// per shader stage.
pub const MOST_STORAGE_BUFFERS: usize = {
    let mut most = 0;
    let mut i = 0;
    while i < KERNELS.len() {
        let n = KERNELS[i].storage_buffers();
        if n > most {
            most = n;
        }
        i += 1;
    }
    most
};

/// The simulation kernels (`shaders/sim/`).
pub mod sim {
    use super::{Kernel, reflected};

    /// `rk4_step`: one RK4 step per fragment over the bomb buffer.
    pub const RK4_STEP: Kernel = reflected::RK4_STEP;
    /// `window_plan`: the GPU's plan of one step for `rk4_window`.
    pub const WINDOW_PLAN: Kernel = reflected::WINDOW_PLAN;
    /// `cull_clear`, `cull_count`, `cull_scan`, `cull_scatter`: fill the reach grid
    /// that `window_plan` laid out, in that order (issue 12).
    pub const CULL_CLEAR: Kernel = reflected::CULL_CLEAR;
    /// See [`CULL_CLEAR`].
    pub const CULL_COUNT: Kernel = reflected::CULL_COUNT;
    /// See [`CULL_CLEAR`].
    pub const CULL_SCAN: Kernel = reflected::CULL_SCAN;
    /// See [`CULL_CLEAR`].
    pub const CULL_SCATTER: Kernel = reflected::CULL_SCATTER;
    /// `cull_sort`: puts each cell of the filled reach grid in bomb order.
    pub const CULL_SORT: Kernel = reflected::CULL_SORT;
    /// `rk4_step_culled`: `rk4_step` (WESL feature `culled`) over the bombs the reach
    /// grid says can push.
    pub const RK4_STEP_CULLED: Kernel = reflected::RK4_STEP_CULLED;
    /// `ball_contact_count`: step 1 of a contact pass.
    pub const BALL_CONTACT_COUNT: Kernel = reflected::BALL_CONTACT_COUNT;
    /// `ball_contact_scatter`: step 3 of a contact pass.
    pub const BALL_CONTACT_SCATTER: Kernel = reflected::BALL_CONTACT_SCATTER;
    /// `spawn_scan`: step 2 of a contact pass.
    pub const SPAWN_SCAN: Kernel = reflected::SPAWN_SCAN;

    /// `collider_contact_count`: step 1 of a collider's contact pass (docs/model.md §8),
    /// with rotation or without.
    pub fn collider_contact_count(rotation: bool) -> Kernel {
        if rotation {
            reflected::COLLIDER_CONTACT_COUNT_ROTATION
        } else {
            reflected::COLLIDER_CONTACT_COUNT
        }
    }

    /// `collider_contact_scatter`: step 3 of a collider's contact pass, with rotation
    /// or without.
    pub fn collider_contact_scatter(rotation: bool) -> Kernel {
        if rotation {
            reflected::COLLIDER_CONTACT_SCATTER_ROTATION
        } else {
            reflected::COLLIDER_CONTACT_SCATTER
        }
    }

    /// `rigid_step`: one rigid RK4 step per fragment (docs/model.md §5), with rotation or without.
    pub fn rigid_step(rotation: bool) -> Kernel {
        if rotation {
            reflected::RIGID_STEP_ROTATION
        } else {
            reflected::RIGID_STEP
        }
    }

    /// `rigid_step` over the bombs the reach grid says can push (issue 12), with
    /// rotation or without.
    pub fn rigid_step_culled(rotation: bool) -> Kernel {
        if rotation {
            reflected::RIGID_STEP_CULLED_ROTATION
        } else {
            reflected::RIGID_STEP_CULLED
        }
    }

    /// `rigid_window`: up to 64 rigid steps per dispatch with the ground contact after
    /// each, with rotation or without, plain or in the software variant (`subgroup_sums`).
    pub fn rigid_window(rotation: bool, subgroup_sums: bool) -> Kernel {
        match (rotation, subgroup_sums) {
            (false, false) => reflected::RIGID_WINDOW,
            (true, false) => reflected::RIGID_WINDOW_ROTATION,
            (false, true) => reflected::RIGID_WINDOW_SUBGROUP_SUMS,
            (true, true) => reflected::RIGID_WINDOW_ROTATION_SUBGROUP_SUMS,
        }
    }

    /// `ground_contact`: docs/model.md §5.5's contact pass, with rotation or without.
    pub fn ground_contact(rotation: bool) -> Kernel {
        if rotation {
            reflected::GROUND_CONTACT_ROTATION
        } else {
            reflected::GROUND_CONTACT
        }
    }

    /// `ball_contact_count` on the rotated triangle (docs/model.md §5.3 with §4).
    pub const BALL_CONTACT_COUNT_ROTATION: Kernel = reflected::BALL_CONTACT_COUNT_ROTATION;
    /// `ball_contact_scatter` on the rotated triangle.
    pub const BALL_CONTACT_SCATTER_ROTATION: Kernel = reflected::BALL_CONTACT_SCATTER_ROTATION;

    /// `rk4_window` (up to 64 steps per dispatch over a planned window of bombs) with
    /// the software variant's WESL features `subgroup_sums` and `four_lanes`
    /// (`shaders/software/`) on or off.
    pub fn rk4_window(subgroup_sums: bool, four_lanes: bool) -> Kernel {
        match (subgroup_sums, four_lanes) {
            (false, false) => reflected::RK4_WINDOW,
            (false, true) => reflected::RK4_WINDOW_FOUR_LANES,
            (true, false) => reflected::RK4_WINDOW_SUBGROUP_SUMS,
            (true, true) => reflected::RK4_WINDOW_SUBGROUP_SUMS_FOUR_LANES,
        }
    }
}

/// `accel_probe` (`shaders/probe/`): the force seam's acceleration for a list of
/// fragments, for tests and tools.
pub const ACCEL_PROBE: Kernel = reflected::ACCEL_PROBE;

/// `collider_probe` (`shaders/probe/`): the collider BVH walk for a list of segments,
/// for tests.
pub const COLLIDER_PROBE: Kernel = reflected::COLLIDER_PROBE;

/// The render pipelines (`shaders/render/`), one module each.
pub mod render {
    /// `vs_fragments`, `fs_fragments`.
    pub const FRAGMENTS: &str = linked!("render_fragments");
    /// `vs_fragments`, `fs_fragments` for rigid fragments (WESL feature `spin`): the
    /// chunk's spin blocks bound too, fragments drawn rotated (docs/model.md §5.3).
    pub const FRAGMENTS_SPIN: &str = linked!("render_fragments_spin");
    /// `vs_textured`, `fs_textured`: fragments with the source's look (texture
    /// coordinates, normals, materials of `exploder_sim::subdivide::Look`).
    pub const TEXTURED: &str = linked!("render_textured");
    /// `vs_textured`, `fs_textured` for rigid fragments (spin blocks bound, rotated).
    pub const TEXTURED_SPIN: &str = linked!("render_textured_spin");
    /// `vs_ground`, `fs_ground`: the ground plane of docs/model.md §5.5.
    pub const GROUND: &str = linked!("render_ground");
    /// `vs_spheres`, `fs_spheres`, `fs_spheres_hidden`.
    pub const SPHERES: &str = linked!("render_spheres");
    /// `vs_grid`, `fs_grid`.
    pub const GRID: &str = linked!("render_grid");
    /// `vs_corners`, `fs_corners`: fragments from a vertex buffer of their current
    /// corners (the vertex-buffer draw path: no storage buffers, for WebGL2).
    pub const CORNERS: &str = linked!("render_corners");
    /// `vs_colliders`, `fs_colliders`: colliders' triangles (docs/model.md §8).
    pub const COLLIDERS: &str = linked!("render_colliders");
    /// `cs_accumulate`, `vs_resolve`, `fs_resolve`: motion blur's sum of sub-frames in
    /// linear light and its write into the sRGB target.
    pub const ACCUMULATE: &str = linked!("render_accumulate");
}

/// One linked module, for validation.
#[derive(Clone, Copy, Debug)]
pub struct Linked {
    /// A kernel's entry point; a render module's artifact.
    pub name: &'static str,
    /// Its WGSL.
    pub source: &'static str,
    /// Whether it uses subgroup operations (validate with subgroup capabilities).
    pub subgroups: bool,
}

/// Every linked module and variant: the kernels of [`KERNELS`], then the render modules.
pub fn all() -> Vec<Linked> {
    let kernels = KERNELS.iter().map(|k| Linked {
        name: k.entry,
        source: k.wgsl,
        // build.rs names every variant with WESL feature `subgroup_sums` after it.
        subgroups: k.artifact.contains("_subgroup_sums"),
    });
    let render = [
        ("render_fragments", render::FRAGMENTS),
        ("render_fragments_spin", render::FRAGMENTS_SPIN),
        ("render_textured", render::TEXTURED),
        ("render_textured_spin", render::TEXTURED_SPIN),
        ("render_ground", render::GROUND),
        ("render_spheres", render::SPHERES),
        ("render_grid", render::GRID),
        ("render_corners", render::CORNERS),
        ("render_colliders", render::COLLIDERS),
    ]
    .map(|(name, source)| Linked {
        name,
        source,
        subgroups: false,
    });
    kernels.chain(render).collect()
}
