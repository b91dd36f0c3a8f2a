"""How the engine's objects look in a notebook: LaTeX (``_repr_latex_``) and plain ``repr``.

Covers the ODE, kernel relations, explicit kernels and each order's harmonic
contribution. The LaTeX strings are compared exactly where the layout is the point
(term order, ``\\dot y`` notation, signs) and rendered with matplotlib's mathtext
where they must be valid TeX.
"""

from __future__ import annotations

import io

import pytest
import sympy as sp

from volterra_sym import OMEGA, Q0, PolynomialODE, harmonic_series, kernel, kernel_relation
from volterra_sym._probing import H

from conftest import D, a, b, c, duffing, k, m, u, y, zeta


def _mixed() -> PolynomialODE:
    """Quadratic, cubic and a derivative nonlinearity: y'' + zeta y' + k y + b y^2 + a y^3 + c y^2 y' = u."""
    return PolynomialODE(D(y, 2) + zeta * D(y) + k * y + b * y**2 + a * y**3 + c * y**2 * D(y) - u, y, u)


# ------------------------------------------------------------------ the ODE
def test_ode_latex_term_order_and_dot_notation():
    ode = _mixed()
    assert ode._repr_latex_() == (
        r"$\displaystyle \ddot{y} + \zeta \dot{y} + k y + b y^{2} + a y^{3} + c y^{2} \dot{y} = u$"
    )
    assert sp.latex(ode) == ode._repr_latex_()[len(r"$\displaystyle ") : -1]


def test_ode_latex_signs_sum_coefficients_and_input_terms():
    ode = PolynomialODE(m * D(y, 2) + (zeta + c) * D(y) + k * y - 2 * a * y * D(y) ** 2 - u - c * D(u), y, u)
    assert sp.latex(ode) == r"m \ddot{y} + \left(c + \zeta\right) \dot{y} + k y - 2 a y \dot{y}^{2} = c \dot{u} + u"
    ode = PolynomialODE(sp.Eq(D(y, 4) + 4 * D(y, 3) + 6 * D(y, 2) + 4 * D(y) + y + y * D(y, 4) ** 2, -u + y * u), y, u)
    assert sp.latex(ode) == r"y^{(4)} + 4 \dddot{y} + 6 \ddot{y} + 4 \dot{y} + y - y u + y \left(y^{(4)}\right)^{2} = - u"


def test_ode_latex_is_valid_mathtext():
    mathtext = pytest.importorskip("matplotlib.mathtext")
    for ode in (_mixed(), duffing()):
        buf = io.BytesIO()
        mathtext.math_to_image(f"${sp.latex(ode)}$", buf, format="png")
        assert len(buf.getvalue()) > 500


def test_ode_plain_repr_is_short_and_readable():
    text = repr(_mixed())
    lines = text.splitlines()
    assert lines[0] == "PolynomialODE  y'' + y'*zeta + k*y + b*y**2 + a*y**3 + c*y**2*y' = u"
    assert len(lines) <= 6 and max(map(len, lines)) < 100
    assert str(_mixed()) == text


# --------------------------------------------------------- kernel relations
def test_kernel_relation_latex_and_repr():
    rel = kernel_relation(_mixed(), 2)
    assert rel._repr_latex_() == (
        r"$\displaystyle H_{2}{\left(s_{1},s_{2} \right)} = - b H_{1}{\left(s_{1} \right)} "
        r"H_{1}{\left(s_{2} \right)} H_{1}{\left(s_{1} + s_{2} \right)}$"
    )
    assert repr(rel) == str(rel) == "H_2(s1, s2) = -b*H_1(s1)*H_1(s2)*H_1(s1 + s2)"


def test_kernel_relation_repr_is_short_for_high_orders():
    rel = kernel_relation(_mixed(), 6)
    full, short = str(rel), repr(rel)
    assert len(full) > 600
    assert len(short) < 260 and short.startswith("H_6(s1, s2, s3, s4, s5, s6) = ")
    n_terms = len(sp.Add.make_args(sp.expand(sp.numer(sp.together(rel.rhs)))))
    assert short.endswith(f"... [{n_terms} terms; str() shows all]")
    assert full.startswith(short.split(" ... [")[0])


