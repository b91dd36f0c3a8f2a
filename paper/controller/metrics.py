"""Scores of a closed-loop run relative to the quasi-static optimum of the exact-torque joint.

Over the scored window (after the warm-up) of a :class:`~paper.controller.closed_loop.ScenarioRun`:

``power_ratio``
    the energy the forcing transferred, ``W(t_end) - W(t_0)`` (accumulated at every step
    of the simulation), over ``int P*(f(t)) dt``, with ``P*`` the exact quasi-static
    optimum (:class:`~paper.controller.optimum.ExactOptimum`) at the instantaneous frequency;
``amplitude_ratio``
    the mean over the window of ``A(t) / A*(f(t))``, with ``A(t) = 2 |D(t) - D(t - T)| / T``
    the first-harmonic amplitude demodulated over the last local period ``T = 1/f(t)``
    (``D`` the running ``int theta e^{-j varphi} dt`` of the run).
"""

from __future__ import annotations

import numpy as np

from .closed_loop import ScenarioRun
from .optimum import ExactOptimum

__all__ = ["amplitude_history", "score"]


def amplitude_history(run: ScenarioRun) -> np.ndarray:
    """``A(t)`` (rad) per run, shape ``(runs, samples)``; nan during the first period."""
    T = 1.0 / run.f
    back = run.t - T
    out = np.full(run.theta.shape, np.nan)
    ok = back >= 0
    for i, D in enumerate(run.demod):
        earlier = np.interp(back[ok], run.t, D.real) + 1j * np.interp(back[ok], run.t, D.imag)
        out[i, ok] = 2 * np.abs(D[ok] - earlier) / T[ok]
    return out


def score(run: ScenarioRun, optimum: ExactOptimum) -> dict[str, dict[str, float]]:
    """``{controller: {"power_ratio", "amplitude_ratio", "mean_power", "mean_amplitude"}}``."""
    m = run.t >= run.scenario.warmup
    t, f = run.t[m], run.f[m]
    duration = t[-1] - t[0]
    p_star = np.trapezoid(optimum.optimum(f, "power"), t)
    a_star = optimum.optimum(f, "amplitude")
    amp = amplitude_history(run)[:, m]
    out = {}
    for i, name in enumerate(run.names):
        energy = run.work[i, m][-1] - run.work[i, m][0]
        out[name] = {
            "power_ratio": float(energy / p_star),
            "amplitude_ratio": float(np.mean(amp[i] / a_star)),
            "mean_power": float(energy / duration),
            "mean_amplitude": float(np.mean(amp[i])),
        }
    return out
