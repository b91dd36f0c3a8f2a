"""Nested (Horner-like) forms of truncated sums of closed-form contributions.

A truncated harmonic ``c(m) = c_1(m) + c_3(m) + ... + c_N(m)`` of low order is a sum of
factored polynomials in ``G_k = 1/L(j k Omega)``, the forcing and the parameters
(:mod:`~volterra_sym.codegen._explicit`). Evaluated term by term, every order repeats
the powers of its predecessors; nested, ``g_1 (u_1 + g_3 (u_3 + ...))``, each order costs
its own polynomial and one product. These are exact sympy rewrites (each one an
identity, tested with :func:`sympy.expand`); :mod:`~volterra_sym.codegen._emit` prints
the result, one body per truncation order, with
:func:`~volterra_sym.codegen._straight.straight_line` (``nested=True``: updated in place).

* :func:`nest_terms` -- common factors of every tail pulled out (:func:`sympy.factor_terms`);
* :func:`use_moduli` -- ``G_k conj(G_k) = |G_k|**2`` as a real symbol ``R_k``;
* :func:`push_numbers` -- numeric factors moved into the innermost polynomial;
* :func:`moduli_in_sums` -- inside a complex sum, ``R_k`` back as ``G_k conj(G_k)``;
* :func:`horner` -- a greedy multivariate Horner scheme for every sum.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["nest_terms", "use_moduli", "push_numbers", "moduli_in_sums", "horner"]


def nest_terms(terms: list[sp.Expr]) -> sp.Expr:
    """``sum(terms)`` nested from the last term inwards: ``t1 + t2 + t3 = g1*(u1 + g2*(u2 + g3*u3))``.

    Each tail ``t_j + ... + t_N`` gets its common factors (numbers, powers of ``G_k``,
    ``Q0`` and the parameters) pulled out by :func:`sympy.factor_terms`, so a truncated
    series is a Horner-like scheme in the forcing: every order costs its own
    polynomial and one product, not a product of all its powers.
    """
    acc = terms[-1]
    for t in reversed(terms[:-1]):
        acc = sp.factor_terms(t + acc, radical=False, clear=False, fraction=False)
    return acc


def push_numbers(expr: sp.Expr, num: sp.Expr) -> sp.Expr:
    """``num*expr`` with every numeric factor (``I`` included) moved into the innermost sum.

    In ``3*x*(16 + x*(...))`` the ``3`` would cost a pass over the arrays; folded into
    the coefficients of the innermost polynomial it costs nothing.
    """
    if isinstance(expr, sp.Mul):
        coeff, rest = expr.as_coeff_mul()
        numbers = [f for f in rest if f.is_number]
        others = [f for f in rest if not f.is_number]
        if num is sp.S.One and any(not f.is_real for f in numbers):  # ``I`` stays outside (a shared factor
            others, numbers = [*numbers, *others], []  # inside would become a temporary of its own)
        sums = [f for f in others if isinstance(f, sp.Add)]
        if len(sums) == 1:
            num = num * coeff * sp.Mul(*numbers)
            return sp.Mul(*(f for f in others if f is not sums[0]), push_numbers(sums[0], num), evaluate=False)
        return sp.Mul(num * coeff * sp.Mul(*numbers), *others)
    if isinstance(expr, sp.Add):
        return sp.Add(*(push_numbers(t, num) for t in expr.args))
    return num * expr


def moduli_in_sums(expr: sp.Expr, inverse: dict) -> sp.Expr:
    """Inside a complex sum, a real term ``c*R_k`` back as ``c*G_k*conj(G_k)``.

    Added on its own a real term costs its real products plus a mixed-type add; as a
    product of ``G``'s it joins a Horner group of the sum (one scaled add).
    """
    if isinstance(expr, sp.Mul):
        return sp.Mul(*(moduli_in_sums(f, inverse) for f in expr.args), evaluate=False)
    if not isinstance(expr, sp.Add):
        return expr
    terms = [moduli_in_sums(t, inverse) for t in expr.args]
    if all(t.free_symbols <= set(inverse) for t in terms):
        return sp.Add(*terms)
    out = []
    for t in terms:
        if t.free_symbols and t.free_symbols <= set(inverse):
            t = t.xreplace({r: g * sp.conjugate(g) for r, g in inverse.items()})
        out.append(t)
    return sp.Add(*out)


def horner(expr: sp.Expr) -> sp.Expr:
    """Greedy multivariate Horner form of every sum: ``v*(sum of t/v) + rest`` for the factor ``v``
    shared by the most terms (``45*G_1**2 + 15*G_1*G_3 + ...`` -> ``G_1*(45*G_1 + 15*G_3) + ...``)."""
    if isinstance(expr, sp.Mul):
        return sp.Mul(*(horner(f) for f in expr.args), evaluate=False)
    if not isinstance(expr, sp.Add):
        return expr
    terms = [horner(t) for t in expr.args]
    if len(terms) < 3:
        return sp.Add(*terms)
    counts: dict[sp.Expr, int] = {}
    for t in terms:
        for f in sp.Mul.make_args(t):
            base = f.base if isinstance(f, sp.Pow) and f.exp.is_Integer and f.exp > 0 else f
            if not base.is_number:
                counts[base] = counts.get(base, 0) + 1
    if not counts:
        return sp.Add(*terms)
    best = max(sorted(counts, key=sp.default_sort_key), key=lambda b: counts[b])
    if counts[best] < 2:
        return sp.Add(*terms)
    inner = [t for t in terms if any((f.base if isinstance(f, sp.Pow) else f) == best for f in sp.Mul.make_args(t))]
    rest = [t for t in terms if t not in inner]
    return sp.Add(best * horner(sp.Add(*(t / best for t in inner))), horner(sp.Add(*rest)))


def use_moduli(expr: sp.Expr, moduli: dict) -> sp.Expr:
    """Rewrite ``G**a * conj(G)**b`` as ``R**min(a, b)`` times the remaining power (``R = |G|**2``)."""

    def fix(node: sp.Expr) -> sp.Expr:
        if not isinstance(node, sp.Mul):
            return node
        powers = node.as_powers_dict()
        changed = False
        for g, r in moduli.items():
            c = sp.conjugate(g)
            a, b = powers.get(g, 0), powers.get(c, 0)
            if a and b and a.is_Integer and b.is_Integer and a > 0 and b > 0:
                common = min(a, b)
                powers[g], powers[c] = a - common, b - common
                powers[r] = powers.get(r, 0) + common
                changed = True
        if not changed:
            return node
        return sp.Mul(*(base**e for base, e in powers.items() if e != 0))

    return expr.replace(lambda n: isinstance(n, sp.Mul), fix)
