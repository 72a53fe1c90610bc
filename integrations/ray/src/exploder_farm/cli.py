"""`python -m exploder_farm render|export|wedge SCENE -o DIR [--chunk N] [--address ADDR]`.

Options this runner does not know are exploder's own (`--frames`, `--size`, `--engine`, …):
they go unchanged to every exploder command it runs.
"""

from __future__ import annotations

import argparse
import os
import shutil
import socket
import sys
import tempfile
from pathlib import Path

from . import plan
from .plan import Chunk, ExploderError, Job, UsageError

USAGE_EXIT = 2


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="python -m exploder_farm",
        description="Run exploder render, export or wedge as frame chunks on a Ray cluster. "
        "Options not listed here are exploder's own and are passed to every chunk.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    for name, what in [
        ("render", "PNG frames into DIR, as `exploder render -o DIR` writes them"),
        ("export", "one file per chunk: DIR/<scene stem>_<first>-<last>.<ext>"),
        ("wedge", "each variant's frames chunked, then the contact sheets"),
    ]:
        s = sub.add_parser(name, help=what, description=what)
        s.add_argument("scene", help="scene file (.toml)")
        s.add_argument("-o", "--out", required=True, help="output folder that every node sees")
        s.add_argument("--chunk", type=int, default=50, help="frames per task (default 50)")
        s.add_argument("--address", help="Ray cluster to join (default: start a local one)")
        s.add_argument("--exploder", default="exploder", help="exploder binary (default: PATH)")
        s.add_argument("--start-frame", type=int, help="first frame of the range to chunk")
        s.add_argument("--end-frame", type=int, help="last frame of the range, inclusive")
        s.add_argument("--max-frames", help="passed to exploder")
        s.add_argument("--max-retries", type=int, default=3, help="retries of a lost chunk")
        s.add_argument("--verbose", action="store_true", help="show the workers' Ray logs")
        g = s.add_mutually_exclusive_group()
        g.add_argument("--resume", action="store_true", help="keep frames already written")
        g.add_argument("--overwrite", action="store_true", help="replace existing outputs")
        if name == "wedge":
            s.add_argument("--vary", action="append", default=[], help="KEY=V1,V2,…")
            s.add_argument("--zip", action="store_true", help="pair the --vary lists")
        if name == "export":
            s.add_argument("--format", help="exploder export's --format (gltf, pc2, mdd)")
            s.add_argument("--gltf", action="store_true", help="write .gltf plus .bin")
    return p


def main(argv: list[str] | None = None) -> int:
    args, passthrough = parser().parse_known_args(argv)
    try:
        return run(args, passthrough)
    except UsageError as e:
        print(f"error: {e}", file=sys.stderr)
        return USAGE_EXIT
    except ExploderError as e:
        print(str(e), file=sys.stderr)
        return 1


def run(args: argparse.Namespace, passthrough: list[str]) -> int:
    if args.chunk < 1:
        raise UsageError(f"--chunk {args.chunk}: a chunk has at least one frame")
    if "--gif" in passthrough:
        raise UsageError("--gif: chunks write frames; `exploder render --resume --gif` makes one")
    exe = find_exploder(args.exploder)
    options = list(passthrough)
    if args.max_frames is not None:
        options += ["--max-frames", args.max_frames]
    existing = "--resume" if args.resume else "--overwrite" if args.overwrite else None
    scene = os.path.abspath(args.scene)
    out = Path(os.path.abspath(args.out))
    check_address(args.address)
    check_writable(out)
    if args.command == "wedge":
        varies = [a for v in args.vary for a in ("--vary", v)] + (["--zip"] if args.zip else [])
        return wedge(args, Job(exe, "render", scene, options, existing), varies, out)
    if args.command == "export":
        if args.gltf:
            options.append("--gltf")
        if args.format:
            options += ["--format", args.format]
        job = Job(exe, "export", scene, options, existing)
        first, last = range_of(job, args)
        ext = "gltf" if args.gltf else plan.EXPORT_EXTENSIONS.get(args.format or "glb", "glb")
        chunks = plan.export_chunks(job, out, first, last, args.chunk, ext)
        return execute(args, chunks, out)
    job = Job(exe, "render", scene, options, existing)
    first, last = range_of(job, args)
    chunks = plan.render_chunks(job, out, first, last, args.chunk, f"render {Path(scene).stem}")
    return execute(args, chunks, out)


def range_of(job: Job, args: argparse.Namespace, scene: str | None = None) -> tuple[int, int]:
    total = plan.frame_total(job.exe, job.command, scene or job.scene, job.options)
    return plan.frame_range(total, args.start_frame, args.end_frame)


