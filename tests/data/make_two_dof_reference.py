"""Converged steady responses of the two_dof system (issue 12), both outputs.

Run from the project root::

    PYTHONPATH=src .venv/bin/python tests/data/make_two_dof_reference.py

The system of the ``two_dof`` derivation (unit masses, input on the first)::

    y1'' + (c1+c2) y1' - c2 y2' + (k1+k2) y1 - k2 y2 + b y1**2 + a (y1 - y2)**3 = u
    y2'' + c2 (y2' - y1') + k2 (y2 - y1) + a (y2 - y1)**3 = 0

built here as a :class:`~volterra_sym._system.PolynomialSystem` (independent of the
derivation file), at ``PARAMS``, integrated by :func:`volterra_sym._simulate.simulate_ode`
with ``method="converged"``, ``rtol=1e-12``, ``atol=1e-15`` and ``periodic_tol=1e-11``
(the residual transient is below 1e-11 relative), from rest, in a process sweep. Writes
``tests/data/two_dof_reference.npz``:

* ``Omega`` (``n_O``), ``Q0`` (``n_Q``), one array per parameter;
* ``c[i, j, k, m]``: complex ``c(m)`` of output ``k`` (0: ``y1``, 1: ``y2``), ``m = 0..3``,
  at ``Q0[i]``, ``Omega[j]`` (nan where a point failed);
* ``ok[i, j]``, ``periodicity[i, j]`` (the residual-transient estimate) and ``periods[i, j]``.

The grid spans both linear resonances (undamped at Omega = 0.647 and 1.89). The largest
forcing gives amplitudes near 1 at the first one (``2|c_2(1)|`` = 1.08 at Q0 = 0.2,
Omega = 0.7), where the series may converge slowly or not at all: the references hold
there, use the small-Q0 rows for truncation slopes ``Q0**(N+2)``. About 3 minutes on
two cores.
"""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np
import sympy as sp

from volterra_sym._simulate import simulate_ode
from volterra_sym._sweep import grid, sweep
from volterra_sym._system import PolynomialSystem

OUT = Path(__file__).resolve().parent / "two_dof_reference.npz"
PARAMS = {"k1": 1.0, "k2": 1.5, "c1": 0.1, "c2": 0.05, "a": 0.5, "b": 0.3}
OMEGAS = tuple(np.round(np.linspace(0.3, 2.5, 12), 12))
Q0S = (0.02, 0.05, 0.1, 0.2)
HARMONICS = 3
SETTINGS = {"rtol": 1e-12, "atol": 1e-15, "periodic_tol": 1e-11}


def two_dof() -> PolynomialSystem:
    """The issue's two-degree-of-freedom oscillator with symbolic parameters."""
    t = sp.Symbol("t")
    y1, y2, u = (sp.Function(n)(t) for n in ("y1", "y2", "u"))
    k1, k2, c1, c2, a, b = sp.symbols("k1 k2 c1 c2 a b")
    D = lambda f: f.diff(t)
    return PolynomialSystem(
        [D(D(y1)) + (c1 + c2) * D(y1) - c2 * D(y2) + (k1 + k2) * y1 - k2 * y2 + b * y1**2 + a * (y1 - y2) ** 3 - u,
         D(D(y2)) + c2 * (D(y2) - D(y1)) + k2 * (y2 - y1) + a * (y2 - y1) ** 3],
        [y1, y2], [u])


def _point(system: PolynomialSystem, Q0: float, Omega: float):
    return simulate_ode(system, PARAMS, Omega, Q0, harmonics=HARMONICS, **SETTINGS)


def main() -> None:
    system = two_dof()
    points = grid(Q0=list(Q0S), Omega=list(OMEGAS))
    res = sweep(partial(_point, system), points, unpack=True, max_workers=2, chunksize=1)
    res.raise_failures()
    shape = (len(Q0S), len(OMEGAS))
    c = np.full(shape + (2, HARMONICS + 1), np.nan + 0j)
    ok, periodicity, periods = np.zeros(shape, bool), np.full(shape, np.nan), np.zeros(shape, int)
    for n, r in enumerate(res.results):
        i, j = np.unravel_index(n, shape)
        ok[i, j], periodicity[i, j], periods[i, j] = r.ok, r.periodicity, r.periods
        if r.ok:
            c[i, j] = r.c
        print(f"Q0={Q0S[i]:<5} Omega={OMEGAS[j]:<6.4g} {'ok' if r.ok else 'FAILED ' + r.reason} "
              f"|c1|=({abs(c[i, j, 0, 1]):.6e}, {abs(c[i, j, 1, 1]):.6e}) periods={r.periods}")
    np.savez(OUT, c=c, ok=ok, periodicity=periodicity, periods=periods, Omega=np.array(OMEGAS),
             Q0=np.array(Q0S), **{name: np.array(v) for name, v in PARAMS.items()})
    print(f"wrote {OUT} ({int(ok.sum())} of {ok.size} points ok, {res.elapsed:.0f} s)")


if __name__ == "__main__":
    main()
