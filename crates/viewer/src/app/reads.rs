//! What the UI waits for across frames without blocking (`crate::pending`): the spawned
//! bombs it lists, the fragments under a click that places a bomb, and, in a browser,
//! the bytes of dropped files.

use std::path::Path;
use std::sync::Arc;

use exploder_sim::mesh::MemoryFiles;

use super::ExploderApp;
use crate::panels::bombs::add_bomb;
use crate::pending::{Pending, take_ready};
use crate::pick::{Ray, pick_fragment};

/// A click that places a bomb once the fragments it was made on have been read.
pub(super) struct Pick {
    pub ray: Ray,
    /// The time shown when clicked: the bomb goes off then.
    pub now: f32,
    pub fragments: Pending<Result<exploder_sim::Fragments, String>>,
}

/// Files dropped in a browser: names and bytes.
pub(crate) type DroppedBytes = Pending<Result<Vec<(String, Vec<u8>)>, String>>;

impl ExploderApp {
    /// Takes the readbacks that have arrived: the spawned bombs, the fragments a click
    /// waits for to place a bomb, dropped files' bytes.
    pub(super) fn receive_reads(&mut self) {
        match take_ready(&mut self.spawned_read) {
            Some(Ok(s)) => self.spawned = s,
            Some(Err(e)) => self.error = Some(e),
            None => {}
        }
        self.place_when_read();
        match take_ready(&mut self.dropped_read) {
            Some(Ok(files)) => self.open_dropped(files),
            Some(Err(e)) => self.error = Some(format!("could not read the dropped files: {e}")),
            None => {}
        }
    }

    /// Places the bomb of a click once the fragments it was made on have arrived: where
    /// the click's ray first meets them, going off at the time shown when clicked.
    pub(super) fn place_when_read(&mut self) {
        let Some(pick) = &mut self.pick else {
            return;
        };
        let Some(read) = pick.fragments.poll() else {
            return;
        };
        let (ray, now) = (pick.ray, pick.now);
        self.pick = None;
        let hit = match read {
            Ok(f) => pick_fragment(&ray, &f).map(|(_, s)| ray.at(s)),
            Err(e) => {
                self.error = Some(format!("could not read the fragments back: {e}"));
                return;
            }
        };
        match hit {
            Some(p) => {
                add_bomb(&mut self.doc.scene, &mut self.selected, p.to_array(), now);
                self.info = Some(format!(
                    "Bomb {} placed at ({:.3}, {:.3}, {:.3}), going off at t = {now:.2} s",
                    self.doc.scene.bombs.len(),
                    p.x,
                    p.y,
                    p.z
                ));
            }
            None => self.info = Some("Click on the mesh itself to place a bomb there".into()),
        }
    }

    /// Opens files dropped in a browser, as the page's *Open files…* does: a scene
    /// (`.toml`) with the other files as its own, else a mesh (`.obj`, `.gltf`, `.glb`)
    /// in place of the scene's, keeping the bombs. Files are keyed by name: an OBJ's
    /// `.mtl` and textures arrive beside it.
    fn open_dropped(&mut self, dropped: Vec<(String, Vec<u8>)>) {
        let mut files = MemoryFiles::new();
        let names: Vec<String> = dropped.iter().map(|(n, _)| n.clone()).collect();
        for (name, bytes) in dropped {
            files.insert(&name, bytes);
        }
        let is = |n: &&String, exts: &[&str]| {
            let ext = Path::new(n.as_str()).extension().and_then(|e| e.to_str());
            ext.is_some_and(|e| exts.iter().any(|x| e.eq_ignore_ascii_case(x)))
        };
        if let Some(scene) = names.iter().find(|n| is(n, &["toml"])) {
            let text = files.get(Path::new(scene)).map(String::from_utf8_lossy);
            let text = text.unwrap_or_default().into_owned();
            self.open_text(&text, Path::new(scene), Arc::new(files));
        } else if let Some(mesh) = names.iter().find(|n| is(n, &["obj", "gltf", "glb"])) {
            self.replace_mesh(Path::new(mesh), &files);
        } else {
            self.error = Some(format!(
                "{}: drop a scene (.toml) or a mesh (.obj, .gltf, .glb)",
                names.join(", ")
            ));
        }
    }
}
