"""Where a Volterra series about the equilibrium exists: Routh-Hurwitz conditions of ``L(s)``.

The series of a polynomial ODE ``L(D) y + ... = B(D) u`` about ``y = 0`` exists only
when the linearisation is asymptotically stable: every root of ``L(s)`` in the open
left half-plane. For ``L(s) = a_n s**n + ... + a_0`` this holds if and only if the
Hurwitz determinants ``Delta_1, ..., Delta_n`` of the normalised polynomial
``L(s)/a_n`` are all positive (Routh-Hurwitz); since ``Delta_n = a_0/a_n *
Delta_{n-1}``, the last one is replaced by ``a_0/a_n > 0``. Marginal cases (a root on
the imaginary axis) make a determinant zero and fail the strict inequality.

:func:`hurwitz_conditions` returns these conditions as sympy expressions ``expr``
meaning ``expr > 0``: symbolic for a parametric ``L``, numbers for a numeric one
(:func:`is_stable` evaluates them). Code generation prints them into every module
(``stable(...)``; the evaluators return nan where they fail).
"""

from __future__ import annotations

import sympy as sp

from .errors import ModelError

__all__ = ["hurwitz_matrix", "hurwitz_conditions", "is_stable"]


def _coefficients(L: sp.Expr, s: sp.Symbol) -> list[sp.Expr]:
    """``[a_n, ..., a_0]`` of ``L`` in ``s``; a :class:`ModelError` if it is not a polynomial in ``s``."""
    try:
        poly = sp.Poly(sp.expand(L), s)
    except sp.PolynomialError as exc:
        raise ModelError(f"`L` must be a polynomial in {s}; got {L}: {exc}") from None
    if poly.is_zero:
        raise ModelError("`L` is identically zero: the linear part has no dynamics to be stable")
    return list(poly.all_coeffs())


def hurwitz_matrix(coefficients: list[sp.Expr]) -> sp.Matrix:
    """The ``n x n`` Hurwitz matrix of ``a_n s**n + ... + a_0`` given as ``[a_n, ..., a_0]``.

    Entry ``(i, j)`` (from 0) is ``a_{n - (2 j - i + 1)}`` in the descending list, zero
    outside ``0..n``.
    """
    n = len(coefficients) - 1
    def entry(i: int, j: int) -> sp.Expr:
        k = 2 * j - i + 1
        return coefficients[k] if 0 <= k <= n else sp.S.Zero
    return sp.Matrix(n, n, entry)


def hurwitz_conditions(L: sp.Expr, s: sp.Symbol) -> list[sp.Expr]:
    """Routh-Hurwitz conditions of ``L(s)``: expressions each of which must be ``> 0``.

    Parameters
    ----------
    L : sympy expression
        The linear operator, a polynomial in ``s`` (coefficients symbolic or numeric).
    s : Symbol
        The Laplace variable.

    Returns
    -------
    list of sympy expressions
        ``[Delta_1, ..., Delta_{n-1}, a_0/a_n]`` of ``L/a_n`` (each factored); all
        positive if and only if every root of ``L`` has a negative real part. Empty
        for a constant ``L`` (no poles). Numbers when ``L`` is numeric.

    Examples
    --------
    >>> import sympy as sp
    >>> s, k, zeta = sp.symbols("s k zeta")
    >>> hurwitz_conditions(s**2 + zeta*s + k, s)
    [zeta, k]
    """
    coeffs = _coefficients(L, s)
    n = len(coeffs) - 1
    if n == 0:
        return []
    lead = coeffs[0]
    normed = [sp.cancel(c / lead) for c in coeffs]
    H = hurwitz_matrix(normed)
    conditions = [sp.factor(H[:k, :k].det(method="berkowitz")) for k in range(1, n)]
    conditions.append(sp.factor(normed[-1]))
    return conditions


def is_stable(L: sp.Expr, s: sp.Symbol, values: dict | None = None) -> bool:
    """Whether every root of ``L(s)`` (with ``values`` substituted) lies in the open left half-plane.

    Raises
    ------
    ModelError
        A condition does not evaluate to a real number (a free symbol is left).
    """
    out = True
    for cond in hurwitz_conditions(L, s):
        value = sp.sympify(cond).xreplace(values or {})
        if not value.is_number or not value.is_real and value.is_real is not None:
            raise ModelError(f"the stability condition {cond} > 0 does not evaluate to a real number; give `values`")
        out = out and bool(value > 0)
    return out
