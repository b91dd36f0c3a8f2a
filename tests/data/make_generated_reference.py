"""Snapshot of every generated function on a fixed random grid (the refactoring oracle).

Run from the project root::

    .venv/bin/python tests/data/make_generated_reference.py

It evaluates every public function of every module in ``generated/`` (numpy) and
``generated/numba/`` (numba, when installed) on a seeded grid of physical
arguments and writes ``tests/data/generated_reference.npz``.
``tests/test_generated_reference.py`` re-evaluates the current modules and compares.
The snapshot was taken before the issue-10 redesign of codegen (commit 04f9f06).
"""

from __future__ import annotations

import importlib
import inspect
import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "generated_reference.npz"
POINTS = 24
KERNEL_ORDERS = 9

#: physical ranges of the public arguments (uniform), by name; others keep their defaults
RANGES = {
    "Omega": (0.3, 2.5),
    "k": (0.6, 1.6),
    "zeta": (0.1, 0.4),
    "a": (-0.05, 0.3),
    "b": (-0.2, 0.2),
    "c": (0.0, 0.3),
    "Q0": (0.02, 0.25),
    "F": (0.1, 1.5),
}
#: the compliant joint's frequency is in rad/s over the paper's 0.3..3 Hz
JOINT_RANGES = {"Omega": (2 * np.pi * 0.5, 2 * np.pi * 3.0), "F": (0.1, 1.5)}

#: functions whose numbers the issue-11 indicator redesign changes on purpose
EXEMPT = ("convergence",)


def arguments(mod, rng) -> dict[str, np.ndarray]:
    ranges = {**RANGES, **(JOINT_RANGES if "F" in mod.ARGUMENTS else {})}
    out = {}
    for name in mod.ARGUMENTS:
        if name in ranges:
            lo, hi = ranges[name]
            out[name] = rng.uniform(lo, hi, POINTS)
    return out


def kernel_points(n: int, rng) -> list[np.ndarray]:
    return [1j * rng.uniform(-2.5, 2.5, POINTS) + rng.uniform(-0.2, 0.0, POINTS) for _ in range(n)]


def evaluate(mod, seed: int = 1234) -> dict[str, np.ndarray]:
    """Every function of ``mod`` on the grid: ``{"<function>|<options>": values}``."""
    rng = np.random.default_rng(seed)
    args = arguments(mod, rng)
    kargs = {n: v for n, v in args.items() if n in mod.KERNEL_ARGUMENTS}
    out: dict[str, np.ndarray] = {}
    for n in range(1, min(mod.MAX_ORDER, KERNEL_ORDERS) + 1):
        s = kernel_points(n, rng)
        out[f"H{n}"] = np.asarray(getattr(mod, f"H{n}")(*s, **kargs))
    for m in (m for m in mod.HARMONICS if m in mod.NONZERO_ORDERS):
        for order in range(1, mod.MAX_ORDER + 1):
            out[f"harmonic|m={m}|order={order}"] = np.asarray(mod.harmonic(**args, m=m, order=order))
        out[f"harmonic_orders|m={m}"] = np.asarray(mod.harmonic_orders(**args, m=m))
        if m >= 1 and "m" in inspect.signature(mod.amplitude).parameters:
            out[f"amplitude|m={m}"] = np.asarray(mod.amplitude(**args, m=m))
    if "m" not in inspect.signature(mod.amplitude).parameters:
        for order in (3, 7, 11):
            out[f"amplitude|order={order}"] = np.asarray(mod.amplitude(**args, order=order))
    out["convergence"] = np.asarray(mod.convergence(**args))
    if hasattr(mod, "amplitude_hb"):
        out["amplitude_hb"] = np.asarray(mod.amplitude_hb(**args))
        out["amplitude_hb_roots"] = np.asarray(mod.amplitude_hb_roots(**args))
    return out


def modules(root: Path) -> list[tuple[str, str]]:
    """``(key, import path)`` of every generated module, numpy then numba."""
    found = [("numpy/" + p.stem, f"volterra_sym.generated.{p.stem}") for p in sorted((root / "generated").glob("*.py"))
             if not p.name.startswith("_")]
    try:
        import numba  # noqa: F401
    except ImportError:
        return found
    found += [("numba/" + p.stem, f"volterra_sym.generated.numba.{p.stem}")
              for p in sorted((root / "generated" / "numba").glob("*.py")) if not p.name.startswith("_")]
    return found


def main() -> int:
    root = HERE.parents[1]
    data = {}
    for key, path in modules(root):
        mod = importlib.import_module(path)
        for name, val in evaluate(mod).items():
            data[f"{key}|{name}"] = val
        print(f"{key}: {sum(k.startswith(key + '|') for k in data)} arrays", file=sys.stderr)
    np.savez_compressed(OUT, **data)
    print(f"wrote {OUT} ({OUT.stat().st_size} bytes)", file=sys.stderr)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
