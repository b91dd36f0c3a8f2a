"""Frequency estimators driven by the measured forcing: an adaptive frequency oscillator and zero crossings.

Both read the forcing torque normalised by its amplitude, ``e(t) = Gamma(t) / (I Q0)``
(``= sin varphi(t)``), sampled every ``dt`` (the controller's clock), and return an
estimate of the forcing frequency ``Omega`` (rad/s). They are stepped by the closed loop
(:mod:`paper.controller.closed_loop`) side by side on the same samples.

Adaptive frequency oscillator (AFO)
-----------------------------------
The adaptive phase oscillator of Buchli & Ijspeert / Righetti, Buchli & Ijspeert
(Physica D 216, 2006; Buchli, Righetti & Ijspeert, Biol. Cybern. 2008)::

    phi'   = omega - K e(t) sin(phi)
    omega' = -eta e(t) sin(phi)

integrated by forward Euler at the controller rate, with the output ``omega`` smoothed by
a first-order low-pass of time constant ``tau_out``. For ``e = sin(Omega t)`` the averaged
dynamics of the phase error ``psi = phi - Omega t`` and of ``delta = omega - Omega`` are
``psi' = delta - (K/2) cos psi``, ``delta' = -(eta/2) cos psi``: the locked state
``psi = -pi/2``, ``delta = 0`` has the characteristic polynomial
``lambda^2 + (K/2) lambda + eta/2``. The default gains ``K = 4 /s`` and
``eta = K^2/8 = 2 /s^2`` make it critically damped with the double root ``-K/4 = -1 /s``
(time constant 1 s; an initial error decays as ``(1 + t) e^{-t}``: below 1 % after 6.6 s
once locked); the locking range is ``|omega - Omega| < K/2 = 2 rad/s``; the ``2 Omega``
ripple of ``omega`` (amplitude ``eta / (4 Omega)``, 0.07 rad/s at 1.2 Hz) is reduced by
the output filter ``tau_out = 0.5 s``. ``tests/test_controller.py`` measures the
convergence to a constant forcing frequency.

Zero-crossing baseline
----------------------
Every sign change of ``e`` is located by linear interpolation between samples; the
estimate is ``pi / (t_k - t_{k-1})`` from the last two crossings (half a period), held
between crossings. Exact for a pure sinusoid of constant frequency, up to the
interpolation error; under a sweep it lags by about half a period.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from volterra_sym.errors import VolterraError

__all__ = ["AFO_GAINS", "AdaptiveFrequencyOscillator", "ZeroCrossing", "settling"]

#: The documented AFO gains: phase coupling K (1/s), frequency gain eta (1/s^2), output filter (s).
AFO_GAINS = {"K": 4.0, "eta": 2.0, "tau_out": 0.5}


def _positive(name: str, value: float) -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise VolterraError(f"`{name}` must be a positive finite number; got {value!r}")
    return float(value)


@dataclass
class AdaptiveFrequencyOscillator:
    """Adaptive phase oscillator (Righetti, Buchli & Ijspeert 2006) with a smoothed output.

    Parameters
    ----------
    omega0 : float
        Initial frequency (rad/s).
    dt : float
        Sampling step (s).
    K, eta, tau_out : float
        Phase coupling (1/s), frequency adaptation gain (1/s^2), output low-pass (s);
        defaults :data:`AFO_GAINS`.
    """

    omega0: float
    dt: float
    K: float = AFO_GAINS["K"]
    eta: float = AFO_GAINS["eta"]
    tau_out: float = AFO_GAINS["tau_out"]

    def __post_init__(self) -> None:
        for name in ("omega0", "dt", "K", "eta", "tau_out"):
            setattr(self, name, _positive(name, getattr(self, name)))
        self.phi = 0.0
        self.omega = self.omega0
        self.estimate = self.omega0
        self._smooth = self.dt / (self.tau_out + self.dt)

    def update(self, e: float) -> float:
        """Advance one step with the normalised forcing sample ``e``; return the estimate (rad/s)."""
        coupling = e * math.sin(self.phi)
        self.phi += self.dt * (self.omega - self.K * coupling)
        self.omega -= self.dt * self.eta * coupling
        self.estimate += self._smooth * (self.omega - self.estimate)
        return self.estimate


@dataclass
class ZeroCrossing:
    """Half-period estimate from the last two zero crossings of the forcing.

    Parameters
    ----------
    omega0 : float
        Estimate until two crossings have been seen (rad/s).
    dt : float
        Sampling step (s).
    """

    omega0: float
    dt: float

    def __post_init__(self) -> None:
        self.omega0 = _positive("omega0", self.omega0)
        self.dt = _positive("dt", self.dt)
        self.estimate = self.omega0
        self._t = 0.0
        self._prev = None
        self._last = None

    def update(self, e: float) -> float:
        """Advance one step with the forcing sample ``e``; return the estimate (rad/s)."""
        prev, self._prev = self._prev, e
        t = self._t
        self._t += self.dt
        if prev is None or (prev < 0) == (e < 0) or prev == e:
            return self.estimate
        crossing = t - self.dt + self.dt * prev / (prev - e)
        if self._last is not None and crossing > self._last:
            self.estimate = math.pi / (crossing - self._last)
        self._last = crossing
        return self.estimate


def settling(estimator, f_hz: float, duration: float, tol: float = 0.01) -> tuple[float, float]:
    """Feed ``sin(2 pi f_hz t)`` for ``duration`` s; return (settling time, final relative error).

    The settling time is the first time after which ``|estimate / Omega - 1| <= tol`` for the
    rest of the record (``inf`` if it never settles); the final error is taken at the end.
    """
    Omega = 2 * math.pi * f_hz
    n = int(round(duration / estimator.dt))
    last_bad = -1
    err = math.inf
    for k in range(n):
        err = abs(estimator.update(math.sin(Omega * k * estimator.dt)) / Omega - 1)
        if err > tol:
            last_bad = k
    settled = math.inf if last_bad == n - 1 else (last_bad + 1) * estimator.dt
    return settled, err
