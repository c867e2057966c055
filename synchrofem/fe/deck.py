"""Abaqus/CalculiX decks with a ``*FREQUENCY`` and a ``*MODAL DYNAMIC`` step: reader, runner
that reproduces CalculiX 2.20, writer.

:func:`read_modal_dynamic_deck` takes the mesh, materials and solid sections from
:func:`synchrofem.fe.inp.read_inp` and parses the rest itself: ``*NSET`` (node numbers,
``GENERATE``), ``*BOUNDARY`` (``node or set, first[, last[, 0]]``), ``*AMPLITUDE``
(``NAME=``, time/value pairs), and the steps ``*FREQUENCY, STORAGE=YES`` (number of modes)
and ``*MODAL DYNAMIC`` (``dt, total``) with ``*MODAL DAMPING`` (direct ``first, last, ratio``
lines or ``RAYLEIGH`` with ``, , alpha, beta``), ``*CLOAD`` (``AMPLITUDE=``; the value acts
at EVERY node of a set; a later line for the same node and DOF replaces an earlier one;
``OP=NEW`` drops the earlier loads), ``*NODE PRINT, NSET=..[, FREQUENCY=n]`` with ``U``.
``*NODE FILE`` / ``*EL FILE`` (frd output) are accepted and ignored. Point elements and
constraints, as :func:`synchrofem.fe.deck_system.write_system_deck` writes them: ``*ELEMENT,
TYPE=MASS`` with ``*MASS, ELSET=`` (a point mass on DOFs 1-3), ``TYPE=SPRINGA`` with
``*SPRING, ELSET=`` (a blank line, then the rate: linear springs only) and ``*EQUATION``
(translational DOFs 1-3; :func:`deck_system` gives ccx's semantics). Anything else (other
element types such as B31/B32 or U1, ``*RIGID BODY``, rotational DOFs 4-6, nonlinear springs)
raises a one-line :class:`~synchrofem.errors.InputError`.

:func:`run_modal_dynamic_deck` does what CalculiX 2.20 does (``dyna.c``, ``modaldynamics.f``,
``modaldampings.f``; docs/transient.md gives the evidence):

* increments of fixed length dt (``DIRECT`` is the default), at most ``*STEP, INC=`` of
  them (default 100; more stop ccx with "max. # of increments reached", here an
  InputError); ``theta`` (step fraction) grows by ``dt/total`` while ``1 - theta > 1e-6``,
  so the last increment may end after ``total`` (total 0.00205 s with dt = 0.0001 s gives 21
  increments up to 0.0021 s, checked with ccx);
* output at the end of every ``FREQUENCY``-th increment and of the last one; t = 0 is not
  printed;
* the load is evaluated at the start of the step (t = 0, amplitude value a(0)) and at the end
  of every increment; in between the modal load is LINEAR (``bb = (aanew - aa)/dtime``), i.e.
  amplitude breakpoints inside an increment are not resolved: the amplitude is sampled at
  the increment times;
* every modal equation is integrated exactly for that piecewise-linear load (closed forms for
  under-, over- and critically damped modes and rigid modes in ``dyna.c``) — the same
  recurrence as :mod:`synchrofem.fe.transient`;
* damping: direct ratios only for the modes named (others 0, no *MODAL DAMPING = undamped);
  Rayleigh ``zeta_i = (alpha + beta omega_i^2)/(2 omega_i)``, 0 for a zero frequency;
* no static correction (only prescribed nonzero boundary displacements get a quasi-static
  part in CalculiX; this runner rejects them).

:func:`write_modal_dynamic_deck` writes such a deck from a mesh, materials, node sets, fixed
sets, loads, amplitudes, damping and output sets (through :func:`synchrofem.fe.inp.write_inp`),
so any case built with the Python API can be run by ccx as well. :func:`read_ccx_node_print`
parses ccx's ``.dat`` displacement tables. :func:`write_complex_frequency_deck` writes the
rotating-frame eigenvalue problem of a spinning solid (``*STATIC`` with ``CENTRIF``,
``*FREQUENCY`` and ``*COMPLEX FREQUENCY, CORIOLIS`` in ``PERTURBATION`` steps) and
:func:`read_ccx_complex_frequencies` reads its frequencies and turning directions
(tests/test_fe_gyroscopic.py).
"""

from __future__ import annotations

import re
import tempfile
import time
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Mapping, Sequence

import numpy as np
import scipy.sparse as sp

from synchrofem.errors import InputError, read_input_text
from synchrofem.fe import constraints as con
from synchrofem.fe.damping import DirectDamping, RayleighDamping
from synchrofem.fe.inp import (
    InpModel,
    keyword_blocks,
    parse_keyword,
    read_inp,
    set_members,
    write_inp,
)
from synchrofem.fe.loads import Amplitude, Load, nodal_force
from synchrofem.fe.modal import ModalResult, solve_modal
from synchrofem.fe.solid import solid_model
from synchrofem.fe.system import SystemBuilder
from synchrofem.fe.transient import TransientResult, modal_transient, probe_nodes
from synchrofem.store import atomic_write_text

MODEL_KEYWORDS = {"HEADING", "NODE", "ELEMENT", "NSET", "ELSET", "MATERIAL", "ELASTIC",
                  "DENSITY", "SOLID SECTION", "SURFACE", "BOUNDARY", "AMPLITUDE", "MASS",
                  "SPRING", "EQUATION"}
