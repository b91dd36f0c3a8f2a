"""Cached exact-torque simulations of the chain: the points the study and the tests check the series at.

    PYTHONPATH=src:. python -m paper.chain.references      # rewrites paper/data/chain_reference.npz

Each *group* is a fixed list of points ``(F, Omega, Q0)`` (:func:`groups`), simulated by
:func:`paper.chain.exact.simulate_point` (converged steady state, DOP853) and stored in
:data:`CACHE` as ``<group>_F``, ``<group>_Omega``, ``<group>_Q0``, ``<group>_c`` (complex
``c_j(0..3)`` per joint) and ``<group>_ok``. :func:`load` returns a group from the cache when
its points are the ones :func:`groups` defines now (:data:`MATCH_RTOL`), else simulates it (the
study then says so, and ``tests/test_joint_chain.py`` fails until the cache is rebuilt).

The groups:

``line``
    the two-joint line of maxima of the distal joint at :data:`LINE_HZ`, and for each, the
    neighbours ``F_j (1 +- LINE_STEP)`` inside the tension box (is it a maximum of the exact chain?);
``map``
    a few ``(F_1, F_2)`` of the fixed-frequency map (:data:`MAP_HZ`);
``equal``
    a few ``(F, Omega)`` of the equal-tension map;
``scaling``
    one point at ``Q0 (1/8, 1/4, 1/2, 1)`` times the Table's, simulated at ``rtol = 1e-12``: the
    truncation error of the degree-``N`` series must fall like ``Q0**(N + 2)``;
``three``
    the three-joint chain at a few points (the notebook's check);
``inertia``
    the points of ``map`` and ``equal`` with the rods' full inertia (``inertia="full"`` of
    :class:`paper.chain.exact.ExactChain`): what the small-angle inertia of the model costs.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np

from volterra_sym import sweep

from paper import joint
from paper.chain import exact, maxima, series

__all__ = ["CACHE", "BOUNDS", "MAP_HZ", "LINE_HZ", "LINE_STEP", "SCALING_POINT", "SCALING_FACTORS", "Group",
           "distal_objective", "line_points", "groups", "load", "simulate_group", "main"]

CACHE = Path(__file__).resolve().parents[1] / "data" / "chain_reference.npz"
#: A cached point is current when it matches the point asked for to this relative tolerance: the line of
#: maxima's tensions are deterministic to the maximiser's step (1e-7 in log F), not to the last bit, and
#: the group returned holds the cached points (the checks evaluate the series exactly there).
MATCH_RTOL = 1e-5
#: The tension box of the maps and the line of maxima (N): the paper's range.
BOUNDS = (2e-3, 0.3)
#: Frequency of the ``(F_1, F_2)`` map (Hz): the paper's upper cut.
MAP_HZ = 1.5
#: Frequencies of the checks on the line of maxima (Hz).
LINE_HZ = (1.0, 2.0, 3.0)
#: Relative step to the neighbours of a maximum.
LINE_STEP = 0.1
#: ``(F, Omega)`` of the truncation-error scaling and its forcing factors.
SCALING_POINT = ((0.05, 0.02), 2 * np.pi * 2.0)
SCALING_FACTORS = (0.125, 0.25, 0.5, 1.0)
#: Tolerances of the scaling simulations (the default converged method has rtol = 1e-10).
SCALING_TOL = {"rtol": 1e-12, "atol": 1e-14}

_MAP_F = ((0.1, 0.01), (0.2, 0.05), (0.01, 0.1), (0.03, 0.005), (0.003, 0.003))
_EQUAL = ((0.02, 2.5), (0.05, 3.0), (0.1, 1.0), (0.2, 0.7), (0.01, 1.5))
_THREE = (((0.1, 0.05, 0.02), 2.0), ((0.02, 0.02, 0.02), 3.0), ((0.2, 0.1, 0.05), 1.5))


@dataclass(frozen=True)
class Group:
    """Simulated points: ``F`` ``(k, n)``, ``Omega``, ``Q0`` ``(k,)``, ``c`` ``(k, n, 4)``, ``ok`` ``(k,)``."""

    F: np.ndarray
    Omega: np.ndarray
    Q0: np.ndarray
    c: np.ndarray
    ok: np.ndarray
    cached: bool

    @property
    def amplitude(self) -> np.ndarray:
        """``2 |c_j(1)|``, shape ``(k, n)`` (rad)."""
        return 2 * np.abs(self.c[..., 1])


def distal_objective(F1, F2, Omega):
    """The distal joint's amplitude (series of order :data:`paper.chain.series.DEFAULT_ORDER`)."""
    return series.amplitude((F1, F2), Omega, series.DEFAULT_ORDER)[1]


