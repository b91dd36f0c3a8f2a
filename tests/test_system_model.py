"""PolynomialSystem: parsing of coupled equations, the exposed L, B and monomials, display, every input error."""

from __future__ import annotations

import pytest
import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym._system import PolynomialSystem, SystemMonomial
from volterra_sym.errors import ModelError, NonPolynomialError

t = sp.Symbol("t")
s = sp.Symbol("s")
y1, y2, u, u1, u2 = (sp.Function(name)(t) for name in ("y1", "y2", "u", "u1", "u2"))
k1, k2, c1, c2, a, b, g = sp.symbols("k1 k2 c1 c2 a b g")
D = lambda f, n=1: f.diff(t, n)


def two_dof_equations() -> list[sp.Expr]:
    """Issue 12's two_dof: unit masses, input on the first."""
    return [
        D(y1, 2) + (c1 + c2) * D(y1) - c2 * D(y2) + (k1 + k2) * y1 - k2 * y2 + b * y1**2 + a * (y1 - y2) ** 3 - u,
        D(y2, 2) + c2 * (D(y2) - D(y1)) + k2 * (y2 - y1) + a * (y2 - y1) ** 3,
    ]


def two_dof() -> PolynomialSystem:
    return PolynomialSystem(two_dof_equations(), [y1, y2], [u])


def coupled_inputs() -> PolynomialSystem:
    """Two inputs, a derivative cross product y1*y2' and an input nonlinearity u2*y2."""
    return PolynomialSystem(
        [sp.Eq(D(y1, 2) + c1 * D(y1) + k1 * y1 - k2 * y2 + b * y1 * D(y2) + a * y1**3, u1),
         sp.Eq(D(y2) + k2 * y2 - y1 + g * u2 * y2, u2 + c2 * D(u2))],
        [y1, y2], [u1, u2])


def test_two_dof_linear_part():
    sys = two_dof()
    assert (sys.p, sys.q, sys.t) == (2, 1, t)
    assert sys.output_names == ("y1", "y2") and sys.input_names == ("u",)
    assert sys.outputs == (y1, y2) and sys.inputs == (u,)
    expected_L = sp.Matrix([[s**2 + (c1 + c2) * s + k1 + k2, -c2 * s - k2], [-c2 * s - k2, s**2 + c2 * s + k2]])
    assert (sys.L - expected_L).applyfunc(sp.expand) == sp.zeros(2, 2)
    assert sys.B == sp.Matrix([[1], [0]])
    assert sp.expand(sys.determinant - expected_L.det()) == 0
    assert (sys.H1 - expected_L.inv() * sp.Matrix([1, 0])).applyfunc(sp.simplify) == sp.zeros(2, 1)
    assert sys.params == (a, b, c1, c2, k1, k2)
    assert sys.highest_orders == (2, 2) and sys.mass_matrix == sp.eye(2)


def test_two_dof_monomials():
    first, second = two_dof().monomials
    assert [(m.coeff, m.y_factors) for m in first] == [
        (b, ((0, 0), (0, 0))),
        (a, ((0, 0), (0, 0), (0, 0))),
        (-3 * a, ((0, 0), (0, 0), (1, 0))),
        (3 * a, ((0, 0), (1, 0), (1, 0))),
        (-a, ((1, 0), (1, 0), (1, 0))),
    ]
    assert [(m.coeff, m.y_factors) for m in second] == [
        (-a, ((0, 0), (0, 0), (0, 0))),
        (3 * a, ((0, 0), (0, 0), (1, 0))),
        (-3 * a, ((0, 0), (1, 0), (1, 0))),
        (a, ((1, 0), (1, 0), (1, 0))),
    ]
    assert all(m.u_factors == () for row in (first, second) for m in row)
    assert first[2].factors == (("y", 0, 0), ("y", 0, 0), ("y", 1, 0)) and first[2].degree == 3
    assert two_dof().degrees == (2, 3) and not two_dof().is_odd
    assert two_dof().nonzero_orders == frozenset(range(1, 65))
    odd = two_dof().substitute({"b": 0})
    assert odd.is_odd and odd.nonzero_orders == frozenset(range(1, 65, 2))


