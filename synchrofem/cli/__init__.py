"""The ``synchrofem`` command: a thin layer over the Python API.

Each module in this package that defines ``register(subparsers)`` adds one subcommand; the
subcommand's handler is stored as ``func`` on its parser and returns an exit code. Bad input
(:class:`synchrofem.errors.InputError`, argparse errors) prints one line on stderr and exits
with code 2, without a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
import warnings

import synchrofem.cli as pkg
from synchrofem.errors import InputError, PhysicsWarning


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        sys.stderr.write(f"{self.prog}: error: {message}\n")
        raise SystemExit(2)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="synchrofem",
                     description="Synchronizer dynamics: analytical, multibody, FE modal, DOE.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)

    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"synchrofem.cli.{info.name}")
        if hasattr(mod, "register"):
            mod.register(sub)
    return parser


def _format_warning(message, category, filename, lineno, line=None):
    return f"warning: {message}\n"


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    warnings.formatwarning = _format_warning
    warnings.simplefilter("default", PhysicsWarning)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        sys.stderr.write(f"synchrofem {args.command}: error: {exc}\n")
        return 2
    except KeyboardInterrupt:
        sys.stderr.write("interrupted; finished results are kept and a rerun resumes\n")
        return 130


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
