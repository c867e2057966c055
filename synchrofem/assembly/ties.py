"""Bonded interfaces of a synchronizer in each modal state (docs/modal.md, "Tie method").

* both states: sleeve spline band on the hub spline band; every strut on the floor and walls
  of its hub slot; every detent ball in its strut's seat; ring k's inner cone on the outer
  cone of ring k+1 (the clutch body's cone for the innermost ring);
* engaged: also the sleeve spline band on the clutch-body dog band.
"""

from __future__ import annotations

from synchrofem.fe.ties import TiePair


def tie_pairs(parts, state: str | None) -> list[TiePair]:
    """Bonded interfaces among ``parts`` (volume keys) in a modal state (None: a lone part)."""
    parts = set(parts)
    out = []
    if {"sleeve", "hub"} <= parts:
        out.append(TiePair("sleeve:spline_flanks", "hub:spline_flanks"))
    if state == "engaged" and {"sleeve", "clutch_body"} <= parts:
        out.append(TiePair("sleeve:spline_flanks", "clutch_body:dog_flanks"))
    for d in sorted(p for p in parts if p.startswith("detent") and not p.endswith("_ball")):
        if "hub" in parts:
            out += [TiePair(f"{d}:bottom", "hub:slot_floor"),
                    TiePair(f"{d}:slot_faces", "hub:slot_walls")]
        if f"{d}_ball" in parts:
            out.append(TiePair(f"{d}_ball:sphere", f"{d}:seat"))
    rings = sorted((p for p in parts if p.startswith("ring") and p[4:].isdigit()),
                   key=lambda p: int(p[4:]))
    for r in rings:
        inner = f"ring{int(r[4:]) + 1}"
        if inner in parts:
            out.append(TiePair(f"{r}:cone_inner", f"{inner}:cone_outer"))
        elif "clutch_body" in parts:
            out.append(TiePair(f"{r}:cone_inner", "clutch_body:cone_outer"))
    return out
