"""The harmonic recursion: a convolution over (order, harmonic), in any algebra.

For a line-spectrum input each monomial's contribution to ``c_n(m)`` is a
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

One recursion for every model the engine takes:

* **harmonics** are integers ``m`` (one tone, ``u = Q0 sin(Omega t)``: the order-1
  *lines* are ``m = +-1``) or multi-indices ``(m_1, ..., m_K)`` (``K`` tones: the
  lines are ``+-e_k``, the frequency ``m.Omega = sum_k m_k Omega_k``); any finite set
  of order-1 lines closed under negation works (a periodic input with ``R`` harmonics
  has the lines ``+-1..+-R``). The harmonics of order ``n`` are the ``n``-fold sums
  of lines.
* **outputs**: a :class:`~volterra_sym._model.PolynomialODE` is one equation in one
  output; a system (``PolynomialSystem``) has ``p`` equations whose nonlinear terms
  are summed per equation and solved together by the algebra
  (:meth:`Algebra.solve`: ``L(j m.Omega)^{-1}`` applied to the ``p`` sums).

Factors of a monomial are keyed ``("y", i, d)`` (``D^d y_i``) and ``("u", j, d)``
(``D^d u_j``); a single equation has the one channel ``0``.
"""

from __future__ import annotations

from typing import Any, Protocol, Sequence, Union

import sympy as sp

from ._model import Monomial, PolynomialODE

__all__ = ["OMEGA", "Q0", "input_coeff", "Algebra", "Convolution", "Harmonic", "mname", "is_negative", "add_harmonics", "negate_harmonic",
           "factors_of", "equations_of"]

#: Forcing frequency (rad/s) and amplitude symbols used by every harmonic expression.
OMEGA = sp.Symbol("Omega", real=True)
Q0 = sp.Symbol("Q0", real=True)

#: A harmonic: an integer (one tone) or a tuple of integers (one entry per tone).
Harmonic = Union[int, tuple]


def input_coeff(k: int) -> sp.Expr:
    """``U_k`` of ``Q0 sin(Omega t)``: ``-j Q0/2`` at ``k = +1`` and ``+j Q0/2`` at ``k = -1``."""
    return -sp.I * Q0 / 2 if k == 1 else sp.I * Q0 / 2


def add_harmonics(a: Harmonic, b: Harmonic) -> Harmonic:
    """``a + b`` for integer harmonics or multi-indices."""
    return a + b if isinstance(a, int) else tuple(x + y for x, y in zip(a, b))


def negate_harmonic(a: Harmonic) -> Harmonic:
    """``-a`` for an integer harmonic or a multi-index."""
    return -a if isinstance(a, int) else tuple(-x for x in a)


def is_negative(m: Harmonic) -> bool:
    """Whether ``m`` is a "negative" harmonic: ``m < 0``, or its first nonzero entry is."""
    if isinstance(m, int):
        return m < 0
    return next((x < 0 for x in m if x), False)


def mname(m: Harmonic) -> str:
    """``m`` in a program name: ``3`` or ``m3`` for ``-3``; a multi-index joins its entries with ``_``."""
    if not isinstance(m, int):
        return "_".join(mname(x) for x in m)
    return str(m) if m >= 0 else f"m{-m}"


def factors_of(mono: Any) -> tuple[tuple[str, int, int], ...]:
    """Factors of a monomial in their fixed block order: output factors, then input factors."""
    if isinstance(mono, Monomial):
        return tuple(("y", 0, d) for d in mono.y_orders) + tuple(("u", 0, e) for e in mono.u_orders)
    return tuple(mono.factors)


def equations_of(model: Any) -> tuple[tuple[Any, ...], ...]:
    """The nonlinear monomials per equation: one equation for a :class:`PolynomialODE`."""
    return (model.monomials,) if isinstance(model, PolynomialODE) else tuple(model.monomials)


class Algebra(Protocol):
    """The values a :class:`Convolution` computes with (sympy expressions, exact polynomials, ...)."""

    zero: Any

    def is_zero(self, value: Any) -> bool:
        """Whether ``value`` is (structurally) zero."""

    def solve(self, m: Harmonic, sums: list) -> list:
        """``L(j m.Omega)^{-1}`` applied to the per-equation sums (one equation: ``[sums[0]/L]``)."""

    def drive(self, i: int, m: Harmonic) -> Any:
        """The order-1 source of equation ``i`` at line ``m``: ``sum_j B_ij(j m.Omega) U_j(m)``."""

    def input(self, j: int, m: Harmonic, d: int) -> Any:
        """The input factor ``(j m.Omega)**d U_j(m)`` of ``D^d u_j`` at line ``m``."""

    def derivative(self, m: Harmonic, d: int, value: Any) -> Any:
        """The output factor ``(j m.Omega)**d value`` of ``D^d y_i`` (``d >= 1``)."""

    def coefficient(self, index: int, mono: Monomial) -> Any:
        """The coefficient of monomial ``index``."""

    def total(self, terms: list) -> Any:
        """The sum of a non-empty list of values."""

    def name(self, label: str, value: Any) -> Any:
        """``value`` recorded under ``label`` (a program assignment), or ``value`` itself."""

    def conjugate(self, value: Any) -> Any:
        """The complex conjugate (only used with ``conjugate=True``)."""


