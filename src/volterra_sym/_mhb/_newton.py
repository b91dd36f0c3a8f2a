"""Newton's method for the balance equations, started from the linear response or the Volterra series.

The balance residual is a polynomial in the real Fourier coefficients, with the exact
Jacobian of :mod:`._fourier`; Newton therefore converges quadratically near a regular
solution. A step that does not reduce the residual is halved (at most :data:`BACKTRACK`
times): far from a solution the first full steps of a hardening oscillator overshoot.

Starts: :func:`linear_guess` (the first harmonic of the linear response) and :func:`series_guess`
(every harmonic ``c(0..H)`` of the Volterra series truncated at :data:`SERIES_ORDER`, with the
ratio-test indicator of :func:`volterra_sym.convergence_ratio` on ``c(1)`` saying whether it converges).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from .._harmonics import OMEGA, Q0 as Q0_SYMBOL, harmonic_program
from .._indicator import convergence_ratio
from ._fourier import BalanceSystem

__all__ = ["newton", "linear_guess", "series_guess", "BACKTRACK", "SERIES_ORDER"]

#: Order of the Volterra series used by :func:`series_guess`.
SERIES_ORDER = 9

#: Halvings of a Newton step that increases the residual.
BACKTRACK = 8


def newton(fun: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]], x0: np.ndarray, *,
           tol: float = 1e-13, max_iter: int = 40) -> tuple[np.ndarray, int, bool]:
    """Solve ``fun(x)[0] = 0`` (``fun`` returns residual and Jacobian).

    Converged when the step is below ``tol (1 + |x|)`` (infinity norms). Returns
    ``(x, iterations, converged)``; a singular Jacobian or a non-finite residual stops it.
    """
    x = np.array(x0, dtype=float)
    R, J = fun(x)
    for it in range(1, max_iter + 1):
        if not np.all(np.isfinite(R)):
            return x, it, False
        try:
            dx = np.linalg.solve(J, -R)
        except np.linalg.LinAlgError:
            return x, it, False
        norm, step = np.linalg.norm(R), 1.0
        for _ in range(BACKTRACK):
            Rn, Jn = fun(x + step * dx)
            if np.linalg.norm(Rn) <= norm or np.linalg.norm(step * dx, np.inf) <= tol * (1 + np.linalg.norm(x, np.inf)):
                break
            step /= 2
        x, R, J = x + step * dx, Rn, Jn
        if np.linalg.norm(step * dx, np.inf) <= tol * (1 + np.linalg.norm(x, np.inf)):
            return x, it, bool(np.all(np.isfinite(R)))
    return x, max_iter, False


def linear_guess(system: BalanceSystem, Omega: float, Q0: float, coeffs: np.ndarray) -> np.ndarray:
    """The linear response ``c(1) = H1(j Omega) U(1)``, ``U(1) = -j Q0/2``, in the real layout."""
    Lv, Bv = system.linear(coeffs, np.array([1j * Omega]))
    c = np.zeros(system.H + 1, dtype=complex)
    c[1] = -0.5j * Q0 * Bv[0] / Lv[0]
    return system.to_real(c)


def series_guess(system: BalanceSystem, values: dict[str, float], Omega: float, Q0: float, *,
                 order: int = SERIES_ORDER) -> tuple[np.ndarray, float]:
    """The Volterra series ``c(0..min(H, order))`` truncated at ``order`` (real layout) and its convergence ratio.

    The ratio is :func:`volterra_sym.convergence_ratio` of the orders of ``c(1)``: ``< 1`` where the
    series converges (``inf`` when it cannot be estimated, e.g. a linear ODE: the series is then exact).
    The coefficients are the deviation ``y`` of ``system.ode`` itself (no equilibrium added).
    """
    ode = system.ode
    prog = harmonic_program(ode, order)
    top = min(system.H, order)
    keys = [(n, m) for (n, m), e in sorted(prog.outputs.items()) if 0 <= m <= top and e != 0]
    env = {p: np.asarray(complex(values[p.name])) for p in ode.params}
    env[OMEGA], env[Q0_SYMBOL] = np.asarray(complex(Omega)), np.asarray(complex(Q0))
    out = prog.pruned(keys).evaluate(env, complex) if keys else {}
    c = np.zeros(system.H + 1, dtype=complex)
    for (n, m) in keys:
        c[m] += complex(out[(n, m)])
    first = [n for n, m in keys if m == 1]
    per_order = np.array([complex(out.get((n, 1), 0.0)) for n in range(1, order + 1)])
    ratio = float(convergence_ratio(per_order, tuple(first))) if len(first) > 1 else math.inf
    return system.to_real(c), ratio
