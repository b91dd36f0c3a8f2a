"""Explicit low-order contributions: ``c_n(m)`` as factored polynomials in ``G_k = 1/L(j k Omega)``.

At low orders the expanded contribution is a short polynomial in the ``G_k``, the
forcing and the parameters, and its factored form (:func:`sympy.factor_terms`: common monomial and numeric factors; e.g. for the Duffing oscillator
``c_5(1) = -3j/32 Q0**5 a**2 G_1**4 conj(G_1)**2 (6 G_1 + G_3 + 3 conj(G_1))``) costs
fewer numpy operations than the recursion, which has to build every intermediate
table. The generated evaluators use these forms for truncations up to the order
where they stop being cheaper (decided in :mod:`~volterra_sym.codegen.emit` by
counting the printed operations) and the recursion above it. ``harmonic`` gets one
body per truncation order, the sum of the forms nested from the highest order
inwards (common factors of every tail pulled out, numbers folded into the innermost
polynomial, a greedy Horner scheme for each sum), evaluated in place; the per-order
``harmonic_orders`` evaluates the forms one by one.

The expansion interprets the engine's harmonic program in a sparse polynomial ring
(:mod:`sympy.polys.rings`) with the ``G_k`` as generators; it is exact (Gaussian
rationals).
"""

from __future__ import annotations

import sympy as sp
from sympy.polys.rings import ring

from .._harmonics import OMEGA, Q0, harmonic_program
from .._model import PolynomialODE
from .._program import interpret

__all__ = ["explicit_contributions", "g_index"]

#: Expansion stops at the first order whose contribution has more terms than this.
MAX_TERMS = 40
#: ... and never goes beyond this order.
MAX_ORDER = 9


def g_index(sym: sp.Symbol) -> int:
    """``k`` of the program symbol ``G_k`` / ``G_mk`` (``1/L(j k Omega)``)."""
    name = sym.name
    return -int(name[3:]) if name.startswith("G_m") else int(name[2:])


def explicit_contributions(ode: PolynomialODE, order: int, harmonics) -> dict[int, dict[int, sp.Expr]]:
    """Factored ``c_n(m)`` for each ``m`` in ``harmonics`` and the low orders where they stay short.

    Returns
    -------
    dict
        ``m -> {n: expr}`` for consecutive nonzero orders ``n`` from the first one,
        stopping at the first order with more than :data:`MAX_TERMS` terms (or above
        :data:`MAX_ORDER`); expressions are in the program's ``G_k``/``G_mk`` symbols,
        ``Omega``, ``Q0`` and the ODE parameters. Empty when the coefficients are
        not polynomial in the parameters.
    """
    top = min(order, MAX_ORDER)
    prog = harmonic_program(ode, top)
    gsyms = [s for s, _ in prog.assignments if s.name.startswith("G_")]
    gens = [*gsyms, OMEGA, Q0, *ode.params]
    try:
        R, *_ = ring(gens, sp.QQ_I)
        for mono in ode.monomials:
            R.from_expr(mono.coeff)
        for c in (ode.L, ode.B):
            R.from_expr(sp.expand(c).subs(sp.Symbol("s"), 1))
    except Exception:  # coefficients that are not polynomial: the recursion only
        return {}
    env = {s: g for s, g in zip(gens, R.gens)}

    def const(e: sp.Expr):
        return R.ground_new(R.domain.from_sympy(e))

    cache: dict = {}
    values: dict = {}
    out: dict[int, dict[int, sp.Expr]] = {m: {} for m in harmonics}
    done = {m: False for m in harmonics}
    for sym, expr in prog.assignments:
        if sym.name.startswith("G_"):
            continue
        env[sym] = interpret(expr, env, const, cache)
    for m in harmonics:
        for n in range(1, top + 1):
            e = prog.outputs.get((n, m), 0)
            if e == 0 or done[m]:
                continue
            poly = interpret(sp.sympify(e), env, const, cache)
            if len(poly.terms()) > MAX_TERMS:
                done[m] = True
                continue
            values[(n, m)] = poly
            out[m][n] = sp.factor_terms(poly.as_expr())
    return {m: v for m, v in out.items() if v}
