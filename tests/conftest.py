"""Shared oscillators for the test suite."""

from __future__ import annotations

import sympy as sp
import pytest

from volterra_sym import PolynomialODE

t = sp.Symbol("t")
y = sp.Function("y")(t)
u = sp.Function("u")(t)
zeta, k, a, b, c, m, g = sp.symbols("zeta k a b c m g")

D = lambda f, n=1: f.diff(t, n)


def duffing() -> PolynomialODE:
    """The paper's Duffing oscillator y'' + zeta y' + k y + a y^3 = u."""
    return PolynomialODE(D(y, 2) + zeta * D(y) + k * y + a * y**3 - u, y, u)


def helmholtz() -> PolynomialODE:
    """Quadratic (Helmholtz) oscillator y'' + zeta y' + k y + b y^2 = u."""
    return PolynomialODE(D(y, 2) + zeta * D(y) + k * y + b * y**2 - u, y, u)


def quadratic_cubic() -> PolynomialODE:
    """Worden & Tomlinson's m y'' + c y' + k y + b y^2 + a y^3 = u."""
    return PolynomialODE(m * D(y, 2) + c * D(y) + k * y + b * y**2 + a * y**3 - u, y, u)


def derivative_nonlinearity() -> PolynomialODE:
    """Nonlinear damping and a mixed term: y'' + zeta y' + k y + b y^2 y' + a y y'^2 = u."""
    return PolynomialODE(D(y, 2) + zeta * D(y) + k * y + b * y**2 * D(y) + a * y * D(y) ** 2 - u, y, u)


def input_nonlinearity() -> PolynomialODE:
    """Input nonlinearity, cross term and an input derivative: y'' + zeta y' + k y + b y u + g u^2 = u + c u'."""
    return PolynomialODE(sp.Eq(D(y, 2) + zeta * D(y) + k * y + b * y * u + g * u**2, u + c * D(u)), y, u)


def third_order() -> PolynomialODE:
    """A third-order linear operator with a quadratic term: y''' + 2 y'' + zeta y' + k y + b y^2 = u."""
    return PolynomialODE(D(y, 3) + 2 * D(y, 2) + zeta * D(y) + k * y + b * y**2 - u, y, u)


ALL = {
    "duffing": duffing,
    "helmholtz": helmholtz,
    "quadratic_cubic": quadratic_cubic,
    "derivative_nonlinearity": derivative_nonlinearity,
    "input_nonlinearity": input_nonlinearity,
    "third_order": third_order,
}


@pytest.fixture(params=sorted(ALL))
def any_ode(request) -> PolynomialODE:
    return ALL[request.param]()