def test_derivative_and_input_nonlinearities():
    sys = coupled_inputs()
    assert sys.B == sp.Matrix([[1, 0], [0, 1 + c2 * s]])
    assert sys.L == sp.Matrix([[s**2 + c1 * s + k1, -k2], [-1, s + k2]])
    first, second = sys.monomials
    assert SystemMonomial(b, ((0, 0), (1, 1)), ()) in first
    assert second == (SystemMonomial(g, ((1, 0),), ((1, 0),)),)
    assert second[0].factors == (("y", 1, 0), ("u", 1, 0))
    assert sys.has_input_nonlinearity and sys.highest_orders == (2, 1)
    only_input_square = PolynomialSystem([D(y1) + y1 + g * u**2, D(y2) + y2 - y1], [y1, y2], [u])
    assert only_input_square.nonzero_orders == {2}
    assert second[0].expr(sys.outputs, sys.inputs, t) == g * u2 * y2


def test_single_equation_agrees_with_polynomial_ode():
    y = sp.Function("y")(t)
    zeta, k = sp.symbols("zeta k")
    eq = sp.Eq(D(y, 2) + zeta * D(y) + k * y + b * y**2 * D(y) + a * y * D(y) ** 2 + g * y * u, u + c1 * D(u))
    ode, sys = PolynomialODE(eq, y, u), PolynomialSystem([eq], [y], [u])
    assert sys.L == sp.Matrix([[ode.L]]) and sys.B == sp.Matrix([[ode.B]])
    assert [(m.coeff, m.factors) for m in sys.monomials[0]] == [(m.coeff, m.factors) for m in ode.monomials]
    assert sys.params == ode.params
    assert sp.simplify(sys.H1[0, 0] - ode.H1) == 0


def test_mass_matrix_with_inertia_coupling():
    m = sp.Symbol("m")
    sys = PolynomialSystem([D(y1, 2) + m * D(y2, 2) + D(y1) + y1 - u, D(y2, 2) + D(y2) + y2 + a * y1**2],
                           [y1, y2], [u])
    assert sys.mass_matrix == sp.Matrix([[1, m], [0, 1]])


def test_taylor_expands_non_polynomial_terms():
    eqs = [D(y1, 2) + D(y1) + y1 + sp.sin(y1 - y2) - y1 + y2 - u, D(y2) + y2 - y1]
    sys = PolynomialSystem(eqs, [y1, y2], [u], taylor=3)
    assert sys.L == sp.Matrix([[s**2 + s + 1, 0], [-1, s + 1]])
    assert [(m.coeff, m.y_factors) for m in sys.monomials[0]] == [
        (-sp.Rational(1, 6), ((0, 0),) * 3), (sp.Rational(1, 2), ((0, 0), (0, 0), (1, 0))),
        (-sp.Rational(1, 2), ((0, 0), (1, 0), (1, 0))), (sp.Rational(1, 6), ((1, 0),) * 3)]
    assert sys.taylor == 3 and sys.equations[0].has(sp.sin)


def test_params_given_and_substitute():
    sys = PolynomialSystem(two_dof_equations(), [y1, y2], [u], params=[k1, k2, c1, c2, a, b])
    assert sys.params == (k1, k2, c1, c2, a, b)
    num = sys.substitute({"k1": 1, "k2": 2, c1: sp.Rational(1, 10), "c2": sp.Rational(1, 5)})
    assert num.params == (a, b) and sp.expand(num.L[1, 1] - (s**2 + s / 5 + 2)) == 0
    assert sys.parameter_values({"a": 1.0}) == {a: 1.0}
    assert two_dof() == two_dof() and hash(two_dof()) == hash(two_dof()) and two_dof() != num
    with pytest.raises(ModelError, match="unknown parameter 'q'"):
        sys.parameter_values({"q": 1})
    with pytest.raises(ModelError, match="missing value"):
        sys.parameter_values({"a": 1}, complete=True)


