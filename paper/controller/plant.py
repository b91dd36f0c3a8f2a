"""The exact-torque joint (paper Eq. Torque) as a batch of fixed-step simulations.

The plant of every closed-loop run is the joint of the paper's Table with the *exact*
restoring torque ``tau(theta, F)`` (no Taylor truncation) and a first-order tension
actuator,

.. math::

    I \\ddot\\theta + \\zeta I \\dot\\theta + \\tau(\\theta, F) = I Q_0 \\sin\\varphi(t),
    \\qquad T_a \\dot F = F_{cmd} - F, \\qquad 0 \\le F_{cmd} \\le F_{max},

integrated by the classical fourth-order Runge-Kutta method with a fixed step, vectorised
over a batch of runs (each run its own tension command; the forcing phase ``varphi`` is
given at the half steps). The command is held over a step (a digital controller at the
step rate); because it is saturated and the actuator is first order, ``F`` stays in
``[0, F_max]``. :func:`steady_state` gives the steady first harmonic and mean transferred
power at fixed ``(Omega, F)`` pairs with the same integrator (a step of one
``samples``-th of each run's own period, so the Fourier sums are exact rectangle rules);
``tests/test_controller.py`` checks both against ``scipy.integrate.solve_ivp``.

Units are SI; angles in radians; power in watts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from paper import joint as J  # the one place the joint's torque and Table come from
from volterra_sym.errors import SimulationError

__all__ = ["TABLE", "ACTUATOR_TIME", "F_MAX", "Actuator", "rk4_step", "steady_state", "SteadyState"]

#: The paper's Table (geometry, inertia, damping, forcing amplitude).
TABLE = J.TABLE
#: Time constant of the tension actuator (s): bandwidth 1/(2 pi T_a) = 2.0 Hz.
ACTUATOR_TIME = 1.0 / (2 * math.pi * 2.0)
#: Saturation of the tension actuator (N): the upper end of the paper's tension maps.
F_MAX = 0.3


@dataclass(frozen=True)
class Actuator:
    """First-order tension actuator ``T_a F' = clip(F_cmd, 0, F_max) - F``.

    Attributes
    ----------
    time_constant : float
        ``T_a`` (s); the bandwidth is ``1/(2 pi T_a)`` Hz.
    F_max : float
        Upper saturation (N); the lower one is 0.
    """

    time_constant: float = ACTUATOR_TIME
    F_max: float = F_MAX

    def __post_init__(self) -> None:
        for name in ("time_constant", "F_max"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise SimulationError(f"`{name}` must be a positive finite number; got {value!r}")

    @property
    def bandwidth_hz(self) -> float:
        """``1 / (2 pi T_a)`` (Hz)."""
        return 1.0 / (2 * math.pi * self.time_constant)

    def saturate(self, command: np.ndarray) -> np.ndarray:
        """The command clipped to ``[0, F_max]``."""
        return np.clip(command, 0.0, self.F_max)


def _rhs(theta, v, F, command, drive, actuator: Actuator, params) -> tuple:
    """Time derivatives of ``(theta, thetadot, F)``; ``drive = sin(varphi)`` at this time."""
    acc = params.Q0 * drive - params.zeta * v - J.torque(theta, F, params) / params.I
    return v, acc, (command - F) / actuator.time_constant


def rk4_step(state: tuple, command: np.ndarray, drive: tuple, dt, actuator: Actuator = Actuator(),
             params=TABLE) -> tuple:
    """One classical RK4 step of the batch ``state = (theta, thetadot, F)``.

    ``command`` is the (already saturated) tension command held over the step;
    ``drive = (sin varphi(t), sin varphi(t + dt/2), sin varphi(t + dt))``; ``dt`` a scalar
    or one step per run.
    """
    th, v, F = state
    s0, s1, s2 = drive
    k1 = _rhs(th, v, F, command, s0, actuator, params)
    k2 = _rhs(th + 0.5 * dt * k1[0], v + 0.5 * dt * k1[1], F + 0.5 * dt * k1[2], command, s1, actuator, params)
    k3 = _rhs(th + 0.5 * dt * k2[0], v + 0.5 * dt * k2[1], F + 0.5 * dt * k2[2], command, s1, actuator, params)
    k4 = _rhs(th + dt * k3[0], v + dt * k3[1], F + dt * k3[2], command, s2, actuator, params)
    return tuple(x + dt / 6.0 * (a + 2 * b + 2 * c + d) for x, a, b, c, d in zip(state, k1, k2, k3, k4))


@dataclass(frozen=True)
class SteadyState:
    """Steady response at fixed ``(Omega, F)`` pairs (arrays of the batch shape).

    Attributes
    ----------
    Omega, F : numpy.ndarray
        The forcing frequency (rad/s) and the constant tension (N).
    c1 : numpy.ndarray
        Complex first Fourier coefficient of ``theta`` (``theta ~ c1 e^{j Omega t} + cc``).
    amplitude : numpy.ndarray
        ``2 |c1|`` (rad).
    power : numpy.ndarray
        Mean power transferred by the forcing, ``<I Q0 sin(Omega t) thetadot>`` (W).
    residual : numpy.ndarray
        Relative change of ``2|c1|`` between the last two window periods (a settling check).
    """

    Omega: np.ndarray
    F: np.ndarray
    c1: np.ndarray
    amplitude: np.ndarray
    power: np.ndarray
    residual: np.ndarray


def steady_state(Omega, F, *, settle_time: float = 6.0, window: int = 2, samples: int = 256,
                 params=TABLE) -> SteadyState:
    """Steady first harmonic and mean power of the exact-torque joint at constant tension.

    Every pair is integrated from rest for ``ceil(settle_time * f_max)`` periods of its own
    (the slowest transient decays as ``exp(-zeta t/2)``, ``zeta/2 = 3.5 /s``: 6 s leave
    ``1e-9`` of it at the slowest run), then ``window`` more periods are Fourier-projected.

    Parameters
    ----------
    Omega, F : array_like
        Forcing frequencies (rad/s, > 0) and tensions (N, >= 0), broadcast together.
    settle_time : float
        Seconds of transient at the highest frequency (lower ones get more).
    window : int
        Whole periods averaged (>= 2).
    samples : int
        Steps per period (>= 32).
    """
    Om, Fv = (np.asarray(x, dtype=float) for x in np.broadcast_arrays(Omega, F))
    if not (np.all(np.isfinite(Om)) and np.all(Om > 0)):
        raise SimulationError("`Omega` must hold positive finite frequencies (rad/s)")
    if not (np.all(np.isfinite(Fv)) and np.all(Fv >= 0)):
        raise SimulationError("`F` must hold finite tensions >= 0 (N)")
    if not (isinstance(window, int) and window >= 2 and isinstance(samples, int) and samples >= 32):
        raise SimulationError(f"`window` must be an integer >= 2 and `samples` >= 32; got {window!r}, {samples!r}")
    n_settle = math.ceil(settle_time * float(Om.max()) / (2 * math.pi))
    dt = 2 * math.pi / Om / samples
    act = Actuator()
    state = (np.zeros_like(Om), np.zeros_like(Om), Fv.copy())
    half = np.sin(Om * dt / 2), np.cos(Om * dt / 2)
    acc = np.zeros((window,) + Om.shape, dtype=complex)
    power = np.zeros_like(Om)
    for k in range((n_settle + window) * samples):
        s0 = math.sin(2 * math.pi * (k % samples) / samples)
        c0 = math.cos(2 * math.pi * (k % samples) / samples)
        drive = (s0, s0 * half[1] + c0 * half[0], s0 * (half[1] ** 2 - half[0] ** 2) + 2 * c0 * half[0] * half[1])
        if k >= n_settle * samples:
            p = (k - n_settle * samples) // samples
            acc[p] += state[0] * complex(c0, -s0)
            power += params.I * params.Q0 * s0 * state[1]
        state = rk4_step(state, Fv, drive, dt, act, params)
    c_per = acc / samples
    c1 = c_per.mean(axis=0)
    amp = 2 * np.abs(c1)
    residual = np.abs(np.abs(c_per[-1]) - np.abs(c_per[-2])) / np.maximum(np.abs(c_per[-1]), 1e-300)
    return SteadyState(Om, Fv, c1, amp, power / (window * samples), residual)
