"""The model about an equilibrium, and its equilibria, for any parsed single-equation model.

The engine of :mod:`volterra_sym._equilibria` (the public face, which documents the
mathematics). It works on a parsed model without naming its class, so that
:class:`~volterra_sym._model.PolynomialODE` can use it (``PolynomialODE(..., about=y0)``
and the hint of its stability error) while the model module stays above it:

* :func:`static_polynomial` -- ``P(y0)``, the left side at ``y = y0`` constant, ``u = 0``;
* :func:`shift` -- the model in the deviation ``x = y - y0`` (validated, stability checked);
* :func:`find_equilibria` -- every equilibrium with its linearisation and stability.

A model here is an object with the attributes of a
:class:`~volterra_sym._model.PolynomialODE` (``y, u, t, L, B, monomials, params,
equilibrium``, its ``_substituted`` and ``_check_stable`` methods) whose class has the
constructors ``_unchecked`` and ``_lin_terms``; the shifted model is of the same class.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np
import sympy as sp

from ._stability import hurwitz_conditions
from ._symbols import S
from .errors import ModelError

__all__ = ["Equilibrium", "static_polynomial", "shift", "shifted", "find_equilibria", "stability_condition"]

#: A numeric root with ``|Im| <= _REAL_TOL * max(1, |root|)`` counts as real.
_REAL_TOL = 1e-9
#: A numeric ``y0`` is an equilibrium when ``|P(y0)| <= _STATIC_TOL * sum_i |P_i(y0)|``.
_STATIC_TOL = 1e-9


@dataclass(frozen=True)
class Equilibrium:
    """One constant solution ``y = y0`` (with ``u = 0``) and its linear stability.

    Attributes
    ----------
    y0 : sympy.Expr
        The equilibrium, in the coordinates of the model it was found in (a
        ``sympy.Float`` with numeric parameters). Pass it to :func:`about`.
    L : sympy.Expr
        The linear operator ``L(s)`` of the model about ``y0`` (in ``s``).
    condition : sympy.Boolean
        Asymptotic stability of the linearisation: ``True``/``False`` with numeric
        parameters, else the Routh-Hurwitz conditions on the coefficients of ``L``.
    poles : tuple of complex or None
        The roots of ``L(s)`` (numeric parameters only).
    """

    y0: sp.Expr
    L: sp.Expr
    condition: sp.Basic
    poles: tuple[complex, ...] | None = None

    @property
    def stable(self) -> bool | None:
        """True or False when decided (numeric parameters, or a condition that evaluates), else None."""
        if self.condition is sp.true:
            return True
        if self.condition is sp.false:
            return False
        return None

    def __repr__(self) -> str:
        if self.poles is not None:
            poles = ", ".join(f"{p.real:.6g}{p.imag:+.6g}j" for p in self.poles)
            state = "stable" if self.stable else "unstable"
            return f"Equilibrium(y0={float(self.y0):.10g}, {state}, poles=[{poles}])"
        state = {True: "stable", False: "unstable"}.get(self.stable, f"stable iff {sp.sstr(self.condition)}")
        return f"Equilibrium(y0={sp.sstr(self.y0)}, L(s)={sp.sstr(self.L)}, {state})"


def _static_terms(ode: Any, y0: sp.Expr) -> list[sp.Expr]:
    terms = [ode.L.subs(S, 0) * y0]
    terms += [m.coeff * y0 ** len(m.y_orders) for m in ode.monomials
              if not m.u_orders and not any(m.y_orders)]
    return terms


def static_polynomial(ode: Any, y0: sp.Expr) -> sp.Expr:
    """``P(y0)``: the left-hand side of ``ode`` at ``y = y0`` constant and ``u = 0``."""
    return sp.Add(*_static_terms(ode, y0))


def _check_static(ode: Any, y0: sp.Expr) -> None:
    """Raise ModelError unless ``P(y0) = 0`` (exactly, or to ``_STATIC_TOL`` for numbers)."""
    parts = _static_terms(ode, y0)
    residual = sp.Add(*parts)
    if residual == 0:
        return
    if all(p.is_number for p in parts):
        scale = sum(abs(complex(p)) for p in parts)
        if math.isfinite(scale) and abs(complex(residual)) <= _STATIC_TOL * scale:
            return
    elif sp.simplify(residual) == 0:
        return
    raise ModelError(
        f"`y0` = {sp.sstr(y0)} is not an equilibrium of {ode.equation_str()}: the static equation "
        f"(y constant, u = 0) leaves {sp.sstr(sp.simplify(residual))}, not 0. Use one of "
        f"equilibria(ode) (with `values` for numeric parameters)"
    )


def _shifted_expression(ode: Any, y0: sp.Expr) -> sp.Expr:
    """``L(D) x + N(y0 + x, ...) - B(D) u`` expanded, without its constant term ``P(y0)``."""
    x, u, t = ode.y, ode.u, ode.t
    out = [c * x.diff(t, k) if k else c * x for k, c in type(ode)._lin_terms(ode.L)]
    out += [-c * u.diff(t, k) if k else -c * u for k, c in type(ode)._lin_terms(ode.B)]
    for m in ode.monomials:
        term = m.coeff * (y0 + x) ** m.y_orders.count(0)
        for d in m.y_orders:
            term *= x.diff(t, d) if d else 1
        for e in m.u_orders:
            term *= u.diff(t, e) if e else u
        out.append(term)
    expanded = sp.expand(sp.Add(*out))
    moving = {x, u}
    return sp.Add(*(a for a in sp.Add.make_args(expanded)
                    if a.atoms(sp.Derivative) or a.has(*moving)))


def shift(ode: Any, y0: object) -> Any:
    """The model ``ode`` in the deviation ``x = y - y0``: :func:`volterra_sym.about` without its type check.

    Raises
    ------
    ModelError
        ``y0`` is not a constant, or not an equilibrium, or the shifted model is unstable.
    """
    if isinstance(y0, (str, bytes, bool)) or not isinstance(y0, (sp.Basic, int, float, np.integer, np.floating)):
        raise ModelError(f"`y0` must be a number or a sympy expression (`about=`: a real number or an expression "
                         f"in the parameters); got {type(y0).__name__} {y0!r:.60}")
    y0 = sp.sympify(y0)
    if not isinstance(y0, sp.Expr):
        raise ModelError(f"`y0` must be a number or a sympy expression (`about=`); got {y0!r:.60}")
    if y0.is_number and (y0.is_real is False or not math.isfinite(complex(y0).real) or complex(y0).imag != 0):
        raise ModelError(f"`y0` (`about=`) must be a finite real number; got {y0}")
    if y0.has(ode.t) or y0.atoms(sp.Function) & {ode.y, ode.u}:
        raise ModelError(f"`y0` must be a constant (an expression in the parameters); got {y0}")
    _check_static(ode, y0)
    out = shifted(ode, y0)
    out._check_stable()
    return out


def shifted(ode: Any, y0: sp.Expr) -> Any:
    """:func:`shift` without its final stability check (``y0`` already validated).

    The equilibria themselves need the linearisation about unstable points too.
    """
    expr = _shifted_expression(ode, y0)
    equilibrium = ode.equilibrium + y0
    out = type(ode)._unchecked(expr, ode.y, ode.u, equilibrium=equilibrium)
    order = [p for p in ode.params if p in out.params]
    order += [p for p in out.params if p not in order]
    if tuple(order) != out.params:
        out = type(ode)._unchecked(expr, ode.y, ode.u, order, equilibrium=equilibrium)
    return out


def stability_condition(L: sp.Expr) -> sp.Basic:
    """Routh-Hurwitz stability of ``L(s)`` (all roots in ``Re s < 0``) as a sympy Boolean.

    The conjunction of :func:`volterra_sym._stability.hurwitz_conditions` (each
    ``> 0``), simplified; ``True``/``False`` when decided.
    """
    return sp.simplify(sp.And(*(sp.simplify(c) > 0 for c in hurwitz_conditions(L, S))))


def _numeric_values(ode: Any, values: Mapping) -> Any:
    if not isinstance(values, Mapping):
        raise ModelError(f"`values` must be a mapping from parameters to numbers; got {type(values).__name__}")
    numeric = ode._substituted(values)
    if numeric.params:
        raise ModelError(
            f"`values` must give a real number for every parameter; missing "
            f"{', '.join(map(str, numeric.params))} (or pass no `values` for symbolic equilibria)"
        )
    coeffs = [*numeric.lin_coefficients(), *(m.coeff for m in numeric.monomials), numeric.equilibrium]
    if any(not sp.sympify(c).is_real for c in coeffs):
        raise ModelError(f"`values` must be real numbers; the model at them is {numeric.equation_str()}")
    return numeric


def _numeric_equilibria(ode: Any) -> tuple[Equilibrium, ...]:
    Y = sp.Dummy("y0")
    coeffs = [float(c) for c in sp.Poly(static_polynomial(ode, Y), Y).all_coeffs()]
    roots = np.roots(coeffs) if len(coeffs) > 1 else np.zeros(0)
    real = sorted(r.real for r in roots if abs(r.imag) <= _REAL_TOL * max(1.0, abs(r)))
    distinct: list[float] = []
    for r in real:
        if not distinct or abs(r - distinct[-1]) > 1e3 * _REAL_TOL * max(1.0, abs(r)):
            distinct.append(r)
    out = []
    for r in distinct:
        L = shifted(ode, sp.Float(r, 17)).L
        poles = tuple(complex(p) for p in np.roots([complex(c) for c in sp.Poly(L, S).all_coeffs()]))
        stable = sp.true if all(p.real < 0 for p in poles) else sp.false
        out.append(Equilibrium(sp.Float(r, 17), L, stable, poles))
    return tuple(out)


def find_equilibria(ode: Any, values: Mapping[sp.Symbol | str, float] | None = None) -> tuple[Equilibrium, ...]:
    """The equilibria of ``ode``: :func:`volterra_sym.equilibria` without its type check.

    Raises
    ------
    ModelError
        The equilibria are not isolated, sympy cannot solve the static equation, or
        ``values`` is not a complete mapping of real numbers.
    """
    if values is not None:
        ode = _numeric_values(ode, values)
    Y = sp.Dummy("y0")
    static = sp.expand(static_polynomial(ode, Y))
    if static == 0:
        raise ModelError(
            f"every constant y is an equilibrium of {ode.equation_str()} (L(0) = 0 and no term in "
            f"y alone): the equilibria are not isolated; pick one and call about(ode, y0)"
        )
    if not ode.params:
        return _numeric_equilibria(ode)
    try:
        solutions = sp.solve(static, Y)
    except NotImplementedError as exc:
        raise ModelError(
            f"sympy cannot solve the static equation {static.subs(Y, sp.Symbol('y0'))} = 0 symbolically; "
            f"pass numeric `values` for every parameter"
        ) from exc
    out = []
    for y0 in solutions:
        L = shifted(ode, y0).L
        out.append(Equilibrium(y0, L, stability_condition(L)))
    return tuple(out)
