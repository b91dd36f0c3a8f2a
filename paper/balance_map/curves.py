"""The joint's Duffing model by multi-harmonic balance: one response curve per tension, on maps.

For each tension ``F`` the curve over ``Omega`` comes from
:func:`volterra_sym.frequency_response` (pseudo-arclength continuation through the folds,
Hill stability) of :data:`paper.duffing_model.DUFFING` with ``k(F), a(F)`` of
:func:`paper.joint.duffing_coefficients`. :func:`trace_tension` is the module-level worker a
sweep ships to other processes: it returns plain arrays (:class:`TensionCurve`), including
the Newton-polished solutions at a few probe frequencies with their change from ``H`` to
``H + 2`` harmonics (the convergence test of the validity map). :func:`branch_map` puts the
curves on a frequency grid: the largest and smallest stable amplitude, the number of stable
solutions (two where the model is bistable), the unstable amplitude between them.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import CubicSpline

from volterra_sym import frequency_response, harmonic_balance
from volterra_sym.errors import SimulationError

from paper import duffing_model, joint

__all__ = ["H_MAP", "MAP_STEP", "MAX_SOLUTIONS", "TensionCurve", "trace_tension", "coefficient_change", "branch_map"]

#: Highest harmonic of the maps; the convergence test compares with ``H_MAP + 2``.
H_MAP = 21
#: Largest continuation step of the map curves (in ``(c, Omega)``): the maps interpolate along the curve by
#: cubic splines (the study measures the error at the probes); solutions at probes are Newton-polished.
MAP_STEP = 0.25
#: At most this many coexisting solutions are kept at a probe (three for a Duffing oscillator).
MAX_SOLUTIONS = 3


@dataclass(frozen=True)
class TensionCurve:
    """One tension's response curve (plain arrays: it pickles) and its probe solutions.

    ``Omega, amplitude, stable`` follow the curve in arclength order; ``folds`` is
    ``(n_folds, 2)``: ``Omega`` and amplitude. The probe arrays are ``(n_probe, MAX_SOLUTIONS)``,
    solutions sorted by amplitude, ``nan`` (``stable``: -1) where fewer exist: ``c`` holds
    ``c(1)`` and ``c(3)`` (``(..., 2)``), ``dH`` the largest change of any ``c(m)`` from
    ``H_MAP`` to ``H_MAP + 2`` harmonics (``inf`` if Newton failed at ``H_MAP + 2``) and
    ``state`` the initial state ``(y(0), y'(0))`` that starts a simulation on the solution.
    """

    F: float
    Q0: float
    Omega: np.ndarray
    amplitude: np.ndarray
    stable: np.ndarray
    folds: np.ndarray
    status: str
    probe_Omega: np.ndarray
    probe_amplitude: np.ndarray
    probe_stable: np.ndarray
    probe_c: np.ndarray
    probe_dH: np.ndarray
    probe_state: np.ndarray


def _values(F: float, params: joint.JointParameters) -> dict[str, float]:
    k, a = joint.duffing_coefficients(float(F), params)
    return {"zeta": float(params.zeta), "k": float(k), "a": float(a)}


def coefficient_change(values: dict, point, H: int) -> float:
    """``max_m |c_{H+2}(m) - c_H(m)|`` over ``m = 0..H + 2`` (``c_H(m) = 0`` for ``m > H``), Newton at ``H + 2``."""
    try:
        wider = harmonic_balance(duffing_model.DUFFING, values, point.Omega, point.Q0, H=H + 2,
                                 start=point.coefficients)
    except SimulationError:
        return float("inf")
    c = wider.coefficients
    return float(max(np.max(np.abs(c[:H + 1] - point.coefficients)), np.max(np.abs(c[H + 1:]))))


def initial_state(point) -> tuple[float, float]:
    """``(y(0), y'(0))`` of ``y = sum_m c(m) e^(j m Omega t)``: a simulation started there is on ``point``."""
    c = np.asarray(point.coefficients)
    m = np.arange(len(c))
    return float(c[0].real + 2 * np.sum(c[1:].real)), float(2 * np.sum((1j * m[1:] * point.Omega * c[1:]).real))


def trace_tension(F: float, probe_hz: tuple[float, ...] = (), *, params: joint.JointParameters,
                  f_range_hz: tuple[float, float], H: int = H_MAP) -> TensionCurve:
    """The response curve at tension ``F`` over ``f_range_hz``, and its solutions at ``probe_hz``."""
    values = _values(F, params)
    curve = frequency_response(duffing_model.DUFFING, values, tuple(2 * np.pi * np.asarray(f_range_hz)), params.Q0,
                               H=H, max_step=MAP_STEP)
    n = len(probe_hz)
    shape = (n, MAX_SOLUTIONS)
    amp, dH = np.full(shape, np.nan), np.full(shape, np.nan)
    stable = np.full(shape, -1, dtype=int)
    c, state = np.full(shape + (2,), np.nan + 0j), np.full(shape + (2,), np.nan)
    W = 2 * np.pi * np.asarray(probe_hz, dtype=float)
    for i, w in enumerate(W):
        for j, s in enumerate(curve.solutions_at(float(w))[:MAX_SOLUTIONS]):
            amp[i, j], stable[i, j] = s.amplitude, int(s.stable)
            c[i, j] = s.coefficients[1], s.coefficients[3]
            dH[i, j] = coefficient_change(values, s, H)
            state[i, j] = initial_state(s)
    folds = np.array([(f.value, f.amplitude) for f in curve.folds]).reshape(-1, 2)
    return TensionCurve(float(F), float(params.Q0), curve.values, curve.amplitude, curve.stable, folds,
                        curve.status, W, amp, stable, c, dH, state)


def _segments(curve: TensionCurve, W: np.ndarray):
    """Each segment's amplitude at each ``W`` it spans, by a cubic spline in chord length along the curve.

    Returns ``(inside, amplitude, stable)``, shape ``(n_segments, len(W))``. The spline's
    ``Omega(t) = W`` is solved by Newton from the linear interpolant, kept inside the segment.
    """
    lam, A, st = curve.Omega, curve.amplitude, curve.stable
    keep = np.r_[True, np.hypot(np.diff(lam), np.diff(A)) > 0]  # a refined fold may repeat a point
    lam, A, st = lam[keep], A[keep], st[keep]
    t = np.r_[0.0, np.cumsum(np.hypot(np.diff(lam) / np.ptp(lam), np.diff(A) / max(np.ptp(A), 1e-300)))]
    Om_t, A_t = CubicSpline(t, lam), CubicSpline(t, A)
    lo, hi = np.minimum(lam[:-1], lam[1:]), np.maximum(lam[:-1], lam[1:])
    inside = (W >= lo[:, None]) & ((W < hi[:, None]) | ((W == hi[:, None]) & (hi[:, None] == lam.max())))
    inside &= (hi > lo)[:, None]
    seg, col = np.nonzero(inside)
    tau = t[seg] + (W[col] - lam[seg]) / (lam[seg + 1] - lam[seg]) * (t[seg + 1] - t[seg])
    for _ in range(6):
        with np.errstate(divide="ignore", invalid="ignore"):
            step = (Om_t(tau) - W[col]) / Om_t(tau, 1)
        tau = np.clip(tau - np.where(np.isfinite(step), step, 0.0), t[seg], t[seg + 1])
    amp = np.full(inside.shape, np.nan)
    amp[seg, col] = A_t(tau)
    w = (tau - t[seg]) / (t[seg + 1] - t[seg])
    stable = np.zeros(inside.shape, dtype=bool)
    stable[seg, col] = np.where(w < 0.5, st[seg], st[seg + 1])
    return inside, amp, stable


def branch_map(curve: TensionCurve, Omega: np.ndarray) -> dict[str, np.ndarray]:
    """The curve's solutions at each ``Omega`` (cubic-spline interpolation along the curve's segments).

    Returns ``max_stable``, ``min_stable``, ``unstable`` (largest unstable amplitude; nan if
    none), ``n_stable`` and ``n_solutions``, each shaped like ``Omega``.
    """
    inside, a, s = _segments(curve, np.asarray(Omega, dtype=float))
    u = inside & ~s
    with warnings.catch_warnings():  # all-nan columns: no stable (or unstable) solution at that Omega
        warnings.simplefilter("ignore", RuntimeWarning)
        out = {"max_stable": np.nanmax(np.where(s, a, np.nan), axis=0),
               "min_stable": np.nanmin(np.where(s, a, np.nan), axis=0),
               "unstable": np.nanmax(np.where(u, a, np.nan), axis=0)}
    out["n_stable"] = s.sum(axis=0)
    out["n_solutions"] = inside.sum(axis=0)
    return out