def test_zero_relation_says_why_in_every_form():
    rel = kernel_relation(duffing(), 2)
    assert rel._repr_latex_() == r"$\displaystyle H_{2}{\left(s_{1},s_{2} \right)} = 0$"
    assert repr(rel).endswith("[zero: the system is odd in (y, u), so every even-order kernel vanishes]")


# --------------------------------------------------------- explicit kernels
def test_explicit_kernel_latex_with_and_without_h1():
    ode = _mixed()
    s1, s2 = sp.symbols("s1 s2")
    assert sp.latex(kernel(ode, 2, h1=True)) == (
        r"- b H_{1}{\left(s_{1} \right)} H_{1}{\left(s_{2} \right)} H_{1}{\left(s_{1} + s_{2} \right)}"
    )
    explicit = kernel(ode, 2)
    L = lambda x: x**2 + zeta * x + k
    assert sp.cancel(explicit - (-b / (L(s1) * L(s2) * L(s1 + s2)))) == 0
    assert explicit._repr_latex_().startswith(r"$\displaystyle - \frac{b}{")


# ----------------------------------------------------- harmonic contributions
def test_harmonic_series_repr_is_one_line():
    hs = harmonic_series(_mixed(), 3)
    text = repr(hs)
    assert "\n" not in text
    assert text.startswith("HarmonicSeries(order=3, harmonics -3..3, ")
    assert text.endswith("; y'' + y'*zeta + k*y + b*y**2 + a*y**3 + c*y**2*y' = u)")


def test_harmonic_series_latex_lists_every_nonzero_contribution():
    latex = harmonic_series(_mixed(), 3)._repr_latex_()
    rows = [r"c_{2}(0)", r"c_{1}(1)", r"c_{3}(1)", r"c_{2}(2)", r"c_{3}(3)"]
    positions = [latex.index(rw + " &=") for rw in rows]
    assert positions == sorted(positions)  # grouped by harmonic, then order
    assert r"c_{1}(0)" not in latex and r"c_{3}(2)" not in latex
    odd = harmonic_series(duffing(), 3)._repr_latex_()
    assert r"c_{2}(0)" not in odd and r"c_{2}(2)" not in odd and r"c_{3}(3) &=" in odd


def test_each_contribution_displays_the_right_closed_form():
    hs = harmonic_series(_mixed(), 3)
    h1 = H(1)
    jW = sp.I * OMEGA
    # u = Q0 sin: U(+1) = -j Q0/2; c_2(2) = H2(jW, jW) U(+1)^2 and H2 = -b H1 H1 H1(sum)
    expected = {
        (1, 1): -sp.I * Q0 * h1(jW) / 2,
        (2, 2): b * Q0**2 * h1(jW) ** 2 * h1(2 * jW) / 4,
        (2, 0): -b * Q0**2 * h1(0) * h1(jW) * h1(-jW) / 2,
    }
    for (n, mm), expr in expected.items():
        got = hs.contribution(n, mm)
        assert sp.expand(got - expr) == 0, (n, mm, got)
        assert got._repr_latex_() == f"$\\displaystyle {sp.latex(got)}$"
    assert sp.latex(hs.contribution(2, 2)) == (
        r"\frac{Q_{0}^{2} b H_{1}^{2}{\left(i \Omega \right)} H_{1}{\left(2 i \Omega \right)}}{4}"
    )
    # the derivative nonlinearity c y^2 y' brings a factor (j Omega) into c_3(1)
    c_terms = [term for term in sp.Add.make_args(hs.contribution(3, 1)) if term.has(c)]
    assert c_terms and all(term.has(OMEGA) for term in c_terms)


def test_time_variable_is_not_displayed():
    # derivatives print as \dot y, \ddot y: no (t) and no d/dt in the display
    latex = sp.latex(_mixed())
    assert r"\left(t" not in latex and "frac{d" not in latex and "(t)" not in repr(_mixed())