POINT_ELEMENTS = ("MASS", "SPRINGA")      # read here; read_inp reads the solid elements
STEP_KEYWORDS = {"FREQUENCY": {"BOUNDARY", "NODE FILE", "EL FILE", "NODE PRINT"},
                 "MODAL DYNAMIC": {"MODAL DAMPING", "CLOAD", "NODE PRINT", "NODE FILE",
                                   "EL FILE"}}
THETA_TOL = 1e-6           # dyna.c: while (1 - theta > 1e-6)
DEFAULT_INC = 100          # CalculiX's default maximum number of increments of a step (INC=)


@dataclass(frozen=True)
class DeckLoad:
    """``*CLOAD``: ``value_N`` on DOF ``dof`` (1..3) of every node of ``nodes`` (point
    indices; or a set name for the writer), scaled by amplitude ``amplitude`` (None: 1)."""

    nodes: object
    dof: int
    value_N: float
    amplitude: str | None = None


@dataclass(frozen=True, eq=False)
class ModalDynamicDeck:
    path: Path
    model: InpModel
    node_ids: np.ndarray                          # node number of every mesh point
    node_sets: Mapping[str, np.ndarray]           # NAME -> point indices
    fixed: tuple                                  # ((points, first_dof, last_dof), ...)
    amplitudes: Mapping[str, Amplitude]
    n_modes: int
    loads: tuple                                  # DeckLoad with point indices
    damping: object
    dt: float
    total: float
    node_print: tuple                             # ((set name, frequency), ...)
    masses: tuple = ()                            # ((point, mass kg), ...)
    springs: tuple = ()                           # ((point a, point b, k N/m), ...) SPRINGA
    equations: tuple = ()                         # (((point, dof, coefficient), ...), ...)
    coordinates: np.ndarray | None = None         # (n_nodes, 3) of every node

    @cached_property
    def increment_times(self) -> np.ndarray:
        """End times of CalculiX's increments (fixed dt; module doc)."""
        dtheta = self.dt / self.total
        n_max = int(np.ceil(self.total / self.dt)) + 2
        theta = np.cumsum(np.full(n_max, dtheta))
        keep = np.concatenate([[True], 1.0 - theta[:-1] > THETA_TOL])
        n = int(np.flatnonzero(keep)[-1]) + 1
        return theta[:n] * self.total


def _err(path, message: str, parameter: str = "deck") -> InputError:
    return InputError(parameter, f"{Path(path).name}: {message}")


def _fields(line: str) -> list[str]:
    return [f.strip() for f in line.split(",")]


def _numbers(data) -> list[float]:
    out = []
    for line in data:
        for f in _fields(line):
            if f:
                out.append(float(f))
    return out


def _read_solid(path: Path, text: str) -> InpModel:
    """:func:`~synchrofem.fe.inp.read_inp` of the deck with its MASS / SPRINGA element blocks
    blanked out (that reader knows solid elements only; line numbers are kept)."""
    out, skip = [], False
    for line in text.splitlines():
        s = line.strip()
        if s.startswith("*") and not s.startswith("**"):
            kw, opts = parse_keyword(s)
            skip = kw == "ELEMENT" and opts.get("TYPE", "").upper() in POINT_ELEMENTS
            if skip:
                out.append("** point element block")
                continue
        out.append("** point element" if skip else line)
    with tempfile.TemporaryDirectory() as tmp:
        copy = Path(tmp) / path.name
        copy.write_text("\n".join(out) + "\n")
        try:
            return read_inp(copy)
        except InputError as exc:
            raise InputError(exc.parameter, exc.message.replace(str(copy), str(path))) from None


def _equations(path: Path, data, index) -> list:
    """Terms ``((point, dof, coefficient), ...)`` of every equation of a *EQUATION block:
    a line with the number of terms, then the terms (node, dof, coefficient) on as many lines
    as needed."""
    out, i = [], 0
    while i < len(data):
        try:
            n = int(float(_fields(data[i])[0]))
            nums: list[str] = []
            i += 1
            while len(nums) < 3 * n and i < len(data):
                nums += [v for v in _fields(data[i]) if v]
                i += 1
            if n < 2 or len(nums) != 3 * n:
                raise ValueError
            terms = []
            for k in range(n):
                node, dof, coef = int(float(nums[3 * k])), int(float(nums[3 * k + 1])), \
                    float(nums[3 * k + 2])
                if node not in index or not 1 <= dof <= 3:
                    raise _err(path, f"*EQUATION term (node {node}, DOF {dof}): the node must "
                               "exist and only translational DOFs 1-3 are supported", "equation")
                terms.append((index[node], dof, coef))
            if terms[0][2] == 0.0:
                raise _err(path, "*EQUATION: the first (dependent) coefficient is 0",
                           "equation")
        except InputError:
            raise
        except (ValueError, IndexError):
            raise _err(path, "*EQUATION needs the number of terms (>= 2) and that many "
                       "'node, dof, coefficient' terms", "equation") from None
        out.append(tuple(terms))
    return out


