"""Closed-form paths of ``c(m)``: factored ``c_n(m)`` and nested truncations, where cheaper.

The recursion over lower orders evaluates every ``c(m)``; for low truncation orders
the closed forms of :func:`~volterra_sym.codegen._explicit.explicit_contributions`
cost fewer operations. :func:`explicit_path` prints both kinds -- the factored
``c_n(m)`` one by one (``harmonic_orders``) and one nested (Horner-like) body per
truncation order (``harmonic``, see :mod:`~volterra_sym.codegen._nested`) -- and keeps
each up to the highest order where the cost model
(:mod:`~volterra_sym.codegen._cost`) finds it cheaper than the recursion.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .._harmonics import G, OMEGA
from .._model import S, PolynomialODE
from .._symbols import internal_symbol, inverse_index
from ._cost import cumulative_ops
from ._nested import horner, moduli_in_sums, nest_terms, push_numbers, use_moduli
from ._printer import ComplexInverse, StrictNumPyPrinter
from ._straight import Line, Stage, straight_line

__all__ = ["StageContext", "Truncation", "ExplicitPath", "explicit_path", "fix_denominator", "inline_inverses"]


@dataclass(frozen=True)
class StageContext:
    """One order ``n`` of a staged body: its statements, its printed value and its operation count."""

    n: int
    lines: tuple[Line, ...]
    value: str
    ops: int

    @classmethod
    def of(cls, stage: Stage) -> "StageContext":
        return cls(int(stage.key), tuple(stage.lines), stage.values[0], stage.ops)


@dataclass(frozen=True)
class Truncation:
    """The nested body of ``c(m)`` truncated at order ``n``: statements, returned value, operations."""

    n: int
    lines: tuple[Line, ...]
    value: str
    ops: int


@dataclass(frozen=True)
class ExplicitPath:
    """Closed forms of ``c(m)`` used where cheaper than the recursion.

    ``stages``: factored ``c_n(m)``, ``n <= K``, each value printed without the common
    factor ``scale`` (``"1j"`` or ``""``), which the templates apply (once to the sum,
    or to each per-order row); ``first_real``: the first term is real (made complex
    by the template); ``inplace``: the first term is a fresh array, accumulated in
    place; ``truncations``: nested bodies for the truncation orders they serve.
    """

    K: int
    scale: str
    first_real: bool
    inplace: bool
    stages: tuple
    truncations: tuple[Truncation, ...]


def fix_denominator(expr: sp.Expr) -> sp.Expr:
    """``1/L(j m Omega)`` as ``ComplexInverse(re, im)`` with real ``re``, ``im`` (real arguments)."""
    den = sp.expand(1 / expr)
    re, im = den.as_real_imag()
    if re.has(sp.re, sp.im, sp.Abs, sp.arg) or im.has(sp.re, sp.im, sp.Abs, sp.arg):
        return expr
    if im == 0:
        return 1 / sp.expand(re)
    return ComplexInverse(sp.expand(re), sp.expand(im))


def inline_inverses(forms: dict, ode: PolynomialODE, defined: set[int]) -> dict:
    """``forms`` (``m -> {n: c_n(m)}``) with every ``G_k``, ``|k|`` not in ``defined``, replaced by its value.

    The recursion's program names ``1/L(j k Omega)`` only where the value is not trivial
    (:meth:`~volterra_sym._program.Program.assign`): a numeric ``L(0)`` (a numeric
    linear stiffness) gives no ``G_0`` definition, so the closed forms must carry the
    number itself, never the symbol (which no generated body defines).
    """
    out = {}
    for m, by_order in forms.items():
        used = set().union(*(e.free_symbols for e in by_order.values()))
        inline = {}
        for sym in used:
            k = inverse_index(sym)
            if k is not None and abs(k) not in defined:
                inline[sym] = 1 / ode.L.subs(S, sp.I * k * OMEGA)
        out[m] = {n: e.xreplace(inline) for n, e in by_order.items()} if inline else by_order
    return out


def _modulus_symbol(g: sp.Symbol) -> sp.Symbol:
    """The real ``_R_m = |G_m|**2`` beside the internal ``_G_m``."""
    m = inverse_index(g)
    return internal_symbol(f"_R_{m}" if m >= 0 else f"_R_m{-m}", "modulus", m, real=True)


def _g_assignments(gdefs: dict, moduli: dict, used: set) -> list[tuple[sp.Symbol, sp.Expr]]:
    """The ``G_k`` definitions ``used`` needs; ``R_k = |G_k|**2`` first where used, shared by ``G_k``."""
    asg = []
    for sym, g in gdefs.items():
        r = moduli.get(sym)
        if r is not None and (sym in used or r[0] in used):
            re, im = g.args[:2]
            asg.append((r[0], 1 / (re**2 + im**2)))
            asg.append((sym, ComplexInverse(re, im, r[0])))
        elif sym in used:
            asg.append((sym, g))
    return asg


def _forms_on_targets(forms: dict, gdefs: dict, values: dict) -> tuple[dict, dict, dict]:
    """``G(k)`` of the forms on the body's ``_G_k`` names, and the moduli of the complex ones."""
    gmap = {}
    for sym in gdefs:
        k = inverse_index(sym)
        gmap[G(k)] = sym
        if k:
            gmap[G(-k)] = sp.conjugate(sym)
    moduli = {sym: (_modulus_symbol(sym), e) for sym, e in gdefs.items() if isinstance(e, ComplexInverse)}
    exprs = {n: use_moduli(forms[n].xreplace(values).xreplace(gmap), {g: r for g, (r, _) in moduli.items()})
             for n in sorted(forms)}
    return exprs, gmap, moduli


