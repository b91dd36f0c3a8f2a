"""The quasi-static optimum of the exact-torque joint, and the check of the schedule against it.

At each frequency of a grid, the steady response of the exact-torque joint
(:func:`paper.controller.plant.steady_state`, fixed-step RK4 with exact Fourier sums) is
computed on a tension scan around the scheduled tension (``F_sched (1 + s)``,
``s in [-span, span]``); a parabola through the best three scan points locates the exact
maximiser ``F_exact``, which is then simulated too, together with the scheduled tension
and ``F_sched (1 +- delta)``. The quasi-static optimum reported at a frequency is the
largest *simulated* value there (every number comes from a simulation, none from a fit).
For the power it is bounded by ``(I Q0)^2 / (2 zeta I)`` (:func:`power_bound`): with
linear damping the mean input power equals ``zeta I <thetadot^2>``, and Cauchy-Schwarz
on ``-I Q0 Omega Re c(1)`` gives the bound, reached by a sinusoidal response in phase
with the forcing.

Scores of a closed-loop run (:func:`score`), over its scored window (after the warm-up):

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

from dataclasses import dataclass

import numpy as np

from volterra_sym.errors import VolterraError

from .closed_loop import ScenarioRun
from .plant import TABLE, steady_state
from .schedule import Schedule

__all__ = ["ExactOptimum", "exact_optimum", "power_bound", "amplitude_history", "score"]


def power_bound(params=TABLE) -> float:
    """``(I Q0)^2 / (2 zeta I)`` (W): no steady response of the joint takes more mean power."""
    return (params.I * params.Q0) ** 2 / (2 * params.zeta * params.I)


@dataclass(frozen=True)
class ExactOptimum:
    """Exact-torque steady optimum on a frequency grid, per objective.

    Attributes
    ----------
    f_hz : numpy.ndarray
        Frequencies (Hz).
    delta : float
        Relative tension offset of the ``F +- delta`` check.
    F_exact, value : dict of numpy.ndarray
        ``{"power": ..., "amplitude": ...}``: the best simulated tension (N) and its value
        (W or rad).
    F_sched, at_sched, at_minus, at_plus : dict of numpy.ndarray
        Scheduled tension and the simulated values at ``F_sched``, ``F_sched (1 - delta)``
        and ``F_sched (1 + delta)``.
    """

    f_hz: np.ndarray
    delta: float
    F_exact: dict
    value: dict
    F_sched: dict
    at_sched: dict
    at_minus: dict
    at_plus: dict

    def optimum(self, f_hz, objective: str = "power") -> np.ndarray:
        """Quasi-static optimum at ``f_hz`` (linear interpolation between grid frequencies)."""
        if objective not in self.value:
            raise VolterraError(f"`objective` must be 'power' or 'amplitude'; got {objective!r}")
        return np.interp(f_hz, self.f_hz, self.value[objective])


def _values(ss, objective: str) -> np.ndarray:
    return ss.power if objective == "power" else ss.amplitude


def _vertex(F: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Maximiser of the parabola through the best scan point and its neighbours, per row."""
    i = np.clip(np.argmax(y, axis=1), 1, F.shape[1] - 2)
    rows = np.arange(F.shape[0])
    x0, x1, x2 = F[rows, i - 1], F[rows, i], F[rows, i + 1]
    y0, y1, y2 = y[rows, i - 1], y[rows, i], y[rows, i + 1]
    num = (x1 - x0) ** 2 * (y1 - y2) - (x1 - x2) ** 2 * (y1 - y0)
    den = (x1 - x0) * (y1 - y2) - (x1 - x2) * (y1 - y0)
    with np.errstate(divide="ignore", invalid="ignore"):
        xv = x1 - 0.5 * num / den
    return np.where(np.isfinite(xv) & (xv > x0) & (xv < x2), xv, x1)


def exact_optimum(f_hz, schedule: Schedule, *, span: float = 0.3, n: int = 9, delta: float = 0.05,
                  samples: int = 256) -> ExactOptimum:
    """Exact-torque optimum at ``f_hz`` (Hz) for both objectives; see the module docstring."""
    f = np.asarray(f_hz, dtype=float)
    if f.ndim != 1 or f.size == 0:
        raise VolterraError("`f_hz` must be a non-empty 1-D array of frequencies (Hz)")
    if not (0 < delta < span < 1):
        raise VolterraError(f"`delta` and `span` must satisfy 0 < delta < span < 1; got {delta!r}, {span!r}")
    Om = 2 * np.pi * f[:, None]
    scale = 1 + span * np.linspace(-1, 1, n)
    objectives = ("power", "amplitude")
    F_s = {o: schedule.tension(f, o) for o in objectives}
    scan_F = {o: F_s[o][:, None] * scale[None, :] for o in objectives}
    scan = {o: _values(steady_state(Om, scan_F[o], samples=samples), o) for o in objectives}
    cols = {o: np.stack([_vertex(scan_F[o], scan[o]), F_s[o], F_s[o] * (1 - delta), F_s[o] * (1 + delta)], axis=1)
            for o in objectives}
    check = {o: _values(steady_state(Om, cols[o], samples=samples), o) for o in objectives}
    F_exact, value = {}, {}
    for o in objectives:
        allF = np.concatenate([scan_F[o], cols[o]], axis=1)
        allv = np.concatenate([scan[o], check[o]], axis=1)
        best = np.argmax(allv, axis=1)
        F_exact[o] = allF[np.arange(f.size), best]
        value[o] = allv[np.arange(f.size), best]
    return ExactOptimum(f, delta, F_exact, value, F_s, {o: check[o][:, 1] for o in objectives},
                        {o: check[o][:, 2] for o in objectives}, {o: check[o][:, 3] for o in objectives})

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
