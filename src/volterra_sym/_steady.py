"""The steady-state engine behind every time-domain reference: ``x' = f(t, x)`` to its periodic response.

:func:`steady_response` integrates a first-order system forced at ``Omega`` from a
given state, waits out the transient and projects chosen state components (the
*outputs*) onto the harmonics ``c(m)``. Both methods, their transient lengths and
their periodicity tests are described in :mod:`volterra_sym._simulate` (the
single-equation entry points) and used unchanged by
:mod:`volterra_sym._simulate_system` (systems, several outputs). The outcome is a
:class:`Steady` record, one row per output; callers turn it into their result type.

Failures are values: an integration failure or a response that is not periodic
gives ``ok = False`` with a ``reason``. Bad arguments raise :class:`SimulationError`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Mapping, Sequence

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from ._symbols import S
from ._validation import check_int, check_real
from .errors import SimulationError

__all__ = ["METHODS", "PAPER_SETTINGS", "OPTIONS", "Steady", "steady_response", "check_options", "check_finite", "check_positive", "transient_rate",
           "forcing_derivative", "float_values", "decay_rate_of"]

#: Integration settings of each method: solver, rtol, atol.
METHODS: dict[str, dict[str, object]] = {
    "converged": {"solver": "DOP853", "rtol": 1e-10, "atol": 1e-12},
    "paper": {"solver": "RK45", "rtol": 1e-6, "atol": 1e-6},
}

#: The paper method's choices (the paper states none of them; see :mod:`volterra_sym._simulate`).
PAPER_SETTINGS = {"min_transient_periods": 20, "decay_times": 10.0, "window_periods": 20,
                  "samples_per_period": 64, "edge": 0.1, "periodic_tol": 1e-3}
_MIN_TRANSIENT_PERIODS = 5

#: The keyword options of :func:`steady_response` that the model entry points pass on.
OPTIONS = ("x0", "rtol", "atol", "periodic_tol", "max_periods", "samples_per_period", "fourier_periods", "blowup")


@dataclass(frozen=True)
class Steady:
    """The outcome of :func:`steady_response`, one entry per output in ``c``, ``amplitude``, ``ripple``.

    ``c[i]`` holds the complex ``c(0..M)`` of output ``i`` (converged; nan rows if not
    ok) and ``c`` is None for the paper method; ``amplitude[i]`` is ``2|c_i(1)|``
    (converged) or the mean Hilbert envelope (paper), nan if not ok; ``ripple[i]``
    the paper method's relative envelope ripple (else nan).
    """

    method: str
    ok: bool
    reason: str
    periods: int
    window: int
    periodicity: float
    nfev: int
    c: tuple[np.ndarray, ...] | None
    amplitude: tuple[float, ...]
    ripple: tuple[float, ...]


def steady_response(
    rhs: Callable,
    n_state: int,
    Omega: float,
    *,
    decay_rate: float,
    method: str = "converged",
    harmonics: int = 3,
    args: tuple = (),
    outputs: Sequence[int] = (0,),
    x0: Sequence[float] | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    periodic_tol: float = 1e-10,
    max_periods: int = 2000,
    samples_per_period: int = 128,
    fourier_periods: int = 2,
    blowup: float = 1e8,
    restart_clock: bool = False,
) -> Steady:
    """Steady periodic response of ``x' = rhs(t, x, *args)`` at the state components ``outputs``.

    The arguments are those of :func:`volterra_sym._simulate.simulate_system`, plus
    ``outputs``, the indices of the state components projected onto ``c(m)``, and
    ``restart_clock``: after the transient, integrate every period (and the Fourier
    window) from ``t = 0`` instead of ``t = n T``, which is exact for a ``T``-periodic
    ``rhs`` and removes the rounding of ``Omega t`` at large ``t``. That rounding (about
    ``Omega ulp(n T)`` per period) sets a floor on the periodicity estimate ``delta / (1 -
    exp(-lambda T))``: ~3e-10 for a lightly damped system (``lambda T ~ 0.05``) after
    1000 periods, above ``periodic_tol = 1e-11`` at any ``rtol``; with the restart the
    floor is ~1e-13. The single-equation entry points keep the absolute clock (their
    numbers are unchanged); systems restart it.
    """
    if method not in METHODS:
        raise SimulationError(f"`method` must be one of {sorted(METHODS)}; got {method!r}")
    if not callable(rhs):
        raise SimulationError(f"`rhs` must be callable as rhs(t, x, *args); got {rhs!r}")
    n_state = _check_int(n_state, "n_state", 1)
    Omega = check_positive(Omega, "Omega")
    decay_rate = check_positive(decay_rate, "decay_rate")
    harmonics = _check_int(harmonics, "harmonics", 0)
    samples_per_period = _check_int(samples_per_period, "samples_per_period", 4)
    if harmonics >= samples_per_period // 2:
        raise SimulationError(f"`harmonics` = {harmonics} needs `samples_per_period` > {2 * harmonics} "
                              f"(got {samples_per_period}); raise it or ask for fewer harmonics")
    fourier_periods = _check_int(fourier_periods, "fourier_periods", 1)
    max_periods = _check_int(max_periods, "max_periods", 2)
    settings = METHODS[method]
    rtol = check_positive(settings["rtol"] if rtol is None else rtol, "rtol")
    atol = check_positive(settings["atol"] if atol is None else atol, "atol")
    periodic_tol = check_positive(periodic_tol, "periodic_tol")
    blowup = check_positive(blowup, "blowup")
    if not isinstance(args, tuple):
        raise SimulationError(f"`args` must be a tuple of extra arguments of `rhs`; got {args!r}")
    outputs = tuple(_check_int(i, "outputs", 0) for i in outputs)
    if not outputs or max(outputs) >= n_state:
        raise SimulationError(f"`outputs` must be state indices in 0..{n_state - 1}; got {outputs!r}")
    x = _initial_state(x0, n_state)
    run = _Runner(rhs, args, settings["solver"], rtol, atol, blowup)
    T = 2 * math.pi / Omega
    if method == "paper":
        return _paper(run, x, T, decay_rate, max_periods, outputs)
    return _converged(run, x, T, decay_rate, harmonics, periodic_tol, max_periods,
                      samples_per_period, fourier_periods, outputs, bool(restart_clock))


# ------------------------------------------------------------------ engine
class _Failure(Exception):
    """An integration failure: becomes ``ok=False`` with this message."""


class _Runner:
    """``solve_ivp`` with the blow-up event and failure translation."""

    def __init__(self, rhs, args, solver, rtol, atol, blowup) -> None:
        self.rhs, self.args, self.solver = rhs, tuple(args), solver
        self.rtol, self.atol, self.blowup = rtol, atol, blowup
        self.nfev = 0

        def escaped(t, x, *a):
            return blowup - max(abs(v) for v in x)

        escaped.terminal = True
        self.event = escaped

    def __call__(self, x, t0, t1, *, dense=False):
        sol = solve_ivp(self.rhs, (t0, t1), x, method=self.solver, rtol=self.rtol, atol=self.atol,
                        dense_output=dense, events=self.event, args=self.args or None)
        self.nfev += sol.nfev
        if sol.status == -1:
            raise _Failure(f"solver failed at t = {sol.t[-1]:.6g}: {sol.message}")
        if sol.status == 1:
            raise _Failure(f"blow-up: a state component exceeded {self.blowup:.3g} in magnitude at "
                           f"t = {sol.t_events[0][0]:.6g} (unbounded response)")
        if not np.all(np.isfinite(sol.y)):
            raise _Failure(f"non-finite state reached before t = {t1:.6g}")
        return sol


def _relative_change(a: np.ndarray, b: np.ndarray, scale: np.ndarray, atol: float) -> float:
    return float(np.max(np.abs(b - a) / np.maximum(scale, atol)))


def _failed(method, reason, periods, periodicity, nfev, n_out, harmonics=None) -> Steady:
    c = None if harmonics is None else tuple(np.full(harmonics + 1, complex(math.nan, math.nan))
                                             for _ in range(n_out))
    nans = (math.nan,) * n_out
    return Steady(method, False, reason, periods, 0, periodicity, nfev, c, nans, nans)


def _converged(run, x, T, rate, harmonics, tol, max_periods, K, P, outputs, restart) -> Steady:
    settle = -math.expm1(-rate * T)  # 1 - exp(-lambda T): the transient's decay per period
    n_tr = int(min(max(_MIN_TRANSIENT_PERIODS, math.ceil(math.log(1 / tol) / (rate * T))), max_periods - 1))
    periods, change, prev = n_tr, math.nan, None
    try:
        x = run(x, 0.0, n_tr * T).y[:, -1]
        while True:
            start = 0.0 if restart else periods * T
            sol = run(x, start, start + T)
            periods += 1
            scale = np.max(np.abs(sol.y), axis=1)
            change = _relative_change(x, sol.y[:, -1], scale, run.atol) / settle
            if change <= tol:
                x = sol.y[:, -1]
                break
            if periods >= max_periods:
                two = math.nan if prev is None else _relative_change(prev, sol.y[:, -1], scale, run.atol)
                kind = ("a period-2 sub-harmonic (the state repeats after two periods)" if two <= 1e3 * tol
                        else "sub-harmonic, quasi-periodic or chaotic")
                raise _Failure(
                    f"not periodic with period 2 pi/Omega after {periods} periods: the state "
                    f"still changes by {change:.3g} (relative, > periodic_tol = {tol:.3g}) per period; "
                    f"{kind}, or a transient slower than decay_rate = {rate:.3g} (raise `max_periods`)")
            prev, x = x, sol.y[:, -1]
        t0 = 0.0 if restart else periods * T
        t = t0 + np.arange(P * K) * (T / K)
        sol = run(x, t0, t0 + P * T, dense=True)
        periods += P
        states = sol.sol(t)
    except _Failure as exc:
        return _failed("converged", str(exc), periods, change, run.nfev, len(outputs), harmonics)
    cs, amps = [], []
    for i in outputs:
        spectrum = np.fft.fft(states[i].reshape(P, K), axis=1).mean(axis=0) / K
        c = spectrum[: harmonics + 1].copy()
        c[0] = c[0].real
        cs.append(c)
        amps.append(2 * abs(spectrum[1]))
    return Steady("converged", True, "", periods, P, change, run.nfev, tuple(cs), tuple(amps),
                  (math.nan,) * len(outputs))


def _paper(run, x, T, rate, max_periods, outputs) -> Steady:
    from scipy.signal import hilbert

    cfg = PAPER_SETTINGS
    n_tr = max(cfg["min_transient_periods"], math.ceil(cfg["decay_times"] / (rate * T)))
    n_w, K = cfg["window_periods"], cfg["samples_per_period"]
    total = n_tr + n_w
    if total > max_periods:
        reason = (f"the paper method needs {total} periods (transient {n_tr} + window {n_w}), "
                  f"more than `max_periods` = {max_periods}")
        return _failed("paper", reason, 0, math.nan, 0, len(outputs))
    try:
        sol = run(x, 0.0, total * T, dense=True)
    except _Failure as exc:
        return _failed("paper", str(exc), total, math.nan, run.nfev, len(outputs))
    t = n_tr * T + np.arange(n_w * K + 1) * (T / K)
    states = sol.sol(t)
    amps, ripples = [], []
    for i in outputs:
        env = np.abs(hilbert(states[i, :-1]))
        edge = int(round(cfg["edge"] * len(env)))
        middle = env[edge : len(env) - edge]
        amp = float(middle.mean())
        amps.append(amp)
        ripples.append(float((middle.max() - middle.min()) / amp) if amp > 0 else 0.0)
    scale = np.max(np.abs(states), axis=1)
    change = _relative_change(states[:, -1 - K], states[:, -1], scale, run.atol)
    if change > cfg["periodic_tol"]:
        reason = (f"not periodic with period 2 pi/Omega: the state changes by {change:.3g} (relative, "
                  f"> {cfg['periodic_tol']:g}) over the last period; envelope ripple {max(ripples):.3g}")
        nans = (math.nan,) * len(outputs)
        return Steady("paper", False, reason, total, n_w, change, run.nfev, None, nans, tuple(ripples))
    return Steady("paper", True, "", total, n_w, change, run.nfev, None, tuple(amps), tuple(ripples))


# ---------------------------------------------------------------- arguments
def check_finite(v: object, name: str) -> float:
    """``v`` as a finite float, or a :class:`SimulationError` naming ``name``."""
    try:
        f = float(v)
    except (TypeError, ValueError):
        f = math.nan
    if not math.isfinite(f):
        raise SimulationError(f"`{name}` must be a finite real number; got {v!r}")
    return f


def transient_rate(computed: float, given: float | None, operator: str) -> float:
    """The decay rate the transient is waited out with: ``given`` if set, else ``computed > 0``.

    ``operator`` names the linear operator whose roots gave ``computed`` (``"L(s) = ..."``);
    a rest state that is not asymptotically stable has no transient time, so the caller must
    pass ``decay_rate=`` (a :class:`SimulationError` says so).
    """
    if given is not None:
        return given
    if not computed > 0:
        raise SimulationError(f"{operator} has a root with non-negative real part at these `values` (slowest "
                              f"decay rate {computed:.3g}): the rest state is not asymptotically stable, so there "
                              f"is no transient time to wait for; pass `decay_rate=` explicitly")
    return computed


def check_positive(v: object, name: str) -> float:
    """``v`` as a finite float ``> 0``, or a :class:`SimulationError` naming ``name``."""
    f = check_finite(v, name)
    if f <= 0:
        raise SimulationError(f"`{name}` must be positive; got {v!r}")
    return f


def _initial_state(x0: object, n_state: int) -> np.ndarray:
    try:
        x = np.zeros(n_state) if x0 is None else np.asarray(x0, dtype=float)
    except (TypeError, ValueError):
        x = np.full(0, np.nan)
    if x.shape != (n_state,) or not np.all(np.isfinite(x)):
        raise SimulationError(f"`x0` must be {n_state} finite numbers; got {x0!r}")
    return x


def check_options(options: Mapping[str, object]) -> None:
    """Refuse keyword options that :func:`steady_response` does not take, naming them."""
    unknown = sorted(set(options) - set(OPTIONS))
    if unknown:
        raise SimulationError(f"unknown option(s) {', '.join(map(repr, unknown))}; the options are {list(OPTIONS)}")


def _check_int(v: object, name: str, minimum: int) -> int:
    return check_int(v, name, minimum=minimum, error=SimulationError)


# ------------------------------------------- the model side, shared by both entry points
def forcing_derivative(e: int, q: sp.Symbol, w: sp.Symbol, t: sp.Symbol) -> sp.Expr:
    """``D^e [q sin(w t)] = q w^e sin(w t + e pi/2)``."""
    return q * w**e * [sp.sin, sp.cos, lambda z: -sp.sin(z), lambda z: -sp.cos(z)][e % 4](w * t)


def float_values(model, values: Mapping[sp.Symbol | str, float]) -> tuple[float, ...]:
    """The real value of every parameter of ``model`` (a PolynomialODE or PolynomialSystem), in its order."""
    got = model.parameter_values(values, complete=True)  # the one unknown/missing parameter check
    return tuple(check_real(got[p], f"values[{p.name}]", error=SimulationError) for p in model.params)


def decay_rate_of(L: sp.Expr, env: dict) -> float:
    """``min(-Re(root))`` over the roots of ``L(s)`` at the given values."""
    coeffs = [complex(c) for c in sp.Poly(L.subs(env), S).all_coeffs()]
    roots = np.roots(coeffs)
    return float(np.min(-roots.real)) if len(roots) else math.inf
