"""``synchrofem transient``: transient response by modal superposition.

    synchrofem transient --mesh DECK.inp [--json] [--out DIR] [--backend B]

runs the deck's ``*FREQUENCY, STORAGE=YES`` and ``*MODAL DYNAMIC`` steps the way CalculiX 2.20
does (:mod:`synchrofem.fe.deck`). ``--json`` prints one object with ``frequencies_hz``,
``time_s`` and ``node_print`` = {NSET: {node id: [[ux, uy, uz], ...]}} (one row per printed
time, SI); ``--out DIR`` writes transient.json, history.csv (every printed set, u/v/a),
history.png and modes.npz. Each case kind has its own function returning a
:class:`synchrofem.fe.deck.DeckResult`-like summary, so further case options can be added
to the same subcommand.
"""

from __future__ import annotations

from pathlib import Path

from synchrofem.errors import InputError
from synchrofem.fe.deck import read_modal_dynamic_deck, run_modal_dynamic_deck
from synchrofem.store import atomic_write_json, to_json


def _deck_case(args) -> tuple[dict, object]:
    """(summary, transient result) of an Abaqus/CalculiX deck."""
    path = Path(args.mesh)
    if not path.exists():
        raise InputError("mesh", f"no such file {str(path)!r}")
    if path.suffix.lower() != ".inp":
        raise InputError("mesh", f"needs an Abaqus/CalculiX .inp deck, got {path.suffix!r}")
    result = run_modal_dynamic_deck(read_modal_dynamic_deck(path), backend=args.backend)
    if args.out:
        result.modal.save(Path(args.out) / "modes.npz")
    return result.summary(), result.transient


def _report(summary: dict, transient, args) -> int:
    if args.out:
        out = Path(args.out)
        atomic_write_json(out / "transient.json", summary)
        if transient.probes:
            transient.to_csv(out / "history.csv")
            transient.plot(out / "history.png")
    if args.json:
        print(to_json(summary))
        return 0
    f = summary["frequencies_hz"]
    print(f"{len(f)} modes: " + ", ".join(f"{x:.2f}" for x in f) + " Hz")
    t = summary["time_s"]
    print(f"{len(t)} printed times from {t[0]:.6g} s to {t[-1]:.6g} s")
    for name, nodes in summary["node_print"].items():
        peak = max(float(abs(u).max()) for u in nodes.values())
        print(f"  set {name}: {len(nodes)} nodes, peak |u| = {peak:.6g} m")
    return 0


def _run(args) -> int:
    if not args.mesh:
        raise InputError("mesh", "give --mesh DECK.inp")
    summary, transient = _deck_case(args)
    return _report(summary, transient, args)


def register(sub) -> None:
    p = sub.add_parser("transient", help="transient response by modal superposition",
                       description=__doc__.split("\n\n")[0])
    p.add_argument("--mesh", help="Abaqus/CalculiX deck with *FREQUENCY and *MODAL DYNAMIC")
    p.add_argument("--backend", default="auto", choices=["auto", "pardiso", "superlu"])
    p.add_argument("--out", help="folder for transient.json, history.csv/.png, modes.npz")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=_run)
