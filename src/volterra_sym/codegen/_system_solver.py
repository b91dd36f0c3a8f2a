"""Solver coefficients of generated system bodies in real arithmetic (issue 12, speed).

A system body solves ``c_{:,n}(m) = adj L(j m Omega) r(n, m) / det L(j m Omega)`` at every
order; collected over the product tables (:func:`~volterra_sym.codegen._system_context._collect_solve`)
each output is ``sum_j M_j P_j`` with order-independent coefficients

.. math::

    M_j = K_j \\frac{F_j(j m \\Omega)}{D(j m \\Omega)}
        = K_j\\, r_m \\big[(X D_r + Y D_i) + j\\,(Y D_r - X D_i)\\big],
    \\qquad r_m = \\frac{1}{D_r^2 + D_i^2},

where ``F_j = X + jY`` is a combination of adjugate entries, ``D = D_r + j D_i`` the
determinant and ``K_j`` the parameter factor they share. ``D_r, D_i, X, Y`` are real
polynomials in ``Omega`` (Horner form, in ``Omega**2`` where they are even or odd), so every
operation but the last is real; the last writes the real and imaginary parts of the result in
place (the runtime helper ``_inverse(re, im, r) = (re + 1j*im)*r``, printed for
:class:`~volterra_sym.codegen._printer.ScaledComplex`).

Why: in numpy an operation mixing a real and a complex array costs about twice one on two
complex arrays (the real operand is cast first), and a complex division about four times a
real one; the complex Horner forms in ``s_m = j m Omega`` of the determinant and the
adjugate entries were mostly such operations. The static harmonic (real) keeps its form.
The rewrite is an identity by construction (``F = K (X + jY)`` exactly; checked at random points by
``tests/test_system_solver.py``).
"""

from __future__ import annotations

import sympy as sp

from .._convolution import OMEGA
from ._printer import ScaledComplex

__all__ = ["real_coefficients"]


def _real_imag(expr: sp.Expr) -> tuple[sp.Expr, sp.Expr] | None:
    """``(re, im)`` of a polynomial in real symbols and ``I``, or ``None`` if it is not one."""
    e = sp.expand(expr)
    re, im = e.coeff(sp.I, 0), e.coeff(sp.I, 1)
    if re.has(sp.I) or im.has(sp.I) or sp.expand(re + sp.I * im - e) != 0:
        return None
    return re, im


def _horner(expr: sp.Expr, w: sp.Symbol) -> sp.Expr:
    """``expr`` in Horner form in ``w`` (its coefficients, rational in the parameters, whole)."""
    if expr == 0 or w not in expr.free_symbols:
        return expr
    try:
        return sp.horner(sp.Poly(expr, w), wrt=w)
    except sp.PolynomialError:
        return expr


class _Harmonic:
    """One harmonic ``m``: its frequency ``w = m Omega`` and ``DetInv_m = 1/det L(j w)`` from real parts.

    Written in ``w`` the polynomials ``Re det L(j w)``, ``-Im det L(j w)`` (``_Dre_m``, ``_Dni_m``)
    and the coefficients' have the same parameter coefficients at every harmonic (shared); with
    ``_Rd_m = 1/(Dre**2 + Dni**2)``, ``_Dinv_m = (Dre + j Dni) Rd`` is assembled once.
    """

    def __init__(self, m: int, det: sp.Expr) -> None:
        tag = str(m) if m >= 0 else f"m{-m}"
        self.m = m
        self.w = OMEGA if m == 1 else sp.Symbol(f"_w_{tag}", real=True)
        self.defs = [] if m == 1 else [(self.w, m * OMEGA)]
        parts = _real_imag(self.in_w(det))
        self.valid = parts is not None
        if parts is None:  # not a polynomial in real arguments: its coefficients keep the complex form
            return
        re, nim, r = (sp.Symbol(f"_{k}_{tag}", real=True) for k in ("Dre", "Dni", "Rd"))
        self.inverse = sp.Symbol(f"_Dinv_{tag}")
        self.defs += [(re, _horner(parts[0], self.w)), (nim, _horner(-parts[1], self.w)),
                      (r, 1 / (re**2 + nim**2)), (self.inverse, ScaledComplex(re, nim, r))]

    def in_w(self, expr: sp.Expr) -> sp.Expr:
        """``expr`` (a function of ``m Omega``) in terms of ``w``."""
        return sp.expand(expr.xreplace({OMEGA: self.w / self.m}))


