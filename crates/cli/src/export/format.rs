//! Which file an export writes: `--format`, else `-o`'s extension, else a `.glb`
//! (docs/decisions.md, "Point caches").

use std::path::{Path, PathBuf};

use super::files::Outputs;
use crate::usage::UsageError;

/// `--format`'s values. `usd` is accepted by the parser so that it gets its own
/// message rather than clap's list.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum FormatArg {
    /// glTF 2.0: `.glb`, or `.gltf` plus `.bin` with `--gltf`.
    Gltf,
    /// PC2 point cache (little-endian) plus the base mesh as OBJ.
    Pc2,
    /// MDD point cache (big-endian) plus the base mesh as OBJ.
    Mdd,
    /// USD as a text layer (`.usda`).
    Usda,
    /// Binary USD (crate files): not built yet.
    Usd,
}

/// A point cache's byte layout ([`super::cache_layout`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CacheKind {
    /// PC2.
    Pc2,
    /// MDD.
    Mdd,
}

impl CacheKind {
    /// The file extension, which is also the `--format` value.
    pub fn ext(self) -> &'static str {
        match self {
            CacheKind::Pc2 => "pc2",
            CacheKind::Mdd => "mdd",
        }
    }
}

/// What an export writes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// glTF: a `.glb` or a `.gltf` plus `.bin`.
    Gltf(Outputs),
    /// A point cache at this path, its base mesh beside it.
    Cache(CacheKind, PathBuf),
    /// A text USD layer at this path.
    Usda(PathBuf),
}

const USD: &str = "binary USD (.usd, .usdc, .usdz, --format usd) is not built yet; \
                   write a text layer with -o FILE.usda or --format usda";

/// The target of `--format`, `--gltf` and `-o` for `scene` (whose stem names the
/// default output).
pub fn target(
    format: Option<FormatArg>,
    gltf: bool,
    out: Option<&Path>,
    scene: &Path,
) -> Result<Target, UsageError> {
    let ext = out
        .and_then(Path::extension)
        .map(|e| e.to_string_lossy().to_lowercase());
    let format = match format {
        Some(f) => f,
        None => match ext.as_deref() {
            None if out.is_none() => FormatArg::Gltf,
            Some("glb" | "gltf") => FormatArg::Gltf,
            Some("pc2") => FormatArg::Pc2,
            Some("mdd") => FormatArg::Mdd,
            Some("usda") => FormatArg::Usda,
            Some("usd" | "usdc" | "usdz") => FormatArg::Usd,
            other => {
                let got =
                    other.map_or("no extension".into(), |e| format!("unknown extension .{e}"));
                return Err(UsageError(format!(
                    "-o {}: {got}; the file name must end in .glb, .gltf (with \
                     --gltf), .pc2, .mdd or .usda, or pass --format gltf|pc2|mdd|usda",
                    out.map_or(PathBuf::new(), Path::to_path_buf).display()
                )));
            }
        },
    };
    let kind = match format {
        FormatArg::Gltf => return Ok(Target::Gltf(Outputs::new(out, scene, gltf)?)),
        FormatArg::Usd => return Err(UsageError(USD.into())),
        FormatArg::Usda => return usda(gltf, out, ext.as_deref(), scene),
        FormatArg::Pc2 => CacheKind::Pc2,
        FormatArg::Mdd => CacheKind::Mdd,
    };
    if gltf {
        return Err(UsageError(format!(
            "--gltf: writes glTF, but the format is {} (a point cache)",
            kind.ext()
        )));
    }
    let path = match out {
        Some(p) => p.to_owned(),
        None => {
            let stem = scene
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy());
            PathBuf::from("out").join(format!("{stem}.{}", kind.ext()))
        }
    };
    if out.is_some() && ext.as_deref() != Some(kind.ext()) {
        return Err(UsageError(format!(
            "-o {}: the file name must end in .{} (--format {})",
            path.display(),
            kind.ext(),
            kind.ext()
        )));
    }
    Ok(Target::Cache(kind, path))
}

/// The target of `--format usda` (or a `.usda` output).
fn usda(
    gltf: bool,
    out: Option<&Path>,
    ext: Option<&str>,
    scene: &Path,
) -> Result<Target, UsageError> {
    if gltf {
        return Err(UsageError(
            "--gltf: writes glTF, but the format is usda".into(),
        ));
    }
    match out {
        Some(p) if ext != Some("usda") => Err(UsageError(format!(
            "-o {}: the file name must end in .usda (--format usda)",
            p.display()
        ))),
        Some(p) => Ok(Target::Usda(p.to_owned())),
        None => {
            let stem = scene
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy());
            Ok(Target::Usda(
                PathBuf::from("out").join(format!("{stem}.usda")),
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use super::*;

    fn t(format: Option<FormatArg>, gltf: bool, out: Option<&str>) -> Result<Target, String> {
        target(format, gltf, out.map(Path::new), Path::new("s/debris.toml"))
            .map_err(|e| e.to_string())
    }

    #[test]
    fn the_format_comes_from_the_flag_else_the_extension() {
        let cache = |k, p: &str| Ok(Target::Cache(k, PathBuf::from(p)));
        assert_eq!(
            t(None, false, Some("a/x.pc2")),
            cache(CacheKind::Pc2, "a/x.pc2")
        );
        assert_eq!(
            t(None, false, Some("x.MDD")),
            cache(CacheKind::Mdd, "x.MDD")
        );
        assert_eq!(
            t(Some(FormatArg::Pc2), false, None),
            cache(CacheKind::Pc2, "out/debris.pc2")
        );
        let Ok(Target::Gltf(o)) = t(None, false, None) else {
            panic!("glTF by default")
        };
        assert_eq!(o.main, Path::new("out/debris.glb"));
        let Ok(Target::Gltf(o)) = t(None, true, Some("x.gltf")) else {
            panic!("--gltf")
        };
        assert_eq!(o.bin.as_deref(), Some(Path::new("x.bin")));
        let e = t(None, false, Some("x.abc")).unwrap_err();
        assert!(e.contains("x.abc: unknown extension .abc"), "{e}");
        let e = t(None, false, Some("x")).unwrap_err();
        assert!(e.contains("x: no extension;"), "{e}");
        let e = t(Some(FormatArg::Mdd), false, Some("x.pc2")).unwrap_err();
        assert!(e.contains("must end in .mdd"), "{e}");
        let e = t(None, false, Some("x.usdc")).unwrap_err();
        assert!(e.starts_with("binary USD (.usd, .usdc"), "{e}");
        let e = t(Some(FormatArg::Usd), false, None).unwrap_err();
        assert!(e.contains("write a text layer with -o FILE.usda"), "{e}");
        assert_eq!(
            t(None, false, Some("a/x.USDA")),
            Ok(Target::Usda(PathBuf::from("a/x.USDA")))
        );
        assert_eq!(
            t(Some(FormatArg::Usda), false, None),
            Ok(Target::Usda(PathBuf::from("out/debris.usda")))
        );
        let e = t(Some(FormatArg::Usda), false, Some("x.pc2")).unwrap_err();
        assert!(e.contains("x.pc2: the file name must end in .usda"), "{e}");
        let e = t(Some(FormatArg::Pc2), true, None).unwrap_err();
        assert!(e.starts_with("--gltf"), "{e}");
        // As before: a .gltf without --gltf names the flag.
        let e = t(None, false, Some("x.gltf")).unwrap_err();
        assert!(e.contains("must end in .glb (pass --gltf"), "{e}");
    }
}
