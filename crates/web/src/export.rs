//! `exploder.exportGltf`: a scene's glTF export, byte for byte what `exploder export`
//! writes for the same options, on a CPU engine of its own (the native frames:
//! [`exploder_export`] builds both). Stepped one frame at a time so that the page can
//! yield between frames.

use exploder_engine::Engine;
use exploder_export::{
    DEFAULT_MAX_FRAMES, DEFAULT_MAX_SIZE_MIB, FrameRange, GltfOptions, GltfPlan, Timing, bin::Bin,
    bin_uri, glb,
};

use crate::session::{WebError, WebScene};

/// What to export, as `exploder export`'s flags say it (`None`: the flag's default).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct GltfRequest {
    /// `.gltf` JSON plus its buffer instead of one `.glb` (`--gltf`): the buffer's file
    /// name, which the JSON names (the CLI's `FILE.bin` beside `FILE.gltf`).
    pub separate_bin: Option<String>,
    /// `--frames`, `--duration`, `--fps`.
    pub timing: Timing,
    /// `--start-frame`, `--end-frame`.
    pub range: FrameRange,
    /// `--thickness`.
    pub thickness: Option<f32>,
    /// `--max-frames`.
    pub max_frames: Option<u64>,
    /// `--max-size` in MiB.
    pub max_size_mib: Option<u64>,
}

/// The export's bytes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GltfFiles {
    /// One `.glb`.
    Glb(Vec<u8>),
    /// A `.gltf` and its `.bin`.
    Gltf {
        /// The `.gltf` JSON.
        json: Vec<u8>,
        /// The buffer.
        bin: Vec<u8>,
    },
}

/// An export under way: the plan made, frames `0..next` simulated.
pub struct GltfRun<'a> {
    scene: &'a WebScene,
    plan: GltfPlan,
    bin: Bin,
    engine: Engine,
    fps: f32,
    binary: bool,
    next: u64,
}

impl std::fmt::Debug for GltfRun<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GltfRun")
            .field("range", &self.plan.range)
            .field("next", &self.next)
            .finish_non_exhaustive()
    }
}

/// `--thickness`: a finite number ≥ 0.
fn check_thickness(t: Option<f32>) -> Result<(), WebError> {
    match t {
        Some(t) if !t.is_finite() || t < 0.0 => Err(WebError::new(format!(
            "--thickness: must be a finite number ≥ 0, got {t}"
        ))),
        _ => Ok(()),
    }
}

impl<'a> GltfRun<'a> {
    /// Resolves the frames and plans the document (its size checked) before anything
    /// is simulated, as the command line does.
    pub fn new(scene: &'a WebScene, request: &GltfRequest) -> Result<GltfRun<'a>, WebError> {
        check_thickness(request.thickness)?;
        let loaded = scene.loaded();
        let max_frames = request.max_frames.unwrap_or(DEFAULT_MAX_FRAMES);
        let (fps, range) = request
            .timing
            .resolve(&loaded.scene, &request.range, max_frames, "export")
            .map_err(|e| WebError::new(e.0))?;
        let options = GltfOptions {
            fps,
            range,
            thickness: request.thickness,
            bin_uri: request.separate_bin.as_deref().map(bin_uri),
            max_size_mib: request.max_size_mib.unwrap_or(DEFAULT_MAX_SIZE_MIB),
        };
        let plan =
            GltfPlan::new(&loaded.scene, scene.built(), &options).map_err(|e| WebError::of(&e))?;
        Ok(GltfRun {
            bin: plan.bin(),
            engine: Engine::cpu_engine(scene.built().simulation.clone()),
            scene,
            plan,
            fps,
            binary: request.separate_bin.is_none(),
            next: 0,
        })
    }

    /// Frames to simulate in all (those before the range too).
    pub fn frames(&self) -> u64 {
        self.plan.range.end
    }

    /// Frames simulated so far.
    pub fn simulated(&self) -> u64 {
        self.next
    }

    /// Simulates the next frame (recording it when it is in the range); false when
    /// every frame is done.
    pub fn step(&mut self) -> Result<bool, WebError> {
        let k = self.next;
        if k >= self.frames() {
            return Ok(false);
        }
        let steps = self.scene.loaded().scene.steps_until(k as f32 / self.fps);
        self.engine.advance_to_step(steps)?;
        if self.plan.range.contains(&k) {
            let first = self.plan.range.start;
            self.bin.record(k - first, &self.engine.cpu().fragments);
        }
        self.next += 1;
        Ok(self.next < self.frames())
    }

    /// The export's bytes, once every frame is simulated.
    pub fn finish(mut self) -> Result<GltfFiles, WebError> {
        while self.step()? {}
        let json = std::mem::take(&mut self.plan.json);
        let bin = std::mem::take(&mut self.bin.bytes);
        match self.binary {
            false => Ok(GltfFiles::Gltf { json, bin }),
            true => glb(&json, &bin)
                .to_vec()
                .map(GltfFiles::Glb)
                .map_err(|e| WebError::new(format!("cannot write the GLB: {e}"))),
        }
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use exploder_sim::mesh::MemoryFiles;

    use super::*;

    fn scene() -> WebScene {
        let mut files = MemoryFiles::new();
        files.insert("m.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n".to_vec());
        let text = "[mesh]\npath = \"m.obj\"\n[simulation]\nduration = 0.05\nfps = 60\n";
        WebScene::load(text, "s.toml", files).unwrap()
    }

    #[test]
    fn a_glb_of_every_frame_and_the_cli_messages_for_bad_options() {
        let scene = scene();
        let run = GltfRun::new(&scene, &GltfRequest::default()).unwrap();
        // 0.05 s at 60 fps: frames 0 ..= 3.
        assert_eq!((run.frames(), run.simulated()), (4, 0));
        let GltfFiles::Glb(glb) = run.finish().unwrap() else {
            panic!("a .glb")
        };
        assert_eq!(&glb[..8], b"glTF\x02\0\0\0");
        assert_eq!(
            u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize,
            glb.len()
        );
        let again = GltfRun::new(&scene, &GltfRequest::default()).unwrap();
        assert_eq!(again.finish().unwrap(), GltfFiles::Glb(glb));
        let bad = |request: GltfRequest| GltfRun::new(&scene, &request).unwrap_err().to_string();
        let late = FrameRange {
            start_frame: None,
            end_frame: Some(9),
        };
        assert_eq!(
            bad(GltfRequest {
                range: late,
                ..Default::default()
            }),
            "--end-frame: the run has frames 0 to 3 (--frames, --duration, --fps), got 9"
        );
        assert_eq!(
            bad(GltfRequest {
                thickness: Some(-1.0),
                ..Default::default()
            }),
            "--thickness: must be a finite number ≥ 0, got -1"
        );
    }

    #[test]
    fn a_separate_buffer_is_named_percent_encoded() {
        let scene = scene();
        let request = GltfRequest {
            separate_bin: Some("my scene.bin".into()),
            ..Default::default()
        };
        let GltfFiles::Gltf { json, bin } =
            GltfRun::new(&scene, &request).unwrap().finish().unwrap()
        else {
            panic!("a .gltf and its .bin")
        };
        let json = String::from_utf8(json).unwrap();
        assert!(json.contains("\"uri\":\"my%20scene.bin\""), "{json}");
        assert!(
            json.contains(&format!("\"byteLength\":{}", bin.len())),
            "{json}"
        );
    }
}
