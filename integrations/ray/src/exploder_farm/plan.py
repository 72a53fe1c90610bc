"""What to run: the frame chunks of a render, an export or a wedge, as `exploder` command lines.

Every chunk is one `--start-frame A --end-frame B` run of the binary. Exploder re-simulates a
chunk from t = 0, so a chunk's bytes equal those frames of one whole run on any node; the
runner needs no shared state but the output folder.
"""

from __future__ import annotations

import re
import subprocess
from dataclasses import dataclass, field
from pathlib import Path

# Folder (inside the output folder) where each chunk records its attempts: a retry finds the
# record of the attempt before it and runs with --resume. Removed once everything completed.
STATE_DIR = ".exploder_farm"


class UsageError(Exception):
    """Bad input, found before anything ran (exit code 2)."""


class ExploderError(Exception):
    """The exploder binary failed on the driver (its `error: ...` lines are the message)."""


@dataclass(frozen=True)
class Chunk:
    """One task: the frames `first ..= last` of one output folder."""

    name: str
    """Task name, as the Ray dashboard shows it."""
    key: str
    """File-name-safe id, for the attempt records."""
    argv: list[str]
    """The first attempt's command line."""
    retry_argv: list[str]
    """A retry's command line (with --resume, or --overwrite for exports)."""
    first: int
    last: int
    state_dir: str
    outputs: list[str] = field(default_factory=list)
    """The files the chunk writes, for the progress count (empty: counted when done)."""

    @property
    def frames(self) -> int:
        return self.last - self.first + 1


def error_lines(stderr: str) -> str:
    """Exploder's `error: ...` line and what follows it (its causes), else the last lines."""
    lines = [line.rstrip() for line in stderr.splitlines() if line.strip()]
    for i, line in enumerate(lines):
        if line.startswith("error"):
            return "\n".join(lines[i : i + 12])
    return "\n".join(lines[-12:]) or "(no output)"


def run_exploder(argv: list[str]) -> subprocess.CompletedProcess[str]:
    """Runs the binary on the driver; a failure raises ExploderError with its error lines."""
    try:
        done = subprocess.run(argv, capture_output=True, text=True, check=False)
    except OSError as e:
        raise UsageError(f"{argv[0]}: cannot run the exploder binary ({e})") from e
    if done.returncode != 0:
        raise ExploderError(error_lines(done.stderr))
    return done


_TOTAL = re.compile(r"pass --max-frames (\d+) \(or more\)")


def frame_total(exe: str, command: str, scene: str, options: list[str]) -> int:
    """The frames of the whole run, as exploder itself resolves them: asked with
    `--max-frames 0`, which it refuses before writing anything, naming the count."""
    # The user's own --max-frames is applied by every chunk; here it would clash with ours.
    rest = [
        a for i, a in enumerate(options) if "--max-frames" not in (a, options[i - 1] if i else "")
    ]
    argv = [exe, command, scene, *rest, "--max-frames", "0"]
    try:
        done = subprocess.run(argv, capture_output=True, text=True, check=False)
    except OSError as e:
        raise UsageError(f"{exe}: cannot run the exploder binary ({e})") from e
    found = _TOTAL.search(done.stderr)
    if found is None:
        raise ExploderError(error_lines(done.stderr))
    return int(found.group(1))


def frame_range(total: int, start: int | None, end: int | None) -> tuple[int, int]:
    """The frames to produce, `first ..= last`, checked against the run's `total`."""
    first = 0 if start is None else start
    last = total - 1 if end is None else end
    if first < 0 or last >= total or first > last:
        raise UsageError(
            f"--start-frame {first} --end-frame {last}: the run has frames 0 ..= {total - 1}"
        )
    return first, last


def spans(first: int, last: int, chunk: int) -> list[tuple[int, int]]:
    """`first ..= last` cut into spans of `chunk` frames (the last one shorter)."""
    return [(a, min(a + chunk - 1, last)) for a in range(first, last + 1, chunk)]


@dataclass(frozen=True)
class Job:
    """The shared part of every chunk's command line."""

    exe: str
    command: str
    """`render` or `export`."""
    scene: str
    options: list[str]
    """Options passed through to exploder (size, frames, engine, …)."""
    existing: str | None
    """`--resume`, `--overwrite` or None, as the user asked."""


def render_chunks(
    job: Job, out: Path, first: int, last: int, chunk: int, label: str, root: Path | None = None
) -> list[Chunk]:
    """Chunks of `exploder render` into `out` (`frame_00000.png`, … as one run names them);
    their attempt records go under `root` (default `out`), the folder the user named."""
    state = str((root or out) / STATE_DIR)
    chunks = []
    for a, b in spans(first, last, chunk):
        base = [job.exe, "render", job.scene, "-o", str(out), *job.options]
        rng = ["--start-frame", str(a), "--end-frame", str(b)]
        # A retry of an --overwrite run overwrites again: --resume would keep frames of the
        # earlier run that this attempt had not replaced yet.
        retry = "--overwrite" if job.existing == "--overwrite" else "--resume"
        chunks.append(
            Chunk(
                name=f"{label} frames {a}-{b}",
                key=f"{_safe(label)}.{a:05}-{b:05}",
                argv=[*base, *rng, *([job.existing] if job.existing else [])],
                retry_argv=[*base, *rng, retry],
                first=a,
                last=b,
                state_dir=state,
                outputs=[str(out / f"frame_{k:05}.png") for k in range(a, b + 1)],
            )
        )
    return chunks


EXPORT_EXTENSIONS = {"gltf": "glb", "pc2": "pc2", "mdd": "mdd"}


def export_chunks(
    job: Job, out: Path, first: int, last: int, chunk: int, extension: str
) -> list[Chunk]:
    """Chunks of `exploder export`, one file per chunk: `out/<stem>_<A>-<B>.<ext>` with A and B
    the chunk's first and last frame (5 digits, as frame files are numbered)."""
    stem = Path(job.scene).stem
    state = str(out / STATE_DIR)
    chunks = []
    for a, b in spans(first, last, chunk):
        file = out / f"{stem}_{a:05}-{b:05}.{extension}"
        base = [job.exe, "export", job.scene, "-o", str(file), *job.options]
        rng = ["--start-frame", str(a), "--end-frame", str(b)]
        chunks.append(
            Chunk(
                name=f"export {stem} frames {a}-{b}",
                key=f"{_safe(stem)}.{a:05}-{b:05}",
                argv=[*base, *rng, *([job.existing] if job.existing else [])],
                # Export writes whole files (no --resume): a retry replaces what it left.
                retry_argv=[*base, *rng, "--overwrite"],
                first=a,
                last=b,
                state_dir=state,
            )
        )
    return chunks


def wedge_variants(dry_run_stdout: str) -> list[str]:
    """The variant names that `exploder wedge --dry-run` lists (one indented line each)."""
    return [line.split()[0] for line in dry_run_stdout.splitlines() if line.startswith("  ")]


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=-]+", "_", text)
