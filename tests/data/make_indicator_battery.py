"""Converged simulations of the convergence-indicator battery (issue 11).

Run from the project root (about a minute on one core)::

    PYTHONPATH=src .venv/bin/python tests/data/make_indicator_battery.py

:data:`BATTERY` lists oscillators and forcing points chosen where a truncated Volterra
series is hard to judge: near the fold that ends the small-amplitude branch, near
super-harmonic resonances (``Omega ~ omega0/3``, ``omega0/2``), a quadratic + cubic
stiffness (the case of issue 11, ``Omega = 1.7``, with ``Q0`` up to 5.7), a softening
Duffing up to escape, and derivative nonlinearities (``c y**2 y'``, ``a y y'**2``).
Each point is simulated from rest with :func:`volterra_sym._simulate.simulate_ode`
(``method="converged"``: DOP853, here ``rtol=1e-11``, ``atol=1e-13``, residual
transient below ``1e-10``, first harmonic by Fourier projection over two periods) and
its ``c(1)`` written to ``tests/data/indicator_battery.npz``; a point with no periodic
response (escape, sub-harmonic) is kept with ``ok = False`` and ``c1 = nan``.
``tests/test_indicator.py`` reads the cache and recomputes the series side (fast).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import sympy as sp

from volterra_sym import PolynomialODE

HERE = Path(__file__).resolve().parent
OUT = HERE / "indicator_battery.npz"
#: Highest order of the series side; the tests judge truncations at ORDERS.
MAX_ORDER = 11
ORDERS = (7, 9, 11)
#: solve_ivp settings of the reference (tighter than the converged defaults).
SIMULATION = {"rtol": 1e-11, "atol": 1e-13, "periodic_tol": 1e-10, "max_periods": 6000, "harmonics": 1}

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
zeta, k, a, b, c = sp.symbols("zeta k a b c")
D = lambda f, n=1: f.diff(t, n)  # noqa: E731

#: name -> the ODE (every term on the left, ``= u``)
EQUATIONS = {
    "quadratic_cubic": D(y, 2) + zeta * D(y) + k * y + b * y**2 + a * y**3 - u,
    "duffing": D(y, 2) + zeta * D(y) + k * y + a * y**3 - u,
    "helmholtz": D(y, 2) + zeta * D(y) + k * y + b * y**2 - u,
    "nonlinear_damping": D(y, 2) + zeta * D(y) + k * y + c * y**2 * D(y) - u,
    "mixed_derivative": D(y, 2) + zeta * D(y) + k * y + c * y**2 * D(y) + a * y * D(y) ** 2 - u,
}

#: (label, equation, parameter values, Omega values, Q0 values): every Omega x Q0 is a point
BATTERY = (
    ("quadratic+cubic, issue 11", "quadratic_cubic", {"zeta": 0.2, "k": 1.0, "b": 0.3, "a": 0.2},
     (1.7,), (0.5, 1.0, 1.5, 2.0, 2.5, 2.8, 3.2, 4.0, 5.7)),
    ("quadratic+cubic, below resonance", "quadratic_cubic", {"zeta": 0.2, "k": 1.0, "b": 0.3, "a": 0.2},
     (0.8,), (0.2, 0.4, 0.6, 0.8, 1.0, 1.3)),
    ("hardening Duffing, fold", "duffing", {"zeta": 0.1, "k": 1.0, "a": 0.5},
     (1.4,), (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0)),
    ("hardening Duffing, resonance", "duffing", {"zeta": 0.2, "k": 1.0, "a": 1.0},
     (1.0, 1.2), (0.05, 0.1, 0.2, 0.3, 0.4)),
    ("softening Duffing", "duffing", {"zeta": 0.2, "k": 1.0, "a": -0.1},
     (0.8, 1.0), (0.1, 0.2, 0.3, 0.4, 0.5, 0.6)),
    ("Duffing, super-harmonic 1/3", "duffing", {"zeta": 0.05, "k": 1.0, "a": 1.0},
     (0.333, 0.35), (0.1, 0.3, 0.5, 0.7, 0.9, 1.2)),
    ("Helmholtz, super-harmonic 1/2", "helmholtz", {"zeta": 0.1, "k": 1.0, "b": 0.5},
     (0.5,), (0.05, 0.1, 0.15, 0.2, 0.25, 0.3)),
    ("nonlinear damping c y^2 y'", "nonlinear_damping", {"zeta": 0.1, "k": 1.0, "c": 0.5},
     (1.0, 1.3), (0.05, 0.1, 0.2, 0.3, 0.5, 0.8)),
    ("mixed derivative c y^2 y' + a y y'^2", "mixed_derivative", {"zeta": 0.2, "k": 1.0, "c": 0.2, "a": 0.3},
     (0.9, 1.5), (0.1, 0.2, 0.4, 0.6, 0.8, 1.0)),
)


def ode_of(name: str) -> PolynomialODE:
    """The battery oscillator ``name`` (a key of :data:`EQUATIONS`)."""
    return PolynomialODE(EQUATIONS[name], y, u)


def points():
    """Every battery point as ``(case, label, equation, values, Omega, Q0)``."""
    case = 0
    for label, name, values, omegas, amplitudes in BATTERY:
        for Omega in omegas:
            for Q0 in amplitudes:
                yield case, label, name, values, Omega, Q0
        case += 1


def main() -> None:
    from volterra_sym._simulate import simulate_ode

    rows = []
    for case, label, name, values, Omega, Q0 in points():
        r = simulate_ode(ode_of(name), values, Omega, Q0, **SIMULATION)
        rows.append((case, Omega, Q0, r.harmonic(1) if r.ok else complex(np.nan, np.nan), r.ok, r.reason))
        print(f"{label:40s} Omega={Omega:<6g} Q0={Q0:<5g} {'ok' if r.ok else r.reason[:60]} "
              f"amp={r.amplitude:.6g} periods={r.periods}", flush=True)
    case, Omega, Q0, c1, ok, reason = zip(*rows)
    np.savez(OUT, case=np.array(case), Omega=np.array(Omega), Q0=np.array(Q0), c1=np.array(c1),
             ok=np.array(ok), reason=np.array(reason), simulation=np.array(repr(SIMULATION)))
    print(f"wrote {OUT} ({len(rows)} points)")


if __name__ == "__main__":
    main()
