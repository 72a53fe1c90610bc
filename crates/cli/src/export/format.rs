//! Which file an export writes: `--format`, else `-o`'s extension, else a `.glb`
//! (docs/decisions.md, "Point caches").

use std::path::{Path, PathBuf};

use super::files::Outputs;
use crate::usage::UsageError;

/// `--format`'s values.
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
    /// Binary USD (a crate file: `.usd` or `.usdc`).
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
    /// A binary USD layer (crate file) at this path.
    Usdc(PathBuf),
}

const USDZ: &str = "-o {}: USDZ packages (.usdz) are not written; write a crate file \
                    with -o FILE.usdc (its texture beside it) or a text layer with -o FILE.usda";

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
            Some("usd" | "usdc") => FormatArg::Usd,
            Some("usdz") => {
                let p = out.map_or(PathBuf::new(), Path::to_path_buf);
                return Err(UsageError(USDZ.replace("{}", &p.display().to_string())));
            }
            other => {
                let got =
                    other.map_or("no extension".into(), |e| format!("unknown extension .{e}"));
                return Err(UsageError(format!(
                    "-o {}: {got}; the file name must end in .glb, .gltf (with \
                     --gltf), .pc2, .mdd, .usd, .usdc or .usda, or pass --format \
                     gltf|pc2|mdd|usd|usda",
                    out.map_or(PathBuf::new(), Path::to_path_buf).display()
                )));
            }
        },
    };
    let kind = match format {
        FormatArg::Gltf => return Ok(Target::Gltf(Outputs::new(out, scene, gltf)?)),
        FormatArg::Usd => return usd(true, gltf, out, ext.as_deref(), scene),
        FormatArg::Usda => return usd(false, gltf, out, ext.as_deref(), scene),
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

/// The target of `--format usd` or `usda` (`binary`: the former), or a `.usd`, `.usdc`
/// or `.usda` output.
fn usd(
    binary: bool,
    gltf: bool,
    out: Option<&Path>,
    ext: Option<&str>,
    scene: &Path,
) -> Result<Target, UsageError> {
    let (name, exts) = match binary {
        true => ("usd", &["usd", "usdc"][..]),
        false => ("usda", &["usda"][..]),
    };
    if gltf {
        return Err(UsageError(format!(
            "--gltf: writes glTF, but the format is {name}"
        )));
    }
    let path = match out {
        Some(p) if !ext.is_some_and(|e| exts.contains(&e)) => {
            let want = exts.iter().map(|e| format!(".{e}")).collect::<Vec<_>>();
            return Err(UsageError(format!(
                "-o {}: the file name must end in {} (--format {name})",
                p.display(),
                want.join(" or ")
            )));
        }
        Some(p) => p.to_owned(),
        None => {
            let stem = scene
                .file_stem()
                .map_or("scene".into(), |s| s.to_string_lossy());
            let ext = if binary { "usdc" } else { "usda" };
            PathBuf::from("out").join(format!("{stem}.{ext}"))
        }
    };
    Ok(match binary {
        true => Target::Usdc(path),
        false => Target::Usda(path),
    })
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
        let usdc = |p: &str| Ok(Target::Usdc(PathBuf::from(p)));
        assert_eq!(t(None, false, Some("a/x.usdc")), usdc("a/x.usdc"));
        assert_eq!(t(None, false, Some("x.USD")), usdc("x.USD"));
        assert_eq!(
            t(Some(FormatArg::Usd), false, None),
            usdc("out/debris.usdc")
        );
        let e = t(None, false, Some("x.usdz")).unwrap_err();
        assert!(
            e.starts_with("-o x.usdz: USDZ packages (.usdz) are not written"),
            "{e}"
        );
        let e = t(Some(FormatArg::Usd), false, Some("x.usda")).unwrap_err();
        assert!(
            e.contains("x.usda: the file name must end in .usd or .usdc"),
            "{e}"
        );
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
