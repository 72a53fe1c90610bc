//! `exploder wedge SCENE --vary KEY=V1,V2,… [--vary …] [--zip] -o DIR`: the scene
//! rendered once per combination of values, each variant into `DIR/<variant>/` (its
//! `scene.toml` and frames, byte for byte what `exploder render` of that file writes)
//! and a contact sheet of all variants per frame, `DIR/sheet_00000.png`, …. Every
//! variant is checked before anything is written; the renders run one after another
//! through `render`'s own code, each on all the cores the frame loop uses.

mod font;
mod sheet;
mod vary;

use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use exploder_render::Image;
use exploder_render::frame_loop::{Existing, Interrupt, frame_file_name};
use exploder_render::output::{read_png, write_atomically, write_png};
use exploder_sim::{LoadedScene, Scene, SimError};
use rayon::prelude::*;
use toml::{Table, Value};

use crate::frames::progress_bar;
use crate::render_cmd::{self, Bar, Prepared, RenderArgs};
use crate::usage::UsageError;
use sheet::Layout;
use vary::Vary;

/// The longest folder name a variant may get (file systems allow 255 bytes).
const MAX_NAME_BYTES: usize = 200;

/// Arguments of `exploder wedge`.
#[derive(clap::Args, Debug)]
#[command(
    mut_arg("out", |a| a.required(true).help(
        "Folder of the wedge: DIR/<variant>/ per variant (its scene.toml and frames) and \
         the contact sheets DIR/sheet_00000.png, …"
    )),
    mut_arg("scene", |a| a.help("The scene file (.toml) the variants start from")),
    // One GIF path cannot serve several variants; `render --gif` of a variant's scene.
    mut_arg("gif", |a| a.hide(true)),
)]
pub struct WedgeArgs {
    /// `render`'s arguments, applied to every variant.
    #[command(flatten)]
    pub render: RenderArgs,
    /// A scene key and its values, KEY=V1,V2,… (the key as the scene's errors name it:
    /// bomb[0].c, ground.friction, physics.drag, mesh.subdivision, render.thickness);
    /// repeat for more keys.
    #[arg(long = "vary", value_name = "KEY=V1,V2,…", required = true)]
    pub vary: Vec<String>,
    /// Pair the lists (the first values together, then the second, …) instead of
    /// taking their Cartesian product (in the order given, the last key fastest).
    #[arg(long)]
    pub zip: bool,
    /// List the variants (folder and values) and exit without writing anything.
    #[arg(long)]
    pub dry_run: bool,
}

/// One combination of values.
struct Variant {
    /// `(key, value as typed)`, one per `--vary`.
    pairs: Vec<(String, String)>,
    /// Its folder under `DIR`.
    name: String,
    /// Its scene file's text.
    text: String,
    /// That text parsed and validated.
    scene: Scene,
}

impl Variant {
    /// The tile's label: `bomb[0].c = 0.05`, a line per key.
    fn label(&self) -> Vec<String> {
        self.pairs.iter().map(|(k, v)| format!("{k} = {v}")).collect()
    }

    /// How errors name it: `--vary bomb[0].c=-1 --vary ground.friction=0.5`.
    fn flags(&self) -> String {
        flags(&self.pairs)
    }
}

fn flags(pairs: &[(String, String)]) -> String {
    pairs
        .iter()
        .map(|(k, v)| format!("--vary {k}={v}"))
        .collect::<Vec<_>>()
        .join(" ")
}