class Convolution:
    """Tables of the recursion for one model in one algebra, advanced order by order.

    Attributes
    ----------
    outputs : list of dict
        Per output ``i``: ``(n, m) -> c_{i,n}(m)`` for the orders done so far.
    Y : dict
        ``outputs[0]`` (the output of a single equation).

    Parameters
    ----------
    model : PolynomialODE or PolynomialSystem
    algebra : Algebra
    conjugate : bool
        Negative harmonics as conjugates of positive ones (real parameters and ``Omega``).
    share : bool
        Monomials whose first ``r`` factors agree share their partial-product table
        (the program keeps one table per monomial: its names are part of generated code).
    lines : sequence of harmonics, optional
        The order-1 harmonics of the input, closed under negation (default ``(-1, 1)``:
        one tone).
    """

    def __init__(self, model: Any, algebra: Algebra, *, conjugate: bool = False, share: bool = False,
                 lines: Sequence[Harmonic] = (-1, 1)) -> None:
        self.model, self.alg, self.conjugate, self.share = model, algebra, conjugate, share
        self.equations = equations_of(model)
        self.monomials = [(i, mono) for i, monos in enumerate(self.equations) for mono in monos]
        self.factors = [list(factors_of(mono)) for _, mono in self.monomials]
        self.kinds = sorted({f for fl in self.factors for f in fl})
        self.F: dict[tuple[str, int, int], dict[tuple[int, Harmonic], Any]] = {f: {} for f in self.kinds}
        # partial products over the first r >= 2 factors of a monomial, by table key
        self.P: dict[Any, dict[tuple[int, Harmonic], Any]] = {}
        self.outputs: list[dict[tuple[int, Harmonic], Any]] = [{} for _ in self.equations]
        self.Y = self.outputs[0]
        self._done: set = set()  # (table key, order) pairs computed
        self._sets: dict[int, list] = {1: sorted(set(lines))}
        self.order = 0

    def harmonics_of(self, n: int) -> list[Harmonic]:
        """The harmonics of order ``n``; with ``conjugate`` the positive ones first."""
        while n not in self._sets:
            k = max(self._sets)
            self._sets[k + 1] = sorted({add_harmonics(a, b) for a in self._sets[k] for b in self._sets[1]})
        ms = list(self._sets[n])
        if self.conjugate:  # negative harmonics read their positive partners: do those first
            ms.sort(key=lambda m: (is_negative(m), negate_harmonic(m) if is_negative(m) else m))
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
                    if self.conjugate and is_negative(m):
                        pos = table.get((n, negate_harmonic(m)))
                        table[(n, m)] = alg.conjugate(pos) if pos is not None and not alg.is_zero(pos) else alg.zero
                        continue
                    terms = [
                        v1 * v2
                        for (n1, m1), v1 in prev.items()
                        if n1 < n
                        and (v2 := fr.get((n - n1, add_harmonics(m, negate_harmonic(m1))))) is not None
                        and not alg.is_zero(v2)
                        and not alg.is_zero(v1)
                    ]
                    if terms:
                        table[(n, m)] = alg.name(f"P{mi}_{r}_{n}_{mname(m)}", alg.total(terms))

    def _label(self, i: int, n: int, m: Harmonic) -> str:
        return f"Y_{n}_{mname(m)}" if len(self.outputs) == 1 else f"Y{i}_{n}_{mname(m)}"

    def _contributions(self, n: int) -> None:
        alg = self.alg
        for m in self.harmonics_of(n):
            if self.conjugate and is_negative(m):
                for Y in self.outputs:
                    pos = Y[(n, negate_harmonic(m))]
                    Y[(n, m)] = alg.conjugate(pos) if not alg.is_zero(pos) else alg.zero
                continue
            sums = [alg.drive(i, m) if n == 1 else alg.zero for i in range(len(self.outputs))]
            for mi, (i, mono) in enumerate(self.monomials):
                table = self.P.get(self._key(mi, len(self.factors[mi])), {})
                if (n, m) in table:
                    sums[i] = sums[i] - alg.coefficient(mi, mono) * table[(n, m)]
            if all(alg.is_zero(v) for v in sums):
                values = [alg.zero] * len(sums)
            else:
                values = alg.solve(m, sums)
            for i, (Y, v) in enumerate(zip(self.outputs, values)):
                Y[(n, m)] = alg.name(self._label(i, n, m), v) if not alg.is_zero(v) else alg.zero

    def _factor_series(self, n: int) -> None:
        alg = self.alg
        for kind, ch, d in self.kinds:
            for m in self.harmonics_of(n):
                if kind == "y":
                    val = self.outputs[ch][(n, m)]
                    val = alg.derivative(m, d, val) if d else val
                elif n == 1:
                    val = alg.input(ch, m, d)
                else:
                    continue
                if not alg.is_zero(val):
                    self.F[(kind, ch, d)][(n, m)] = val
