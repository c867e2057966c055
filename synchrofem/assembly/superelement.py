"""A synchronizer part as a Craig-Bampton superelement on axial / torsional face coordinates.

:func:`body_superelement` meshes one part (:func:`synchrofem.mesh.part_mesh`, cached), assembles
K and M with its Table 3.5 material (:func:`synchrofem.assembly.cases.case_model`, the same
model the modal study's free parts use) and reduces it with
:func:`synchrofem.fe.generalized_cb.generalized_craig_bampton` onto, for every contact face,

    <part>.<face>.x      = (1/A) int u_x dA                 (mean axial displacement, m)
    <part>.<face>.theta  = (1/A) int (y u_z - z u_y)/r^2 dA  (mean rotation about x, rad)

(:func:`synchrofem.fe.generalized_cb.face_rows`; ``rotation="polar"`` gives the RBE3 rotation
int u_theta r dA / int r^2 dA instead) plus ``n_modes`` fixed-interface normal modes
``<part>.q1..qn`` (every face's x and theta held). The frame floats: the axial translation and
the rotation about the shaft axis are carried by the face coordinates (all faces' x equal and
all thetas equal is a rigid motion, zero strain energy, and the reduced mass matrix gives the
part's mass and polar inertia about the axis exactly); the other four rigid motions, which the
mechanism's coaxial joints hold, are removed by mean-axis conditions (see the generic module).

Faces are the part's named surfaces (``surf:<part>:<name>``, :func:`synchrofem.fe.groups.
named_surfaces`) by name, optionally restricted (:func:`face_triangles`) to one axial side,
``"<name>:x+"`` / ``":x-"`` (e.g. the front and the rear end face of ``sleeve:dog_chamfers``),
and to the triangles facing axially or radially, ``":axial"`` / ``":radial"`` (e.g.
``fork_groove:x+:axial``, the groove's front wall). ``faces`` is a list of such specs (label =
spec with ``:x+`` -> ``_xp``, ``:x-`` -> ``_xm``, ``:axial`` -> ``_ax``, ``:radial`` -> ``_rad``)
or a mapping label -> spec.
Named surfaces of the axisym meshes (SC-74; docs/superelement.md lists all parts): sleeve
``fork_groove``, ``dog_chamfers`` (both end faces of the tooth band), ``spline_flanks`` (bore),
``outer``; hub ``bore``, ``face_in``, ``face_out``, ``slot_walls``, ``slot_floor``,
``spline_flanks``.

Verified in tests/test_superelement.py (mass and polar inertia against the mesh's isoparametric
mass properties, axial stiffness against E A / L, fixed-interface frequency against the free
part's) and, generically, tests/test_fe_generalized_cb.py.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from synchrofem import catalog
from synchrofem.assembly.cases import CaseModel, case_model
from synchrofem.errors import InputError
from synchrofem.fe.generalized_cb import (
    GeneralizedCB,
    axis_rigid_modes,
    face_rows,
    generalized_craig_bampton,
)
from synchrofem.fe.groups import region
from synchrofem.fe.massprops import mass_properties

SIDES = {"x+": "_xp", "x-": "_xm"}
FACINGS = {"axial": "_ax", "radial": "_rad"}
FACING_COS = np.cos(np.pi / 4)      # |n_x| above: facing axially, below: radially


def _label(spec: str) -> str:
    name, *mods = spec.split(":")
    return name + "".join({**SIDES, **FACINGS}.get(m, f"_{m}") for m in mods)


def _parse_faces(faces) -> dict[str, str]:
    if isinstance(faces, str):
        raise InputError("faces", "give a list of face names (or a mapping label -> face)")
    pairs = ([(str(k), str(v)) for k, v in faces.items()] if isinstance(faces, Mapping)
             else [(_label(str(spec)), str(spec)) for spec in faces])
    out = dict(pairs)
    if len(out) < len(pairs):
        raise InputError("faces", f"face labels repeat: {[k for k, _ in pairs]}")
    if not out:
        raise InputError("faces", "needs at least one face")
    return out


def face_triangles(model: CaseModel, part: str, spec: str) -> np.ndarray:
    """Triangles of the face ``spec`` of ``part``: ``name`` with optional modifiers
    ``:x+`` / ``:x-`` (centroid above / below the middle of the surface's axial extent) and
    ``:axial`` / ``:radial`` (flat-triangle normal within / beyond 45 deg of the x axis),
    e.g. ``fork_groove:x+:axial`` = the groove's front wall."""
    name, *mods = spec.split(":")
    key = f"{part}:{name}"
    if key not in model.surfaces:
        known = sorted(k.split(":", 1)[1] for k in model.surfaces if k.startswith(f"{part}:"))
        raise InputError("faces", f"{part} has no surface {name!r}; it has {known}")
    tris = model.surfaces[key]
    corners = model.solid.points[tris[:, :3]]
    keep = np.ones(len(tris), bool)
    cx = corners[:, :, 0].mean(axis=1)
    mid = 0.5 * (cx.min() + cx.max())
    normal = np.cross(corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0])
    axial = np.abs(normal[:, 0]) >= FACING_COS * np.linalg.norm(normal, axis=1)
    for m in mods:
        if m not in SIDES and m not in FACINGS:
            raise InputError("faces", f"side of {spec!r}: modifiers must be among "
                             f"{sorted(SIDES) + sorted(FACINGS)}, got {m!r}")
        keep &= {"x+": cx > mid, "x-": cx < mid, "axial": axial, "radial": ~axial}[m]
    if not keep.any():
        raise InputError("faces", f"{spec!r} selects no triangles")
    return tris[keep]


