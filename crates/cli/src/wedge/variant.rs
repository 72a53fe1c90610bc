//! The variants of a wedge: each combination of `--vary` values set in the base scene's
//! TOML document, checked by the scene's own parser and validation, with its folder
//! name and label.

use std::collections::HashMap;
use std::path::Path;

use exploder_sim::{Scene, SimError};
use toml::{Table, Value};

use super::vary::{self, Vary};
use crate::usage::UsageError;

/// The longest folder name a variant may get (file systems allow 255 bytes).
const MAX_NAME_BYTES: usize = 200;

/// One combination of values.
pub(super) struct Variant {
    /// `(key, value as typed)`, one per `--vary`.
    pub(super) pairs: Vec<(String, String)>,
    /// Its folder under `DIR`.
    pub(super) name: String,
    /// Its scene file's text.
    pub(super) text: String,
    /// That text parsed and validated.
    pub(super) scene: Scene,
}

impl Variant {
    /// The tile's label: `bomb[0].c = 0.05`, a line per key.
    pub(super) fn label(&self) -> Vec<String> {
        self.pairs
            .iter()
            .map(|(k, v)| format!("{k} = {v}"))
            .collect()
    }

    /// How errors name it: `--vary bomb[0].c=-1 --vary ground.friction=0.5`.
    pub(super) fn flags(&self) -> String {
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

/// Parses each `--vary`; a key given twice is refused (one value per key per variant).
pub(super) fn parse_varies(scene: &Path, specs: &[String]) -> Result<Vec<Vary>, UsageError> {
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
pub(super) fn base_document(scene: &Path) -> anyhow::Result<Table> {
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
pub(super) fn variant(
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
    let text =
        format!("# A variant written by `exploder wedge`; paths are absolute.\n{header}\n{body}");
    // The parser's own message without its excerpt of the generated text, whose line
    // numbers are of no file the user wrote.
    if let Err(e) = toml::from_str::<Scene>(&text) {
        return Err(refuse(e.message().trim_end().replace('\n', " ")));
    }
    let scene = Scene::from_toml_str(&text, base).map_err(|e| refuse(scene_reason(e)))?;
    let refs: Vec<(&str, &str)> = pairs
        .iter()
        .map(|(k, v)| (k.as_str(), v.as_str()))
        .collect();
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
pub(super) fn check_names(base: &Path, variants: &[Variant]) -> Result<(), UsageError> {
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