def read_modal_dynamic_deck(path) -> ModalDynamicDeck:
    """Parse a deck (module doc); one-line InputError for anything not supported."""
    path = Path(path)
    text = read_input_text("mesh", path, "Abaqus/CalculiX deck")
    blocks = list(keyword_blocks(text))
    solid = any(kw == "ELEMENT" and opts.get("TYPE", "").upper() not in POINT_ELEMENTS
                for kw, opts, _ in blocks)
    model = _read_solid(path, text) if solid else None   # raises for a bad mesh
    coords: dict[int, tuple] = {}
    try:
        for kw, _, data in blocks:
            if kw == "NODE":
                for line in data:
                    if line:
                        f = [float(x) for x in _fields(line) if x]
                        coords[int(f[0])] = tuple((f[1:4] + [0.0] * 3)[:3])
    except (ValueError, IndexError):
        raise _err(path, "cannot read a *NODE line", "mesh") from None
    ids = sorted(coords)
    if not ids:
        raise _err(path, "no *NODE", "mesh")
    node_ids = np.array(ids, dtype=np.int64)
    index = {nid: i for i, nid in enumerate(ids)}
    point_elements: dict[str, list] = {}         # ELSET -> [(type, node indices)]
    mass_of: dict[str, float] = {}
    spring_of: dict[str, float] = {}
    equations: list = []
    nsets: dict[str, list[int]] = {}
    amplitudes: dict[str, Amplitude] = {}
    fixed, loads, prints = [], {}, []
    damping = None
    n_modes = dt = total = None
    step = None               # None outside a step, else the procedure of the current step
    in_step = False
    n_dynamic = 0
    step_inc = max_inc = DEFAULT_INC

    def points_of(token: str, what: str) -> np.ndarray:
        tok = token.strip()
        if re.fullmatch(r"\d+", tok):
            if int(tok) not in index:
                raise _err(path, f"{what}: node {tok} does not exist")
            return np.array([index[int(tok)]])
        name = tok.upper()
        if name not in nsets:
            raise _err(path, f"{what}: node set {tok!r} does not exist (known: "
                       f"{', '.join(sorted(nsets)) or 'none'})")
        return np.array([index[n] for n in nsets[name] if n in index], dtype=np.int64)

    for kw, opts, data in blocks:
        data = [d for d in data if d]
        if kw == "STEP":
            if in_step:
                raise _err(path, "*STEP inside a step (missing *END STEP)")
            if set(opts) - {"INC"}:
                raise _err(path, f"*STEP parameters {sorted(set(opts) - {'INC'})} are not "
                           "supported (linear perturbation-free steps only)", "step")
            in_step, step = True, None
            step_inc = int(float(opts.get("INC", DEFAULT_INC) or DEFAULT_INC))
            continue
        if kw == "END STEP":
            if not in_step:
                raise _err(path, "*END STEP without *STEP")
            if step is None:
                raise _err(path, "a step without a procedure (*FREQUENCY or *MODAL DYNAMIC)")
            in_step, step = False, None
            continue
        if in_step and kw in STEP_KEYWORDS:
            if step is not None:
                raise _err(path, f"*{kw} in a step that already has *{step}")
            step = kw
            if kw == "FREQUENCY":
                if opts.get("STORAGE", "").upper() != "YES":
                    raise _err(path, "*FREQUENCY needs STORAGE=YES for a later *MODAL DYNAMIC")
                vals = _numbers(data[:1])
                if not vals or int(vals[0]) < 1:
                    raise _err(path, "*FREQUENCY needs the number of modes (>= 1)")
                n_modes = int(vals[0])
            else:
                if n_modes is None:
                    raise _err(path, "*MODAL DYNAMIC needs a *FREQUENCY, STORAGE=YES step "
                               "before it", "frequency")
                n_dynamic += 1
                if n_dynamic > 1:
                    raise _err(path, "only one *MODAL DYNAMIC step is supported")
                bad = set(opts) - {"SOLVER", "DIRECT"}
                if bad or opts.get("DIRECT", "YES").upper() not in ("YES", ""):
                    raise _err(path, f"*MODAL DYNAMIC parameters {sorted(bad) or ['DIRECT=NO']}"
                               " are not supported (fixed increments only)")
                vals = _numbers(data[:1])
                if len(vals) < 2:
                    raise _err(path, "*MODAL DYNAMIC needs a data line 'dt, total'")
                dt, total = vals[0], vals[1]
                if not dt > 0:
                    raise _err(path, f"*MODAL DYNAMIC time increment must be > 0 s, got {dt:g}",
                               "dt")
                if not total > 0:
                    raise _err(path, f"*MODAL DYNAMIC step time must be > 0 s, got {total:g}",
                               "total")
                if dt > total:
                    raise _err(path, f"*MODAL DYNAMIC increment {dt:g} exceeds the step time "
                               f"{total:g}", "dt")
                max_inc = step_inc
            continue
        if in_step:
            allowed = STEP_KEYWORDS.get(step, set()) if step else set()
            if kw not in allowed:
                where = f"a *{step} step" if step else "a step before its procedure keyword"
                raise _err(path, f"keyword *{kw} is not supported in {where}", "keyword")
        elif kw not in MODEL_KEYWORDS:
            raise _err(path, f"keyword *{kw} is not supported in the model data", "keyword")

        if kw == "NSET":
            name = opts.get("NSET", "").upper()
            nsets.setdefault(name, []).extend(set_members(data, "GENERATE" in opts))
        elif kw == "ELEMENT" and opts.get("TYPE", "").upper() in POINT_ELEMENTS:
            etype = opts["TYPE"].upper()
            per = 1 if etype == "MASS" else 2
            try:
                flat = [int(float(v)) for line in data for v in _fields(line) if v]
            except ValueError:
                raise _err(path, f"*ELEMENT, TYPE={etype}: cannot read the node numbers",
                           "element") from None
            if len(flat) % (per + 1):
                raise _err(path, f"*ELEMENT, TYPE={etype} needs rows 'element, {per} "
                           "node(s)'", "element")
            elset = opts.get("ELSET", "EALL").upper()
            for i in range(0, len(flat), per + 1):
                nodes_ = flat[i + 1:i + 1 + per]
                for nd in nodes_:
                    if nd not in index:
                        raise _err(path, f"*ELEMENT, TYPE={etype}: node {nd} does not exist",
                                   "element")
                point_elements.setdefault(elset, []).append(
                    (etype, [index[nd] for nd in nodes_]))
        elif kw in ("MASS", "SPRING"):
            elset = opts.get("ELSET", "").upper()
            if not elset:
                raise _err(path, f"*{kw} needs ELSET=", kw.lower())
            if kw == "SPRING" and (len(data) != 1 or set(opts) - {"ELSET"}):
                raise _err(path, "*SPRING: only linear SPRINGA springs (a blank line, then "
                           "the stiffness) are supported", "spring")
            vals = _numbers(data[:1])
            if not vals:
                raise _err(path, f"*{kw}, ELSET={elset} needs a value", kw.lower())
            (mass_of if kw == "MASS" else spring_of)[elset] = vals[0]
        elif kw == "EQUATION":
            equations += _equations(path, data, index)
        elif kw == "AMPLITUDE":
            name = opts.get("NAME", "").upper()
            if not name:
                raise _err(path, "*AMPLITUDE needs NAME=", "amplitude")
            if opts.get("TIME", "STEP TIME").upper() != "STEP TIME" or \
                    opts.get("VALUE", "RELATIVE").upper() != "RELATIVE" or \
                    opts.get("DEFINITION", "TABULAR").upper() != "TABULAR" or \
                    set(opts) - {"NAME", "TIME", "VALUE", "DEFINITION"}:
                raise _err(path, f"*AMPLITUDE {name}: only TABULAR, STEP TIME, RELATIVE "
                           "amplitudes are supported", "amplitude")
            if name in amplitudes:
                raise _err(path, f"*AMPLITUDE {name} is defined twice", "amplitude")
            v = _numbers(data)
            if len(v) < 2 or len(v) % 2:
                raise _err(path, f"*AMPLITUDE {name} needs time/value pairs", "amplitude")
            amplitudes[name] = Amplitude(np.array(v[0::2]), np.array(v[1::2]), name)
        elif kw == "BOUNDARY":
            for line in data:
                f = _fields(line)
                if len(f) < 2:
                    raise _err(path, f"*BOUNDARY line {line!r} needs 'node or set, first dof'",
                               "boundary")
                first = int(float(f[1]))
                last = int(float(f[2])) if len(f) > 2 and f[2] else first
                value = float(f[3]) if len(f) > 3 and f[3] else 0.0
                if value != 0.0:
                    raise _err(path, "*BOUNDARY with a nonzero value (prescribed motion) is "
                               "not supported", "boundary")
                if not 1 <= first <= last:
                    raise _err(path, f"*BOUNDARY DOFs {first}..{last} invalid", "boundary")
                fixed.append((points_of(f[0], "*BOUNDARY"), first, last))
        elif kw == "MODAL DAMPING":
            if "RAYLEIGH" in opts:
                f = _fields(data[0]) if data else []
                if len(f) < 4:
                    raise _err(path, "*MODAL DAMPING, RAYLEIGH needs ', , alpha, beta'",
                               "damping")
                damping = RayleighDamping(float(f[2] or 0), float(f[3] or 0),
                                          rigid_mass_damping=False)
            else:
                ranges = []
                for line in data:
                    f = _fields(line)
                    if len(f) < 3:
                        raise _err(path, f"*MODAL DAMPING line {line!r} needs 'first, last, "
                                   "ratio'", "damping")
                    lo, hi = int(float(f[0])), int(float(f[1]))
                    ranges.append((lo, max(lo, hi), float(f[2])))
                damping = DirectDamping(tuple(ranges), 0.0)
        elif kw == "CLOAD":
            amp = opts.get("AMPLITUDE")
            if opts.get("OP", "MOD").upper() == "NEW":
                loads.clear()
            if set(opts) - {"AMPLITUDE", "OP"}:
                raise _err(path, f"*CLOAD parameters {sorted(set(opts) - {'AMPLITUDE', 'OP'})}"
                           " are not supported", "cload")
            for line in data:
                f = _fields(line)
                if len(f) < 3:
                    raise _err(path, f"*CLOAD line {line!r} needs 'node or set, dof, value'",
                               "cload")
                dof = int(float(f[1]))
                if dof not in (1, 2, 3):
                    raise _err(path, f"*CLOAD DOF {dof}: solid nodes have DOFs 1..3", "cload")
                for p in points_of(f[0], "*CLOAD"):
                    loads[(int(p), dof)] = (float(f[2]), amp.upper() if amp else None)
        elif kw == "NODE PRINT":
            name = opts.get("NSET", "").upper()
            if not name:
                raise _err(path, "*NODE PRINT needs NSET=", "node print")
            points_of(name, "*NODE PRINT")
            bad = set(opts) - {"NSET", "FREQUENCY", "GLOBAL", "TOTALS"}
            if bad or opts.get("TOTALS", "NO").upper() != "NO":
                raise _err(path, f"*NODE PRINT parameters {sorted(bad) or ['TOTALS']} are not "
                           "supported", "node print")
            keys = [k.upper() for line in data for k in _fields(line) if k]
            if keys != ["U"]:
                raise _err(path, f"*NODE PRINT: only U is supported, got {keys}", "node print")
            freq = int(float(opts.get("FREQUENCY", "1") or 1))
            if freq < 1:
                raise _err(path, "*NODE PRINT FREQUENCY must be >= 1", "node print")
            if step == "MODAL DYNAMIC":
                prints.append((name, freq))
    if in_step:
        raise _err(path, "the last step has no *END STEP")
    if dt is None:
        raise _err(path, "no *MODAL DYNAMIC step", "modal dynamic")
    for (p, dof), (val, amp) in loads.items():
        if amp is not None and amp not in amplitudes:
            raise _err(path, f"*CLOAD refers to amplitude {amp!r}, which is not defined",
                       "amplitude")
    deck_loads = tuple(DeckLoad(np.array([p]), dof, val, amp)
                       for (p, dof), (val, amp) in loads.items())
    masses, springs = [], []
    for elset, elems in point_elements.items():
        for etype, nodes_ in elems:
            table = mass_of if etype == "MASS" else spring_of
            if elset not in table:
                raise _err(path, f"{etype} elements of ELSET={elset} have no "
                           f"*{'MASS' if etype == 'MASS' else 'SPRING'} card", etype.lower())
            if etype == "MASS":
                masses.append((nodes_[0], table[elset]))
            else:
                springs.append((nodes_[0], nodes_[1], table[elset]))
    sets = {k: np.array([index[n] for n in v if n in index], dtype=np.int64)
            for k, v in nsets.items()}
    deck = ModalDynamicDeck(path, model, node_ids, sets, tuple(fixed), amplitudes, n_modes,
                            deck_loads, damping, float(dt), float(total), tuple(prints),
                            tuple(masses), tuple(springs), tuple(equations),
                            np.array([coords[i] for i in ids], float))
    if len(deck.increment_times) > max_inc:
        raise _err(path, f"*MODAL DYNAMIC needs {len(deck.increment_times)} increments, more "
                   f"than the step allows ({max_inc}; CalculiX stops with 'max. # of "
                   "increments reached'): set *STEP, INC=", "inc")
    return deck


