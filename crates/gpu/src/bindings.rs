//! Bind group layouts and bind groups from the kernels' binding tables, which build.rs
//! reflects from the linked WGSL ([`exploder_shaders::Kernel`]). A layout is the union of
//! the tables of the kernels that share its bind groups; a bind group names its buffers
//! by WGSL variable, checked against that union, so a buffer the kernels lack (or one
//! they bind that is not given) panics at the first bind instead of binding the wrong slot.

use exploder_shaders::{Binding, BindingKind, Kernel};

/// Uniforms bound at a dynamic offset, for their type's size: one slot per dispatch of a
/// buffer written once per submission (step parameters, plans, collider sweeps).
const DYNAMIC: [&str; 3] = ["step", "plan", "collider"];

/// A mismatch between the kernels' binding tables and what the host binds: a
/// programming error, which [`Layout::new`] and [`Layout::bind`] panic with.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum BindingError {
    /// Two kernels sharing a layout declare one binding differently.
    #[error("{layout}: the kernels disagree on binding {binding} (`{first}`, `{second}`)")]
    Conflict {
        /// The layout's label.
        layout: String,
        /// The binding index.
        binding: u32,
        /// Its name in the first kernel.
        first: &'static str,
        /// Its name in the other.
        second: &'static str,
    },
    /// A kernel binds a group other than 0 (the host sets one bind group per dispatch).
    #[error("{layout}: `{name}` is in group {group}; the host binds group 0 only")]
    Group {
        /// The layout's label.
        layout: String,
        /// The variable.
        name: &'static str,
        /// Its group.
        group: u32,
    },
    /// The kernels bind `name` but no buffer was given for it.
    #[error("{layout}: no buffer for `{name}`")]
    Missing {
        /// The layout's label.
        layout: String,
        /// The variable.
        name: &'static str,
    },
    /// A buffer was given for a name the kernels do not bind, or twice.
    #[error("{layout}: `{name}` is not a binding of the kernels, or is given twice")]
    Extra {
        /// The layout's label.
        layout: String,
        /// The name given.
        name: String,
    },
}

/// The union of `kernels`' tables in binding order, each binding declared alike by
/// every kernel that uses it.
pub fn merge(label: &str, kernels: &[Kernel]) -> Result<Vec<Binding>, BindingError> {
    let mut out: Vec<Binding> = Vec::new();
    for b in kernels.iter().flat_map(|k| k.bindings) {
        if b.group != 0 {
            return Err(BindingError::Group {
                layout: label.to_owned(),
                name: b.name,
                group: b.group,
            });
        }
        match out
            .iter()
            .find(|o| o.binding == b.binding || o.name == b.name)
        {
            Some(o) if o == b => {}
            Some(o) => {
                return Err(BindingError::Conflict {
                    layout: label.to_owned(),
                    binding: b.binding,
                    first: o.name,
                    second: b.name,
                });
            }
            None => out.push(*b),
        }
    }
    out.sort_by_key(|b| b.binding);
    Ok(out)
}

/// `given` (name, value) in the order of `table`: every binding of `table` exactly once,
/// nothing else.
pub fn order<'t, T: Copy>(
    label: &str,
    table: &'t [Binding],
    given: &[(&str, T)],
) -> Result<Vec<(&'t Binding, T)>, BindingError> {
    for (i, (name, _)) in given.iter().enumerate() {
        let twice = given[..i].iter().any(|(n, _)| n == name);
        if twice || !table.iter().any(|b| b.name == *name) {
            return Err(BindingError::Extra {
                layout: label.to_owned(),
                name: (*name).to_owned(),
            });
        }
    }
    table
        .iter()
        .map(|b| match given.iter().find(|(n, _)| *n == b.name) {
            Some(&(_, v)) => Ok((b, v)),
            None => Err(BindingError::Missing {
                layout: label.to_owned(),
                name: b.name,
            }),
        })
        .collect()
}

/// Whether the host binds `b` at a dynamic offset.
fn dynamic(b: &Binding) -> bool {
    b.kind == BindingKind::Uniform && DYNAMIC.contains(&b.name)
}

/// The layout entry of `b`: visible to compute, its type's size the minimum where it is
/// bound at a dynamic offset (unchecked until dispatch otherwise).
fn layout_entry(b: &Binding) -> wgpu::BindGroupLayoutEntry {
    let ty = match b.kind {
        BindingKind::Storage { read_only } => wgpu::BufferBindingType::Storage { read_only },
        BindingKind::Uniform => wgpu::BufferBindingType::Uniform,
    };
    let dynamic = dynamic(b);
    wgpu::BindGroupLayoutEntry {
        binding: b.binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: dynamic,
            min_binding_size: if dynamic {
                wgpu::BufferSize::new(u64::from(b.min_size))
            } else {
                None
            },
        },
        count: None,
    }
}

/// A bind group layout built from the binding tables of the kernels that share it.
#[derive(Debug)]
pub struct Layout {
    label: String,
    bindings: Vec<Binding>,
    artifacts: Vec<&'static str>,
    /// The wgpu layout.
    pub layout: wgpu::BindGroupLayout,
}

