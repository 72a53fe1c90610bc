//! `--allow-outside-paths`: the command-line side of `exploder_sim::mesh::LoadOptions`.

use exploder_sim::mesh::LoadOptions;

/// How meshes are read (flattened into every subcommand that loads one).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct LoadArgs {
    /// Let a model read files outside its own folder (absolute paths and `..` that
    /// climbs out of it in glTF URIs or OBJ `mtllib`); refused by default.
    #[arg(long)]
    pub allow_outside_paths: bool,
}

/// Prints what of the mesh's look could not be loaded, one `warning:` line each.
pub fn print_warnings(report: &exploder_sim::LoadReport) {
    for w in &report.warnings {
        eprintln!("warning: {w}");
    }
}

impl LoadArgs {
    /// The load options these flags ask for.
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            allow_outside_paths: self.allow_outside_paths,
            ..LoadOptions::default()
        }
    }
}