@dataclass(frozen=True, eq=False)
class DeckResult:
    deck: ModalDynamicDeck
    modal: ModalResult
    transient: TransientResult
    time_s: np.ndarray                            # printed times
    node_print: Mapping[str, Mapping[str, np.ndarray]]   # set -> node id -> (nt, 3)
    timings_s: Mapping[str, float] = field(default_factory=dict)

    @property
    def frequencies_hz(self) -> np.ndarray:
        return self.modal.frequencies_hz

    def summary(self) -> dict:
        return {"frequencies_hz": self.frequencies_hz, "time_s": self.time_s,
                "node_print": {s: {k: v for k, v in d.items()} for s, d in
                               self.node_print.items()},
                "damping_coefficients": self.transient.info["damping_coefficients"],
                "increments": len(self.deck.increment_times), "timings_s": dict(self.timings_s)}


def deck_system(deck: ModalDynamicDeck) -> tuple:
    """(:class:`~synchrofem.fe.system.System`, DOF of every node (n_nodes, 3)) of a deck, as
    CalculiX 2.20 builds it (``mastruct.c``; docs/transient.md):

    * the solid elements through :func:`~synchrofem.fe.solid.solid_model`;
    * every other node that is used gets three translational DOFs (a 6-DOF node of the
      builder with its rotations held);
    * ``MASS`` ``m``: ``m I_3`` on the node's translations; ``SPRINGA`` ``k`` between nodes a
      and b at distinct positions: ``k [[n n^T, -n n^T], [-n n^T, n n^T]]``,
      ``n = (x_b - x_a)/|x_b - x_a|`` (linear: no initial length change);
    * ``*EQUATION`` ``sum_k c_k u_k = 0``: the first term is dependent,
      ``u_0 = -sum_{k>0} c_k u_k / c_0`` (chains resolved by
      :func:`~synchrofem.fe.constraints.elimination`, as ccx's ``cascade``); ``*BOUNDARY``:
      held DOFs;
    * active DOFs: those of solid and spring elements, then, equation by equation in the
      order of the deck, every DOF of an equation that has at least one active DOF; every
      other DOF of a point node (not the dependent DOF of an equation) is held.

    Not reproduced: ccx drops ``MASS`` entries outside the pattern of elements and equations
    (it prints "add_sm_ei: coefficient should be 0"); decks of
    :func:`synchrofem.fe.deck_system.write_system_deck` have none."""
    n_nodes = len(deck.node_ids)
    xyz = deck.coordinates
    solid = (solid_model(deck.model.mesh, deck.model.materials) if deck.model is not None
             else None)
    builder = SystemBuilder(solid)
    dof_of_node = np.full((n_nodes, 3), -1, dtype=np.int64)
    if solid is not None:
        dof_of_node[:len(solid.dof_of_node)] = solid.dof_of_node
    used = set()
    used.update(p for p, _ in deck.masses)
    used.update(p for a, b, _ in deck.springs for p in (a, b))
    used.update(p for eq in deck.equations for p, _, _ in eq)
    used.update(int(p) for pts, _, _ in deck.fixed for p in pts)
    used.update(int(p) for ld in deck.loads for p in np.atleast_1d(ld.nodes))
    used.update(int(p) for name, _ in deck.node_print for p in deck.node_sets[name])
    held = []
    for p in sorted(used):
        if dof_of_node[p, 0] < 0:
            d6 = builder.add_node(xyz[p], name=f"node {deck.node_ids[p]}")
            dof_of_node[p] = d6[:3]
            held += list(d6[3:])
    active = np.zeros(builder.n, bool)
    if solid is not None:
        active[:solid.ndofs] = True
    for a, b, k in deck.springs:
        d = xyz[b] - xyz[a]
        length = float(np.linalg.norm(d))
        if not length > 0:
            raise _err(deck.path, f"SPRINGA between nodes {deck.node_ids[a]} and "
                       f"{deck.node_ids[b]}: the nodes coincide (no direction of action)",
                       "spring")
        nn = np.outer(d, d) / length ** 2
        dofs = np.concatenate([dof_of_node[a], dof_of_node[b]])
        builder.blocks.append((dofs, k * np.block([[nn, -nn], [-nn, nn]]), np.zeros((6, 6))))
        active[dofs] = True
    for p, m in deck.masses:
        builder.blocks.append((dof_of_node[p], np.zeros((3, 3)), m * np.eye(3)))
    n = builder.n
    relations = []
    for eq in deck.equations:
        dofs = np.array([dof_of_node[p, c - 1] for p, c, _ in eq])
        if active[dofs].any():            # else ccx leaves them as they are (inactive)
            active[dofs] = True
        active[dofs[0]] = True            # the dependent DOF is an MPC DOF in any case
        coef = np.array([c for _, _, c in eq])
        relations.append(con.Relation(dofs[:1], sp.csr_matrix(
            (-coef[1:] / coef[0], (np.zeros(len(eq) - 1, dtype=np.int64), dofs[1:])),
            shape=(1, n)), f"*EQUATION on node {deck.node_ids[eq[0][0]]}"))
    fix = set(held) | set(np.flatnonzero(~active[:n]).tolist())
    for pts, first, last in deck.fixed:
        comps = [c - 1 for c in range(first, min(last, 3) + 1)]
        for p in pts:
            fix.update(int(dof_of_node[p, c]) for c in comps if dof_of_node[p, c] >= 0)
    fixed = np.array(sorted(fix), dtype=np.int64)
    for r in relations:
        builder.constrain(lambda n, r=r: r)
    if len(fixed):
        builder.constrain(lambda n: con.fix(fixed, n, "*BOUNDARY / inactive DOFs"))
    return builder.build(), dof_of_node


