"""Converged simulations of the convergence-indicator battery (issue 11).

Run from the project root (about four minutes on one core)::

    PYTHONPATH=src .venv/bin/python tests/data/make_indicator_battery.py

:data:`BATTERY` lists oscillators and forcing points chosen where a truncated Volterra
series is hard to judge: near the fold that ends the small-amplitude branch, near
super-harmonic resonances (``Omega ~ omega0/3``, ``omega0/2``), a quadratic + cubic
stiffness (the case of issue 11, ``Omega = 1.7``, with ``Q0`` up to 5.7), a softening
Duffing up to escape, and derivative nonlinearities (``c y**2 y'``, ``a y y'**2``).
Each point is simulated with :func:`volterra_sym._simulate.simulate_ode`
(``method="converged"``: DOP853, here ``rtol=1e-11``, ``atol=1e-13``, residual
transient below ``1e-10``, harmonics by Fourier projection over two periods) in two
protocols, and both ``c(1)`` are written to ``tests/data/indicator_battery.npz``:

``c1`` -- a quasi-static sweep up in ``Q0`` (the reference of the tests)
    at each ``Omega`` the smallest ``Q0`` starts from rest, every next one from the
    steady orbit of the previous (``y(0), y'(0)`` from its harmonics ``0..7``). This
    follows the small-amplitude branch, which the Volterra series describes, up to
    its fold, and the only branch beyond.
``c1_rest`` -- from rest at every point
    In a bistable range the transient from rest may end on the coexisting
    large-amplitude branch well before the fold (hardening Duffing far above
    resonance: from ``Q0 ~ 0.6 Q0_fold`` on), where the series still converges to
    the small branch. No indicator computed from the series can see that branch;
    the tests record those points instead of judging the indicator on them.

A point with no periodic response (escape, sub-harmonic) is kept with ``ok = False``
and ``nan``. ``tests/test_indicator.py`` reads the cache and recomputes the series side.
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
SIMULATION = {"rtol": 1e-11, "atol": 1e-13, "periodic_tol": 1e-10, "max_periods": 6000, "harmonics": 7}

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
zeta, k, a, b, c = sp.symbols("zeta k a b c")
D = lambda f, n=1: f.diff(t, n)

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
    ("hardening Duffing, far above resonance", "duffing", {"zeta": 0.05, "k": 1.0, "a": 0.5},
     (2.5,), (3.8, 4.2, 4.5, 4.9, 5.3, 5.7, 6.1, 6.4, 7.2, 7.9)),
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


def orbit_start(result, Omega: float) -> np.ndarray:
    """``(y(0), y'(0))`` of a steady periodic result, from its harmonics."""
    m = np.arange(len(result.c))
    weight = np.where(m == 0, 1.0, 2.0)
    return np.array([np.sum(weight * result.c).real, np.sum(weight * 1j * m * Omega * result.c).real])


def main() -> None:
    from volterra_sym._simulate import simulate_ode

    rows, previous = [], None
    for case, label, name, values, Omega, Q0 in points():
        ode = ode_of(name)
        same_sweep = previous is not None and previous[:2] == (case, Omega) and previous[2].ok
        x0 = orbit_start(previous[2], Omega) if same_sweep else None
        swept = simulate_ode(ode, values, Omega, Q0, x0=x0, **SIMULATION)
        rest = swept if x0 is None else simulate_ode(ode, values, Omega, Q0, **SIMULATION)
        previous = (case, Omega, swept)
        c1, c1_rest = (r.harmonic(1) if r.ok else complex(np.nan, np.nan) for r in (swept, rest))
        rows.append((case, Omega, Q0, c1, swept.ok, swept.reason, c1_rest, rest.ok))
        print(f"{label:40s} Omega={Omega:<6g} Q0={Q0:<5g} {'ok' if swept.ok else swept.reason[:50]} "
              f"amp={swept.amplitude:.6g} from rest {rest.amplitude:.6g}", flush=True)
    case, Omega, Q0, c1, ok, reason, c1_rest, ok_rest = zip(*rows)
    np.savez(OUT, case=np.array(case), Omega=np.array(Omega), Q0=np.array(Q0), c1=np.array(c1),
             ok=np.array(ok), reason=np.array(reason), c1_rest=np.array(c1_rest), ok_rest=np.array(ok_rest),
             simulation=np.array(repr(SIMULATION)))
    print(f"wrote {OUT} ({len(rows)} points)")


if __name__ == "__main__":
    main()
