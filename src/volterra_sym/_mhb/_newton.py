"""Newton's method for the balance equations, started from the linear response.

The balance residual is a polynomial in the real Fourier coefficients, with the exact
Jacobian of :mod:`._fourier`; Newton therefore converges quadratically near a regular
solution. A step that does not reduce the residual is halved (at most :data:`BACKTRACK`
times): far from a solution the first full steps of a hardening oscillator overshoot.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ._fourier import BalanceSystem

__all__ = ["newton", "linear_guess", "BACKTRACK"]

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
