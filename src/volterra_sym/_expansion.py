"""Exact expansion of the harmonic contributions ``c_n(m)`` into polynomials.

The expanded closed forms (``HarmonicSeries.contribution``, and the factored low-order
forms that code generation prints, :mod:`~volterra_sym.codegen._explicit`) are
polynomials in ``G_k = 1/L(j k Omega)``, ``Omega``, ``Q0`` and the parameters. They
are computed here, once for the whole package, by running the harmonic recursion
(:mod:`volterra_sym._convolution`) on exact sparse polynomials.

Two changes of variables keep the arithmetic cheap and exact:

* ``q = j Q0/2`` and ``w = j Omega``: the forcing ``U_{+-1} = -+q`` and the derivative
  factors ``(j m Omega)^d = m^d w^d`` are then free of ``j``, so the coefficients live
  in the smallest ground domain of the model's own numbers (integers for every
  oscillator in ``derivations/``), decided explicitly by :func:`ground_domain`;
* a monomial is one Python integer, the exponents packed in fixed-width bit fields
  wide enough never to carry (:class:`Layout`): multiplying monomials is adding
  integers.

A coefficient that is not polynomial in the parameters (``a/(1 + k)``) becomes a
generator of its own and is substituted back when a polynomial is turned into a
sympy expression (:meth:`Expansion.expression`).
"""

from __future__ import annotations

from functools import cmp_to_key
from typing import Iterable, Mapping

import sympy as sp
from sympy.polys.domains import EX, QQ, QQ_I, ZZ, ZZ_I
from sympy.polys.domains.domain import Domain

from ._convolution import OMEGA, Q0, Convolution
from .errors import OrderError
from ._model import S, Monomial, PolynomialODE
from ._symbols import inverse_symbol

__all__ = ["Poly", "Layout", "ground_domain", "Expansion"]


class Poly:
    """A sparse polynomial: ``{packed monomial: coefficient}`` with no zero coefficients."""

    __slots__ = ("terms",)

    def __init__(self, terms: dict) -> None:
        self.terms = terms

    def __bool__(self) -> bool:
        return bool(self.terms)

    def __len__(self) -> int:
        return len(self.terms)

    def __add__(self, other: "Poly") -> "Poly":
        return Poly.sum([self, other])

    def __neg__(self) -> "Poly":
        return Poly({k: -c for k, c in self.terms.items()})

    def __sub__(self, other: "Poly") -> "Poly":
        return Poly.sum([self, -other])

    def __mul__(self, other: "Poly") -> "Poly":
        a, b = self.terms, other.terms
        if len(a) < len(b):
            a, b = b, a
        if len(b) == 1:  # the ground domains are integral domains: no product vanishes
            ((kb, cb),) = b.items()
            return Poly({ka + kb: ca * cb for ka, ca in a.items()})
        out: dict = {}
        get = out.get
        for kb, cb in b.items():
            for ka, ca in a.items():
                k = ka + kb
                v = get(k)
                out[k] = ca * cb if v is None else v + ca * cb
        return Poly({k: v for k, v in out.items() if v})

    @staticmethod
    def sum(polys: Iterable["Poly"]) -> "Poly":
        """The sum of ``polys`` in one pass (cancelled terms dropped)."""
        out: dict = {}
        get = out.get
        for p in polys:
            for k, c in p.terms.items():
                v = get(k)
                out[k] = c if v is None else v + c
        return Poly({k: v for k, v in out.items() if v})