def wedge(args: argparse.Namespace, job: Job, varies: list[str], out: Path) -> int:
    """Variants from `exploder wedge --dry-run`; the wedge itself writes their scene files and
    their first frame; chunks of `exploder render` of each scene file do the other frames; a
    last `exploder wedge --resume` on this machine keeps them all and draws the sheets."""
    if not varies:
        raise UsageError("wedge: at least one --vary KEY=V1,V2,…")
    base = [job.exe, "wedge", job.scene, *varies, *job.options]
    variants = plan.wedge_variants(plan.run_exploder([*base, "--dry-run"]).stdout)
    first = 0 if args.start_frame is None else args.start_frame
    rng = ["--start-frame", str(first), "--end-frame", str(first)]
    plan.run_exploder([*base, "-o", str(out), *rng, *([job.existing] if job.existing else [])])
    chunks: list[Chunk] = []
    for v in variants:
        scene = str(out / v / "scene.toml")
        vjob = Job(job.exe, "render", scene, job.options, job.existing)
        total = plan.frame_total(job.exe, "render", scene, job.options)
        _, last = plan.frame_range(total, first, args.end_frame)
        if last > first:
            chunks += plan.render_chunks(
                vjob, out / v, first + 1, last, args.chunk, f"wedge {v}", root=out
            )
    code = execute(args, chunks, out)
    if code != 0:
        return code
    end = [] if args.end_frame is None else ["--end-frame", str(args.end_frame)]
    sheets = [*base, "-o", str(out), "--start-frame", str(first), *end, "--resume"]
    print("contact sheets: " + " ".join(sheets[1:]), file=sys.stderr)
    sys.stdout.write(plan.run_exploder(sheets).stdout)
    return 0


def execute(args: argparse.Namespace, chunks: list[Chunk], out: Path) -> int:
    """Runs the chunks on Ray; 0 only if every one completed."""
    from . import runner

    state = out / plan.STATE_DIR
    shutil.rmtree(state, ignore_errors=True)
    frames = sum(c.frames for c in chunks)
    print(
        f"{args.command}: {frames} frames in {len(chunks)} chunks of up to {args.chunk} "
        f"to {out} on {args.address or 'a local Ray instance'}",
        file=sys.stderr,
    )
    if not chunks:
        return 0
    runner.connect(args.address, quiet=not args.verbose)
    summary = runner.run(chunks, args.max_retries)
    if summary.retried:
        print(f"{summary.retried} chunks finished on a retry (--resume)", file=sys.stderr)
    if summary.failed:
        # One message per distinct failure: a bad option fails every chunk the same way.
        by_message: dict[str, list[str]] = {}
        for c, why in sorted(summary.failed, key=lambda f: f[0].first):
            by_message.setdefault(why, []).append(c.name)
        for why, names in by_message.items():
            shown = ", ".join(names[:3]) + (f" and {len(names) - 3} more" if len(names) > 3 else "")
            print(f"{why}\n  (in {shown})", file=sys.stderr)
        done = len(chunks) - len(summary.failed)
        print(
            f"error: {len(summary.failed)} of {len(chunks)} chunks failed ({done} completed); "
            "once the cause is fixed, the same command with --resume finishes the rest",
            file=sys.stderr,
        )
        return 1
    shutil.rmtree(state, ignore_errors=True)
    return 0


def find_exploder(name: str) -> str:
    """The binary's absolute path (the workers run the same path: install it there too)."""
    found = shutil.which(name)
    if found is None:
        raise UsageError(f"{name}: no exploder binary there or on PATH (pass --exploder PATH)")
    return os.path.abspath(found)


def check_address(address: str | None) -> None:
    """A cluster address that nothing listens on is refused at once (ray.init would retry)."""
    if address is None or address == "auto":
        return
    hostport = address.removeprefix("ray://")
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise UsageError(f"--address {address}: expected HOST:PORT (or ray://HOST:PORT)")
    try:
        socket.create_connection((host, int(port)), timeout=5).close()
    except OSError as e:
        raise UsageError(
            f"--address {address}: cannot reach a Ray cluster there ({e}); start one with "
            "`ray start --head` or check the address"
        ) from e


def check_writable(out: Path) -> None:
    """The output folder exists (made if missing) and takes a file, on this machine."""
    try:
        out.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=out, prefix=".exploder_farm_probe"):
            pass
    except OSError as e:
        raise UsageError(f"{out}: the output folder is not writable ({e})") from e
