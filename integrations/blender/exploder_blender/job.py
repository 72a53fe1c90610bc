"""One exploder run in the background: the process, its progress and its error line.
No bpy here, so Cancel and the parsing are testable on their own.

exploder draws its progress bar (`12/61 frames simulated`) only when stderr is a
terminal, so on POSIX the child's stderr is a pseudo-terminal; elsewhere stderr is a
pipe and the progress is unknown until it ends.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import threading
import time

PROGRESS = re.compile(rb"(\d+)/(\d+) frames simulated")
ANSI = re.compile(rb"\x1b\[[0-9;?]*[A-Za-z]")


class Job:
    """`argv` running in `workdir` with its output collected by reader threads; the
    caller removes `workdir` on failure (`cleanup`), `cancel` does it itself."""

    def __init__(self, argv: list[str], workdir: str) -> None:
        self.workdir = workdir
        self.labels: list[str] = []  # the caller's names for exploder's bomb[i]
        self.done = 0
        self.total = 0
        self._err = bytearray()
        self._lock = threading.Lock()
        master = None
        stderr: int = subprocess.PIPE
        if os.name == "posix":
            import pty

            master, slave = pty.openpty()
            _wide(slave)
            stderr = slave
        self.proc = subprocess.Popen(
            argv, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=stderr, cwd=workdir
        )
        if master is not None:
            os.close(stderr)
            fd = master
        else:
            assert self.proc.stderr is not None
            fd = self.proc.stderr.fileno()
        self._fd = fd
        self._reader = threading.Thread(target=self._read, args=(fd, master is not None))
        self._reader.daemon = True
        self._reader.start()
        self._out = threading.Thread(target=self._drain_stdout, daemon=True)
        self._out.start()
        self.stdout = b""

    def _read(self, fd: int, is_pty: bool) -> None:
        while True:
            try:
                chunk = os.read(fd, 65536)
            except OSError:  # EIO: the pty's other end closed
                break
            if not chunk:
                break
            with self._lock:
                self._err += chunk
                found = PROGRESS.findall(self._err[-512:])
                if found:
                    self.done, self.total = (int(x) for x in found[-1])
        if is_pty:
            os.close(fd)

    def _drain_stdout(self) -> None:
        assert self.proc.stdout is not None
        self.stdout = self.proc.stdout.read()

    def poll(self) -> int | None:
        """The exit code once the process has ended and its output is read, else None."""
        rc = self.proc.poll()
        if rc is None:
            return None
        self._reader.join(timeout=2.0)
        self._out.join(timeout=2.0)
        return rc

    def fraction(self) -> float | None:
        return self.done / self.total if self.total else None

    def stderr_text(self) -> str:
        with self._lock:
            raw = ANSI.sub(b"", bytes(self._err))
        return raw.replace(b"\r", b"\n").decode("utf-8", "replace")

    def error_message(self) -> str:
        """exploder's `error: …` line (with what follows it), else the last lines."""
        text = self.stderr_text()
        lines = [ln.strip() for ln in text.splitlines() if ln.strip()]
        for i, ln in enumerate(lines):
            if ln.startswith("error:"):
                return " ".join(lines[i:])
        tail = " ".join(lines[-3:])
        return tail or f"exploder exited with code {self.proc.returncode}"

    def cancel(self, grace: float = 3.0) -> None:
        """Stops the process (SIGTERM: exploder removes its partial files, then SIGKILL
        after `grace` seconds) and removes the work folder."""
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=grace)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.poll()
        self.cleanup()

    def cleanup(self) -> None:
        shutil.rmtree(self.workdir, ignore_errors=True)

    def wait(self, timeout: float | None = None) -> int:
        """Blocks until the process ends (the synchronous mode of the operator)."""
        end = None if timeout is None else time.monotonic() + timeout
        while True:
            rc = self.poll()
            if rc is not None:
                return rc
            if end is not None and time.monotonic() > end:
                self.cancel()
                raise TimeoutError("exploder did not finish in time")
            time.sleep(0.05)


def _wide(fd: int) -> None:
    """A wide terminal, so that the progress bar's line is never cut."""
    try:
        import fcntl
        import struct
        import termios

        fcntl.ioctl(fd, termios.TIOCSWINSZ, struct.pack("HHHH", 50, 400, 0, 0))
    except (ImportError, OSError):
        pass
