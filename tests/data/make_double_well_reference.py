"""Steady responses of the double-well Duffing oscillator started in its right well.

Run from the project root::

    PYTHONPATH=src .venv/bin/python tests/data/make_double_well_reference.py

Integrates the *original* equation ``y'' + zeta y' + k y + a y**3 = Q0 sin(Omega t)``
(not the shifted model: an independent check of ``about`` and the ``double_well``
module) with :func:`volterra_sym._simulate.simulate_ode`, ``method="converged"``
(DOP853, rtol 1e-10, atol 1e-12, residual transient below 1e-10), started at rest in
the right well, ``y(0) = +sqrt(-k/a)``, ``y'(0) = 0``. ``L(s) = s**2 + zeta s + k`` of
the original equation is unstable (the hump at y = 0), so the transient decay rate is
that of the well, ``zeta/2``, passed explicitly. Writes
``tests/data/double_well_reference.npz`` with the parameters, the forcing grid
(``OMEGAS`` x ``Q0S``) and ``c[i, j, m]`` = ``c(m)``, ``m = 0..3``, of ``y``
(``c(0)`` includes the equilibrium), read by ``tests/test_equilibria.py``.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym._simulate import simulate_ode

OUT = Path(__file__).resolve().parent / "double_well_reference.npz"
#: k < 0 < a: wells at +-1, hump at 0; the well's linear resonance is sqrt(-2 k) = 1.414.
PARAMS = {"k": -1.0, "zeta": 0.2, "a": 1.0}
#: below, near and above the well's resonance
OMEGAS = (0.5, 1.3, 2.5)
#: small forcing, doubling: the truncation error of order N falls like Q0**(N + 2) (N + 1 odd/even)
Q0S = (0.005, 0.01, 0.02, 0.04)
HARMONICS = 3


def original_ode() -> PolynomialODE:
    """``y'' + zeta y' + k y + a y**3 = u`` with symbolic parameters."""
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    k, zeta, a = sp.symbols("k zeta a")
    return PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)


def main() -> None:
    ode = original_ode()
    y0 = math.sqrt(-PARAMS["k"] / PARAMS["a"])
    c = np.full((len(OMEGAS), len(Q0S), HARMONICS + 1), np.nan + 0j)
    for i, Omega in enumerate(OMEGAS):
        for j, q in enumerate(Q0S):
            res = simulate_ode(ode, PARAMS, Omega, q, harmonics=HARMONICS,
                               decay_rate=PARAMS["zeta"] / 2, x0=(y0, 0.0))
            if not res.ok:
                raise RuntimeError(f"simulation failed at Omega={Omega}, Q0={q}: {res.reason}")
            c[i, j] = res.c
            print(f"Omega={Omega:<4} Q0={q:<6} c0={res.c[0].real:.12f} |c1|={abs(res.c[1]):.6e} "
                  f"periods={res.periods}")
    np.savez(OUT, c=c, Omega=np.array(OMEGAS), Q0=np.array(Q0S),
             **{name: np.array(v) for name, v in PARAMS.items()})
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
