"""Closed-loop runs: the exact-torque joint under a slowly varying forcing frequency.

A :class:`Scenario` is a forcing-frequency history ``f(t) = Omega(t) / 2 pi`` inside a
band of the paper's range: a warm-up at constant frequency (not scored), then either a
linear chirp from the bottom to the top of the band at ``rate`` Hz/s, or a smooth random
walk (a monotone cubic, PCHIP, through knots drawn uniformly in the band, spaced so that
the mean ``|df/dt|`` between knots is ``rate``; PCHIP never leaves the band). The forcing
is ``Gamma = I Q0 sin(varphi)``, ``varphi = int Omega dt``.

:func:`run_scenario` simulates, in one vectorised batch on the same forcing
(:mod:`paper.controller.plant`, fixed-step RK4), one joint per controller:

``true``
    schedule(power) at the true ``Omega(t)``;
``afo``, ``zero-crossing``
    schedule(power) at the estimate of :class:`~paper.controller.estimators.AdaptiveFrequencyOscillator`
    / :class:`~paper.controller.estimators.ZeroCrossing`, both stepped on the same
    forcing samples in the same loop;
``esc``
    :class:`ExtremumSeeking`, which knows nothing of the model;
``fixed <F>``
    constant tensions (the best of them is the "best fixed F in hindsight").

Every run starts at rest with the tension ``F0`` and the same actuator. The result holds
decimated histories, scored by :func:`paper.controller.optimum.score`.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass, field

import numpy as np
from scipy.interpolate import PchipInterpolator

from volterra_sym.errors import VolterraError

from .estimators import AdaptiveFrequencyOscillator, ZeroCrossing
from .plant import TABLE, Actuator, rk4_step

__all__ = ["Scenario", "ExtremumSeeking", "ESC_GAINS", "ScenarioRun", "run_scenario", "CONTROLLERS"]

#: The model-based controllers, in batch order (fixed tensions follow).
CONTROLLERS = ("true", "afo", "zero-crossing", "esc")
#: Extremum-seeking settings: dither amplitude in log F, dither frequency (Hz), gain (1/s),
#: power low-pass (two cascaded stages, s), washout (s), demodulation phase (rad). The gain
#: and dither frequency were picked by a scan on this study's scenarios (k in {0.5, 1.5, 3, 6},
#: f_dither in {0.1, 0.2, 0.4} Hz): k = 6 is unstable, so k = 3 is within a factor 2 of it.
ESC_GAINS = {"a": 0.15, "f_dither": 0.2, "k": 3.0, "tau_power": 0.25, "tau_washout": 1.6, "phase": math.pi / 4}


@dataclass(frozen=True)
class Scenario:
    """A forcing-frequency history.

    Attributes
    ----------
    kind : {"chirp", "walk"}
        Linear chirp up the band, or smooth random walk.
    rate : float
        Sweep rate (Hz/s): the chirp's slope, or the walk's mean ``|df/dt|`` per segment.
    band : (float, float)
        Frequency band (Hz).
    warmup : float
        Seconds at the initial frequency before scoring starts.
    seed : int
        Random-walk knots (ignored by the chirp).
    segments : int
        Random-walk segments.
    dt : float
        Step of the plant and the controllers' clock (s).
    """

    kind: str
    rate: float
    band: tuple[float, float] = (1.2, 2.8)
    warmup: float = 30.0
    seed: int = 0
    segments: int = 4
    dt: float = 4e-3

    def __post_init__(self) -> None:
        if self.kind not in ("chirp", "walk"):
            raise VolterraError(f"`kind` must be 'chirp' or 'walk'; got {self.kind!r}")
        if not (math.isfinite(self.rate) and self.rate > 0):
            raise VolterraError(f"`rate` must be a positive sweep rate (Hz/s); got {self.rate!r}")
        lo, hi = self.band
        if not (0 < lo < hi):
            raise VolterraError(f"`band` must be (lo, hi) with 0 < lo < hi (Hz); got {self.band!r}")
        if not (self.warmup >= 0 and self.dt > 0):
            raise VolterraError(f"`warmup` must be >= 0 and `dt` > 0; got {self.warmup!r}, {self.dt!r}")

    @property
    def duration(self) -> float:
        """Total simulated time (s), warm-up included."""
        lo, hi = self.band
        if self.kind == "chirp":
            return self.warmup + (hi - lo) / self.rate
        return self.warmup + self.segments * self._spacing()

    def _spacing(self) -> float:
        knots = self._knots()
        return float(np.mean(np.abs(np.diff(knots)))) / self.rate

    def _knots(self) -> np.ndarray:
        lo, hi = self.band
        return np.random.default_rng(self.seed).uniform(lo, hi, self.segments + 1)

    def frequency(self, t: np.ndarray) -> np.ndarray:
        """``f(t)`` (Hz)."""
        t = np.asarray(t, dtype=float)
        lo, hi = self.band
        s = np.clip(t - self.warmup, 0.0, None)
        if self.kind == "chirp":
            return np.minimum(lo + self.rate * s, hi)
        knots = self._knots()
        spline = PchipInterpolator(np.arange(knots.size) * self._spacing(), knots)
        return spline(np.minimum(s, self.segments * self._spacing()))

    def label(self) -> str:
        """Short name, e.g. ``chirp 0.03 Hz/s``."""
        return f"{self.kind} {self.rate:g} Hz/s"


@dataclass
class ExtremumSeeking:
    """Perturbation-based extremum seeking of the measured mean power, in ``x = ln F``.

    The command is ``F = exp(x + a sin(w t))``; the measured power ``p = Gamma thetadot``
    passes two cascaded low-passes (``tau_power``) to give ``J``; a washout (``tau_washout``)
    removes its slow part, and ``x' = k (J - J_slow)/J_slow sin(w t - phase)``. Normalising
    by ``J_slow`` makes the gain independent of the power's scale; nothing about the joint
    is used. Settings: :data:`ESC_GAINS`.
    """

    F0: float
    dt: float
    gains: dict = field(default_factory=lambda: dict(ESC_GAINS))

    def __post_init__(self) -> None:
        if not (self.F0 > 0 and self.dt > 0):
            raise VolterraError(f"`F0` and `dt` must be positive; got {self.F0!r}, {self.dt!r}")
        self.x = math.log(self.F0)
        self._j = [0.0, 0.0]
        self._slow = None
        self._t = 0.0

    def update(self, power: float) -> float:
        """Advance one step with the measured instantaneous power (W); return the tension command (N)."""
        g, dt = self.gains, self.dt
        w = 2 * math.pi * g["f_dither"]
        alpha = dt / (g["tau_power"] + dt)
        self._j[0] += alpha * (power - self._j[0])
        self._j[1] += alpha * (self._j[0] - self._j[1])
        J_now = self._j[1]
        if self._slow is None or self._t < 4 * g["tau_power"]:
            self._slow = J_now  # let the power filters fill before adapting
        else:
            self._slow += dt / (g["tau_washout"] + dt) * (J_now - self._slow)
            if self._slow > 0:
                self.x += dt * g["k"] * (J_now - self._slow) / self._slow * math.sin(w * self._t - g["phase"])
        self._t += dt
        return math.exp(self.x + g["a"] * math.sin(w * self._t))


@dataclass
class ScenarioRun:
    """Histories of one batch (every ``decimate``-th sample).

    Attributes
    ----------
    scenario : Scenario
    names : tuple of str
        Controller of each run (batch order).
    t, f, f_afo, f_zc : numpy.ndarray
        Time (s), true frequency and the two estimates (Hz).
    theta, thetadot, F : numpy.ndarray
        Shape ``(runs, samples)``: angle (rad), velocity (rad/s), tension (N).
    drive, phase : numpy.ndarray
        ``sin varphi`` and ``varphi`` at the samples.
    work : numpy.ndarray
        Shape ``(runs, samples)``: energy transferred by the forcing since ``t = 0``,
        ``int Gamma thetadot dt`` (J), trapezoid rule at every step.
    demod : numpy.ndarray
        Shape ``(runs, samples)``: ``int theta e^{-j varphi} dt`` (rad s), the running
        first-harmonic demodulation (trapezoid rule at every step).
    """

    scenario: Scenario
    names: tuple
    t: np.ndarray
    f: np.ndarray
    f_afo: np.ndarray
    f_zc: np.ndarray
    theta: np.ndarray
    thetadot: np.ndarray
    F: np.ndarray
    drive: np.ndarray
    phase: np.ndarray
    work: np.ndarray
    demod: np.ndarray


def _phase_at_half_steps(scn: Scenario, n: int) -> tuple[np.ndarray, np.ndarray]:
    """``f`` and ``varphi`` at ``t = j dt/2``, ``j = 0..2n`` (trapezoid rule on the half grid)."""
    th = np.arange(2 * n + 1) * (scn.dt / 2)
    f = scn.frequency(th)
    phase = np.concatenate([[0.0], np.cumsum(np.pi * (f[1:] + f[:-1]) * (scn.dt / 2))])
    return f, phase


def run_scenario(scn: Scenario, schedule_f: np.ndarray, schedule_F: np.ndarray, fixed_F: tuple,
                 *, F0: float = 0.05, decimate: int = 5, actuator: Actuator = Actuator()) -> ScenarioRun:
    """Simulate every controller on the scenario ``scn``; see the module docstring.

    ``schedule_f, schedule_F`` are the schedule's grid (Hz) and tensions (N) (linear
    interpolation, as :meth:`~paper.controller.schedule.Schedule.tension`).
    """
    n = int(round(scn.duration / scn.dt))
    f_half, phase_half = _phase_at_half_steps(scn, n)
    sines = np.sin(phase_half)
    names = CONTROLLERS + tuple(f"fixed {F:.4g} N" for F in fixed_F)
    omega0 = math.pi * sum(scn.band)
    afo, zc = AdaptiveFrequencyOscillator(omega0, scn.dt), ZeroCrossing(omega0, scn.dt)
    esc = ExtremumSeeking(F0, scn.dt)
    fixed = np.asarray(fixed_F, dtype=float)
    state = (np.zeros(len(names)), np.zeros(len(names)), np.full(len(names), F0))
    state[2][4:] = actuator.saturate(fixed)
    keep = np.arange(0, n, decimate)
    rec = {k: np.empty((keep.size, len(names))) for k in ("theta", "thetadot", "F", "work")}
    rec["demod"] = np.empty((keep.size, len(names)), dtype=complex)
    work, demod = np.zeros(len(names)), np.zeros(len(names), dtype=complex)
    gain = TABLE.I * TABLE.Q0
    est = np.empty((keep.size, 2))
    command = np.empty(len(names))
    command[4:] = actuator.saturate(fixed)
    sched = lambda om: np.interp(om / (2 * math.pi), schedule_f, schedule_F)
    for k in range(n):
        e = sines[2 * k]
        w_afo, w_zc = afo.update(e), zc.update(e)
        command[0] = sched(2 * math.pi * f_half[2 * k])
        command[1], command[2] = sched(w_afo), sched(w_zc)
        command[3] = esc.update(gain * e * state[1][3])
        command[:4] = actuator.saturate(command[:4])
        if k % decimate == 0:
            i = k // decimate
            rec["theta"][i], rec["thetadot"][i], rec["F"][i] = state
            rec["work"][i], rec["demod"][i] = work, demod
            est[i] = w_afo, w_zc
        new = rk4_step(state, command, (e, sines[2 * k + 1], sines[2 * k + 2]), scn.dt, actuator)
        e1 = sines[2 * k + 2]
        work = work + (0.5 * scn.dt * gain) * (e * state[1] + e1 * new[1])
        rot0, rot1 = cmath.exp(-1j * phase_half[2 * k]), cmath.exp(-1j * phase_half[2 * k + 2])
        demod = demod + (0.5 * scn.dt) * (state[0] * rot0 + new[0] * rot1)
        state = new
    idx = 2 * keep
    return ScenarioRun(scn, names, keep * scn.dt, f_half[idx], est[:, 0] / (2 * math.pi), est[:, 1] / (2 * math.pi),
                       rec["theta"].T, rec["thetadot"].T, rec["F"].T, sines[idx], phase_half[idx],
                       rec["work"].T, rec["demod"].T)
