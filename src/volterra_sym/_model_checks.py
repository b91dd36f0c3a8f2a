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