impl Layout {
    /// The layout of bind groups shared by `kernels` (each kernel's own bindings, merged).
    ///
    /// # Panics
    /// Where the kernels disagree on a binding ([`merge`]): a shader error.
    pub fn new(device: &wgpu::Device, label: &str, kernels: &[Kernel]) -> Layout {
        let bindings = merge(label, kernels).unwrap_or_else(|e| panic!("{e}"));
        let entries: Vec<_> = bindings.iter().map(layout_entry).collect();
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(label),
            entries: &entries,
        });
        Layout {
            label: label.to_owned(),
            bindings,
            artifacts: kernels.iter().map(|k| k.artifact).collect(),
            layout,
        }
    }

    /// The merged table.
    pub fn bindings(&self) -> &[Binding] {
        &self.bindings
    }

    /// Whether `kernel` is one this layout was built for.
    pub fn serves(&self, kernel: &Kernel) -> bool {
        self.artifacts.contains(&kernel.artifact)
    }

    /// A bind group of `buffers` given by WGSL name: whole, or the first `min_size` bytes
    /// of a buffer of slots bound at a dynamic offset (`step`, `plan`).
    ///
    /// # Panics
    /// Where `buffers` misses a binding of the table or names one it lacks ([`order`]):
    /// a programming error, which every test that builds a simulation reaches.
    pub fn bind(
        &self,
        device: &wgpu::Device,
        buffers: &[(&str, &wgpu::Buffer)],
    ) -> wgpu::BindGroup {
        let ordered = order(&self.label, &self.bindings, buffers).unwrap_or_else(|e| panic!("{e}"));
        let entries: Vec<_> = ordered
            .into_iter()
            .map(|(b, buffer)| wgpu::BindGroupEntry {
                binding: b.binding,
                resource: if dynamic(b) {
                    wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer,
                        offset: 0,
                        size: wgpu::BufferSize::new(u64::from(b.min_size)),
                    })
                } else {
                    buffer.as_entire_binding()
                },
            })
            .collect();
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&self.label),
            layout: &self.layout,
            entries: &entries,
        })
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::{BindingError, merge, order};
    use exploder_shaders::sim;

    #[test]
    fn a_bind_names_every_binding_once() {
        let table = sim::RK4_STEP.bindings;
        let all = [
            ("chunk", 5),
            ("rest", 0),
            ("state", 1),
            ("bombs", 2),
            ("control", 3),
            ("step", 4),
        ];
        let ordered = order("rk4_step", table, &all).unwrap();
        assert!(ordered.iter().all(|(b, v)| b.binding == *v));
        let missing = order("rk4_step", table, &all[1..]);
        assert!(matches!(
            missing,
            Err(BindingError::Missing { name: "chunk", .. })
        ));
        let mut extra = all.to_vec();
        extra.push(("lists", 6));
        assert!(matches!(
            order("rk4_step", table, &extra),
            Err(BindingError::Extra { .. })
        ));
        extra[6] = ("rest", 0);
        assert!(matches!(
            order("rk4_step", table, &extra),
            Err(BindingError::Extra { .. })
        ));
    }

    /// Kernels sharing a layout: their union; differing declarations of one binding refused.
    #[test]
    fn shared_layouts_are_the_union_of_their_kernels() {
        // `ball_contact_count` reads no bombs; `ball_contact_scatter` appends to them.
        let count = sim::BALL_CONTACT_COUNT;
        let scatter = sim::BALL_CONTACT_SCATTER;
        assert!(count.bindings.iter().all(|b| b.name != "bombs"));
        let union = merge("ball_contact", &[count, scatter]).unwrap();
        assert_eq!(union, scatter.bindings);
        let grid = [
            sim::CULL_CLEAR,
            sim::CULL_COUNT,
            sim::CULL_SCAN,
            sim::CULL_SCATTER,
            sim::CULL_SORT,
        ];
        let names: Vec<_> = merge("cull fill", &grid)
            .unwrap()
            .iter()
            .map(|b| (b.binding, b.name))
            .collect();
        assert_eq!(
            names,
            [(0, "lists"), (2, "starts"), (3, "fill"), (4, "entries")]
        );
        // Binding 9 is the spawn strengths in one and the spin blocks in the other.
        let rotated = sim::BALL_CONTACT_SCATTER_ROTATION;
        assert!(matches!(
            merge("mixed", &[scatter, rotated]),
            Err(BindingError::Conflict { binding: 9, .. })
        ));
    }

    /// The slots bound at dynamic offsets are the host's step parameters and plans.
    #[test]
    fn dynamic_slots_have_the_host_sizes() {
        use crate::layout::StepParams;
        use crate::plan::PLAN_BYTES;
        let size = |k: exploder_shaders::Kernel, name| {
            let b = k.bindings.iter().find(|b| b.name == name).unwrap();
            u64::from(b.min_size)
        };
        assert_eq!(size(sim::RK4_STEP, "step"), size_of::<StepParams>() as u64);
        assert_eq!(size(sim::rk4_window(false, false), "plan"), PLAN_BYTES);
        assert_eq!(size(sim::rigid_window(true, true), "plan"), PLAN_BYTES);
    }
}