class Layout:
    """Variables of a polynomial and their packing: exponent ``e_i`` of variable ``i`` at bit ``i * width``.

    ``width`` must exceed the bit length of every exponent that can occur, so that adding
    packed monomials adds exponents field by field without carries.
    """

    def __init__(self, variables: list, width: int) -> None:
        self.variables = list(variables)
        self.width = width
        self.mask = (1 << width) - 1
        self.index = {v: i for i, v in enumerate(self.variables)}

    def monomial(self, exponents: Mapping) -> int:
        """The packed monomial ``prod v**e`` for ``exponents = {variable: e}``."""
        return sum(int(e) << (self.index[v] * self.width) for v, e in exponents.items())

    def exponents(self, key: int) -> list[tuple[int, int]]:
        """``[(variable index, exponent), ...]`` of a packed monomial (nonzero exponents)."""
        out, i = [], 0
        while key:
            e = key & self.mask
            if e:
                out.append((i, e))
            key >>= self.width
            i += 1
        return out


def ground_domain(numbers: Iterable[sp.Expr]) -> Domain:
    """The smallest of ``ZZ, QQ, ZZ_I, QQ_I`` holding every number (floats count as rationals), else ``EX``."""
    parts = []
    for x in numbers:
        re, im = sp.sympify(x).as_real_imag()
        parts.append((re, im))
    if all(p.is_Rational or p.is_Float for pair in parts for p in pair):
        gaussian = any(im != 0 for _, im in parts)
        integer = all(p.is_Integer for pair in parts for p in pair)
        if gaussian:
            return ZZ_I if integer else QQ_I
        return ZZ if integer else QQ
    return EX


def _polynomial_terms(expr: sp.Expr, params: tuple) -> list[tuple[tuple[int, ...], sp.Expr]] | None:
    """``expr`` as ``[(exponents of params, number), ...]``, or ``None`` when not polynomial in them."""
    expr = sp.sympify(expr)
    if not expr.free_symbols:
        return [((0,) * len(params), expr)] if expr != 0 else []
    if not params or not expr.is_polynomial(*params):
        return None
    terms = sp.Poly(expr, *params).terms()
    return terms if all(c.is_number for _, c in terms) else None


class _RingAlgebra:
    """The recursion's values as :class:`Poly` in ``G_k``, ``w = j Omega``, ``q = j Q0/2``, parameters."""

    def __init__(self, ode: PolynomialODE, order: int) -> None:
        params = tuple(ode.params)
        w, q = sp.Dummy("w"), sp.Dummy("q")
        mono = {i: _polynomial_terms(mo.coeff, params) for i, mo in enumerate(ode.monomials)}
        bcoeffs = {d: c for (d,), c in sp.Poly(sp.expand(ode.B), S).terms() if c != 0}
        bterms = {d: _polynomial_terms(c, params) for d, c in bcoeffs.items()}
        lterms = [_polynomial_terms(c, params) for c in sp.Poly(sp.expand(ode.L), S).coeffs()]
        # coefficients not polynomial in the parameters: generators of their own
        symbolic = [mo.coeff for i, mo in enumerate(ode.monomials) if mono[i] is None]
        symbolic += [c for d, c in bcoeffs.items() if bterms[d] is None]
        self.generators = {sp.Dummy(f"kappa{i}"): c for i, c in enumerate(dict.fromkeys(symbolic))}
        known = [ts for ts in [*mono.values(), *bterms.values(), *lterms] if ts is not None]
        self.domain = ground_domain(c for ts in known for _, c in ts)
        #: every coefficient (of L too) a polynomial in the parameters with Gaussian-rational numbers
        self.exact = self.domain != EX and not self.generators and all(ts is not None for ts in lterms)
        self.gens = {m: inverse_symbol(m) for m in range(-order, order + 1)}
        # a term of c_n is a tree of at most 2n - 1 recursion nodes (every monomial has degree >= 2);
        # each node brings one G and at most `degree` powers of w, of q and of each parameter
        degree = max([1, *bcoeffs, *(sum(mo.y_orders) + sum(mo.u_orders) for mo in ode.monomials),
                      *(sum(e) for ts in known for e, _ in ts)])
        width = (2 * order * degree).bit_length() + 1
        self.layout = Layout([*self.gens.values(), w, q, *params, *self.generators], width)
        self.w, self.q, self.params = w, q, params
        back = {c: g for g, c in self.generators.items()}
        self._coeff = {i: self._from_terms(ts, back.get(ode.monomials[i].coeff)) for i, ts in mono.items()}
        self._b = {d: self._from_terms(ts, back.get(bcoeffs[d])) for d, ts in bterms.items()}
        self.zero = Poly({})

    def _from_terms(self, terms, generator) -> Poly:
        if terms is None:
            return Poly({self.layout.monomial({generator: 1}): self.domain.one})
        conv = self.domain.from_sympy
        return Poly({self.layout.monomial(dict(zip(self.params, e))): conv(c) for e, c in terms})

    def _term(self, coeff: int, **exponents: int) -> Poly:
        key = self.layout.monomial({getattr(self, v): e for v, e in exponents.items()})
        return Poly({key: self.domain.convert(coeff)})

    def is_zero(self, value: Poly) -> bool:
        return not value.terms

    def inverse(self, m: int) -> Poly:
        return Poly({self.layout.monomial({self.gens[m]: 1}): self.domain.one})

    def solve(self, m: int, sums: list) -> list:
        return [self.inverse(m) * sums[0]]

    def drive(self, i: int, m: int) -> Poly:
        return Poly.sum(b * self._term(-m * m**d, w=d, q=1) for d, b in self._b.items())

    def input(self, j: int, m: int, d: int) -> Poly:
        return self._term(-m * m**d, w=d, q=1)  # U_m = -m q

    def derivative(self, m: int, d: int, value: Poly) -> Poly:
        return value * self._term(m**d, w=d)

    def coefficient(self, index: int, mono: Monomial) -> Poly:
        return self._coeff[index]

    def total(self, terms: list) -> Poly:
        return Poly.sum(terms)

    def name(self, label: str, value: Poly) -> Poly:
        return value

    def conjugate(self, value: Poly) -> Poly:  # pragma: no cover - expansions never use conjugate=True
        raise NotImplementedError("expansions run without conjugate=True")