@dataclass(frozen=True, eq=False)
class Superelement:
    """Reduced M, K ((2F + n), (2F + n), dense) of one part on ``coordinates``: per face
    ``<part>.<label>.x`` and ``.theta``, then ``<part>.q1..qn``; ``faces`` the labels (in
    order), ``face_specs`` their surfaces, ``face_area_m2`` / ``face_radius_m`` (mean radius) /
    ``face_x_m`` (axial centroid) per face, ``reduction`` the generic result (mode shapes,
    recovery), ``model`` the meshed part."""

    synchronizer: str
    part: str
    coordinates: tuple[str, ...]
    M: np.ndarray
    K: np.ndarray
    faces: tuple[str, ...]
    face_specs: tuple[str, ...]
    face_area_m2: tuple[float, ...]
    face_radius_m: tuple[float, ...]
    face_x_m: tuple[float, ...]
    rotation: str
    reduction: GeneralizedCB = field(repr=False)
    model: CaseModel = field(repr=False)

    @property
    def n_faces(self) -> int:
        return len(self.faces)

    @property
    def n_modes(self) -> int:
        return self.reduction.n_modes

    def index(self, coordinate: str) -> int:
        try:
            return self.coordinates.index(coordinate)
        except ValueError:
            raise InputError("coordinate", f"no coordinate {coordinate!r}; "
                             f"known: {list(self.coordinates)}") from None

    def rigid_vector(self, kind: str) -> np.ndarray:
        """Reduced coordinates of the unit rigid axial translation (``"x"``, 1 m) or rotation
        about the axis (``"theta"``, 1 rad): every face's x (theta) = 1, q = 0."""
        if kind not in ("x", "theta"):
            raise InputError("kind", f"must be x or theta, got {kind!r}")
        return self.reduction.rigid_coordinates([1.0, 0.0] if kind == "x" else [0.0, 1.0])

    @cached_property
    def rigid_mass_kg(self) -> float:
        v = self.rigid_vector("x")
        return float(v @ self.M @ v)

    @cached_property
    def polar_inertia_kgm2(self) -> float:
        """Rotary inertia about the shaft axis from the reduced mass matrix."""
        v = self.rigid_vector("theta")
        return float(v @ self.M @ v)

    @cached_property
    def rigid_energy_ratio(self) -> float:
        """max over the two rigid motions of v^T K v / (|v|^2 max|K|) (0 in exact arithmetic)."""
        scale = np.max(np.abs(self.K))
        return float(max(abs(v @ self.K @ v) / (v @ v) / scale
                         for v in (self.rigid_vector("x"), self.rigid_vector("theta"))))

    @cached_property
    def mesh_mass_properties(self) -> dict:
        """Mass, centre and the inertia about the shaft axis, I_axis = Ixx + m (c_y^2 + c_z^2),
        by isoparametric quadrature of the mesh (:mod:`synchrofem.fe.massprops`)."""
        cells = region(self.model.mesh, f"part:{self.part}")
        rho = float(self.model.solid.part_materials[self.part].density_kg_m3)
        mp = mass_properties(self.model.mesh.points, cells, rho)
        c = np.asarray(mp["centre_m"])
        return {**mp, "I_axis_kgm2": mp["Ixx"] + mp["mass_kg"] * (c[1] ** 2 + c[2] ** 2)}

    def _pair_stiffness(self, a: str, b: str, what: str) -> float:
        m = 2 * self.n_faces
        held = {self.index(f"{self.part}.{b}.{c}") for c in ("x", "theta")}
        keep = [i for i in range(m) if i not in held]
        j = keep.index(self.index(f"{self.part}.{a}.{what}"))
        Ky = self.reduction.K_interface[np.ix_(keep, keep)]
        return float(1.0 / np.linalg.solve(Ky, np.eye(len(keep))[:, j])[j])

    def axial_stiffness_N_m(self, face_a: str, face_b: str) -> float:
        """Static axial stiffness of face a against face b: face b held (its x and theta), an
        axial force P on a's x, every other face unloaded, k = P / x_a (condensed statics: the
        fixed-interface modes carry no static load). Holding b's theta instead of leaving it
        free differs by the axial-torsional coupling squared (~1e-7 here)."""
        return self._pair_stiffness(face_a, face_b, "x")

    def torsional_stiffness_Nm_rad(self, face_a: str, face_b: str) -> float:
        """Static torsional stiffness between two faces (as :meth:`axial_stiffness_N_m`)."""
        return self._pair_stiffness(face_a, face_b, "theta")

    @cached_property
    def fixed_interface_hz(self) -> np.ndarray:
        return self.reduction.fixed_interface_hz

    def held(self, *faces: str) -> tuple[tuple[str, ...], np.ndarray, np.ndarray]:
        """(coordinates, M, K) with the x and theta of ``faces`` held at zero (their rows and
        columns deleted), e.g. the hub's bore on the input shaft: the remaining coordinates are
        then measured from that face's mean motion."""
        drop = {self.index(f"{self.part}.{f}.{c}") for f in faces for c in ("x", "theta")}
        keep = [i for i in range(len(self.coordinates)) if i not in drop]
        ix = np.ix_(keep, keep)
        return tuple(self.coordinates[i] for i in keep), self.M[ix], self.K[ix]

    @cached_property
    def lowest_fixed_interface_hz(self) -> float:
        return float(self.fixed_interface_hz[0]) if self.n_modes else float("nan")

    def summary(self) -> dict:
        return {"synchronizer": self.synchronizer, "part": self.part,
                "coordinates": list(self.coordinates), "faces": dict(zip(self.faces,
                                                                         self.face_specs)),
                "face_area_m2": list(self.face_area_m2), "face_radius_m": list(self.face_radius_m),
                "ndofs": int(self.model.solid.ndofs), "size_m": self.model.size_m,
                "rigid_mass_kg": self.rigid_mass_kg,
                "polar_inertia_kgm2": self.polar_inertia_kgm2,
                "mesh_mass_kg": self.mesh_mass_properties["mass_kg"],
                "mesh_I_axis_kgm2": self.mesh_mass_properties["I_axis_kgm2"],
                "fixed_interface_hz": self.fixed_interface_hz.tolist(),
                "interface_mode_coupling": self.reduction.interface_mode_coupling.tolist(),
                "timings_s": dict(self.reduction.timings_s)}


