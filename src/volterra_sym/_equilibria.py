"""Equilibria of a polynomial ODE and the model shifted to one of them.

A Volterra series describes the response about an equilibrium. A
:class:`~volterra_sym._model.PolynomialODE` is written about ``y = 0``; a
bistable oscillator (the double-well Duffing ``y'' + zeta y' + k y + a y**3 = u``
with ``k < 0 < a``: bistable energy harvesters, buckled beams) has an unstable
``y = 0`` and a stable equilibrium in each well, and a series only about those.

* :func:`equilibria` -- the constant solutions ``y = y0`` for ``u = 0``: the real
  roots of the static polynomial ``P(y0) = L(0) y0 + sum_i c_i y0**p_i`` (the
  monomials with only undifferentiated output factors), each with the linear
  operator of the model about it and its stability (numeric parameters: the roots
  of that operator; symbolic: the Routh-Hurwitz conditions in Lienard-Chipart form).
* :func:`about` -- the model in the deviation ``x = y - y0`` (the same function
  symbols), a new :class:`PolynomialODE` with ``equilibrium = y0``. Expanding
  ``(y0 + x)**p`` makes lower-degree terms appear (a quadratic term for the double
  well), so every order of the series and the static offset ``c(0)`` contribute;
  the physical output is ``y0 + x``, hence ``c(0) = y0 + sum_n c_n(0)``.

The shifted model is an ordinary PolynomialODE: kernels, harmonic series,
harmonic balance, simulations, :func:`~volterra_sym.codegen.compile_module` and
derivations take it unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping

import numpy as np
import sympy as sp

from ._stability import hurwitz_conditions
from .errors import ModelError
from ._model import S, PolynomialODE

__all__ = ["Equilibrium", "equilibria", "about", "stability_condition"]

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


def _static_terms(ode: PolynomialODE, y0: sp.Expr) -> list[sp.Expr]:
    terms = [ode.L.subs(S, 0) * y0]
    terms += [m.coeff * y0 ** len(m.y_orders) for m in ode.monomials
              if not m.u_orders and not any(m.y_orders)]
    return terms


def static_polynomial(ode: PolynomialODE, y0: sp.Expr) -> sp.Expr:
    """``P(y0)``: the left-hand side of ``ode`` at ``y = y0`` constant and ``u = 0``."""
    return sp.Add(*_static_terms(ode, y0))


def _check_static(ode: PolynomialODE, y0: sp.Expr) -> None:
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


def _shifted_expression(ode: PolynomialODE, y0: sp.Expr) -> sp.Expr:
    """``L(D) x + N(y0 + x, ...) - B(D) u`` expanded, without its constant term ``P(y0)``."""
    x, u, t = ode.y, ode.u, ode.t
    out = [c * x.diff(t, k) if k else c * x for k, c in PolynomialODE._lin_terms(ode.L)]
    out += [-c * u.diff(t, k) if k else -c * u for k, c in PolynomialODE._lin_terms(ode.B)]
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


def about(ode: PolynomialODE, y0: object) -> PolynomialODE:
    """The model in the deviation ``x = y - y0`` from the equilibrium ``y0``.

    Parameters
    ----------
    ode : PolynomialODE
        The model (for a model built with ``taylor=N``, its truncated polynomial
        is shifted; expand about ``y0`` yourself when ``y0`` is not small).
    y0 : sympy expression or number
        An equilibrium of ``ode`` (see :func:`equilibria`), in its coordinates.

    Returns
    -------
    PolynomialODE
        ``L0(D) x + N0(x, ...) = B0(D) u`` in the same function symbols (``ode.y``
        now stands for ``x``), with ``equilibrium = ode.equilibrium + y0``: the
        physical output is ``equilibrium + x``. Parameters keep the order of
        ``ode.params``; symbols that only ``y0`` brings in follow, by name.

    Raises
    ------
    ModelError
        ``y0`` is not an equilibrium (``P(y0) != 0`` as far as sympy can tell).

    Examples
    --------
    >>> import sympy as sp
    >>> t = sp.Symbol("t"); y, u = sp.Function("y")(t), sp.Function("u")(t)
    >>> zeta, a, w = sp.symbols("zeta a w")
    >>> well = PolynomialODE(y.diff(t, 2) + zeta*y.diff(t) - a*w**2*y + a*y**3 - u, y, u)
    >>> about(well, w).equation_str()
    "y'' + y'*zeta + 2*a*w**2*y + 3*a*w*y**2 + a*y**3 = u"
    """
    if not isinstance(ode, PolynomialODE):
        raise ModelError(f"`ode` must be a PolynomialODE; got {type(ode).__name__}")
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


def shifted(ode: PolynomialODE, y0: sp.Expr) -> PolynomialODE:
    """:func:`about` without its final stability check (``y0`` already validated).

    The equilibria themselves need the linearisation about unstable points too.
    """
    expr = _shifted_expression(ode, y0)
    equilibrium = ode.equilibrium + y0
    out = PolynomialODE._unchecked(expr, ode.y, ode.u, equilibrium=equilibrium)
    order = [p for p in ode.params if p in out.params]
    order += [p for p in out.params if p not in order]
    if tuple(order) != out.params:
        out = PolynomialODE._unchecked(expr, ode.y, ode.u, order, equilibrium=equilibrium)
    return out


def stability_condition(L: sp.Expr) -> sp.Basic:
    """Routh-Hurwitz stability of ``L(s)`` (all roots in ``Re s < 0``) as a sympy Boolean.

    The conjunction of :func:`volterra_sym._stability.hurwitz_conditions` (each
    ``> 0``), simplified; ``True``/``False`` when decided.
    """
    return sp.simplify(sp.And(*(sp.simplify(c) > 0 for c in hurwitz_conditions(L, S))))


def _numeric_values(ode: PolynomialODE, values: Mapping) -> PolynomialODE:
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


def _numeric_equilibria(ode: PolynomialODE) -> tuple[Equilibrium, ...]:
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


def equilibria(ode: PolynomialODE, values: Mapping[sp.Symbol | str, float] | None = None) -> tuple[Equilibrium, ...]:
    """The equilibria (constant solutions with ``u = 0``) of ``ode`` and their stability.

    Parameters
    ----------
    ode : PolynomialODE
        The model.
    values : mapping, optional
        A real number for every parameter (keys are symbols or their names).
        With it: every real equilibrium, ascending, with the poles of its
        linearisation and ``stable`` (all poles in ``Re s < 0``). Without it
        (symbolic parameters): the solutions ``sympy.solve`` finds (real or not,
        depending on the parameters), each with the Routh-Hurwitz condition of
        :func:`stability_condition`.

    Returns
    -------
    tuple of Equilibrium
        In the model's coordinates (add ``ode.equilibrium`` for the physical value).

    Raises
    ------
    ModelError
        Every constant is an equilibrium (``L(0) = 0`` and no static nonlinear
        term: a continuum, e.g. ``y'' + zeta y' + b y'**3 = u``), sympy cannot
        solve the static equation (pass `values`), or `values` is incomplete.

    Examples
    --------
    >>> import sympy as sp
    >>> t = sp.Symbol("t"); y, u = sp.Function("y")(t), sp.Function("u")(t)
    >>> zeta, k, a = sp.symbols("zeta k a")
    >>> well = PolynomialODE(y.diff(t, 2) + zeta*y.diff(t) + k*y + a*y**3 - u, y, u)
    >>> [(float(e.y0), e.stable) for e in equilibria(well, {"zeta": 0.1, "k": -1, "a": 1})]
    [(-1.0, True), (0.0, False), (1.0, True)]
    """
    if not isinstance(ode, PolynomialODE):
        raise ModelError(f"`ode` must be a PolynomialODE; got {type(ode).__name__}")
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
