"""The measured whole-pipeline time (``results/pipeline_time.json``), written by the
Makefile's ``study-timed`` wrapper around ``make study`` (start and end from the shell's
clock, so the set-up of a fresh clone is included) and shown by the report."""

from __future__ import annotations

import datetime
import os
import platform
import subprocess
from pathlib import Path

from synchrofem.errors import InputError
from synchrofem.store import atomic_write_json


def git_commit(cwd: str | Path = ".") -> str | None:
    """The checked-out commit (read-only ``git rev-parse HEAD``), or None without git."""
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True,
                             text=True, timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None


def record(path: str | Path, start_s: float, end_s: float, exit_code: int = 0,
           command: str = "make study") -> Path:
    """Write the time of one pipeline run (epoch seconds ``start_s``, ``end_s``)."""
    if not end_s >= start_s:
        raise InputError("end", f"must be >= start ({start_s:g}), got {end_s:g}")
    started = datetime.datetime.fromtimestamp(start_s, datetime.timezone.utc)
    load = os.getloadavg() if hasattr(os, "getloadavg") else None
    return atomic_write_json(path, {
        "command": command, "wall_s": end_s - start_s, "exit_code": int(exit_code),
        "started": started.isoformat(timespec="seconds"),
        "cpu_count": os.cpu_count(), "load_average": load, "git_commit": git_commit(),
        "python": platform.python_version(), "platform": platform.platform()})