def run_modal_dynamic_deck(deck: ModalDynamicDeck, *, backend: str = "auto") -> DeckResult:
    """Modes of the clamped model, then CalculiX's *MODAL DYNAMIC (module doc)."""
    t0 = time.perf_counter()
    system, dof_of_node = deck_system(deck)
    t1 = time.perf_counter()
    modal = solve_modal(system, deck.n_modes, backend=backend)
    t2 = time.perf_counter()
    t_inc = deck.increment_times
    grid = np.concatenate([[0.0], t_inc])
    groups: dict = {}
    for ld in deck.loads:
        groups.setdefault(ld.amplitude, []).append(ld)
    loads = []
    for amp, lds in groups.items():
        F = sum(nodal_force(system.ndofs, dof_of_node[ld.nodes, ld.dof - 1], ld.value_N)
                for ld in lds)
        a = deck.amplitudes[amp] if amp is not None else Amplitude.constant()
        # CalculiX evaluates the amplitude at the increment ends only (module doc)
        loads.append(Load(F, Amplitude(grid, a(grid), amp or ""), amp or ""))
    probes = []
    for name, _ in deck.node_print:
        pts = np.sort(deck.node_sets[name])
        probes.append(probe_nodes(name, system.ndofs, dof_of_node, pts,
                                  [str(i) for i in deck.node_ids[pts]]))
    tr = modal_transient(modal, t_end=grid[-1], dt=deck.dt, times=grid, loads=loads,
                         damping=deck.damping, probes=probes)
    t3 = time.perf_counter()
    out = {}
    times = None
    for name, freq in deck.node_print:
        k = np.arange(1, len(t_inc) + 1)
        rows = (k % freq == 0) | (k == len(t_inc))
        times = t_inc[rows]
        u = tr.history(name)[1:][rows]
        pr = tr.probes[name]
        ids = [lab.split(":")[0] for lab in pr.labels[0::3]]
        out[name] = {nid: u[:, 3 * j:3 * j + 3] for j, nid in enumerate(ids)}
    if times is None:
        times = t_inc
    return DeckResult(deck, modal, tr, times, out,
                      {"assembly_s": t1 - t0, "modes_s": t2 - t1, "transient_s": t3 - t2})


