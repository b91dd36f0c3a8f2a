"""Explicit low-order contributions: ``c_n(m)`` as factored polynomials in ``G_k = 1/L(j k Omega)``.

At low orders the expanded contribution is a short polynomial in the ``G_k``, the
forcing and the parameters, and its factored form (:func:`sympy.factor_terms`: common monomial and numeric factors; e.g. for the Duffing oscillator
``c_5(1) = -3j/32 Q0**5 a**2 G_1**4 conj(G_1)**2 (6 G_1 + G_3 + 3 conj(G_1))``) costs
fewer numpy operations than the recursion, which has to build every intermediate
table. The generated evaluators use these forms for truncations up to the order
where they stop being cheaper (decided in :mod:`~volterra_sym.codegen._emit` by
counting the printed operations) and the recursion above it. ``harmonic`` gets one
body per truncation order, the sum of the forms nested from the highest order
inwards (common factors of every tail pulled out, numbers folded into the innermost
polynomial, a greedy Horner scheme for each sum), evaluated in place; the per-order
``harmonic_orders`` evaluates the forms one by one.

The expansion is the package's one exact expansion (:mod:`volterra_sym._expansion`),
computed order by order and only as far as the forms stay short.
"""

from __future__ import annotations

from typing import Iterable

import sympy as sp

from .._expansion import Expansion
from .._model import PolynomialODE
from .._probing import check_ode, check_order

__all__ = ["explicit_contributions"]

#: Expansion stops at the first order whose contribution has more terms than this.
MAX_TERMS = 40
#: ... and never goes beyond this order.
MAX_ORDER = 9


def explicit_contributions(ode: PolynomialODE, order: int, harmonics: Iterable[int]) -> dict[int, dict[int, sp.Expr]]:
    """Factored ``c_n(m)`` for each ``m`` in ``harmonics`` and the low orders where they stay short.

    Returns
    -------
    dict
        ``m -> {n: expr}`` for consecutive nonzero orders ``n`` from the first one,
        stopping at the first order with more than :data:`MAX_TERMS` terms (or above
        :data:`MAX_ORDER`); expressions are in the symbols ``G_k``
        (:func:`~volterra_sym._symbols.inverse_symbol`), ``Omega``, ``Q0`` and the ODE
        parameters. Empty when a coefficient of the ODE is not a polynomial in the
        parameters with Gaussian-rational numbers (the recursion is used instead).
    """
    ode = check_ode(ode)
    top = min(check_order(order, "order"), MAX_ORDER)
    expansion = Expansion(ode, top)
    if not expansion.exact:
        return {}
    out: dict[int, dict[int, sp.Expr]] = {}
    for m in harmonics:
        forms = {}
        for n in (n for n in range(abs(m) or 1, top + 1) if (n - m) % 2 == 0):
            poly = expansion.polynomial(n, m)
            if not poly:
                continue
            if len(poly) > MAX_TERMS:
                break
            forms[n] = sp.factor_terms(expansion.expression(poly))
        if forms:
            out[m] = forms
    return out
