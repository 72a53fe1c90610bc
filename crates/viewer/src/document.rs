//! The edited scene: what the panels change, what is saved, and how files become
//! scenes.
//!
//! A [`LoadedScene`] keeps its mesh path relative to the scene file, exactly as the
//! TOML stores it. Saving to another folder rewrites that path relative to the new
//! file (absolute when the two share nothing but the root), so a saved scene loads
//! back equal and finds the same mesh; the colliders' mesh paths likewise.

use std::path::{Component, Path, PathBuf};

use exploder_sim::LoadedScene;

/// What kind of file a path names, by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FileKind {
    /// A scene (`.toml`).
    Scene,
    /// A mesh (`.obj`, `.gltf`, `.glb`).
    Mesh,
}

impl FileKind {
    /// The kind of `path`, or an error naming the extensions understood.
    pub fn of(path: &Path) -> Result<FileKind, String> {
        let toml = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"));
        if toml {
            Ok(FileKind::Scene)
        } else if exploder_sim::mesh::Format::of(path).is_ok() {
            Ok(FileKind::Mesh)
        } else {
            let ext = path
                .extension()
                .map(|e| e.to_string_lossy().to_ascii_lowercase());
            Err(format!(
                "{}: cannot open files of type {:?}: expected a scene (.toml) or a mesh (.obj, .gltf, .glb)",
                path.display(),
                ext.unwrap_or_default()
            ))
        }
    }
}

/// `path` made absolute (against the current folder) with `.` and `..` resolved
/// lexically; the file need not exist. Where there is no current folder (a browser) the
/// path stays relative, and a `..` with nothing before it is kept.
pub fn absolute_lexical(path: &Path) -> PathBuf {
    let abs = std::path::absolute(path).unwrap_or_else(|_| path.to_owned());
    let mut out = PathBuf::new();
    for c in abs.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.components().next_back() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                None | Some(Component::ParentDir) => out.push(".."),
                // `..` of the root is the root.
                Some(_) => {}
            },
            other => out.push(other),
        }
    }
    out
}

/// `target` relative to the folder `base`, both made absolute first. Absolute when
/// they share no folder below the root (or sit on different drives).
pub fn relative_to(target: &Path, base: &Path) -> PathBuf {
    let target = absolute_lexical(target);
    let base = absolute_lexical(base);
    let t: Vec<Component> = target.components().collect();
    let b: Vec<Component> = base.components().collect();
    let common = t.iter().zip(&b).take_while(|(x, y)| x == y).count();
    // Only the root (or a drive prefix) in common: an absolute path is clearer.
    let roots = t
        .iter()
        .take_while(|c| matches!(c, Component::Prefix(_) | Component::RootDir))
        .count();
    if common <= roots {
        return target;
    }
    let mut out = PathBuf::new();
    for _ in common..b.len() {
        out.push("..");
    }
    for c in &t[common..] {
        out.push(c);
    }
    out
}

/// The folder a scene file's relative paths start from.
pub(crate) fn scene_dir(scene_file: &Path) -> PathBuf {
    match scene_file.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_owned(),
        _ => PathBuf::from("."),
    }
}

/// `loaded` with its mesh replaced by the file at `mesh` (a path as the user typed
/// it, relative to the current folder); everything else is kept.
pub fn with_mesh(loaded: &LoadedScene, mesh: &Path) -> LoadedScene {
    let mut out = loaded.clone();
    out.scene.mesh.path = relative_to(mesh, &scene_dir(&loaded.path));
    out
}

/// Collider mesh `mesh` (a path as the user typed it, relative to the current folder)
/// as `loaded`'s `[[collider]]` table names it: relative to the scene file.
pub fn collider_path_in(loaded: &LoadedScene, mesh: &Path) -> PathBuf {
    relative_to(mesh, &scene_dir(&loaded.path))
}

/// A copy of `loaded` as it will be after saving to `path`: same scene, mesh and
/// collider paths rewritten relative to the new file.
pub fn moved_to(loaded: &LoadedScene, path: &Path) -> LoadedScene {
    let mesh = loaded.mesh_path();
    let mut scene = loaded.scene.clone();
    scene.mesh.path = relative_to(&mesh, &scene_dir(path));
    for (i, c) in scene.colliders.iter_mut().enumerate() {
        c.path = relative_to(&loaded.collider_path(i), &scene_dir(path));
    }
    LoadedScene {
        scene,
        path: path.to_owned(),
    }
}

/// Writes `loaded` (already [`moved_to`] its file) as TOML, atomically; refused in a
/// browser, which downloads [`crate::ExploderApp::scene_toml`] instead.
pub fn write_scene(loaded: &LoadedScene) -> Result<(), String> {
    crate::platform::write_scene(loaded)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_paths() {
        let r = relative_to(Path::new("/a/b/mesh.obj"), Path::new("/a/c/d"));
        assert_eq!(r, PathBuf::from("../../b/mesh.obj"));
        let r = relative_to(Path::new("/a/b/mesh.obj"), Path::new("/a/b"));
        assert_eq!(r, PathBuf::from("mesh.obj"));
        let r = relative_to(Path::new("/x/mesh.obj"), Path::new("/a/b"));
        assert_eq!(r, PathBuf::from("/x/mesh.obj"));
        let r = relative_to(Path::new("/a/b/../m.obj"), Path::new("/a/./c"));
        assert_eq!(r, PathBuf::from("../m.obj"));
    }

    #[test]
    fn lexical_parents_stop_at_the_root() {
        assert_eq!(
            absolute_lexical(Path::new("/a/../../b")),
            PathBuf::from("/b")
        );
    }

    #[test]
    fn kinds() {
        assert_eq!(FileKind::of(Path::new("x/s.TOML")), Ok(FileKind::Scene));
        assert_eq!(FileKind::of(Path::new("m.glb")), Ok(FileKind::Mesh));
        assert!(FileKind::of(Path::new("m.stl")).is_err());
    }
}