def explicit_path(forms: dict, dp_stages: list[Stage], gdefs: dict, values: dict, real: list[str]) -> ExplicitPath | None:
    """Closed-form paths where they are cheaper than the recursion, or ``None``.

    ``forms``: ``{n: c_n(m)}`` in ``G(k)``; ``dp_stages``: the recursion's stages (its
    cost per order); ``gdefs``: the ``_G_k`` definitions; ``values``: internal symbols
    as public expressions; ``real``: the public (real) names.
    """
    exprs, gmap, moduli = _forms_on_targets(forms, gdefs, values)
    orders = sorted(exprs)
    # a common imaginary unit is applied once, to the sum
    scaled = all(sp.I in sp.Mul.make_args(e) for e in exprs.values())
    if scaled:
        exprs = {n: e / sp.I for n, e in exprs.items()}
    used = set().union(*(e.free_symbols for e in exprs.values()))
    stages = straight_line(_g_assignments(gdefs, moduli, used), [(n, [], [exprs[n]]) for n in orders], real=real)
    dp_cost = dict(zip([st.key for st in dp_stages], cumulative_ops(dp_stages)))
    K = max((n for n, c in zip(orders, cumulative_ops(stages)) if c < dp_cost.get(n, 0)), default=0)
    keep = [st for st in stages if st.key <= K]
    realness = StrictNumPyPrinter(real=[*real, *(r.name for r, _ in moduli.values())])
    realness.real_names |= {sym.name for sym, e in gdefs.items() if realness.is_real(e)}
    truncations = _nested_truncations(forms, gmap, values, moduli, gdefs, real, realness, dp_cost)
    if not keep and not truncations:
        return None
    # a real first term (e.g. the static offset at order 2) is made complex: the result is complex128
    first_real = bool(keep) and realness.is_real(exprs[keep[0].key])
    # the first term is a fresh product (not an alias of a temporary): accumulate in place
    inplace = first_real or bool(keep) and not keep[0].value_exprs[0].is_Symbol
    return ExplicitPath(K=K, scale="1j" if scaled else "", first_real=first_real, inplace=inplace,
                        stages=tuple(StageContext.of(st) for st in keep), truncations=tuple(truncations))


def _nested_truncations(forms: dict, gmap: dict, values: dict, moduli: dict, gdefs: dict, real: list[str],
                        realness: StrictNumPyPrinter, dp_cost: dict) -> list[Truncation]:
    """One straight-line body per truncation order ``N``: the nested sum of ``c_n(m)``, ``n <= N``.

    Bodies are kept up to the highest truncation where they cost fewer operations
    than the recursion; each returns ``_c`` (see :mod:`~volterra_sym.codegen._nested`
    and ``straight._nested_assign``).
    """
    out = []
    orders = sorted(forms)
    rmap = {g: r for g, (r, _) in moduli.items()}
    acc = sp.Symbol("_c")
    cheaper = []
    for N in orders:
        e = nest_terms([forms[n] for n in orders if n <= N]).xreplace(values).xreplace(gmap)
        e = push_numbers(use_moduli(e, rmap), sp.S.One)
        e = horner(moduli_in_sums(e, {r: g for g, r in rmap.items()}))
        asg = [*_g_assignments(gdefs, moduli, e.free_symbols), (acc, e)]
        (st,) = straight_line(asg, [(N, [acc], [acc])], real=real, nested=True)
        cheaper.append(st.ops < dp_cost.get(N, 0))
        # a real sum (e.g. the static offset at order 2) is returned as complex128
        out.append(Truncation(N, tuple(st.lines), st.values[0] + (" + 0j" if realness.is_real(e) else ""), st.ops))
    # up to the highest truncation where the nested form is cheaper than the recursion
    last = max((i for i, c in enumerate(cheaper) if c), default=-1)
    return out[: last + 1]
