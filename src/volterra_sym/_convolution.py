"""The harmonic recursion: a 2-D convolution over (order, harmonic), in any algebra.

For ``u = Q0 sin(Omega t)`` each monomial's contribution to ``c_n(m)`` is a
convolution, over orders and harmonics, of the lower orders' contributions
(:mod:`volterra_sym._harmonics` states the formula). The recursion is the same
whatever its values are; only the arithmetic differs:

* :func:`~volterra_sym._harmonics.harmonic_program` runs it on sympy expressions and
  names every table entry (a straight-line :class:`~volterra_sym._program.Program`
  shared with code generation);
* :mod:`volterra_sym._expansion` runs it on exact sparse polynomials (the expanded
  closed forms).

An *algebra* supplies the values, as the methods of :class:`Algebra` describe;
:class:`Convolution` holds the tables and advances them one order at a time.
"""

from __future__ import annotations

from typing import Any, Protocol

import sympy as sp

from ._model import Monomial, PolynomialODE
from ._probing import _factor_list as factor_list

__all__ = ["OMEGA", "Q0", "input_coeff", "Algebra", "Convolution"]

#: Forcing frequency (rad/s) and amplitude symbols used by every harmonic expression.
OMEGA = sp.Symbol("Omega", real=True)
Q0 = sp.Symbol("Q0", real=True)


def input_coeff(k: int) -> sp.Expr:
    """``U_k`` of ``Q0 sin(Omega t)``: ``-j Q0/2`` at ``k = +1`` and ``+j Q0/2`` at ``k = -1``."""
    return -sp.I * Q0 / 2 if k == 1 else sp.I * Q0 / 2


class Algebra(Protocol):
    """The values a :class:`Convolution` computes with (sympy expressions, exact polynomials, ...)."""

    zero: Any

    def is_zero(self, value: Any) -> bool:
        """Whether ``value`` is (structurally) zero."""

    def inverse(self, m: int) -> Any:
        """``1/L(j m Omega)``."""

    def drive(self, m: int) -> Any:
        """The order-1 source ``B(j m Omega) U_m`` (``m = +-1``)."""

    def input(self, m: int, d: int) -> Any:
        """The input factor ``(j m Omega)**d U_m`` of ``D^d u`` (``m = +-1``)."""

    def derivative(self, m: int, d: int, value: Any) -> Any:
        """The output factor ``(j m Omega)**d value`` of ``D^d y`` (``d >= 1``)."""

    def coefficient(self, index: int, mono: Monomial) -> Any:
        """The coefficient of monomial ``index``."""

    def total(self, terms: list) -> Any:
        """The sum of a non-empty list of values."""

    def name(self, label: str, value: Any) -> Any:
        """``value`` recorded under ``label`` (a program assignment), or ``value`` itself."""

    def conjugate(self, value: Any) -> Any:
        """The complex conjugate (only used with ``conjugate=True``)."""


class Convolution:
    """Tables of the recursion for one ODE in one algebra, advanced order by order.

    Attributes
    ----------
    Y : dict
        ``(n, m) -> c_n(m)`` for the orders done so far (``|m| <= n``, ``m = n mod 2``).

    Parameters
    ----------
    conjugate : bool
        Negative harmonics as conjugates of positive ones (real parameters and ``Omega``).
    share : bool
        Monomials whose first ``r`` factors agree share their partial-product table
        (the program keeps one table per monomial: its names are part of generated code).
    """

    def __init__(self, ode: PolynomialODE, algebra: Algebra, *, conjugate: bool = False, share: bool = False) -> None:
        self.ode, self.alg, self.conjugate, self.share = ode, algebra, conjugate, share
        self.factors = [factor_list(mono) for mono in ode.monomials]
        self.kinds = sorted({f for fl in self.factors for f in fl})
        self.F: dict[tuple[str, int], dict[tuple[int, int], Any]] = {f: {} for f in self.kinds}
        # partial products over the first r >= 2 factors of a monomial, by table key
        self.P: dict[Any, dict[tuple[int, int], Any]] = {}
        self.Y: dict[tuple[int, int], Any] = {}
        self._done: set = set()  # (table key, order) pairs computed
        self.order = 0

    def harmonics_of(self, n: int) -> list[int]:
        """The harmonics of order ``n``; with ``conjugate`` the positive ones first."""
        ms = list(range(-n, n + 1, 2))
        if self.conjugate:  # negative harmonics read their positive partners: do those first
            ms.sort(key=lambda m: (m < 0, abs(m)))
        return ms

    def advance(self) -> int:
        """Compute the next order ``n`` (partial products, ``c_n(m)``, factor series); return ``n``."""
        n = self.order + 1
        self._partial_products(n)
        self._contributions(n)
        self._factor_series(n)
        self.order = n
        return n

    def _key(self, mi: int, r: int):
        return ("shared", tuple(self.factors[mi][:r])) if self.share else (mi, r)

    def _partial_products(self, n: int) -> None:
        alg = self.alg
        for mi, factors in enumerate(self.factors):
            for r in range(2, min(len(factors), n) + 1):
                key = self._key(mi, r)
                if (key, n) in self._done:
                    continue  # a shared table already done at this order
                self._done.add((key, n))
                table = self.P.setdefault(key, {})
                prev = self.F[factors[0]] if r == 2 else self.P[self._key(mi, r - 1)]
                fr = self.F[factors[r - 1]]
                for m in self.harmonics_of(n):
                    if self.conjugate and m < 0:
                        pos = table.get((n, -m))
                        table[(n, m)] = alg.conjugate(pos) if pos is not None and not alg.is_zero(pos) else alg.zero
                        continue
                    terms = [
                        v1 * v2
                        for (n1, m1), v1 in prev.items()
                        if n1 < n
                        and (v2 := fr.get((n - n1, m - m1))) is not None
                        and not alg.is_zero(v2)
                        and not alg.is_zero(v1)
                    ]
                    if terms:
                        table[(n, m)] = alg.name(f"P{mi}_{r}_{n}_{mname(m)}", alg.total(terms))

    def _contributions(self, n: int) -> None:
        alg = self.alg
        for m in self.harmonics_of(n):
            if self.conjugate and m < 0:
                pos = self.Y[(n, -m)]
                self.Y[(n, m)] = alg.conjugate(pos) if not alg.is_zero(pos) else alg.zero
                continue
            acc = alg.drive(m) if n == 1 else alg.zero
            for mi, mono in enumerate(self.ode.monomials):
                table = self.P.get(self._key(mi, len(self.factors[mi])), {})
                if (n, m) in table:
                    acc = acc - alg.coefficient(mi, mono) * table[(n, m)]
            self.Y[(n, m)] = alg.name(f"Y_{n}_{mname(m)}", alg.inverse(m) * acc) if not alg.is_zero(acc) else alg.zero

    def _factor_series(self, n: int) -> None:
        alg = self.alg
        for kind, d in self.kinds:
            for m in self.harmonics_of(n):
                if kind == "y":
                    val = alg.derivative(m, d, self.Y[(n, m)]) if d else self.Y[(n, m)]
                elif n == 1:
                    val = alg.input(m, d)
                else:
                    continue
                if not alg.is_zero(val):
                    self.F[(kind, d)][(n, m)] = val


def mname(m: int) -> str:
    """``m`` in a program name: ``3`` or ``m3`` for ``-3``."""
    return str(m) if m >= 0 else f"m{-m}"
