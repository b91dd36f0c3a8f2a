"""Checks a polynomial ODE must pass before it is a :class:`~volterra_sym.PolynomialODE`.

Each check raises :class:`~volterra_sym.errors.ModelError` naming what is wrong and
what would work: the equation's type, the output and input functions, symbol names
reserved by the engine (the Laplace variable ``s``, the kernel arguments ``s1, s2,
...``), constant, complex, NaN and infinite coefficients, and the stability of a
numeric linear part (exact Routh-Hurwitz test: no Volterra series exists about an
unstable or marginal equilibrium).
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Iterable, Sequence

import numpy as np
import sympy as sp
from sympy.core.function import AppliedUndef

from .errors import ModelError

__all__ = [
    "check_functions",
    "as_expression",
    "as_value",
    "check_reserved_names",
    "check_constant",
    "is_complex",
    "check_function_list",
    "check_harmonic_names",
    "check_param_list",
    "offending_subexpression",
    "taylor_expand",
]


def _is_function_of_t(f: object) -> bool:
    return isinstance(f, AppliedUndef) and len(f.args) == 1 and isinstance(f.args[0], sp.Symbol)


def check_functions(y: object, u: object) -> tuple[sp.Expr, sp.Expr, sp.Symbol]:
    """``(y, u, t)`` once ``y`` and ``u`` are checked to be different functions of one ``t``."""
    if not _is_function_of_t(y):
        raise ModelError(f"`y` must be an undefined function of one symbol, such as y(t); got {y!r}")
    t = y.args[0]
    if u is None:
        raise ModelError(
            "no input `u` given: an autonomous system has no Volterra series "
            "(a Volterra series maps an input to an output; a self-excited "
            "oscillator such as Van der Pol has none about its unstable "
            "equilibrium). Pass the forcing as u(t)"
        )
    if not _is_function_of_t(u) or u.args[0] != t:
        raise ModelError(f"`u` must be an undefined function of {t}, such as u({t}); got {u!r}")
    if u.func == y.func:
        raise ModelError("`y` and `u` must be different functions")
    return y, u, t


def as_expression(equation: object, y: sp.Expr, u: sp.Expr) -> sp.Expr:
    """The equation as an expression ``lhs - rhs``; strings, numbers and containers are refused."""
    example = f"e.g. sympy.Eq({y}.diff(t, 2) + k*{y} + a*{y}**3, {u})"
    if isinstance(equation, str):
        raise ModelError(
            f"`equation` is a string; pass a sympy expression or sympy.Eq built from your own "
            f"symbols, {example}. A string is not parsed: sympy reads E, I, N, O, Q, S, beta "
            f"and zeta in it as its own constants and functions"
        )
    expr = equation.lhs - equation.rhs if isinstance(equation, sp.Eq) else equation
    if isinstance(expr, sp.Expr) and expr.has(sp.nan):
        raise ModelError(
            "a NaN coefficient in the equation (sympy.nan, or a float('nan') turned into it): "
            "every coefficient must be a finite number or an expression of the parameters"
        )
    if isinstance(expr, sp.Expr) and expr.has(sp.oo, -sp.oo, sp.zoo):
        raise ModelError(
            "an infinite coefficient (oo or zoo) in the equation: every coefficient must be a "
            "finite number or an expression of the parameters"
        )
    if isinstance(expr, sp.Expr) and not expr.is_number:
        return expr
    got = f"the number {equation}" if isinstance(equation, (sp.Expr, int, float, complex)) else f"{type(equation).__name__} {equation!r}"
    raise ModelError(
        f"`equation` must be a sympy expression (meaning expression = 0) or a sympy.Eq in "
        f"{y} and {u}, {example}; got {got}"
    )


def check_reserved_names(expr: sp.Expr, t: sp.Symbol) -> None:
    """Refuse a symbol named like the Laplace variable ``s``, a kernel argument ``s1, s2, ...``
    or the time variable: it would print (and generate code) as the engine's own symbol."""
    for sym in sorted(expr.free_symbols - {t}, key=str):
        name = sym.name
        if name == "s" or (name[:1] == "s" and name[1:].isdigit()):
            raise ModelError(
                f"parameter name {name!r} is reserved: `s` is the Laplace variable of L(s) and "
                f"`s1, s2, ...` are the kernel arguments; rename the parameter"
            )
        if name == t.name:
            raise ModelError(
                f"the symbol {name!r} in the equation is not the time variable of {t}"
                f" (other assumptions) but has its name; use the same symbol or rename it"
            )


def check_constant(c: sp.Expr) -> None:
    if c != 0:
        raise ModelError(
            f"constant term {c} in the equation: y = 0 is not an equilibrium, "
            f"so there is no Volterra series about it. Shift the output to an "
            f"equilibrium y0 (substitute y -> y0 + y) and drop the constant"
        )


def is_complex(c: sp.Expr) -> bool:
    """Whether the coefficient ``c`` is not real for real parameters."""
    if not c.has(sp.I):
        return c.is_real is False
    real = c.xreplace({p: sp.Dummy(p.name, real=True) for p in c.free_symbols})
    return sp.simplify(sp.im(real)) != 0


