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

from typing import Mapping

import sympy as sp

from ._model import PolynomialODE
from ._shift import Equilibrium, find_equilibria, shift, stability_condition
from .errors import ModelError

__all__ = ["Equilibrium", "equilibria", "about", "stability_condition"]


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
    return shift(ode, y0)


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
    return find_equilibria(ode, values)
