"""Time-domain references: the steady periodic response by numerical integration.

Every number the series or harmonic balance predicts can be checked here against
``scipy.integrate.solve_ivp``. The input is ``u(t) = Q0 sin(Omega t)`` (the
package convention), the state starts at rest (``x(0) = 0``) unless ``x0`` is
given, and the output is the first state component ``y = x[0]``.

Three ways in, one engine: :func:`simulate_ode` (a
:class:`~volterra_sym._model.PolynomialODE` at given values, made first order by
:func:`first_order_system`), :func:`simulate_second_order` (``y'' + r(y, y') =
Q0 sin(Omega t)`` for any callable ``r``: the compliant joint's exact torque, no Taylor
approximation) and :func:`simulate_system` (any first-order ``f(t, x)``). The engine
is :func:`volterra_sym._steady.steady_response`; :func:`simulate_ode` hands a
:class:`~volterra_sym._system.PolynomialSystem` to
:mod:`volterra_sym._simulate_system` (vector state, ``c(m)`` per output, the same
methods).

Two methods
-----------
``method="converged"`` (the reference)
    DOP853 with ``rtol=1e-10``, ``atol=1e-12``. The transient is integrated for
    ``ln(1/periodic_tol) / lambda`` (at least 5 periods, rounded up to whole periods),
    ``lambda`` being the decay rate of the slowest linear mode (``zeta/2`` for an
    underdamped oscillator). Then one period at a time until the state repeats:
    with ``delta`` the largest change of a state component over the last period
    relative to that component's range, the residual transient is estimated as
    ``delta / (1 - exp(-lambda T))`` and must be below ``periodic_tol`` (1e-10; the
    agreement with the series at small forcing is then ~1e-10 relative).
    A point that does not settle within ``max_periods`` is reported as not periodic
    (sub-harmonic when the state repeats after two periods, otherwise
    quasi-periodic or chaotic). The coefficients ``c(m) = (1/T) int y e^{-j m Omega t} dt``,
    ``m = 0..harmonics``, are the FFT of ``samples_per_period`` uniform samples per
    period (dense output) averaged over ``fourier_periods`` whole periods that start at
    a multiple of ``T`` (so phases refer to ``t = 0``); the amplitude is ``2 |c(1)|``.
``method="paper"`` (the paper's Octave ``ode45`` + ``hilbert``)
    RK45 with ``rtol = atol = 1e-6``. The paper does not say how much it discards;
    here the transient is ``max(20 periods, 10 / lambda)`` rounded up to whole periods,
    followed by a window of 20 periods sampled uniformly (64 samples per period, from
    the dense output); ``|hilbert(y)|`` over that window, with 10 % of it discarded at
    each edge (the analytic signal of a finite record is wrong near its ends), is
    averaged to give the amplitude. The relative peak-to-peak of that envelope is kept
    as ``ripple``; a state that changes by more than 1e-3 (relative) over the last
    period marks the point as not periodic.

How far apart they are (measured by ``tests/test_simulate.py::test_paper_vs_converged``)
on the Duffing oscillator ``y'' + 0.2 y' + y + a y^3 = Q0 sin(Omega t)``: the paper
method's amplitude over the converged ``2|c(1)|``, minus 1, is

==========================  =========  ===========  ===================
``(a, Q0, Omega)``          amplitude  paper - 1    ``|c(3)/c(1)|^2/4``
==========================  =========  ===========  ===================
``(1, 0.3, 1.2)``           0.926      +1.01e-4     1.01e-4
``(1, 1.0, 1.5)``           1.53       +3.49e-4     3.49e-4
``(-0.1, 0.5, 1.0)``        1.70       +1.82e-5     1.83e-5
``(1, 0.001, 1.0)``         0.0050     -4.0e-4      1.5e-13
==========================  =========  ===========  ===================

The Hilbert envelope of ``c1 e^{j Omega t} + c3 e^{3 j Omega t}`` has mean
``2|c1| (1 + |c3/c1|^2/4 + ...)``: for an O(1) response the method is biased by the
square of the harmonic content (the last column, matched to 1 %), not by its
tolerances; for a small response the absolute tolerance ``1e-6`` dominates (last row,
an amplitude of 5e-3: the compliant joint's angle is of that size). A static offset
enters the same way, as ``(|c0|/amplitude)^2/4``, and when ``|c0|`` exceeds the
oscillation (one well of a double-well oscillator) the envelope measures the offset,
not the first harmonic (``test_hilbert_envelope_measures_the_offset``). On the compliant
joint itself (exact torque, Table values, F = 0.1-1.5 N at 0.5 and 1.5 Hz) the two
agree to 0.5e-6-3.4e-6: heavily damped and forced far below resonance, its response is
nearly sinusoidal and RK45's steps are set by the stiffness. Cost: 0.1-0.5 s per point
for either method here (2e3-4e4 right-hand-side evaluations).

Failures are values, not exceptions: a point whose integration fails (solver
failure, blow-up past ``blowup``, non-finite state) or that is not periodic is
returned with ``ok = False``, ``amplitude = nan`` and ``reason`` saying why, so a
sweep never drops it silently. Bad *arguments* (a negative tolerance, an ODE that
cannot be solved for its highest derivative) raise :class:`SimulationError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable, Mapping, Sequence

import sympy as sp

from ._model import PolynomialODE, S
from ._simulate_system import SimulationResult, SystemSimulationResult, result_of, simulate_polynomial_system
from ._steady import (
    METHODS,
    PAPER_SETTINGS,
    check_finite,
    check_options,
    check_positive,
    decay_rate_of,
    float_values,
    forcing_derivative,
    steady_response,
    transient_rate,
)
from ._system import PolynomialSystem
from .errors import SimulationError

__all__ = [
    "SimulationError",
    "SimulationResult",
    "FirstOrderSystem",
    "first_order_system",
    "simulate_ode",
    "simulate_second_order",
    "simulate_system",
    "METHODS",
    "PAPER_SETTINGS",
]

# ------------------------------------------------------- ODE -> first order
@dataclass(frozen=True)
class FirstOrderSystem:
    """``x' = f(t, x)`` of a :class:`PolynomialODE` at given values and forcing.

    The state is ``x = (y, y', ..., y^(n-1))`` with ``n`` the degree of ``L(s)``.
    Calling the object evaluates ``f``; :attr:`fun` with :attr:`args` is the raw
    compiled function ``fun(t, x, *args)`` (pass both to ``solve_ivp`` to skip one
    Python call per evaluation). Picklable: the compiled function is rebuilt (once
    per process) from the ODE.
    """

    ode: PolynomialODE
    args: tuple[float, ...]
    n_state: int
    decay_rate: float
    fun: Callable = field(repr=False, compare=False)

    def __call__(self, t: float, x: Sequence[float]) -> list[float]:
        return self.fun(t, x, *self.args)

    def __reduce__(self):
        return (_rebuild_system, (self.ode, self.args, self.n_state, self.decay_rate))


def _rebuild_system(ode, args, n_state, decay_rate) -> FirstOrderSystem:
    return FirstOrderSystem(ode, args, n_state, decay_rate, _compile(ode, ode.params)[0])


@lru_cache(maxsize=128)
def _compile(ode: PolynomialODE, params: tuple[sp.Symbol, ...]) -> tuple[Callable, int]:
    """Lambdify ``f(t, x, Q0, Omega, *params)`` once per ODE and parameter order (per process)."""
    n = int(ode.order)
    Lpoly = sp.Poly(ode.L, S)
    coeffs = {k[0]: c for k, c in Lpoly.terms()}
    t = sp.Dummy("t")
    q, w = sp.Dummy("Q0"), sp.Dummy("Omega")
    xs = sp.symbols(f"x0:{n}", real=True)
    nonlinear = []
    for mono in ode.monomials:
        if any(d >= n for d in mono.y_orders):
            term = mono.expr(ode.y, ode.u, ode.t)
            raise SimulationError(
                f"the nonlinear term {term} contains the derivative of order {max(mono.y_orders)} "
                f"of {ode.y}, but L(s) = {ode.L} has degree {n}: the ODE cannot be solved for its "
                f"highest derivative. Only nonlinear terms in derivatives of order < {n} can be simulated")
        val = mono.coeff
        for d in mono.y_orders:
            val *= xs[d]
        for e in mono.u_orders:
            val *= forcing_derivative(e, q, w, t)
        nonlinear.append(val)
    forcing = 0
    if ode.B != 0:
        forcing = sum(c * forcing_derivative(k[0], q, w, t) for k, c in sp.Poly(ode.B, S).terms())
    lower = sum(coeffs.get(k, 0) * xs[k] for k in range(n))
    highest = (forcing - lower - sp.Add(*nonlinear)) / coeffs[n]
    exprs = [*xs[1:], highest]
    fun = sp.lambdify((t, list(xs), q, w, *params), exprs, modules="math", cse=True)
    return fun, n


def first_order_system(
    ode: PolynomialODE, values: Mapping[sp.Symbol | str, float], Q0: float, Omega: float
) -> FirstOrderSystem:
    """The first-order system of ``ode`` for ``u = Q0 sin(Omega t)``.

    Parameters
    ----------
    ode : PolynomialODE
        ``L(D) y + N(y, y', ..., u, u', ...) = B(D) u``.
    values : mapping
        A real number for every parameter (keys are symbols or their names).
    Q0, Omega : float
        Forcing amplitude and frequency (rad per unit time).

    Returns
    -------
    FirstOrderSystem
        Callable ``f(t, x)``, with ``decay_rate = min(-Re(roots of L))`` (``zeta/2`` for
        an underdamped ``s^2 + zeta s + k``; not positive if ``L`` is not stable).

    Raises
    ------
    SimulationError
        A nonlinear term contains a derivative of order >= deg L, the leading
        coefficient of ``L`` vanishes at ``values``, or a value is missing or not real.
    """
    if not isinstance(ode, PolynomialODE):
        raise SimulationError(f"`ode` must be a PolynomialODE; got {type(ode).__name__}")
    fun, n = _compile(ode, ode.params)
    params = float_values(ode, values)
    env, lead = dict(zip(ode.params, params)), sp.Poly(ode.L, S).LC()
    if float(sp.sympify(lead).subs(env)) == 0.0:
        raise SimulationError(f"the leading coefficient {lead} of L(s) = {ode.L} is zero at the given "
                              f"`values`: the ODE cannot be solved for its highest derivative; make it non-zero")
    Q0 = check_finite(Q0, "Q0")
    Omega = check_positive(Omega, "Omega")
    return FirstOrderSystem(ode, (Q0, Omega, *params), n, decay_rate_of(ode.L, env), fun)


# ------------------------------------------------------------- entry points
def simulate_ode(
    ode: PolynomialODE | PolynomialSystem,
    values: Mapping[sp.Symbol | str, float],
    Omega: float,
    Q0: float | Sequence[float] | Mapping[object, float],
    *,
    method: str = "converged",
    harmonics: int = 3,
    decay_rate: float | None = None,
    **options,
) -> SimulationResult | SystemSimulationResult:
    """Steady response of a polynomial ODE (or system) to ``u = Q0 sin(Omega t)``.

    Parameters
    ----------
    ode, values
        The ODE and a real value for each parameter. A
        :class:`~volterra_sym._system.PolynomialSystem` is simulated by
        :func:`~volterra_sym._simulate_system.simulate_polynomial_system` and gives a
        :class:`~volterra_sym._simulate_system.SystemSimulationResult` (``c`` per output).
    Omega, Q0 : float
        Forcing frequency (> 0) and amplitude (for a system: also one per input, or a
        mapping ``{input: Q0_j}``).
    method, harmonics, **options
        As in :func:`simulate_system` (``rtol``, ``atol``, ``periodic_tol``, ``x0``, ...).
    decay_rate : float, optional
        Override the transient decay rate (default: from the roots of ``L(s)``, ``det L(s)``
        for a system).
    """
    if isinstance(ode, PolynomialSystem):
        return simulate_polynomial_system(ode, values, Omega, Q0, method=method, harmonics=harmonics,
                                          decay_rate=decay_rate, **options)
    if not isinstance(ode, PolynomialODE):
        raise SimulationError(f"`ode` must be a PolynomialODE; got {type(ode).__name__} (or a PolynomialSystem)")
    system = first_order_system(ode, values, Q0, Omega)
    rate = transient_rate(system.decay_rate, decay_rate, f"L(s) = {ode.L}")
    check_options(options)
    return simulate_system(system.fun, system.n_state, Omega, decay_rate=rate, method=method,
                           harmonics=harmonics, args=system.args, Q0=system.args[0], **options)


class _SecondOrder:
    """``x' = (x1, Q0 sin(Omega t) - restoring(x0, x1))``; module level so it pickles."""

    __slots__ = ("restoring", "Q0", "Omega")

    def __init__(self, restoring: Callable[[float, float], float], Q0: float, Omega: float) -> None:
        self.restoring, self.Q0, self.Omega = restoring, Q0, Omega

    def __call__(self, t: float, x: Sequence[float]) -> tuple[float, float]:
        y, v = x
        return v, self.Q0 * math.sin(self.Omega * t) - self.restoring(y, v)


def simulate_second_order(
    restoring: Callable[[float, float], float],
    Omega: float,
    Q0: float,
    *,
    decay_rate: float,
    method: str = "converged",
    harmonics: int = 3,
    **options,
) -> SimulationResult:
    """Steady response of ``y'' + restoring(y, y') = Q0 sin(Omega t)``.

    ``restoring`` holds every left-hand-side term but ``y''``: for the compliant joint
    ``restoring(theta, thetadot) = zeta*thetadot + tau(theta, F)/I`` with the exact
    torque. For sweeps over processes it must pickle: a module-level function, with
    parameters bound by ``functools.partial``.

    Parameters
    ----------
    restoring : callable
        ``(y, ydot) -> float``, scalar floats in and out.
    Omega, Q0 : float
        Forcing frequency (> 0) and amplitude.
    decay_rate : float
        Decay rate of the transient, e.g. ``zeta/2`` for linear damping ``zeta y'``.
    method, harmonics, **options
        As in :func:`simulate_system`.
    """
    if not callable(restoring):
        raise SimulationError(f"`restoring` must be a callable (y, ydot) -> float; got {restoring!r}")
    Q0 = check_finite(Q0, "Q0")
    Omega = check_positive(Omega, "Omega")
    check_options(options)
    return simulate_system(_SecondOrder(restoring, Q0, Omega), 2, Omega, decay_rate=decay_rate,
                           method=method, harmonics=harmonics, Q0=Q0, **options)


def simulate_system(
    rhs: Callable,
    n_state: int,
    Omega: float,
    *,
    decay_rate: float,
    method: str = "converged",
    harmonics: int = 3,
    args: tuple = (),
    Q0: float = math.nan,
    x0: Sequence[float] | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    periodic_tol: float = 1e-10,
    max_periods: int = 2000,
    samples_per_period: int = 128,
    fourier_periods: int = 2,
    blowup: float = 1e8,
) -> SimulationResult:
    """Steady periodic response of ``x' = rhs(t, x, *args)``, output ``y = x[0]``.

    Parameters
    ----------
    rhs, args : callable, tuple
        ``rhs(t, x, *args)`` -> ``n_state`` floats; the forcing (period ``2 pi/Omega``) is inside.
    n_state : int
        State dimension.
    Omega : float
        Forcing frequency (> 0); the period is ``T = 2 pi/Omega``.
    decay_rate : float
        Decay rate ``lambda > 0`` of the transient; sets the transient length.
    method : {"converged", "paper"}
        See the module docstring.
    harmonics : int
        Highest harmonic ``M`` returned (converged), ``0 <= M < samples_per_period/2``.
    Q0 : float
        Recorded in the result only.
    x0 : sequence of float, optional
        Initial state (default: at rest).
    rtol, atol : float, optional
        Override the method's tolerances (:data:`METHODS`).
    periodic_tol, max_periods : float, int
        Converged: bound on the estimated residual transient; give up after ``max_periods``.
    samples_per_period, fourier_periods : int
        Converged method: the Fourier window.
    blowup : float
        Report a blow-up when a state component exceeds this in magnitude.
    """
    st = steady_response(rhs, n_state, Omega, decay_rate=decay_rate, method=method, harmonics=harmonics,
                         args=args, x0=x0, rtol=rtol, atol=atol, periodic_tol=periodic_tol,
                         max_periods=max_periods, samples_per_period=samples_per_period,
                         fourier_periods=fourier_periods, blowup=blowup)
    return result_of(st, Omega, (float(Q0),), ("y",), ("u",), single=True)
