//! What a wedge writes besides the variants' frames: their scene files and the contact
//! sheets, each checked against what exists before anything is written.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context as _;
use exploder_render::Image;
use exploder_render::frame_loop::{Existing, Interrupt, frame_file_name};
use exploder_render::output::{read_png, write_atomically, write_png};
use rayon::prelude::*;

use super::sheet::{self, Layout};
use super::variant::Variant;
use super::vary::Vary;
use crate::render_cmd::{Prepared, RenderArgs};
use crate::usage::UsageError;

/// A variant's existing scene file is kept when it is the same text, replaced with
/// `--overwrite`, refused otherwise (a resumed wedge must be the same wedge).
pub(super) fn check_scene_files(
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

pub(super) fn sheet_name(k: u64) -> String {
    format!("sheet_{k:05}.png")
}

/// The frames any variant renders: one sheet each.
pub(super) fn sheet_range(plans: &[Prepared]) -> std::ops::Range<u64> {
    let start = plans.iter().map(|p| p.plan.range.start).min().unwrap_or(0);
    let end = plans.iter().map(|p| p.plan.range.end).max().unwrap_or(0);
    start..end
}

pub(super) fn check_sheets(
    dir: &Path,
    range: std::ops::Range<u64>,
    existing: Existing,
) -> Result<(), UsageError> {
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

pub(super) fn write_scene_files(
    variants: &[Variant],
    renders: &[RenderArgs],
) -> anyhow::Result<()> {
    for (v, a) in variants.iter().zip(renders) {
        if std::fs::read(&a.scene).is_ok_and(|old| old == v.text.as_bytes()) {
            continue;
        }
        if let Some(folder) = a.scene.parent() {
            std::fs::create_dir_all(folder)
                .with_context(|| format!("cannot create {}", folder.display()))?;
        }
        write_atomically(&a.scene, |w| {
            w.write_all(v.text.as_bytes()).map_err(|e| e.to_string())
        })?;
    }
    Ok(())
}

/// Columns of the sheet: every variant in one row up to 4; a product's last key
/// across (its other keys down); otherwise a square-ish grid.
pub(super) fn columns(varies: &[Vary], count: usize, zip: bool) -> u32 {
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

pub(super) fn largest(plans: &[Prepared]) -> (u32, u32) {
    plans.iter().fold((1, 1), |(w, h), p| {
        let (pw, ph) = p.plan.size();
        (w.max(pw), h.max(ph))
    })
}

/// One contact sheet per frame any variant rendered, from the frames on disk.
pub(super) fn write_sheets(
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