def _coefficient(inv: sp.Expr, h: _Harmonic, inverse: sp.Symbol, entries: dict) -> sp.Expr | None:
    """``inv = F * DetInv_m`` (``F`` polynomial in the adjugate entries) as ``K (X + jY) * Dinv_m``.

    ``X``, ``Y`` are real polynomials in ``w = m Omega`` and ``K`` their common parameter factor:
    ``(X + jY) K`` is assembled from real operations (:class:`ScaledComplex`), ``K X`` alone
    where ``F`` is real; one complex product with the harmonic's ``Dinv_m`` remains.
    """
    f = sp.cancel(inv / inverse)  # (also brings the parameters' rational functions to one fraction)
    if inverse in f.free_symbols:
        return None
    f = sp.expand(f.xreplace(entries))
    if f == 0 or f.free_symbols & set(entries):
        return None
    parts = _real_imag(h.in_w(f))
    if parts is None or OMEGA in (parts[0].free_symbols | parts[1].free_symbols) - {h.w}:
        return None
    fr, fi = parts
    k = sp.gcd(fr, fi) if fr != 0 and fi != 0 else (fr if fi == 0 else fi)
    k = k.as_independent(h.w, as_Add=False)[0]
    x, y = _horner(sp.cancel(fr / k), h.w), _horner(sp.cancel(fi / k), h.w)  # F = K (X + jY), exactly
    if y == 0:
        return k * x * h.inverse
    if x == 0:
        return sp.I * k * y * h.inverse
    return ScaledComplex(x, y, k) * h.inverse


def real_coefficients(asg: list, solver: dict, invariant: set) -> list:
    """``asg`` with every solver coefficient of a harmonic ``m != 0`` in real arithmetic.

    Parameters
    ----------
    asg : list of (Symbol, Expr)
        The body's assignments in dependency order (solves collected over their tables).
    solver : dict
        Per private solver symbol (``_DetInv_m``, ``_Adj.._m``, ``_s_m``): ``(kind, m, expr)`` with
        ``expr`` its value as a polynomial in ``Omega`` (``1/Det`` for the inverse).
    invariant : set of Symbol
        Order-independent symbols; the new ones are added.

    Returns
    -------
    list of (Symbol, Expr)
        The assignments with the coefficients replaced by shared real-arithmetic ones and the
        solver assignments nobody reads any more dropped.
    """
    inverses = {s: m for s, (kind, m, _) in solver.items() if kind == "determinant inverse" and m != 0}
    entries = {s: e for s, (kind, m, e) in solver.items() if kind == "adjugate" and m != 0}
    harmonics = {m: _Harmonic(m, 1 / solver[s][2]) for s, m in inverses.items()}
    inverses = {s: m for s, m in inverses.items() if harmonics[m].valid}
    names: dict[sp.Expr, sp.Symbol] = {}
    new_defs: list[tuple[sp.Symbol, sp.Expr, _Harmonic]] = []
    solver_syms = set(solver)

    def rewrite(expr: sp.Expr) -> sp.Expr:
        terms = []
        for t in sp.Add.make_args(expr):
            inv, var = t.as_independent(*[s for s in t.free_symbols if s not in invariant], as_Add=False)
            used = [s for s in inv.free_symbols if s in inverses]
            if len(used) != 1 or not inv.free_symbols & solver_syms:
                terms.append(t)
                continue
            h = harmonics[inverses[used[0]]]
            if inv not in names:
                value = _coefficient(inv, h, used[0], entries)
                if value is None:
                    terms.append(t)
                    continue
                sym = sp.Symbol(f"_M{len(names)}")
                names[inv] = sym
                new_defs.append((sym, value, h))
            terms.append(names[inv] * var)
        return sp.Add(*terms)

    out: list[tuple[sp.Symbol, sp.Expr]] = []
    emitted: set[sp.Symbol] = set()
    for s, e in asg:
        if s in solver_syms:
            out.append((s, e))
            continue
        before = len(new_defs)
        e = rewrite(e)
        for sym, value, h in new_defs[before:]:
            for d, v in h.defs:
                if d not in emitted:
                    emitted.add(d)
                    out.append((d, v))
            out.append((sym, value))
        out.append((s, e))
    invariant |= emitted | {sym for sym, _, _ in new_defs}
    return _drop_unread(out, solver_syms)


def _drop_unread(asg: list, droppable: set) -> list:
    """``asg`` without the ``droppable`` assignments that no other assignment reads (to a fixpoint)."""
    while True:
        read = set().union(*(e.free_symbols for _, e in asg))
        keep = [(s, e) for s, e in asg if s not in droppable or s in read]
        if len(keep) == len(asg):
            return keep
        asg = keep
