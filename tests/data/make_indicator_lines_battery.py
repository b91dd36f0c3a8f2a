"""Converged simulations of the every-line indicator battery (issue 24): tones, a system, periodic inputs.

Run from the project root (about ten minutes on one core)::

    PYTHONPATH=src .venv/bin/python tests/data/make_indicator_lines_battery.py

The battery of ``tests/data/make_indicator_battery.py`` judges the line ``c(1)`` of
single-tone oscillators. This one judges **every line** of three other kinds of series,
each simulated with a DOP853 integration to a residual transient below
``PERIODIC_TOL`` and Fourier projection over two periods
(:func:`volterra_sym._simulate.simulate_system`, :func:`volterra_sym._simulate.simulate_ode`):

``TONES`` -- the ``duffing_two_tone`` module's oscillator ``y'' + zeta y' + k y + b y**2 + a y**3``
    forced by ``Q1 sin(Omega1 t) + Q2 sin(Omega2 t)`` with commensurate tones
    ``Omega_k = P[k] * OMEGA0`` (``OMEGA0 = 0.1``): line ``m`` is the harmonic ``P.m`` of
    ``OMEGA0`` (the pairs ``P`` are chosen so that no two lines with ``|m1| + |m2| <= 9``
    share a harmonic). Each group scales the amplitudes ``s * (Q1, Q2)`` by ``SCALES``
    in a quasi-static sweep (every next ``s`` starts from the previous steady orbit),
    which follows the small-amplitude branch the series describes.
``SYSTEM`` -- the ``two_dof`` system (``make_two_dof_reference.py``) at other
    parameters, from rest; harmonics 0..3 of both outputs.
``PERIODIC`` -- the quadratic + cubic oscillator forced by ``sum_r A_r sin(r Omega t + phi_r)``
    (three harmonics, the engine's :func:`~volterra_sym._spectrum.periodic_response`),
    scaled by ``SCALES`` in a quasi-static sweep; harmonics ``0..PERIODIC_HARMONICS``.

Writes ``tests/data/indicator_lines_battery.npz``: per kind the scales, the simulated
coefficients (``tone_c[g, s, h]``: harmonic ``h`` of ``OMEGA0``; ``system_c[g, s, k, m]``:
output ``k``, harmonic ``m``; ``periodic_c[g, s, M]``) and ``*_ok``.
``tests/test_indicator_lines.py`` reads the cache and recomputes the series side.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
OUT = HERE / "indicator_lines_battery.npz"
PERIODIC_TOL = 1e-10
SCALES = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0)

OMEGA0 = 0.1
#: (label, P, {k, zeta, a, b}, (Q1, Q2)) -- amplitudes at s = 1
TONES = (
    ("issue 24: Omega = (0.8, 1.3)", (8, 13), {"k": 1.0, "zeta": 0.3, "a": 0.2, "b": 0.4}, (0.4, 0.35)),
    ("hardening, Omega = (0.7, 1.1)", (7, 11), {"k": 1.0, "zeta": 0.2, "a": 0.5, "b": 0.3}, (0.45, 0.35)),
    ("cubic only, Omega = (0.9, 1.3)", (9, 13), {"k": 1.0, "zeta": 0.3, "a": 1.0, "b": 0.0}, (0.3, 0.6)),
    ("softening, Omega = (0.8, 1.3)", (8, 13), {"k": 1.0, "zeta": 0.25, "a": -0.1, "b": 0.25}, (0.5, 0.25)),
)
#: harmonics of OMEGA0 kept from the tone simulations (line (0, 3) of P = (9, 13) sits at 39)
TONE_HARMONICS = 48

SYSTEM_PARAMS = {"k1": 1.0, "k2": 1.5, "c1": 0.2, "c2": 0.1, "a": 0.5, "b": 0.3}
SYSTEM_OMEGAS = (0.5, 0.9, 1.5, 2.2)
SYSTEM_Q0S = (0.05, 0.1, 0.2, 0.3, 0.45)

#: (label, Omega, {k, zeta, a, b}, amplitudes A_r at s = 1, phases phi_r)
PERIODIC = (
    ("quadratic+cubic, Omega = 0.45", 0.45, {"k": 1.0, "zeta": 0.25, "a": 0.3, "b": 0.3}, (0.5, 0.3, 0.2), (0.0, 0.7, -1.1)),
    ("hardening, Omega = 0.3", 0.3, {"k": 1.0, "zeta": 0.2, "a": 0.6, "b": 0.0}, (0.6, 0.3, 0.4), (0.3, 0.0, 1.4)),
)
PERIODIC_HARMONICS = 12


def quadratic_cubic_rhs(t: float, x, k: float, zeta: float, a: float, b: float, forcing) -> tuple[float, float]:
    """``y'' + zeta y' + k y + b y**2 + a y**3 = forcing(t)`` as a first-order system."""
    y, v = x
    return v, forcing(t) - zeta * v - k * y - b * y * y - a * y * y * y


class Tones:
    """``Q1 sin(P1 OMEGA0 t) + Q2 sin(P2 OMEGA0 t)`` (picklable)."""

    def __init__(self, P, Q) -> None:
        self.w, self.Q = tuple(p * OMEGA0 for p in P), Q

    def __call__(self, t: float) -> float:
        return self.Q[0] * math.sin(self.w[0] * t) + self.Q[1] * math.sin(self.w[1] * t)