class Expansion:
    """The exact ``c_n(m)`` of an ODE as :class:`Poly`, computed order by order on demand.

    Parameters
    ----------
    ode : PolynomialODE
    order : int
        The highest order that may be asked for.
    max_terms : int, optional
        Refuse (:class:`~volterra_sym.errors.OrderError`) to compute an order whose
        contributions, extrapolated from the growth of the orders already done, would
        hold more terms than this in total (the time grows with the terms).
    """

    def __init__(self, ode: PolynomialODE, order: int, *, max_terms: int | None = None) -> None:
        self.ode, self.order, self.max_terms = ode, order, max_terms
        self.algebra = _RingAlgebra(ode, order)
        self.convolution = Convolution(ode, self.algebra, share=True)
        self.sizes: dict[int, int] = {}  # order -> terms of all its c_n(m)

    def _advance(self) -> None:
        n = self.convolution.order + 1
        predicted = self.predicted_terms(n)
        if self.max_terms is not None and predicted > self.max_terms:
            done = ", ".join(f"{k}: {v}" for k, v in self.sizes.items() if v)
            raise OrderError(
                f"the expanded contributions of order {n} would hold about {predicted:.2g} terms (terms by order "
                f"so far: {done}), more than the {self.max_terms} that expand in a few minutes; ask for a lower "
                "`order`, for form='nested', or for numbers (harmonic_value, compile_module)"
            )
        self.convolution.advance()
        self.sizes[n] = sum(len(v) for (k, _), v in self.convolution.Y.items() if k == n)

    def predicted_terms(self, n: int) -> float:
        """Terms of order ``n`` extrapolated geometrically from the last two nonzero orders done (0 if unknown)."""
        nonzero = [(k, v) for k, v in self.sizes.items() if v]
        if len(nonzero) < 2:
            return 0.0
        (a, sa), (b, sb) = nonzero[-2:]
        return sb * (sb / sa) ** ((n - b) / (b - a))

    @property
    def exact(self) -> bool:
        """Whether every coefficient is a polynomial in the parameters with Gaussian-rational numbers."""
        return self.algebra.exact

    @property
    def done(self) -> int:
        """The highest order computed so far."""
        return self.convolution.order

    def polynomial(self, n: int, m: int) -> Poly:
        """``c_n(m)`` (the zero polynomial where it vanishes); computes the orders up to ``n``."""
        if n > self.order:
            raise ValueError(f"order {n} beyond the expansion's {self.order}")  # pragma: no cover - internal
        while self.convolution.order < n:
            self._advance()
        return self.convolution.Y.get((n, m), self.algebra.zero)

    def expression(self, poly: Poly, inverse: Mapping[int, sp.Expr] | None = None) -> sp.Expr:
        """``poly`` as a sympy expression in ``Omega``, ``Q0``, the parameters and ``G_k``.

        ``inverse`` replaces ``G_k`` by ``inverse[k]`` (e.g. ``H_1(j k Omega)/B(j k Omega)``);
        by default the symbols :func:`~volterra_sym._symbols.inverse_symbol` stay. The
        result is the canonical sympy expression (as ``sympy.Add``/``sympy.Mul`` build it).
        """
        alg, layout = self.algebra, self.algebra.layout
        bases = list(layout.variables)
        for k, g in alg.gens.items():
            bases[layout.index[g]] = inverse[k] if inverse is not None else g
        for gen, value in alg.generators.items():
            bases[layout.index[gen]] = value
        iw, iq = layout.index[alg.w], layout.index[alg.q]
        bases[iw], bases[iq] = OMEGA, Q0  # w = j Omega, q = j Q0 / 2
        to_sympy = alg.domain.to_sympy
        rows = []
        for key, c in poly.terms.items():
            exps = layout.exponents(key)
            unit = sum(e for i, e in exps if i in (iw, iq))
            eq = next((e for i, e in exps if i == iq), 0)
            rows.append((to_sympy(c) * sp.I ** (unit % 4) / sp.Integer(2) ** eq, exps))
        build = _TermBuilder(bases, {f for _, exps in rows for f in exps})
        return sp.Add(*(build(number, exps) for number, exps in rows))