def test_summary_repr_and_latex():
    sys = two_dof()
    text = sys.summary()
    assert text.splitlines()[0] == "PolynomialSystem of 2 equations"
    assert "outputs:    y1(t), y2(t)" in text and "parameters: a, b, c1, c2, k1, k2" in text
    assert "y1'' + (c1 + c2)*y1' + (k1 + k2)*y1 - c2*y2' - k2*y2 + b*y1**2 + a*y1**3" in text
    assert "y2'' + c2*y2' + k2*y2 - c2*y1' - k2*y1 - a*y1**3" in text
    assert "det L(s) = s**4 + (c1 + 2*c2)*s**3" in text
    assert repr(sys) == text == str(sys) and len(text.splitlines()) == 8
    tex = sp.latex(sys)
    assert tex.startswith(r"\begin{aligned} \ddot{y_{1}} + \left(c_{1} + c_{2}\right) \dot{y_{1}}")
    assert r"&= u \\ \ddot{y_{2}}" in tex and tex.endswith(r"&= 0 \end{aligned}")
    coupled = coupled_inputs()
    assert r"+ b y_{1} \dot{y_{2}} + a y_{1}^{3} &= u_{1}" in sp.latex(coupled)
    assert r"+ g y_{2} u_{2} &= c_{2} \dot{u_{2}} + u_{2}" in sp.latex(coupled)
    assert "  y2' + k2*y2 - y1 + g*u2*y2 = c2*u2' + u2" in coupled.summary().splitlines()


