//! `exploder wedge SCENE --vary KEY=V1,V2,… [--vary …] [--zip] -o DIR`: the scene
//! rendered once per combination of values, each variant into `DIR/<variant>/` (its
//! `scene.toml` and frames, byte for byte what `exploder render` of that file writes)
//! and a contact sheet of all variants per frame, `DIR/sheet_00000.png`, …. Every
//! variant is checked before anything is written; the renders run one after another
//! through `render`'s own code, each on all the cores the frame loop uses.

mod font;
mod output;
mod sheet;
mod variant;
mod vary;

use std::path::Path;

use anyhow::Context as _;
use exploder_render::frame_loop::Interrupt;
use exploder_sim::LoadedScene;

use crate::frames::progress_bar;
use crate::render_cmd::{self, Bar, Prepared, RenderArgs};
use crate::usage::UsageError;
use output::{
    check_scene_files, check_sheets, columns, largest, sheet_range, write_scene_files, write_sheets,
};
use sheet::Layout;
use variant::{Variant, base_document, check_names, parse_varies, variant};
use vary::Vary;

/// Arguments of `exploder wedge`.
#[derive(clap::Args, Debug)]
#[command(
    mut_arg("out", |a| a.required_unless_present("dry_run").help(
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
    // The base scene is loaded first, so that its own errors come as `render`'s do.
    LoadedScene::load(&r.scene)?;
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
        print_variants(&varies, &variants, r.out.as_deref(), args.zip);
        return Ok(());
    }
    let dir = r
        .out
        .clone()
        .ok_or_else(|| UsageError("-o DIR is required".into()))?;
    let interrupt = Interrupt::install().context("cannot install the signal handlers")?;
    // Every refusal before the first file is written: plans, frames, scenes, sheets.
    let (renders, plans) = prepare_all(r, &dir, &variants)?;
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

/// `1 variant`, `3 variants`.
fn count(n: usize) -> String {
    format!("{n} variant{}", if n == 1 { "" } else { "s" })
}

/// Each variant's `render` arguments (its scene file and folder under `dir`) and plan,
/// its frames checked against what exists and its scene built; nothing is written.
fn prepare_all(
    r: &RenderArgs,
    dir: &Path,
    variants: &[Variant],
) -> anyhow::Result<(Vec<RenderArgs>, Vec<Prepared>)> {
    let renders: Vec<RenderArgs> = variants
        .iter()
        .map(|v| RenderArgs {
            scene: dir.join(&v.name).join("scene.toml"),
            out: Some(dir.join(&v.name)),
            gif: None,
            ..r.clone()
        })
        .collect();
    let plans = variants
        .iter()
        .zip(&renders)
        .map(|(v, a)| {
            let loaded = LoadedScene {
                scene: v.scene.clone(),
                path: a.scene.clone(),
            };
            let named = || format!("{}: {}", r.scene.display(), v.flags());
            let p = render_cmd::prepare_loaded(a, loaded).with_context(named)?;
            // Built once here and dropped, so that what only the build refuses (a
            // missing mesh, the memory limit) stops the wedge before its first file.
            p.loaded.build_with(&a.load.options()).with_context(named)?;
            Ok(p)
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok((renders, plans))
}

fn print_variants(varies: &[Vary], variants: &[Variant], dir: Option<&Path>, zip: bool) {
    let shape = varies
        .iter()
        .map(|v| v.values.len().to_string())
        .collect::<Vec<_>>()
        .join(if zip { " zipped with " } else { " × " });
    outln!(
        "wedge       {} ({shape}){}",
        count(variants.len()),
        dir.map(|d| format!(" into {}", d.display()))
            .unwrap_or_default()
    );
    let width = variants.iter().map(|v| v.name.len()).max().unwrap_or(0);
    for v in variants {
        outln!("  {:width$}  {}", v.name, v.label().join(", "));
    }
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
        command: "wedge",
    };
    let mut lines = vec![format!(
        "wedge       {} to {}",
        count(variants.len()),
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