class Harmonics:
    """``sum_r A_r sin(r Omega t + phi_r)`` (picklable)."""

    def __init__(self, Omega: float, A, phases) -> None:
        self.Omega, self.A, self.phases = Omega, A, phases

    def __call__(self, t: float) -> float:
        return sum(a * math.sin(r * self.Omega * t + p) for r, (a, p) in enumerate(zip(self.A, self.phases), start=1))


def orbit_start(c: np.ndarray, Omega: float) -> np.ndarray:
    """``(y(0), y'(0))`` of a steady orbit from its harmonics ``c_h`` of ``Omega``."""
    h = np.arange(len(c))
    weight = np.where(h == 0, 1.0, 2.0)
    return np.array([np.sum(weight * c).real, np.sum(weight * 1j * h * Omega * c).real])


def lines_collide(P, own: int = 3, reach: int = 11) -> list:
    """Lines ``|m1| + |m2| <= reach`` at the harmonic ``|P.m|`` of a line ``|m1| + |m2| <= own`` (one of each ``+-m``)."""
    canonical = [(m1, m2) for m1 in range(reach + 1) for m2 in range(-reach, reach + 1)
                 if m1 + abs(m2) <= reach and not (m1 == 0 and m2 < 0)]
    at = lambda m: abs(P[0] * m[0] + P[1] * m[1])  # noqa: E731
    return [(m, l) for m in canonical if sum(map(abs, m)) <= own for l in canonical if l != m and at(l) == at(m)]


def _sweep_up(rhs_args, forcing_of, Omega, harmonics, decay_rate, samples):
    from volterra_sym._simulate import simulate_system

    rows, ok, x0 = [], [], None
    for s in SCALES:
        res = simulate_system(quadratic_cubic_rhs, 2, Omega, decay_rate=decay_rate, args=rhs_args + (forcing_of(s),),
                              harmonics=harmonics, samples_per_period=samples, fourier_periods=2, x0=x0,
                              rtol=1e-11, atol=1e-13, periodic_tol=PERIODIC_TOL, max_periods=400)
        ok.append(res.ok)
        rows.append(np.asarray(res.c) if res.ok else np.full(harmonics + 1, np.nan + 0j))
        x0 = orbit_start(rows[-1], Omega) if res.ok else None
        print(f"  s={s:<4} {'ok' if res.ok else res.reason[:60]} periods={res.periods}", flush=True)
    return rows, ok


def simulate_tones():
    c, ok = [], []
    for label, P, p, Q in TONES:
        assert not lines_collide(P), (label, lines_collide(P))
        print(label, flush=True)
        rows, good = _sweep_up((p["k"], p["zeta"], p["a"], p["b"]), lambda s: Tones(P, (s * Q[0], s * Q[1])),
                               OMEGA0, TONE_HARMONICS, p["zeta"] / 2, 256)
        c.append(rows), ok.append(good)
    return np.array(c), np.array(ok)


def simulate_periodic():
    c, ok = [], []
    for label, Omega, p, A, phases in PERIODIC:
        print(label, flush=True)
        rows, good = _sweep_up((p["k"], p["zeta"], p["a"], p["b"]),
                               lambda s: Harmonics(Omega, tuple(s * a for a in A), phases),
                               Omega, PERIODIC_HARMONICS, p["zeta"] / 2, 128)
        c.append(rows), ok.append(good)
    return np.array(c), np.array(ok)


def simulate_two_dof():
    from make_two_dof_reference import two_dof

    from volterra_sym._simulate import simulate_ode

    system = two_dof()
    c = np.full((len(SYSTEM_OMEGAS), len(SYSTEM_Q0S), 2, 4), np.nan + 0j)
    ok = np.zeros(c.shape[:2], bool)
    for j, Omega in enumerate(SYSTEM_OMEGAS):
        for i, Q0 in enumerate(SYSTEM_Q0S):
            r = simulate_ode(system, SYSTEM_PARAMS, Omega, Q0, harmonics=3, rtol=1e-11, atol=1e-14,
                             periodic_tol=PERIODIC_TOL)
            ok[j, i] = r.ok
            if r.ok:
                c[j, i] = r.c
            print(f"two_dof Omega={Omega} Q0={Q0} {'ok' if r.ok else r.reason[:60]}", flush=True)
    return c, ok


def main() -> None:
    import sys

    sys.path.insert(0, str(HERE))
    t0 = time.perf_counter()
    tone_c, tone_ok = simulate_tones()
    periodic_c, periodic_ok = simulate_periodic()
    system_c, system_ok = simulate_two_dof()
    np.savez(OUT, scales=np.array(SCALES), tone_c=tone_c, tone_ok=tone_ok, periodic_c=periodic_c,
             periodic_ok=periodic_ok, system_c=system_c, system_ok=system_ok,
             system_omegas=np.array(SYSTEM_OMEGAS), system_q0s=np.array(SYSTEM_Q0S))
    n = tone_ok.size + periodic_ok.size + system_ok.size
    print(f"wrote {OUT} ({n} points, {time.perf_counter() - t0:.0f} s)")


if __name__ == "__main__":
    main()