# ---------------------------------------------------------------------------------------------
# writer and ccx output
# ---------------------------------------------------------------------------------------------
def _num(v: float) -> str:
    return repr(float(v))


def _id_lines(ids, per_line: int = 16) -> list[str]:
    ids = [str(int(i)) for i in ids]
    return [", ".join(ids[i:i + per_line]) for i in range(0, len(ids), per_line)]


def dynamic_step_lines(*, amplitudes: Mapping[str, Amplitude], n_modes: int, dt: float,
                       total: float, damping=None, cloads: Sequence[tuple] = (),
                       output: Sequence[str] = ()) -> list[str]:
    """Deck lines from the ``*AMPLITUDE`` s to the end: a ``*FREQUENCY, STORAGE=YES`` step with
    ``n_modes`` and a ``*MODAL DYNAMIC`` step (``dt, total``, ``*STEP, INC=`` large enough)
    with ``damping``, the ``cloads`` ``(amplitude name or None, node or set, dof, value)``
    and ``*NODE PRINT`` (U) of the ``output`` sets."""
    if not (dt > 0 and total > 0 and dt <= total):
        raise InputError("dt", f"needs 0 < dt <= total, got dt={dt:g}, total={total:g}")
    out = []
    for k, a in amplitudes.items():
        out.append(f"*AMPLITUDE, NAME={k.upper()}")
        pairs = [f"{_num(t)}, {_num(v)}" for t, v in zip(a.times, a.values)]
        out += [", ".join(pairs[i:i + 4]) for i in range(0, len(pairs), 4)]
    n_inc = int(np.ceil(total / dt)) + 1
    out += ["*STEP", "*FREQUENCY, STORAGE=YES", f"{int(n_modes)}", "*END STEP",
            f"*STEP, INC={max(n_inc, DEFAULT_INC)}", "*MODAL DYNAMIC",
            f"{_num(dt)}, {_num(total)}"]
    if isinstance(damping, RayleighDamping):
        out += ["*MODAL DAMPING, RAYLEIGH", f", , {_num(damping.alpha)}, {_num(damping.beta)}"]
    elif isinstance(damping, DirectDamping):
        out.append("*MODAL DAMPING")
        if damping.default:
            out.append(f"1, {int(n_modes)}, {_num(damping.default)}")
        out += [f"{int(a)}, {int(b)}, {_num(z)}" for a, b, z in damping.ranges]
    elif damping is not None:
        raise InputError("damping", f"{type(damping).__name__} has no CalculiX keyword; use "
                         "DirectDamping or RayleighDamping")
    groups: dict = {}
    for amp, node, dof, value in cloads:
        groups.setdefault(amp.upper() if amp else None, []).append((node, dof, value))
    for amp, rows in groups.items():
        out.append("*CLOAD" + (f", AMPLITUDE={amp}" if amp else ""))
        out += [f"{node}, {int(dof)}, {_num(value)}" for node, dof, value in rows]
    for k in output:
        out += [f"*NODE PRINT, NSET={k}", "U"]
    out.append("*END STEP")
    return out


