"""Runs chunks as Ray tasks and reports progress.

A chunk whose exploder process dies by a signal, or whose Ray worker is lost, is retried by
Ray (`max_retries`, `retry_exceptions`); the retry finds the attempt record the first one left
in the shared output folder and runs its `retry_argv` (`--resume`), which finishes the chunk to
the same bytes. Exploder exiting with an error is not retried: the same input fails the same way.
"""

from __future__ import annotations

import os
import socket
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import ray

from .plan import Chunk, error_lines


class ChunkLost(Exception):
    """The exploder process of a chunk was killed (a signal): Ray retries the task."""


class ChunkFailed(Exception):
    """Exploder exited with an error: not retried. The message is its error lines."""


def attempt(chunk: Chunk) -> int:
    """Records one more attempt of `chunk` in the shared state folder; returns its number."""
    state = Path(chunk.state_dir)
    try:
        state.mkdir(parents=True, exist_ok=True)
        n = 1 + sum(1 for p in state.iterdir() if p.name.startswith(chunk.key + ".attempt"))
        (state / f"{chunk.key}.attempt{n}").write_text(socket.gethostname() + "\n")
    except OSError as e:
        raise ChunkFailed(
            f"{state.parent}: the output folder is not writable on {socket.gethostname()} ({e})"
        ) from e
    return n


def run_chunk(chunk: Chunk) -> int:
    """The task: runs the chunk's exploder command; returns the attempt number that finished."""
    n = attempt(chunk)
    argv = chunk.argv if n == 1 else chunk.retry_argv
    try:
        done = subprocess.run(argv, capture_output=True, text=True, check=False)
    except OSError as e:
        raise ChunkFailed(f"{argv[0]}: cannot run exploder on {socket.gethostname()} ({e})") from e
    if done.returncode < 0 or done.returncode in (128 + 9, 128 + 15, 128 + 2):
        raise ChunkLost(f"{chunk.name}: exploder was killed (exit {done.returncode})")
    if done.returncode != 0:
        raise ChunkFailed(error_lines(done.stderr))
    return n


@dataclass
class Summary:
    """What a run achieved: failed chunks with their messages, and retried chunk count."""

    failed: list[tuple[Chunk, str]]
    retried: int


def connect(address: str | None, quiet: bool = True) -> None:
    """Joins the cluster at `address`, or starts a local Ray instance without one."""
    import exploder_farm

    # The package travels with the tasks, so that the workers need only Ray and exploder.
    env: dict[str, Any] = {"py_modules": [os.path.dirname(exploder_farm.__file__)]}
    kwargs: dict[str, Any] = {
        "runtime_env": env,
        "log_to_driver": not quiet,
        "logging_level": "WARNING",
        "include_dashboard": None,
    }
    if address is None:
        ray.init(**kwargs)
    else:
        ray.init(address=address, **kwargs)


def run(chunks: list[Chunk], max_retries: int, out: str = "") -> Summary:
    """Submits every chunk and waits for all, printing progress to stderr."""
    task = ray.remote(num_cpus=1)(run_chunk)
    # Latest chunks first: a chunk re-simulates every frame before its first, so the late
    # ones are the longest, and starting them first keeps them off the end of the run.
    order = sorted(chunks, key=lambda c: -c.first)
    refs = {
        task.options(name=c.name, max_retries=max_retries, retry_exceptions=[ChunkLost]).remote(
            c
        ): c
        for c in order
    }
    pending = list(refs)
    done: dict[str, int] = {}
    failed: list[tuple[Chunk, str]] = []
    progress = Progress(chunks)
    while pending:
        ready, pending = ray.wait(pending, num_returns=len(pending), timeout=0.5)
        for ref in ready:
            c = refs[ref]
            try:
                done[c.key] = ray.get(ref)
            except Exception as e:
                failed.append((c, describe(e)))
        progress.show(done, failed, final=not pending)
    retried = sum(1 for n in done.values() if n > 1)
    return Summary(failed=failed, retried=retried)


def describe(e: Exception) -> str:
    """A task's failure in a line or a few: exploder's error, or how the worker was lost."""
    cause = getattr(e, "cause", None)
    if isinstance(cause, ChunkFailed | ChunkLost):
        return str(cause.args[0]) if cause.args else str(cause)
    if isinstance(e, ray.exceptions.WorkerCrashedError | ray.exceptions.NodeDiedError):
        return "its worker died on every attempt"
    first = str(e).strip().splitlines()
    return first[-1] if first else type(e).__name__


class Progress:
    """`frames 40/120 · chunks 2 running, 3 done, 0 failed` on stderr: rewritten in place on a
    terminal, a new line when it changes (at most every 2 s) otherwise."""

    def __init__(self, chunks: list[Chunk]) -> None:
        self.chunks = chunks
        self.total = sum(c.frames for c in chunks)
        self.tty = sys.stderr.isatty()
        self.last_line = ""
        self.last_time = 0.0

    def frames_done(self, done: dict[str, int]) -> int:
        n = 0
        for c in self.chunks:
            if c.key in done:
                n += c.frames
            else:
                n += sum(1 for f in c.outputs if os.path.exists(f))
        return n

    def running(self, done: dict[str, int], failed: list[tuple[Chunk, str]]) -> int:
        over = set(done) | {c.key for c, _ in failed}
        n = 0
        for c in self.chunks:
            if c.key in over:
                continue
            if os.path.exists(os.path.join(c.state_dir, c.key + ".attempt1")):
                n += 1
        return n

    def show(self, done: dict[str, int], failed: list[tuple[Chunk, str]], final: bool) -> None:
        line = (
            f"frames {self.frames_done(done)}/{self.total} · chunks "
            f"{self.running(done, failed)} running, {len(done)} done, {len(failed)} failed"
            f" of {len(self.chunks)}"
        )
        now = time.monotonic()
        if self.tty:
            sys.stderr.write("\r" + line + ("\n" if final else ""))
        elif line != self.last_line and (final or now - self.last_time >= 2.0):
            sys.stderr.write(line + "\n")
            self.last_line, self.last_time = line, now
        sys.stderr.flush()
