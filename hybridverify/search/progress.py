"""Progress on stderr (done, rate, time left), only when stderr is a terminal."""

from __future__ import annotations

import sys
import time
from typing import TextIO


def _duration(seconds: float) -> str:
    seconds = max(0, int(round(seconds)))
    h, rem = divmod(seconds, 3600)
    m, s = divmod(rem, 60)
    return f"{h}h{m:02d}m" if h else (f"{m}m{s:02d}s" if m else f"{s}s")


class Progress:
    """A one-line progress display, redrawn at most twice a second."""

    def __init__(self, total: int, label: str = "runs", stream: TextIO | None = None,
                 enabled: bool | None = None) -> None:
        self.stream = stream or sys.stderr
        isatty = getattr(self.stream, "isatty", lambda: False)
        self.enabled = bool(isatty()) if enabled is None else enabled
        self.total = int(total)
        self.label = label
        self.done = 0
        self.failed = 0
        self.t0 = time.perf_counter()
        self._last = 0.0

    def add_total(self, n: int) -> None:
        self.total += int(n)

    def update(self, done: int = 0, failed: int = 0, force: bool = False) -> None:
        self.done += done
        self.failed += failed
        if not self.enabled:
            return
        now = time.perf_counter()
        if not force and now - self._last < 0.5:
            return
        self._last = now
        elapsed = now - self.t0
        rate = self.done / elapsed * 60.0 if elapsed > 0 else 0.0
        left = (self.total - self.done) / (rate / 60.0) if rate > 0 else float("nan")
        eta = _duration(left) if left == left else "?"
        fail = f", {self.failed} failed" if self.failed else ""
        self.stream.write(f"\r{self.label}: {self.done}/{self.total} runs{fail}, "
                          f"{rate:.0f} runs/min, {eta} left   ")
        self.stream.flush()

    def close(self) -> None:
        if self.enabled:
            self.update(force=True)
            self.stream.write("\n")
            self.stream.flush()