F = sp.Function("F")
x = sp.Symbol("x")
BAD = [
    (ModelError, "`equations` has 1 entries but `outputs` has 2", lambda: PolynomialSystem([D(y1) + y1 - u], [y1, y2], [u])),
    (ModelError, "for a single equation use PolynomialODE", lambda: PolynomialSystem(D(y1) + y1 - u, [y1], [u])),
    (ModelError, r"`equations\[1\]`: `equation` is a string", lambda: PolynomialSystem([D(y1) + y1 - u, "y2"], [y1, y2], [u])),
    (ModelError, r"no linear term in y2\(t\) in any equation: column 1 of L\(s\) is zero",
     lambda: PolynomialSystem([D(y1) + y1 + y2**2 - u, D(y1) + y1 + y2**3], [y1, y2], [u])),
    (ModelError, r"`equations\[1\]` has no linear term in any output",
     lambda: PolynomialSystem([D(y1) + y1 + y2 - u, y1**2 + y2**3], [y1, y2], [u])),
    (ModelError, r"det L\(s\) = 0 identically",
     lambda: PolynomialSystem([D(y1) + y1 + D(y2) + y2 - u, 2 * D(y1) + 2 * y1 + 2 * D(y2) + 2 * y2], [y1, y2], [u])),
    (ModelError, r"det L\(s\) = .* has a root with real part >= 0",
     lambda: PolynomialSystem([D(y1, 2) + y1 - u, D(y2) + y2 - y1], [y1, y2], [u])),
    (NonPolynomialError, r"`equations\[0\]`: only polynomial nonlinearities .* got sin\(y1\(t\)\).*`taylor=N`",
     lambda: PolynomialSystem([D(y1) + y1 + sp.sin(y1) - u, D(y2) + y2], [y1, y2], [u])),
    (ModelError, r"`equations\[1\]`: unknown function F\(t\): only the outputs and inputs",
     lambda: PolynomialSystem([D(y1) + y1 - u, D(y2) + y2 + F(t)], [y1, y2], [u])),
    (ModelError, r"`equations\[1\]`: unknown function F\(a\) of the parameters",
     lambda: PolynomialSystem([D(y1) + y1 - u, D(y2) + F(a) * y2], [y1, y2], [u])),
    (ModelError, r"`equations\[0\]`: unsupported derivative",
     lambda: PolynomialSystem([D(y1) + y1 - u + sp.Derivative(y1 * u, t), D(y2) + y2], [y1, y2], [u])),
    (ModelError, r"`equations\[1\]`: the term t\*y2\(t\) depends on t explicitly",
     lambda: PolynomialSystem([D(y1) + y1 - u, D(y2) + t * y2], [y1, y2], [u])),
    (ModelError, r"`equations\[0\]`: complex coefficient I",
     lambda: PolynomialSystem([D(y1) + y1 + sp.I * y1**2 - u, D(y2) + y2], [y1, y2], [u])),
    (ModelError, r"`equations\[1\]`: constant term 3",
     lambda: PolynomialSystem([D(y1) + y1 - u, D(y2) + y2 + 3], [y1, y2], [u])),
    (ModelError, r"`equations\[0\]`: parameter name 's' is reserved",
     lambda: PolynomialSystem([D(y1) + s * y1 - u, D(y2) + y2], [y1, y2], [u])),
    (ModelError, r"`equations\[1\]`: parameter name 's2' is reserved",
     lambda: PolynomialSystem([D(y1) + y1 - u, D(y2) + sp.Symbol("s2") * y2], [y1, y2], [u])),
    (ModelError, r"`equations\[0\]`: parameter name 'Omega' is reserved",
     lambda: PolynomialSystem([D(y1) + sp.Symbol("Omega") * y1 - u, D(y2) + y2], [y1, y2], [u])),
    (ModelError, r"parameter name 'Q0' is reserved",
     lambda: PolynomialSystem([D(y1) + y1 - sp.Symbol("Q0") * u, D(y2) + y2], [y1, y2], [u])),
    (ModelError, "no input appears in any equation",
     lambda: PolynomialSystem([D(y1) + y1, D(y2) + y2 - y1], [y1, y2], [u])),
    (ModelError, r"the input `inputs\[1\]` = u2\(t\) appears in no equation",
     lambda: PolynomialSystem([D(y1) + y1 - u1, D(y2) + y2], [y1, y2], [u1, u2])),
    (ModelError, r"`outputs\[1\]` must be an undefined function of one symbol",
     lambda: PolynomialSystem([D(y1) + y1 - u, a], [y1, a], [u])),
    (ModelError, r"`inputs\[0\]` = u\(x\) is not a function of t",
     lambda: PolynomialSystem([D(y1) + y1], [y1], [sp.Function("u")(x)])),
    (ModelError, "`inputs` is empty", lambda: PolynomialSystem([D(y1) + y1], [y1], [])),
    (ModelError, r"`outputs` lists y1 twice \(entries 0 and 1\)",
     lambda: PolynomialSystem([D(y1) + y1 - u, D(y1) + y1], [y1, y1], [u])),
    (ModelError, "u is both an output and an input", lambda: PolynomialSystem([D(u) + u], [u], [u])),
    (ModelError, "`outputs` must be a sequence", lambda: PolynomialSystem([D(y1) + y1 - u], y1, [u])),
    (ModelError, "unknown parameter g", lambda: PolynomialSystem([D(y1) + a * y1 - u], [y1], [u], params=[a, g])),
    (ModelError, r"symbol\(s\) a appear in the equations but not in `params`",
     lambda: PolynomialSystem([D(y1) + a * y1 - u], [y1], [u], params=[])),
    (ModelError, "`taylor` must be a positive integer degree", lambda: PolynomialSystem([D(y1) + y1 - u], [y1], [u], taylor=0)),
    (ModelError, r"`equations\[0\]`: `taylor=1` drops the term",
     lambda: PolynomialSystem([D(y1) + y1 + sp.sin(y1) ** 2 - u], [y1], [u], taylor=1)),
]


@pytest.mark.parametrize("error, match, build", BAD, ids=[m[:40] for _, m, _ in BAD])
def test_errors_name_the_equation_and_say_what_works(error, match, build):
    with pytest.raises(error, match=match):
        build()