/// Runs the command.
pub fn run(args: &WedgeArgs) -> anyhow::Result<()> {
    let r = &args.render;
    if r.gif.is_some() {
        return Err(UsageError(
            "--gif: a wedge writes contact sheets, not a GIF; `exploder render \
             DIR/<variant>/scene.toml --gif FILE` makes one of a variant"
                .into(),
        )
        .into());
    }
    let dir = r.out.clone().ok_or_else(|| UsageError("-o DIR is required".into()))?;
    let base = LoadedScene::load(&r.scene)?;
    let varies = parse_varies(&r.scene, &args.vary)?;
    let combos = vary::expand(&varies, args.zip)
        .map_err(|e| UsageError(format!("{}: {e}", r.scene.display())))?;
    let doc = base_document(&r.scene)?;
    let variants = combos
        .iter()
        .map(|idx| variant(&r.scene, &doc, &varies, idx))
        .collect::<Result<Vec<_>, _>>()?;
    check_names(&r.scene, &variants)?;
    if args.dry_run {
        print_variants(&varies, &variants, &dir, args.zip);
        return Ok(());
    }
    let interrupt = Interrupt::install().context("cannot install the signal handlers")?;
    let renders: Vec<RenderArgs> = variants
        .iter()
        .map(|v| RenderArgs {
            scene: dir.join(&v.name).join("scene.toml"),
            out: Some(dir.join(&v.name)),
            gif: None,
            ..r.clone()
        })
        .collect();
    // Every refusal before the first file is written: plans, frames, scenes, sheets.
    let plans = variants
        .iter()
        .zip(&renders)
        .map(|(v, a)| {
            let loaded = LoadedScene {
                scene: v.scene.clone(),
                path: a.scene.clone(),
            };
            render_cmd::prepare_loaded(a, loaded)
                .with_context(|| format!("{}: {}", r.scene.display(), v.flags()))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let existing = render_cmd::existing(r);
    check_scene_files(&variants, &renders, existing)?;
    let sheets = sheet_range(&plans);
    check_sheets(&dir, sheets.clone(), existing)?;
    write_scene_files(&variants, &renders)?;
    let summary = render_all(r, &variants, &renders, &plans, interrupt.clone())?;
    let layout = Layout::new(
        columns(&varies, variants.len(), args.zip),
        variants.len(),
        largest(&plans),
        &variants.iter().map(Variant::label).collect::<Vec<_>>(),
    );
    write_sheets(&dir, &layout, &variants, &plans, sheets.clone(), &interrupt)?;
    for line in summary {
        outln!("{line}");
    }
    let (w, h) = layout.size();
    outln!(
        "sheets      {} contact sheets of {w}×{h} ({} × {} tiles) to {}",
        sheets.end - sheets.start,
        layout.cols,
        layout.rows,
        dir.join("sheet_*.png").display()
    );
    Ok(())
}

fn parse_varies(scene: &Path, specs: &[String]) -> Result<Vec<Vary>, UsageError> {
    let mut varies: Vec<Vary> = Vec::new();
    for spec in specs {
        let refuse = |why: String| UsageError(format!("{}: --vary {spec}: {why}", scene.display()));
        let v = Vary::parse(spec).map_err(refuse)?;
        if varies.iter().any(|w| w.key == v.key) {
            return Err(refuse(format!("{} is varied twice", v.key)));
        }
        varies.push(v);
    }
    Ok(varies)
}

/// The base scene's TOML document (the scene has loaded, so it reads and parses).
fn base_document(scene: &Path) -> anyhow::Result<Table> {
    let text = std::fs::read_to_string(scene).map_err(|source| SimError::Io {
        path: scene.to_owned(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| {
        SimError::SceneParse {
            path: scene.to_owned(),
            reason: e.to_string(),
        }
        .into()
    })
}

/// The variant of `idx` (one value index per `--vary`): the document with its values
/// set and its paths made absolute, checked by the scene's own parser and validation.
fn variant(
    base: &Path,
    doc: &Table,
    varies: &[Vary],
    idx: &[usize],
) -> Result<Variant, UsageError> {
    let pairs: Vec<(String, String)> = varies
        .iter()
        .zip(idx)
        .map(|(v, &i)| (v.key.clone(), v.values[i].0.clone()))
        .collect();
    let refuse = |why: String| UsageError(format!("{}: {}: {why}", base.display(), flags(&pairs)));
    let mut d = doc.clone();
    for (v, &i) in varies.iter().zip(idx) {
        v.apply(&mut d, i).map_err(refuse)?;
    }
    resolve_paths(&mut d, base).map_err(|e| refuse(e.to_string()))?;
    let body = toml::to_string(&d).map_err(|e| refuse(e.to_string()))?;
    let header: String = pairs
        .iter()
        .map(|(k, v)| format!("# {k} = {v}\n"))
        .collect::<String>()
        .chars()
        .map(|c| if c.is_control() && c != '\n' { ' ' } else { c })
        .collect();
    let text = format!("# A variant written by `exploder wedge`; paths are absolute.\n{header}\n{body}");
    let scene = Scene::from_toml_str(&text, base).map_err(|e| refuse(scene_reason(e)))?;
    let refs: Vec<(&str, &str)> = pairs.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
    Ok(Variant {
        name: vary::folder_name(&refs),
        pairs,
        text,
        scene,
    })
}

/// A scene error without the file name in front (the caller names the file).
fn scene_reason(e: SimError) -> String {
    match e {
        SimError::SceneValue { key, reason, .. } => format!("{key}: {reason}"),
        SimError::SceneParse { reason, .. } => reason,
        e => e.to_string(),
    }
}

/// Makes `mesh.path` and each `collider[i].path` absolute, as the base scene resolves
/// them (against its folder), so the variant's scene file finds the same files.
fn resolve_paths(doc: &mut Table, base: &Path) -> std::io::Result<()> {
    let scene = std::path::absolute(base)?;
    let folder = scene.parent().unwrap_or(Path::new("/"));
    let resolve = |t: &mut Table| -> std::io::Result<()> {
        if let Some(Value::String(p)) = t.get_mut("path")
            && Path::new(p.as_str()).is_relative()
        {
            // Lexically, not canonically: a model's own references stay relative to
            // the path the scene names (a symlinked model keeps its folder).
            let abs = std::path::absolute(folder.join(p.as_str()))?;
            if let Some(s) = abs.to_str() {
                *p = s.to_owned();
            }
        }
        Ok(())
    };
    if let Some(Value::Table(mesh)) = doc.get_mut("mesh") {
        resolve(mesh)?;
    }
    if let Some(Value::Array(colliders)) = doc.get_mut("collider") {
        for c in colliders {
            if let Value::Table(t) = c {
                resolve(t)?;
            }
        }
    }
    Ok(())
}

/// Folder names must differ, also in case (macOS and Windows fold it), and fit.
fn check_names(base: &Path, variants: &[Variant]) -> Result<(), UsageError> {
    let mut seen: HashMap<String, usize> = HashMap::new();
    for (i, v) in variants.iter().enumerate() {
        if v.name.len() > MAX_NAME_BYTES {
            return Err(UsageError(format!(
                "{}: {}: the folder name {} is over {MAX_NAME_BYTES} bytes; vary fewer keys \
                 at once",
                base.display(),
                v.flags(),
                v.name
            )));
        }
        if let Some(j) = seen.insert(v.name.to_lowercase(), i) {
            return Err(UsageError(format!(
                "{}: {} and {} would share the folder {}; give the values apart",
                base.display(),
                variants[j].flags(),
                v.flags(),
                v.name
            )));
        }
    }
    Ok(())
}

fn print_variants(varies: &[Vary], variants: &[Variant], dir: &Path, zip: bool) {
    let shape = varies
        .iter()
        .map(|v| v.values.len().to_string())
        .collect::<Vec<_>>()
        .join(if zip { " zipped with " } else { " × " });
    outln!(
        "wedge       {} variants ({shape}) into {}",
        variants.len(),
        dir.display()
    );
    let width = variants.iter().map(|v| v.name.len()).max().unwrap_or(0);
    for v in variants {
        outln!("  {:width$}  {}", v.name, v.label().join(", "));
    }
}

/// A variant's existing scene file is kept when it is the same text, replaced with
/// `--overwrite`, refused otherwise (a resumed wedge must be the same wedge).
fn check_scene_files(
    variants: &[Variant],
    renders: &[RenderArgs],
    existing: Existing,
) -> Result<(), UsageError> {
    for (v, a) in variants.iter().zip(renders) {
        let Ok(old) = std::fs::read(&a.scene) else {
            continue;
        };
        if old != v.text.as_bytes() && existing != Existing::Replace {
            return Err(UsageError(format!(
                "{}: exists with other contents (another wedge's?); pass --overwrite to \
                 replace it",
                a.scene.display()
            )));
        }
    }
    Ok(())
}

fn sheet_name(k: u64) -> String {
    format!("sheet_{k:05}.png")
}

/// The frames any variant renders: one sheet each.
fn sheet_range(plans: &[Prepared]) -> std::ops::Range<u64> {
    let start = plans.iter().map(|p| p.plan.range.start).min().unwrap_or(0);
    let end = plans.iter().map(|p| p.plan.range.end).max().unwrap_or(0);
    start..end
}

fn check_sheets(dir: &Path, range: std::ops::Range<u64>, existing: Existing) -> Result<(), UsageError> {
    if existing != Existing::Refuse {
        return Ok(());
    }
    let found: Vec<PathBuf> = range
        .map(|k| dir.join(sheet_name(k)))
        .filter(|p| p.exists())
        .collect();
    match found.first() {
        Some(first) => Err(UsageError(format!(
            "{} exists{}; pass --overwrite to replace it",
            first.display(),
            match found.len() - 1 {
                0 => String::new(),
                n => format!(" (and {n} more)"),
            }
        ))),
        None => Ok(()),
    }
}

fn write_scene_files(variants: &[Variant], renders: &[RenderArgs]) -> anyhow::Result<()> {
    for (v, a) in variants.iter().zip(renders) {
        if std::fs::read(&a.scene).is_ok_and(|old| old == v.text.as_bytes()) {
            continue;
        }
        if let Some(folder) = a.scene.parent() {
            std::fs::create_dir_all(folder)
                .with_context(|| format!("cannot create {}", folder.display()))?;
        }
        write_atomically(&a.scene, |w| w.write_all(v.text.as_bytes()).map_err(|e| e.to_string()))?;
    }
    Ok(())
}

/// Renders every variant from its written scene file, as `exploder render` of it
/// would, under one progress bar; returns a summary line per variant.
fn render_all(
    r: &RenderArgs,
    variants: &[Variant],
    renders: &[RenderArgs],
    plans: &[Prepared],
    interrupt: Interrupt,
) -> anyhow::Result<Vec<String>> {
    let total = plans.iter().map(|p| p.plan.count()).sum();
    let bar = progress_bar(total, "frames");
    let mut ctx = None;
    let mut bar_at = Bar {
        bar: bar.clone(),
        interrupt,
        offset: 0,
    };
    let mut lines = vec![format!(
        "wedge       {} variants to {}",
        variants.len(),
        r.out.as_deref().unwrap_or(Path::new("")).display()
    )];
    let result = (|| {
        for (v, a) in variants.iter().zip(renders) {
            let named = || format!("{}: {}", r.scene.display(), v.flags());
            let p = render_cmd::prepare(a).with_context(named)?;
            let built = render_cmd::build(a, &p).with_context(named)?;
            // One device for all variants (as `render` opens one for its run).
            let ctx = match &ctx {
                Some(c) => std::sync::Arc::clone(c),
                None => ctx.insert(render_cmd::open_context(r)?).clone(),
            };
            let (engine, rendered) = render_cmd::render_built(a, &p, &built, &ctx, &mut bar_at)?;
            bar_at.offset += p.plan.count();
            let (w, h) = p.plan.size();
            lines.push(format!(
                "  {}  {} frames of {w}×{h}{} ({}, {:.2} s)",
                v.name,
                rendered.frames,
                match rendered.kept {
                    0 => String::new(),
                    n => format!(", {n} kept"),
                },
                engine.name(),
                rendered.wall.as_secs_f64()
            ));
            if r.profile {
                render_cmd::print_profile(&rendered, p.plan.count());
            }
        }
        anyhow::Ok(())
    })();
    bar.finish_and_clear();
    result.map(|()| lines)
}

/// Columns of the sheet: every variant in one row up to 4; a product's last key
/// across (its other keys down); otherwise a square-ish grid.
fn columns(varies: &[Vary], count: usize, zip: bool) -> u32 {
    let last = varies.last().map_or(1, |v| v.values.len());
    let cols = if count <= 4 {
        count
    } else if !zip && varies.len() >= 2 {
        last
    } else {
        (count as f64).sqrt().ceil() as usize
    };
    cols.max(1) as u32
}

fn largest(plans: &[Prepared]) -> (u32, u32) {
    plans.iter().fold((1, 1), |(w, h), p| {
        let (pw, ph) = p.plan.size();
        (w.max(pw), h.max(ph))
    })
}

/// One contact sheet per frame any variant rendered, from the frames on disk.
fn write_sheets(
    dir: &Path,
    layout: &Layout,
    variants: &[Variant],
    plans: &[Prepared],
    range: std::ops::Range<u64>,
    interrupt: &Interrupt,
) -> anyhow::Result<()> {
    let labels: Vec<Vec<String>> = variants.iter().map(Variant::label).collect();
    range.into_par_iter().try_for_each(|k| {
        if interrupt.stopped() {
            return Err(anyhow::anyhow!(
                "stopped by a signal while writing the contact sheets; the variants' \
                 frames are complete (`--resume` writes the sheets)"
            ));
        }
        let frames = plans
            .iter()
            .map(|p| {
                p.plan
                    .range
                    .contains(&k)
                    .then(|| read_png(&p.plan.dir.join(frame_file_name(k))))
                    .transpose()
            })
            .collect::<Result<Vec<Option<Image>>, _>>()?;
        let sheet = sheet::compose(layout, &frames, &labels);
        write_png(&sheet, &dir.join(sheet_name(k)))?;
        Ok(())
    })
}