class _TermBuilder:
    """``number * prod bases[i]**e`` as a canonical ``sympy.Mul``, cheaply.

    ``sympy.Mul`` sorts its factors by :meth:`sympy.Basic.compare` on every call. When
    the factors are powers of distinct bases, none of them a product or a number, and
    the number is rational or imaginary rational, sorting by a rank computed once
    gives the same arguments; anything else goes through ``sympy.Mul``.
    """

    def __init__(self, bases: list, used: set[tuple[int, int]]) -> None:
        self.powers = {(i, e): bases[i] ** e for i, e in used}
        self.fast = len({bases[i] for i, _ in used}) == len({i for i, _ in used}) and all(
            p.is_commutative and not isinstance(p, (sp.Mul, sp.Number)) for p in self.powers.values()
        )
        keyed = sorted({*self.powers.values(), sp.I}, key=cmp_to_key(sp.Basic.compare)) if self.fast else []
        self.rank = {f: r for r, f in enumerate(keyed)}

    def __call__(self, number: sp.Expr, exps: list[tuple[int, int]]) -> sp.Expr:
        factors = [self.powers[f] for f in exps]
        imaginary = number is sp.I or (number.is_Mul and len(number.args) == 2 and number.args[1] is sp.I)
        if not self.fast or not (number.is_Rational or imaginary):
            return sp.Mul(number, *factors)
        if imaginary:
            factors.append(sp.I)
            number = sp.S.One if number is sp.I else number.args[0]
        factors.sort(key=self.rank.__getitem__)
        if number is not sp.S.One:
            factors.insert(0, number)
        return factors[0] if len(factors) == 1 else sp.Mul._from_args(factors, is_commutative=True)
