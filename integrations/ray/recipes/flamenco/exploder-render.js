// Flamenco 3 job type: an Exploder render in frame chunks. Put this file in the Manager's
// `scripts/` folder; every Worker needs `exploder` on its PATH and the shared storage mounted.
// Each task renders `--start-frame A --end-frame B` of one whole run (byte for byte the same
// frames, on any Worker). `--resume` keeps the frames an earlier, interrupted attempt of the
// task wrote, so a requeued task finishes to the same bytes.

const JOB_TYPE = {
  label: "Exploder Render",
  description: "Render an Exploder scene to PNG frames, in chunks of frames",
  settings: [
    { key: "scene", type: "string", subtype: "file_path", required: true,
      description: "Scene file (.toml) on the shared storage" },
    { key: "frames", type: "string", required: true, default: "0-119",
      description: "Frame range, e.g. 0-119 (frame k at time k / fps)" },
    { key: "chunk_size", type: "int32", default: 10, required: true,
      description: "Frames per task" },
    { key: "render_output_path", type: "string", subtype: "dir_path", required: true,
      description: "Folder for frame_00000.png, … on the shared storage" },
    { key: "run_frames", type: "int32", default: 120, required: true,
      description: "Frames of the whole run (exploder --frames)" },
    { key: "extra_args", type: "string", default: "--size 1280x720",
      description: "More exploder render options, space-separated" },
  ],
};

function compileJob(job) {
  const settings = job.settings;
  const extra = settings.extra_args ? settings.extra_args.split(" ").filter((a) => a) : [];
  for (const chunk of frameChunker(settings.frames, settings.chunk_size)) {
    // frameChunker gives "A-B" (or "A" for a chunk of one frame) for a contiguous range.
    const [first, last] = chunk.includes("-") ? chunk.split("-") : [chunk, chunk];
    const task = author.Task(`exploder-${chunk}`, "misc");
    task.addCommand(author.Command("exec", {
      exe: "exploder",
      args: ["render", settings.scene, "-o", settings.render_output_path,
        "--frames", String(settings.run_frames), ...extra,
        "--start-frame", first, "--end-frame", last, "--resume"],
    }));
    job.addTask(task);
  }
}
