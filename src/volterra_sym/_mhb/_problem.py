"""One balance problem: an ODE with numeric values, a forcing, and the parameter being varied.

:class:`BalanceProblem` validates the user's arguments once (every error names its argument)
and turns :class:`~._fourier.BalanceSystem` into the functions the solvers need: the residual on
the unknowns that are kept (all harmonics ``0..H``, or the odd ones), with its Jacobian and its
derivative in the continuation parameter, and the stability of a solution.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import sympy as sp

from ..errors import ModelError, VolterraError
from .._model import PolynomialODE
from .._validation import check_positive_int, check_real
from ._fourier import MAX_H, BalanceSystem, balance_system
from ._newton import linear_guess, newton
from ._stability import hill_exponents, hill_matrices

__all__ = ["BalanceProblem", "Analysis", "real_number"]


def real_number(value: object, name: str, *, positive: bool = False) -> float:
    """``value`` as a finite real float, or a :class:`VolterraError` naming ``name``."""
    return check_real(value, name, positive=positive)


def _values(ode: PolynomialODE, values: object) -> dict[str, float]:
    if not isinstance(values, Mapping):
        raise ModelError(f"`values` must be a mapping parameter name -> number; got {type(values).__name__}")
    names = [p.name for p in ode.params]
    out: dict[str, float] = {}
    for key, val in values.items():
        name = key.name if isinstance(key, sp.Symbol) else key
        if name not in names:
            raise ModelError(f"`values` has an unknown parameter {key!r}; the parameters are {names}")
        out[name] = real_number(val, f"values[{name!r}]")
    missing = [n for n in names if n not in out]
    if missing:
        raise ModelError(f"`values` lacks the parameter(s) {', '.join(missing)}; give a number for each")
    return out


@dataclass(frozen=True)
class Analysis:
    """Stability of one solution by Hill's method."""

    exponents: np.ndarray  #: the ``n`` Floquet exponents, decreasing real part
    multipliers: np.ndarray  #: ``exp(exponents T)``
    stable: bool  #: every exponent has a negative real part
    even_sign: float  #: sign of det of the even-harmonic Jacobian block (odd solutions), else nan


class BalanceProblem:
    """The balance equations of ``ode`` at ``values``, ``Omega``, ``Q0``, varied in ``parameter``."""

    def __init__(self, ode: PolynomialODE, values: Mapping, Omega: float, Q0: float, H: int, *,
                 parameter: str = "Omega", odd: bool | None = None) -> None:
        if not isinstance(ode, PolynomialODE):
            raise ModelError(f"`ode` must be a PolynomialODE; got {type(ode).__name__}")
        self.system: BalanceSystem = balance_system(ode, check_positive_int(H, "H", maximum=MAX_H))
        self.values = _values(ode, values)
        self.Omega = real_number(Omega, "Omega", positive=True)
        self.Q0 = real_number(Q0, "Q0")
        self.parameter = self.system.check_param(parameter)
        if odd is None:
            odd = self.system.odd
        elif not isinstance(odd, bool):
            raise VolterraError(f"`odd` must be True, False or None (detect); got {odd!r}")
        elif odd and not self.system.odd:
            raise VolterraError("`odd=True` needs every term odd in (y, u) (`ode.is_odd`): an even term "
                                "creates even harmonics, so the odd ones alone cannot balance it")
        self.odd = odd
        self.idx = self.system.indices(odd)
        self.even = np.setdiff1d(np.arange(self.system.size), self.idx) if odd else None
        self._kept = np.ix_(self.idx, self.idx)
        self._even_block = np.ix_(self.even, self.even) if odd else None
        self._fixed = self.system.coefficients(self.values)  # the coefficients unless a parameter varies

    def coefficients(self, values: dict[str, float]) -> np.ndarray:
        """Numeric coefficients at ``values`` (cached when the continuation is in Omega or Q0)."""
        return self.system.coefficients(values) if self.parameter in self.system.names else self._fixed

    # ------------------------------------------------------------ points
    def at(self, lam: float) -> tuple[float, float, dict[str, float]]:
        """``(Omega, Q0, values)`` with the continuation parameter set to ``lam``."""
        Omega, Q0, values = self.Omega, self.Q0, self.values
        if self.parameter == "Omega":
            Omega = lam
        elif self.parameter == "Q0":
            Q0 = lam
        else:
            values = {**values, self.parameter: lam}
        return Omega, Q0, values

    @property
    def start(self) -> float:
        """The continuation parameter's value at the given point."""
        return self.at_value(self.parameter)

    def at_value(self, name: str) -> float:
        return {"Omega": self.Omega, "Q0": self.Q0}.get(name, self.values.get(name))

    def full(self, xr: np.ndarray) -> np.ndarray:
        """The real layout of every harmonic from the kept unknowns."""
        x = np.zeros(self.system.size)
        x[self.idx] = xr
        return x

    def fun(self, xr: np.ndarray, lam: float):
        """``(R, J_x, dR/dlam)`` on the kept unknowns."""
        Omega, Q0, values = self.at(lam)
        if not Omega > 0:
            return np.full(len(xr), np.nan), np.eye(len(xr)), np.zeros(len(xr))
        S = self.system
        grad = S.coefficient_gradient(values, self.parameter) if self.parameter in S.names else None
        ev = S.evaluate(self.full(xr), Omega, Q0, self.coefficients(values), param=self.parameter, grad=grad)
        i = self.idx
        return ev.residual[i], ev.jacobian[self._kept], ev.dparam[i]

    def solve(self, lam: float, x0: np.ndarray | None = None) -> tuple[np.ndarray, int, bool]:
        """Newton at fixed ``lam`` from ``x0`` (kept unknowns) or from the linear response."""
        Omega, Q0, values = self.at(lam)
        if x0 is None:
            x0 = linear_guess(self.system, Omega, Q0, self.coefficients(values))[self.idx]

        def f(xr):
            R, J, _ = self.fun(xr, lam)
            return R, J
        return newton(f, x0)

    def analyse(self, xr: np.ndarray, lam: float) -> Analysis:
        """Hill exponents, multipliers and stability of the solution ``xr`` at ``lam``."""
        Omega, Q0, values = self.at(lam)
        S, x = self.system, self.full(xr)
        coeffs = self.coefficients(values)
        A = hill_matrices(S, x, Omega, Q0, coeffs)
        ex, _ = hill_exponents(S, x, Omega, Q0, coeffs, parity=self.odd, matrices=A)
        sign = math.nan
        if self.even is not None:  # A[0] is the balance Jacobian over every harmonic
            sign = float(np.linalg.slogdet(A[0][self._even_block])[0])
        return Analysis(ex, np.exp(ex * 2 * np.pi / Omega), bool(np.all(ex.real < 0)), sign)

    def residual_norm(self, xr: np.ndarray, lam: float) -> float:
        """Largest residual component over every harmonic ``0..H`` (also the ones not kept)."""
        Omega, Q0, values = self.at(lam)
        S = self.system
        return float(np.max(np.abs(S.evaluate(self.full(xr), Omega, Q0, self.coefficients(values),
                                              jacobian=False).residual)))