def line_points(freq_hz=LINE_HZ) -> maxima.LineOfMaxima:
    """The line of maxima of the distal joint at ``freq_hz`` (default settings: deterministic)."""
    return maxima.line_of_maxima(distal_objective, 2 * np.pi * np.asarray(freq_hz, float), BOUNDS)


def _neighbours(F: np.ndarray) -> list[tuple[float, ...]]:
    out = []
    for j in range(len(F)):
        for sign in (-1, 1):
            G = F.copy()
            G[j] *= 1 + sign * LINE_STEP
            if BOUNDS[0] <= G[j] <= BOUNDS[1]:
                out.append(tuple(G))
    return out


def groups() -> dict[str, list[tuple[tuple[float, ...], float, float]]]:
    """Every group's points ``(F, Omega, Q0)``, as the study and the tests use them."""
    Q0 = joint.TABLE.Q0
    line = line_points()
    pts_line = []
    for F, Om in zip(line.F, line.Omega):
        pts_line += [(tuple(F), float(Om), Q0)] + [(G, float(Om), Q0) for G in _neighbours(F)]
    F_s, Om_s = SCALING_POINT
    return {
        "line": pts_line,
        "map": [(F, 2 * np.pi * MAP_HZ, Q0) for F in _MAP_F],
        "equal": [((F, F), 2 * np.pi * f, Q0) for F, f in _EQUAL],
        "scaling": [(F_s, Om_s, s * Q0) for s in SCALING_FACTORS],
        "three": [(F, 2 * np.pi * f, Q0) for F, f in _THREE],
        "inertia": [(F, 2 * np.pi * MAP_HZ, Q0) for F in _MAP_F] + [((F, F), 2 * np.pi * f, Q0) for F, f in _EQUAL],
    }


def _arrays(points) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    return (np.array([p[0] for p in points], float), np.array([p[1] for p in points], float),
            np.array([p[2] for p in points], float))


def simulate_group(name: str, points, executor=None) -> Group:
    """Simulate ``points`` now (``executor`` as in :func:`volterra_sym.sweep`)."""
    options = SCALING_TOL if name == "scaling" else {"inertia": "full"} if name == "inertia" else {}
    res = sweep(partial(exact.simulate_point, **options), list(points), executor=executor, progress=False,
                chunksize=1, desc=f"chain {name}")
    res.raise_failures()
    F, Om, Q = _arrays(points)
    return Group(F, Om, Q, np.array([r.c for r in res.results]), np.array([r.ok for r in res.results]), False)


def load(name: str, executor=None) -> Group:
    """Group ``name`` from :data:`CACHE` if its points are current, else simulated now."""
    points = groups()[name]
    F, Om, Q = _arrays(points)
    if CACHE.exists():
        with np.load(CACHE) as data:
            if f"{name}_F" in data and all(
                data[f"{name}_{k}"].shape == v.shape and np.allclose(data[f"{name}_{k}"], v, rtol=MATCH_RTOL, atol=0)
                for k, v in (("F", F), ("Omega", Om), ("Q0", Q))
            ):
                return Group(*(data[f"{name}_{k}"] for k in ("F", "Omega", "Q0", "c", "ok")), True)
    return simulate_group(name, points, executor)


def main(argv=None) -> int:
    """Rebuild :data:`CACHE` (every group simulated, in parallel)."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--serial", action="store_true")
    args = ap.parse_args(argv)
    start, out = time.time(), {}
    for name, points in groups().items():
        g = simulate_group(name, points, "serial" if args.serial else None)
        out.update({f"{name}_F": g.F, f"{name}_Omega": g.Omega, f"{name}_Q0": g.Q0, f"{name}_c": g.c,
                    f"{name}_ok": g.ok})
        print(f"  {name}: {len(points)} points, all ok: {bool(g.ok.all())}", flush=True)
    CACHE.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(CACHE, **out)
    print(f"wrote {CACHE} in {time.time() - start:.1f} s")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
