"""Run CalculiX ``ccx`` on a deck written by :func:`synchrofem.fe.inp.write_inp` and read
its eigenfrequencies (for cross-checks and benchmarks)."""

from __future__ import annotations

import re
import shutil
import subprocess
import time
from pathlib import Path

import numpy as np


def executable() -> str | None:
    return shutil.which("ccx")


def frequencies_hz(dat_text: str) -> np.ndarray:
    """Frequencies (cycles/time) of the EIGENVALUE OUTPUT table of a ``.dat`` file; rigid
    modes with negative eigenvalue are returned as 0."""
    block = dat_text.split("E I G E N V A L U E   O U T P U T")[1]
    block = block.split("P A R T I C I P A T I O N")[0]
    rows = re.findall(r"^\s*\d+\s+(\S+)\s+(\S+)\s+(\S+)\s+(\S+)\s*$", block, flags=re.M)
    return np.array([float(r[2]) for r in rows])


def run(inp: Path, timeout_s: float = 3600) -> tuple[np.ndarray, float, int]:
    """(frequencies_hz, wall time s, peak RSS kB) of ``ccx -i <job>`` in the deck's folder."""
    inp = Path(inp)
    exe = executable()
    if exe is None:
        raise FileNotFoundError("ccx not on PATH")
    t0 = time.perf_counter()
    timer = shutil.which("time") or "/usr/bin/time"
    cmd = ([timer, "-f", "%M", exe, "-i", inp.stem] if Path(timer).exists()
           else [exe, "-i", inp.stem])
    proc = subprocess.run(cmd, cwd=inp.parent, capture_output=True, text=True, timeout=timeout_s)
    wall = time.perf_counter() - t0
    rss = int(proc.stderr.strip().splitlines()[-1]) if cmd[0] == timer else -1
    dat = inp.with_suffix(".dat")
    if not dat.exists() or "E I G E N" not in dat.read_text():
        raise RuntimeError(f"ccx failed: {proc.stdout[-500:]}")
    return frequencies_hz(dat.read_text()), wall, rss