def write_modal_dynamic_deck(path, mesh, materials: Mapping, *, node_sets: Mapping[str, object],
                             fixed: Sequence[str], loads: Sequence[DeckLoad],
                             amplitudes: Mapping[str, Amplitude], n_modes: int, dt: float,
                             total: float, damping=None, output: Sequence[str] = (),
                             heading: str = "synchrofem modal dynamic") -> Path:
    """Write mesh + materials (:func:`~synchrofem.fe.inp.write_inp`), ``node_sets``
    {NAME: 0-based point indices}, ``*BOUNDARY`` (DOFs 1-3) on the ``fixed`` sets,
    ``*AMPLITUDE`` s, a ``*FREQUENCY, STORAGE=YES`` step with ``n_modes`` and a
    ``*MODAL DYNAMIC`` step (``dt, total``) with ``damping`` (DirectDamping or
    RayleighDamping), the ``loads`` (``DeckLoad.nodes`` = a set name) and ``*NODE PRINT`` of
    the ``output`` sets."""
    names = {k.upper(): np.asarray(v, dtype=np.int64).ravel() for k, v in node_sets.items()}
    for k in names:
        if not re.fullmatch(r"[A-Z][A-Z0-9_]*", k):
            raise InputError("node_sets", f"set name {k!r}: letters, digits and _ only")
    for k in list(fixed) + list(output) + [ld.nodes for ld in loads]:
        if str(k).upper() not in names:
            raise InputError("node_sets", f"set {k!r} is not in node_sets {sorted(names)}")
    if not (dt > 0 and total > 0 and dt <= total):
        raise InputError("dt", f"needs 0 < dt <= total, got dt={dt:g}, total={total:g}")
    path = Path(path)
    write_inp(path, mesh, materials, heading=heading)
    out = [path.read_text().rstrip("\n")]
    for k, pts in names.items():
        out.append(f"*NSET, NSET={k}")
        out += _id_lines(np.unique(pts) + 1)
    if fixed:
        out.append("*BOUNDARY")
        out += [f"{str(k).upper()}, 1, 3" for k in fixed]
    for ld in loads:
        if ld.amplitude and ld.amplitude not in amplitudes and \
                ld.amplitude.upper() not in {k.upper() for k in amplitudes}:
            raise InputError("loads", f"amplitude {ld.amplitude!r} is not defined")
    out += dynamic_step_lines(
        amplitudes=amplitudes, n_modes=n_modes, dt=dt, total=total, damping=damping,
        cloads=[(ld.amplitude, str(ld.nodes).upper(), int(ld.dof), float(ld.value_N))
                for ld in loads], output=[str(k).upper() for k in output])
    return atomic_write_text(path, "\n".join(out) + "\n")