def body_superelement(synchronizer, part: str, faces: Sequence[str] | Mapping[str, str],
                      n_modes: int, *, size_m: float | None = None, detail: str = "axisym",
                      rotation: str = "area", eigen: str = "auto",
                      min_mass_fraction: float = 0.0) -> Superelement:
    """Craig-Bampton superelement of one part of ``synchronizer`` (name or catalog object) on
    the axial and torsional coordinates of ``faces`` plus the lowest ``n_modes``
    fixed-interface modes, of which those whose largest effective mass fraction
    (:attr:`synchrofem.fe.generalized_cb.GeneralizedCB.effective_mass_fraction`) is below
    ``min_mass_fraction`` are dropped (e.g. 1e-6: the non-axisymmetric modes, which axial and
    torsional face loads of an axisymmetric part do not excite)."""
    if not 0.0 <= float(min_mass_fraction) < 1.0:
        raise InputError("min_mass_fraction", f"must be in [0, 1), got {min_mass_fraction!r}")
    syn = catalog.load(synchronizer) if isinstance(synchronizer, str) else synchronizer
    specs = _parse_faces(faces)
    model = case_model(syn, part=part, size_m=size_m, detail=detail)
    if model.ties or len(model.solid.parts) != 1:
        raise InputError("part", f"{part!r} is meshed as {len(model.solid.parts)} tied "
                         "volumes; superelements are built for single-volume parts")
    solid = model.solid
    n = solid.ndofs
    rows = [face_rows(solid.points, face_triangles(model, part, spec), solid.dof_of_node, n,
                      rotation=rotation) for spec in specs.values()]
    B = sp.vstack([r.B for r in rows]).tocsr()
    carried, frame = axis_rigid_modes(solid.points, solid.dof_of_node, n)
    red = generalized_craig_bampton(solid.K, solid.M, B, n_modes, rigid=carried, frame=frame,
                                    eigen=eigen)
    if min_mass_fraction > 0 and red.n_modes:
        red = red.select_modes(np.flatnonzero(red.effective_mass_fraction.max(axis=0)
                                              >= min_mass_fraction))
    names = [f"{part}.{lab}.{c}" for lab in specs for c in ("x", "theta")]
    names += [f"{part}.q{i + 1}" for i in range(red.n_modes)]
    return Superelement(syn.name, part, tuple(names), red.M, red.K, tuple(specs),
                        tuple(specs.values()), tuple(r.area_m2 for r in rows),
                        tuple(r.mean_radius_m for r in rows), tuple(r.centre_x_m for r in rows),
                        rotation, red, model)
