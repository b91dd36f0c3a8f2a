"""Command line: ``volterra-sym derive [PATHS...] [--out DIR] [--check]``.

Also ``python -m volterra_sym ...``. ``make derive`` runs
``volterra-sym derive derivations --out generated`` and ``make check-generated``
adds ``--check``.
"""

from __future__ import annotations

import argparse
import sys
from typing import Sequence

__all__ = ["main", "build_parser"]


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``volterra-sym`` command."""
    parser = argparse.ArgumentParser(
        prog="volterra-sym",
        description=(
            "Volterra-series frequency-domain descriptions of polynomial ODEs: "
            "derive numpy and numba evaluators from derivation files."
        ),
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    d = sub.add_parser(
        "derive",
        help="generate the numpy and numba modules of each derivation file",
        description=(
            "Run each derivation file (a Python file defining DERIVATION = Derivation(...)) "
            "through the engine and write OUT/<name>.py and OUT/numba/<name>.py (both or "
            "neither; each is imported before it is written). A failing file (any exception, "
            "sys.exit included) is reported with its path and the error; the others still "
            "generate; the exit status is then 1. Modules whose derivation file under PATHS "
            "no longer exists (or now generates another name) are listed and removed; other "
            "modules in OUT are left alone."
        ),
    )
    d.add_argument(
        "paths",
        nargs="*",
        default=["derivations"],
        metavar="PATHS",
        help="derivation files or folders of them (default: derivations)",
    )
    d.add_argument("--out", default="generated", metavar="DIR", help="output folder (default: generated)")
    d.add_argument(
        "--check",
        action="store_true",
        help="regenerate into a temporary folder and diff against DIR instead of writing; "
        "exit 1 and print the diff when they differ",
    )
    d.add_argument(
        "--jobs",
        type=int,
        default=1,
        metavar="N",
        help="render and verify the derivation files in N worker processes (default: 1); "
        "the output does not depend on N",
    )
    d.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bars (also: VOLTERRA_SYM_PROGRESS=0); by default a bar appears "
        "on stderr for derivations that take more than a second",
    )
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of ``volterra-sym``; returns the exit status."""
    args = build_parser().parse_args(argv)
    if args.command == "derive":
        from .codegen._derive import derive

        if args.no_progress:
            from ._progress import set_progress

            set_progress(False)
        return derive(args.paths, args.out, check=args.check, jobs=args.jobs)
    return 2  # pragma: no cover - argparse rejects unknown commands


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