def as_value(value: object, name: object) -> sp.Expr:
    """A substitution value as a sympy expression: a number or an expression, never a string."""
    if isinstance(value, sp.Expr):
        return value
    if isinstance(value, (numbers.Number, np.number)) and not isinstance(value, (bool, np.bool_)):
        return sp.sympify(value)
    raise ModelError(
        f"the value of {name} must be a number or a sympy expression; got {value!r} (a string is "
        f"not parsed: build the expression from your own symbols)"
    )


def check_function_list(functions: object, name: str, t: sp.Symbol | None = None) -> tuple[tuple[sp.Expr, ...], sp.Symbol]:
    """``(functions, t)``: a non-empty sequence of distinct undefined functions of one symbol ``t``."""
    example = "[y1(t), y2(t)]" if name == "outputs" else "[u(t)]"
    if isinstance(functions, (str, sp.Basic)) or not isinstance(functions, Iterable):
        raise ModelError(f"`{name}` must be a sequence of functions of t, e.g. {example}; got {functions!r}")
    items = tuple(functions)
    if not items:
        raise ModelError(f"`{name}` is empty; give at least one function of t, e.g. {example}")
    for k, f in enumerate(items):
        if not _is_function_of_t(f):
            raise ModelError(f"`{name}[{k}]` must be an undefined function of one symbol, such as y1(t); got {f!r}")
        t = f.args[0] if t is None else t
        if f.args[0] != t:
            raise ModelError(f"`{name}[{k}]` = {f} is not a function of {t}: every output and input must depend on the same t")
    names = [f.func.__name__ for f in items]
    for k, fname in enumerate(names):
        if fname in names[:k]:
            raise ModelError(f"`{name}` lists {fname} twice (entries {names.index(fname)} and {k}); each function once")
    return items, t


def check_harmonic_names(expr: sp.Expr) -> None:
    """Refuse a symbol named ``Omega``, ``Q0`` or ``Q0_<j>``: the forcing frequency and amplitudes."""
    for sym in sorted(expr.free_symbols, key=str):
        if sym.name in ("Omega", "Q0") or sym.name.startswith("Q0_"):
            raise ModelError(
                f"parameter name {sym.name!r} is reserved: `Omega` is the forcing frequency and "
                f"`Q0`, `Q0_1`, ... the forcing amplitudes of the harmonic outputs; rename the parameter"
            )


def check_param_list(params: object, used: set, t: sp.Symbol) -> tuple[sp.Symbol, ...]:
    """The parameters: the symbols ``used`` sorted by name, or ``params`` checked against them."""
    if params is None:
        return tuple(sorted(used, key=lambda s: s.name))
    if isinstance(params, (str, sp.Basic)) or not isinstance(params, Iterable):
        raise ModelError(f"`params` must be a sequence of sympy Symbols, e.g. [k, a]; got {params!r}")
    params = tuple(params)
    for p in params:
        if not isinstance(p, sp.Symbol):
            raise ModelError(f"`params` must be sympy Symbols; got {p!r}")
        if p == t:
            raise ModelError(f"`params` must not contain the time variable {t}")
        if p not in used:
            raise ModelError(
                f"unknown parameter {p}: it does not appear in the equations "
                f"(their symbols are {sorted(used, key=str) or 'none'})"
            )
    missing = used - set(params)
    if missing:
        raise ModelError(
            f"symbol(s) {', '.join(sorted(map(str, missing)))} appear in the equations but "
            f"not in `params`; list them or substitute values"
        )
    return params


def offending_subexpression(term: sp.Expr, gens: Sequence[sp.Symbol]) -> sp.Expr:
    """The smallest sub-expression of ``term`` that makes it non-polynomial in ``gens``."""
    gens_set = set(gens)
    for node in sp.preorder_traversal(term):
        if isinstance(node, sp.Pow) and node.base.free_symbols & gens_set:
            if not (node.exp.is_Integer and node.exp >= 0):
                return node
        elif isinstance(node, sp.Function) and node.free_symbols & gens_set:
            return node
    return term


def taylor_expand(expr: sp.Expr, gens: Sequence[sp.Symbol], degree: int,
                  readable: Callable[[sp.Expr], sp.Expr], where: str = "") -> sp.Expr:
    """Expand each non-polynomial term of ``expr`` about ``gens = 0`` to total ``degree``.

    Polynomial terms are kept whole. ``readable`` turns placeholders back into the user's
    functions for the message; ``where`` (e.g. "`equations[1]`: ") prefixes it.
    """
    eps = sp.Dummy("eps")
    gens_set = set(gens)
    out = []
    for term in sp.Add.make_args(sp.expand(expr)):
        if not term.free_symbols & gens_set or term.is_polynomial(*gens):
            out.append(term)
            continue
        scaled = term.xreplace({g: eps * g for g in gens})
        series = sp.expand(sp.series(scaled, eps, 0, degree + 1).removeO().subs(eps, 1))
        if series == 0:
            raise ModelError(
                f"{where}`taylor={degree}` drops the term {readable(term)} entirely: its "
                f"expansion has no terms of degree <= {degree}. Raise `taylor`"
            )
        out.append(series)
    return sp.Add(*out)
