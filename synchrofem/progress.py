"""A dependency-free progress line on stderr: done/total, elapsed and estimated time left."""

from __future__ import annotations

import sys
import time


class Progress:
    def __init__(self, total: int, label: str = "", stream=None, min_interval_s: float = 0.2):
        self.total = max(int(total), 0)
        self.label = label
        self.done = 0
        self.stream = stream if stream is not None else sys.stderr
        self.t0 = time.perf_counter()
        self._last = 0.0
        self.min_interval_s = min_interval_s

    def eta_s(self) -> float | None:
        if self.done == 0:
            return None
        rate = (time.perf_counter() - self.t0) / self.done
        return rate * (self.total - self.done)

    def advance(self, n: int = 1, note: str = "") -> None:
        self.done += n
        now = time.perf_counter()
        if now - self._last < self.min_interval_s and self.done < self.total:
            return
        self._last = now
        eta = self.eta_s()
        eta_txt = "?" if eta is None else f"{eta:6.1f}s"
        width = 24
        filled = int(width * self.done / self.total) if self.total else width
        bar = "#" * filled + "." * (width - filled)
        self.stream.write(f"\r{self.label} [{bar}] {self.done}/{self.total} "
                          f"elapsed {now - self.t0:6.1f}s left {eta_txt} {note[:30]:30s}")
        if self.done >= self.total:
            self.stream.write("\n")
        self.stream.flush()
