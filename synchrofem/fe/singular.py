"""Free mechanisms: which motion does each rigid (zero-frequency) mode describe?

For every rigid mode phi, the mass-weighted projection on the six rigid-body motions of each
body (translations x, y, z; rotations about the body's axes through the global origin, x =
shaft axis) gives a share; the motion is named after the largest shares, e.g.
``"sleeve: translation x"`` or ``"all bodies: rotation x"``. :func:`check_mechanism` raises an
``InputError`` naming the free motions when a constrained study has more rigid modes than it
allows (a joint or tie left out leaves a mechanism free).
"""

from __future__ import annotations

import numpy as np

from synchrofem.errors import InputError
from synchrofem.fe.modal import DIRECTIONS, ModalResult
from synchrofem.fe.system import System

_WORDS = {"x": "translation x", "y": "translation y", "z": "translation z",
          "rx": "rotation x", "ry": "rotation y", "rz": "rotation z"}


def name_motion(system: System, phi: np.ndarray, origin=(0.0, 0.0, 0.0)) -> str:
    """Name of the rigid motion ``phi`` (global rigid-body space first, then per body)."""
    R = system.rigid_body_vectors(origin)
    MR = system.M @ R
    # least-squares fit phi ~ R c in the M inner product
    c = np.linalg.lstsq(R.T @ MR, MR.T @ phi, rcond=None)[0]
    fit = R @ c
    mphi = phi @ (system.M @ phi)
    if mphi > 0 and (phi - fit) @ (system.M @ (phi - fit)) < 1e-6 * mphi:
        d = int(np.argmax(np.abs(c) * np.sqrt(np.diag(R.T @ MR))))
        return f"all bodies: {_WORDS[DIRECTIONS[d]]}"
    names = []
    for b, body in enumerate(system.bodies):
        Rb = system.rigid_body_vectors(origin, body=b)
        MRb = system.M @ Rb
        G = Rb.T @ MRb
        if not np.any(np.diag(G) > 0):
            continue
        cb = np.linalg.lstsq(G, MRb.T @ phi, rcond=None)[0]
        share = np.abs(cb) * np.sqrt(np.maximum(np.diag(G), 0))
        if share.max() > 1e-3 * np.sqrt(max(mphi, 1e-300)):
            d = int(np.argmax(share))
            names.append((share.max(), f"{body}: {_WORDS[DIRECTIONS[d]]}"))
    names.sort(reverse=True)
    return ", ".join(n for _, n in names[:3]) or "unnamed motion"


def free_motions(system: System, result: ModalResult) -> list[str]:
    return [name_motion(system, result.modes[:, i]) for i in np.flatnonzero(result.rigid)]


def check_mechanism(system: System, result: ModalResult, allowed_rigid: int) -> list[str]:
    """Names of the free motions; ``InputError`` if there are more than ``allowed_rigid``."""
    names = free_motions(system, result)
    if len(names) > allowed_rigid:
        raise InputError("constraints", f"system is a mechanism: {len(names)} rigid modes, "
                         f"{allowed_rigid} allowed; free motions: " + "; ".join(names))
    return names
