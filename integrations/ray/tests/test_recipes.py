"""The farm-manager recipes of docs/farm.md (integrations/ray/recipes): their syntax, and the
frame ranges they hand exploder, with a stand-in `exploder` that prints its arguments."""

from __future__ import annotations

import json
import os
import shlex
import subprocess
from pathlib import Path

import yaml

RECIPES = Path(__file__).resolve().parents[1] / "recipes"

FLAMENCO_HARNESS = """
const frameChunker = (frames, size) => {
  const [a, b] = frames.split("-").map(Number);
  const out = [];
  for (let s = a; s <= b; s += size) {
    const e = Math.min(s + size - 1, b);
    out.push(s === e ? `${s}` : `${s}-${e}`);
  }
  return out;
};
const author = {
  Task: (name, type) => ({ name, type, commands: [], addCommand(c) { this.commands.push(c); } }),
  Command: (type, params) => ({ type, params }),
};
const job = { settings: { scene: "/s/x.toml", frames: "0-24", chunk_size: 10,
  render_output_path: "/s/out", run_frames: 25, extra_args: "--size 64x48" },
  tasks: [], addTask(t) { this.tasks.push(t); } };
compileJob(job);
console.log(JSON.stringify(job.tasks.map((t) => [t.name, t.commands[0].params])));
"""


def test_flamenco_job_type() -> None:
    js = RECIPES / "flamenco/exploder-render.js"
    subprocess.run(["node", "--check", str(js)], check=True)
    done = subprocess.run(
        ["node", "-e", js.read_text() + FLAMENCO_HARNESS],
        capture_output=True,
        text=True,
        check=True,
    )
    tasks = json.loads(done.stdout)
    assert [name for name, _ in tasks] == ["exploder-0-9", "exploder-10-19", "exploder-20-24"]
    assert tasks[2][1] == {
        "exe": "exploder",
        "args": [
            "render",
            "/s/x.toml",
            "-o",
            "/s/out",
            "--frames",
            "25",
            "--size",
            "64x48",
            "--start-frame",
            "20",
            "--end-frame",
            "24",
            "--resume",
        ],
    }


def command_line(file: str, tokens: dict[str, str]) -> list[str]:
    line = next(
        ln for ln in (RECIPES / file).read_text().splitlines() if ln and not ln.startswith("#")
    )
    for token, value in tokens.items():
        line = line.replace(token, value)
    subprocess.run(["bash", "-n", "-c", line], check=True)
    return shlex.split(line)


def test_opencue_and_deadline_command_lines() -> None:
    cue = command_line("cue/opencue.sh", {"#FRAME_START#": "40", "#FRAME_END#": "59"})
    deadline = command_line("cue/deadline.sh", {"<STARTFRAME>": "40", "<ENDFRAME>": "59"})
    for argv in (cue, deadline):
        assert argv[:2] == ["exploder", "render"]
        i = argv.index("--start-frame")
        assert argv[i : i + 5] == ["--start-frame", "40", "--end-frame", "59", "--resume"]


def test_kubernetes_indexed_job(tmp_path: Path) -> None:
    job = yaml.safe_load((RECIPES / "kubernetes/indexed-job.yaml").read_text())
    spec = job["spec"]
    assert (job["kind"], spec["completionMode"]) == ("Job", "Indexed")
    container = spec["template"]["spec"]["containers"][0]
    env = {e["name"]: e["value"] for e in container["env"]}
    frames, chunk = int(env["FRAMES"]), int(env["CHUNK"])
    assert spec["completions"] == -(-frames // chunk)
    fake = tmp_path / "exploder"
    fake.write_text('#!/bin/sh\necho "$@"\n')
    fake.chmod(0o755)
    ranges = []
    for index in (0, 1, spec["completions"] - 1):
        run_env = {
            **os.environ,
            **env,
            "JOB_COMPLETION_INDEX": str(index),
            "PATH": f"{tmp_path}:{os.environ['PATH']}",
        }
        done = subprocess.run(
            [*container["command"], container["args"][0]],
            env=run_env,
            capture_output=True,
            text=True,
            check=True,
        )
        argv = done.stdout.split()
        i = argv.index("--start-frame")
        ranges.append((int(argv[i + 1]), int(argv[i + 3])))
    assert ranges == [(0, 19), (20, 39), (980, 999)]