def write_complex_frequency_deck(path, mesh, materials: Mapping, *,
                                node_sets: Mapping[str, object], fixed: Sequence[str],
                                speed_rad_s: float, n_modes: int, n_complex: int | None = None,
                                axis=(1.0, 0.0, 0.0), point=(0.0, 0.0, 0.0),
                                heading: str = "synchrofem complex frequency") -> Path:
    """A CalculiX 2.20 rotating-frame eigenvalue deck of a solid spinning at ``speed_rad_s``
    about ``axis`` through ``point`` (``ccx`` manual, complex frequency analysis):
    ``*STATIC`` with ``*DLOAD`` ``CENTRIF`` (``Omega^2``, point, axis) on every element,
    ``*FREQUENCY, STORAGE=YES`` with ``n_modes`` and ``*COMPLEX FREQUENCY, CORIOLIS`` with
    ``n_complex`` (default ``n_modes``), both in ``*STEP, PERTURBATION`` steps (the
    eigenmodes then include the centrifugal prestress and spin softening; the complex step
    checks that its perturbation flag equals that of the stored modes). ``fixed``: node sets
    held in DOFs 1-3."""
    names = {k.upper(): np.asarray(v, dtype=np.int64).ravel() for k, v in node_sets.items()}
    for k in list(fixed):
        if str(k).upper() not in names:
            raise InputError("node_sets", f"set {k!r} is not in node_sets {sorted(names)}")
    if not speed_rad_s >= 0:
        raise InputError("speed_rad_s", f"must be >= 0 rad/s, got {speed_rad_s:g}")
    a = np.asarray(axis, float).reshape(3)
    if not np.linalg.norm(a) > 0:
        raise InputError("axis", "must be a nonzero vector")
    a = a / np.linalg.norm(a)
    n_complex = int(n_modes if n_complex is None else n_complex)
    if not 1 <= n_complex <= int(n_modes):
        raise InputError("n_complex", f"must be in [1, {int(n_modes)}] (the modes of the "
                         f"*FREQUENCY step), got {n_complex}")
    path = Path(path)
    write_inp(path, mesh, materials, heading=heading)
    out = [path.read_text().rstrip("\n")]
    elsets = re.findall(r"^\*ELEMENT, TYPE=\S+, ELSET=(\S+)$", out[0], flags=re.M)
    for k, pts in names.items():
        out.append(f"*NSET, NSET={k}")
        out += _id_lines(np.unique(pts) + 1)
    out.append("*BOUNDARY")
    out += [f"{str(k).upper()}, 1, 3" for k in fixed]
    p = np.asarray(point, float).reshape(3)
    centrif = ", ".join(_num(v) for v in (speed_rad_s ** 2, *p, *a))
    out += ["*STEP", "*STATIC", "*DLOAD"] + [f"{es}, CENTRIF, {centrif}" for es in elsets]
    out += ["*END STEP", "*STEP, PERTURBATION", "*FREQUENCY, STORAGE=YES", f"{int(n_modes)}",
            "*END STEP", "*STEP, PERTURBATION", "*COMPLEX FREQUENCY, CORIOLIS",
            f"{n_complex}", "*END STEP"]
    return atomic_write_text(path, "\n".join(out) + "\n")


def read_ccx_complex_frequencies(dat_text: str):
    """(frequency Hz (k,), growth rate rad/s (k,), turning direction 'F'/'B' (k,)) of the
    last ``*COMPLEX FREQUENCY`` step of a ccx ``.dat`` file: its EIGENVALUE OUTPUT table
    (``MODE NO, real part rad/time, real part cycles/time, imaginary part rad/time``) and the
    EIGENMODE TURNING DIRECTION table that follows it."""
    turning = dat_text.rsplit("E I G E N M O D E   T U R N I N G   D I R E C T I O N", 1)
    if len(turning) != 2:
        raise InputError("dat", "no complex frequency output (EIGENMODE TURNING DIRECTION)")
    head = turning[0].rsplit("E I G E N V A L U E   O U T P U T", 1)[1]
    head = head.split("P A R T I C I P A T I O N", 1)[0]
    rows = re.findall(r"^\s*\d+\s+(\S+)\s+(\S+)\s+(\S+)\s*$", head, flags=re.M)
    dirs = re.findall(r"^\s*\d+\s+([FB])\s*$", turning[1], flags=re.M)
    f = np.array([float(r[1]) for r in rows])
    g = np.array([float(r[2]) for r in rows])
    return f, g, np.array(dirs[:len(f)])


_DISP = re.compile(r"displacements \(vx,vy,vz\) for set (\S+) and time\s+(\S+)")


def read_ccx_node_print(dat_text: str):
    """(times (nt,), {set: {node id: (nt, 3)}}) of the displacement tables of a ccx
    ``.dat`` file (one table per set and output time)."""
    times: list[float] = []
    tables: dict[str, dict[str, list]] = {}
    lines = dat_text.splitlines()
    i = 0
    while i < len(lines):
        m = _DISP.search(lines[i])
        if not m:
            i += 1
            continue
        name, t = m.group(1).upper(), float(m.group(2))
        if not times or t > times[-1]:
            times.append(t)
        i += 1
        while i < len(lines) and not lines[i].strip():
            i += 1
        while i < len(lines) and lines[i].strip() and not _DISP.search(lines[i]):
            f = lines[i].split()
            tables.setdefault(name, {}).setdefault(f[0], []).append([float(x) for x in f[1:4]])
            i += 1
    return np.array(times), {k: {n: np.array(v) for n, v in d.items()}
                             for k, d in tables.items()}
