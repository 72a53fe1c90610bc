//! Reflection of a linked compute kernel with naga: the resource bindings its entry
//! point uses, written out as a `Kernel` constant (src/lib.rs) for the host to build its
//! bind group layouts from and to bind buffers to by name.

use std::fmt::Write;

use naga::valid::{Capabilities, ValidationFlags, Validator};

/// One buffer binding of a kernel, as src/lib.rs's `Binding` holds it.
pub struct Reflected {
    group: u32,
    binding: u32,
    name: String,
    /// `BindingKind`'s variant, as Rust source.
    kind: &'static str,
    min_size: u32,
}

/// A linked compute kernel: its artifact, entry point and bindings.
pub struct Kernel {
    artifact: String,
    entry: String,
    bindings: Vec<Reflected>,
}

/// Parses and validates the WGSL of `artifact` and lists the buffers its one compute entry
/// point uses, in (group, binding) order. A malformed kernel fails the build.
pub fn reflect(artifact: &str, wgsl: &str) -> Kernel {
    let module = naga::front::wgsl::parse_str(wgsl)
        .unwrap_or_else(|e| panic!("{artifact}: {}", e.emit_to_string(wgsl)));
    // Every capability: the variants' own checks are the tests' (tests/wgsl.rs); here
    // only the bindings matter.
    let info = Validator::new(ValidationFlags::all(), Capabilities::all())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{artifact}: {e:?}"));
    let [entry] = module.entry_points.as_slice() else {
        panic!("{artifact}: one entry point expected");
    };
    assert!(
        entry.stage == naga::ShaderStage::Compute,
        "{artifact}: not a compute kernel"
    );
    // Only what the entry point reaches: wgpu checks those against the layout.
    let uses = info.get_entry_point(0);
    let mut bindings: Vec<Reflected> = module
        .global_variables
        .iter()
        .filter(|&(handle, _)| !uses[handle].is_empty())
        .filter_map(|(_, var)| {
            let kind = match var.space {
                naga::AddressSpace::Uniform => "Uniform",
                naga::AddressSpace::Storage { access } => {
                    if access.contains(naga::StorageAccess::STORE) {
                        "Storage { read_only: false }"
                    } else {
                        "Storage { read_only: true }"
                    }
                }
                naga::AddressSpace::Handle => {
                    panic!("{artifact}: textures and samplers unsupported")
                }
                _ => return None,
            };
            let rb = var
                .binding
                .as_ref()
                .unwrap_or_else(|| panic!("{artifact}: unbound resource"));
            Some(Reflected {
                group: rb.group,
                binding: rb.binding,
                name: var
                    .name
                    .clone()
                    .unwrap_or_else(|| panic!("{artifact}: unnamed binding")),
                kind,
                // Runtime-sized arrays count one element, as WebGPU's minimum binding size.
                min_size: module.types[var.ty].inner.size(module.to_ctx()),
            })
        })
        .collect();
    bindings.sort_by_key(|b| (b.group, b.binding));
    Kernel {
        artifact: artifact.to_owned(),
        entry: entry.name.clone(),
        bindings,
    }
}

impl Kernel {
    /// The Rust constant of this kernel, named after its artifact in capitals.
    pub fn constant(&self) -> String {
        let mut s = String::new();
        let a = &self.artifact;
        let _ = writeln!(s, "/// Artifact `{a}` (entry point `{}`).", self.entry);
        let _ = writeln!(s, "pub const {}: Kernel = Kernel {{", self.const_name());
        let _ = writeln!(s, "    artifact: {a:?},");
        let _ = writeln!(s, "    entry: {:?},", self.entry);
        let _ = writeln!(
            s,
            "    wgsl: include_str!(concat!(env!(\"OUT_DIR\"), \"/{a}.wgsl\")),"
        );
        let _ = writeln!(s, "    bindings: &[");
        for b in &self.bindings {
            let _ = writeln!(
                s,
                "        Binding {{ group: {}, binding: {}, name: {:?}, kind: BindingKind::{}, min_size: {} }},",
                b.group, b.binding, b.name, b.kind, b.min_size
            );
        }
        let _ = writeln!(s, "    ],\n}};");
        s
    }

    /// The constant's name: the artifact's, in capitals.
    pub fn const_name(&self) -> String {
        self.artifact.to_uppercase()
    }
}

/// The Rust source of every kernel's constant, and `ALL` listing them in link order.
pub fn source(kernels: &[Kernel]) -> String {
    let mut s = String::from("// Written by shaders/build.rs from the linked kernels.\n\n");
    for k in kernels {
        s.push_str(&k.constant());
        s.push('\n');
    }
    let _ = writeln!(s, "/// Every compute kernel, in link order.");
    let _ = writeln!(s, "pub const ALL: [Kernel; {}] = [", kernels.len());
    for k in kernels {
        let _ = writeln!(s, "    {},", k.const_name());
    }
    s.push_str("];\n");
    s
}
