"""PolynomialODE: parsing, the exposed linear/nonlinear parts, display, and every input error."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from conftest import D, a, b, c, derivative_nonlinearity, duffing, g, input_nonlinearity, k, t, u, y, zeta
from volterra_sym import ModelError, NonPolynomialError, PolynomialODE, VolterraError

s = sp.Symbol("s")


def test_duffing_parts():
    ode = duffing()
    assert sp.expand(ode.L - (s**2 + zeta * s + k)) == 0
    assert ode.B == 1
    assert sp.simplify(ode.H1 - 1 / (s**2 + zeta * s + k)) == 0
    assert ode.order == 2
    assert ode.degrees == (3,)
    (mono,) = ode.monomials
    assert (mono.coeff, mono.y_orders, mono.u_orders) == (a, (0, 0, 0), ())
    assert ode.is_odd
    assert set(ode.params) == {zeta, k, a}
    assert {1, 3, 5, 7} <= ode.nonzero_orders and not ({2, 4, 6} & ode.nonzero_orders)


def test_eq_and_expression_forms_agree():
    lhs = D(y, 2) + zeta * D(y) + k * y + a * y**3
    assert PolynomialODE(sp.Eq(lhs, u), y, u) == PolynomialODE(lhs - u, y, u)


def test_derivative_products_and_input_terms():
    ode = derivative_nonlinearity()
    orders = {m.y_orders: m.coeff for m in ode.monomials}
    assert orders == {(0, 0, 1): b, (0, 1, 1): a}
    assert not ode.is_odd or all(m.degree % 2 for m in ode.monomials)
    ode = input_nonlinearity()
    assert sp.expand(ode.B - (1 + c * s)) == 0
    terms = {(m.y_orders, m.u_orders): m.coeff for m in ode.monomials}
    assert terms == {((0,), (0,)): b, ((), (0, 0)): g}
    assert ode.has_input_nonlinearity and not ode.is_odd
    assert ode.monomials_of_degree(2) == ode.monomials


def test_any_operator_order_and_degree():
    ode = PolynomialODE(D(y, 4) + 3 * D(y, 3) + D(y, 2) + zeta * D(y) + k * y + a * y**5 * D(y, 2) - u, y, u)
    assert ode.order == 4
    assert ode.degrees == (6,)
    assert ode.monomials[0].y_orders == (0, 0, 0, 0, 0, 2)


def test_params_default_and_explicit():
    assert PolynomialODE(D(y, 2) + k * y + a * y**3 - u, y, u, params=[k, a]).params == (k, a)
    assert PolynomialODE(D(y, 2) + D(y) + 2 * y + y**3 - u, y, u).params == ()


def test_summary_and_latex():
    ode = duffing()
    text = repr(ode)
    assert text.splitlines()[0] == "PolynomialODE  y'' + y'*zeta + k*y + a*y**3 = u"
    assert "L(s) = k + s**2 + s*zeta" in text
    assert "even-order kernel is zero" in text
    latex = ode._repr_latex_()
    assert r"\ddot{y}" in latex and r"\dot{y}" in latex and "a y^{3}" in latex


def test_taylor_option_expands_explicitly():
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + k * sp.sin(y) - u, y, u, taylor=5)
    coeffs = {m.degree: m.coeff for m in ode.monomials}
    assert coeffs == {3: -k / 6, 5: k / 120}


def test_substitute_keeps_the_taylor_degree():
    """A model built with ``taylor=N`` stays expandable after substitution (it used to re-parse without it)."""
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + k * sp.sin(y) - u, y, u, taylor=3)
    sub = ode.substitute({"k": 2})
    assert sub.taylor == 3
    assert {m.degree: m.coeff for m in sub.monomials} == {3: sp.Rational(-1, 3)}
    assert sp.expand(sub.L - (s**2 + zeta * s + 2)) == 0


def test_substitute():
    ode = duffing().substitute({"a": 0})
    assert ode.monomials == ()
    with pytest.raises(ModelError, match=r"unknown parameter 'q'"):
        duffing().substitute({"q": 1})
    with pytest.raises(ModelError, match=r"the value of k must be a number or a sympy expression; got 'abc'"):
        duffing().substitute({"k": "abc"})
    assert sp.expand(duffing().substitute({"k": np.float64(2.0), zeta: sp.Rational(1, 5)}).L - (s**2 + s / 5 + 2)) == 0


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    "term, shown",
    [
        (sp.sin(y), r"sin\(y\(t\)\)"),
        (sp.exp(y), r"exp\(y\(t\)\)"),
        (1 / y, r"1/y\(t\)"),
        (sp.sqrt(y), r"sqrt\(y\(t\)\)"),
        (sp.cos(D(y)), r"cos\(Derivative\(y\(t\), t\)\)"),
    ],
)
def test_non_polynomial_term(term, shown):
    with pytest.raises(NonPolynomialError, match=rf"only polynomial nonlinearities are supported; got {shown}.*taylor=N"):
        PolynomialODE(D(y, 2) + k * y + term - u, y, u)


def test_errors_are_value_errors():
    assert issubclass(VolterraError, ValueError)
    with pytest.raises(ValueError):
        PolynomialODE(D(y, 2) + k * y + sp.sin(y) - u, y, u)


def test_time_dependent_coefficient():
    with pytest.raises(ModelError, match=r"the term t\*y\(t\) depends on t explicitly.*time-invariant"):
        PolynomialODE(D(y, 2) + k * y + t * y - u, y, u)
    with pytest.raises(ModelError, match=r"depends on t explicitly"):
        PolynomialODE(D(y, 2) + k * y + sp.cos(t) * y**3 - u, y, u)


def test_no_linear_term():
    with pytest.raises(ModelError, match=r"no linear term in y\(t\): L\(s\) = 0.*e\.g\. k\*y\(t\)"):
        PolynomialODE(a * y**3 + b * D(y) ** 2 - u, y, u)


def test_constant_term():
    with pytest.raises(ModelError, match=r"constant term 3 .*not an equilibrium.*y -> y0 \+ y"):
        PolynomialODE(D(y, 2) + k * y + 3 - u, y, u)


def test_output_not_function_of_t():
    ys = sp.Symbol("y")
    with pytest.raises(ModelError, match=r"`y` must be an undefined function of one symbol, such as y\(t\)"):
        PolynomialODE(k * ys - u, ys, u)
    with pytest.raises(ModelError, match=r"`y` must be an undefined function"):
        PolynomialODE(k * y - u, sp.Function("y")(t, sp.Symbol("x")), u)


def test_input_not_function_of_t():
    tau = sp.Symbol("tau")
    with pytest.raises(ModelError, match=r"`u` must be an undefined function of t"):
        PolynomialODE(D(y, 2) + k * y - sp.Function("u")(tau), y, sp.Function("u")(tau))
    with pytest.raises(ModelError, match=r"`u` must be an undefined function of t"):
        PolynomialODE(D(y, 2) + k * y - sp.Symbol("u"), y, sp.Symbol("u"))
    with pytest.raises(ModelError, match=r"`y` and `u` must be different functions"):
        PolynomialODE(D(y, 2) + k * y, y, y)


def test_unknown_function_of_t():
    w = sp.Function("w")(t)
    with pytest.raises(ModelError, match=r"unknown function w\(t\).*only the output y\(t\) and the input u\(t\)"):
        PolynomialODE(D(y, 2) + k * y + w * y - u, y, u)


def test_unknown_parameter():
    q = sp.Symbol("q")
    with pytest.raises(ModelError, match=r"unknown parameter q: it does not appear in the equation"):
        PolynomialODE(D(y, 2) + k * y - u, y, u, params=[k, q])
    with pytest.raises(ModelError, match=r"symbol\(s\) a appear in the equation but not in `params`"):
        PolynomialODE(D(y, 2) + k * y + a * y**3 - u, y, u, params=[k])
    with pytest.raises(ModelError, match=r"`params` must be sympy Symbols; got 'k'"):
        PolynomialODE(D(y, 2) + k * y - u, y, u, params=["k"])
    with pytest.raises(ModelError, match=r"`params` must not contain the time variable t"):
        PolynomialODE(D(y, 2) + k * y - u, y, u, params=[k, t])


def test_autonomous_system_has_no_volterra_series():
    mu = sp.Symbol("mu")
    van_der_pol = D(y, 2) - mu * (1 - y**2) * D(y) + y
    with pytest.raises(ModelError, match=r"autonomous system has no Volterra series.*Van der Pol"):
        PolynomialODE(van_der_pol, y, u)
    with pytest.raises(ModelError, match=r"no input `u` given.*Van der Pol"):
        PolynomialODE(van_der_pol, y)


def test_bad_taylor_degree():
    with pytest.raises(ModelError, match=r"`taylor` must be a positive integer degree >= 1; got 0"):
        PolynomialODE(D(y, 2) + k * sp.sin(y) - u, y, u, taylor=0)


# ------------------------------------------- issue 11: no silent wrong model
def test_parameter_named_like_the_laplace_variable_is_refused():
    s_param = sp.Symbol("s")
    with pytest.raises(ModelError, match=r"parameter name 's' is reserved: `s` is the Laplace variable"):
        PolynomialODE(D(y, 2) + zeta * D(y) + s_param * y + a * y**3 - u, y, u)
    with pytest.raises(ModelError, match=r"parameter name 's' is reserved"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + sp.Symbol("s", positive=True) * y**3 - u, y, u)
    with pytest.raises(ModelError, match=r"parameter name 's2' is reserved.*kernel arguments"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + sp.Symbol("s2") * y**3 - u, y, u)
    # names that merely start with s are parameters like any other
    assert sp.Symbol("sigma") in PolynomialODE(D(y, 2) + sp.Symbol("sigma") * D(y) + k * y - u, y, u).params


@pytest.mark.parametrize("name", ["Y_0", "Y_1", "U_0", "U_1"])
def test_real_symbols_named_like_the_placeholders_stay_parameters(name):
    p = sp.Symbol(name, real=True)
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + k * y + p * y**2 + a * y**3 - u + D(u), y, u)
    assert {(m.y_orders, m.coeff) for m in ode.monomials} == {((0, 0), p), ((0, 0, 0), a)}
    assert sp.expand(ode.L - (s**2 + zeta * s + k)) == 0 and sp.expand(ode.B - (1 - s)) == 0
    assert p in ode.params


def test_a_time_symbol_with_other_assumptions_is_refused():
    with pytest.raises(ModelError, match=r"symbol 't' in the equation is not the time variable"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + sp.Symbol("t", real=True) * y**3 - u, y, u)


def test_taylor_keeps_the_users_polynomial_terms():
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + k * sp.sin(y) + a * y**5 - u, y, u, taylor=3)
    assert {m.degree: m.coeff for m in ode.monomials} == {3: -k / 6, 5: a}
    duff = PolynomialODE(D(y, 2) + zeta * D(y) + k * y + a * y**3 - u, y, u, taylor=2)
    assert duff == duffing() and duff.monomials == duffing().monomials


def test_taylor_refuses_a_degree_that_drops_a_term():
    with pytest.raises(ModelError, match=r"`taylor=2` drops the term .*y\(t\)\*\*3\*sin\(y\(t\)\).*Raise `taylor`"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + a * y**3 * sp.sin(y) - u, y, u, taylor=2)


def test_taylor_integers_are_uniform():
    expected = PolynomialODE(D(y, 2) + zeta * D(y) + k * sp.sin(y) - u, y, u, taylor=3).monomials
    assert PolynomialODE(D(y, 2) + zeta * D(y) + k * sp.sin(y) - u, y, u, taylor=np.int64(3)).monomials == expected
    for bad in (True, 3.0, "3"):
        with pytest.raises(ModelError, match=r"`taylor` must be a positive integer degree; got"):
            PolynomialODE(D(y, 2) + zeta * D(y) + k * sp.sin(y) - u, y, u, taylor=bad)


@pytest.mark.parametrize(
    "lhs, roots",
    [
        (D(y, 2) + sp.Rational(1, 5) * D(y) - y + y**3, r"-1\.105, 0\.9050"),  # double well about y = 0
        (D(y, 2) + y + y**3, r"-1\.0\*I, 1\.0\*I"),  # undamped: marginal
        (D(y) + y**2, r"0"),  # an integrator: marginal
        (D(y, 3) + D(y, 2) + D(y) + 2 * y, None),  # Routh: 1*1 - 2 < 0
    ],
)
def test_numeric_unstable_or_marginal_linear_part_is_refused(lhs, roots):
    match = r"L\(s\) = .* has a root with real part >= 0 \(its roots: " + (roots or "") + r".*unstable or marginal"
    with pytest.raises(ModelError, match=match):
        PolynomialODE(lhs - u, y, u)


def test_numeric_stable_linear_parts_are_accepted():
    for lhs in (D(y, 2) + 0.2 * D(y) + y, D(y, 3) + 2 * D(y, 2) + 3 * D(y) + 5 * y, 2 * y, D(y) + sp.sqrt(2) * y):
        ode = PolynomialODE(lhs + y**3 - u, y, u)
        assert all(sp.re(r) < 0 for r in sp.Poly(ode.L, s).nroots()) or ode.order == 0


@pytest.mark.parametrize("coeff", [(1 + 2 * sp.I) * a, sp.I * k, sp.I])
def test_complex_coefficients_are_refused(coeff):
    with pytest.raises(ModelError, match=r"complex coefficient .*I.* coefficients must be real"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + coeff * y**3 - u, y, u)
    with pytest.raises(ModelError, match=r"complex coefficient"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + coeff * y - u, y, u)


def test_imaginary_unit_that_cancels_is_real():
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + k * y + sp.I * (sp.I * a) * y**3 - u, y, u)
    assert ode.monomials[0].coeff == -a


@pytest.mark.parametrize(
    "equation, shown",
    [
        ("y(t).diff(t, 2) + zeta*y(t) - u(t)", r"`equation` is a string; pass a sympy expression.*E, I, N, O, Q, S, beta"),
        (None, r"`equation` must be a sympy expression .* or a sympy.Eq .*got NoneType None"),
        ([D(y, 2) + k * y - u], r"`equation` must be a sympy expression .*got list"),
        (3, r"`equation` must be a sympy expression .*got the number 3"),
        (sp.Integer(0), r"`equation` must be a sympy expression .*got the number 0"),
        (sp.Eq(y, y), r"`equation` must be a sympy expression .*got BooleanTrue"),
    ],
)
def test_equation_of_the_wrong_kind(equation, shown):
    with pytest.raises(ModelError, match=shown):
        PolynomialODE(equation, y, u)


@pytest.mark.parametrize("y_arg, u_arg, shown", [
    ("y", u, r"`y` must be an undefined function"), (None, u, r"`y` must be an undefined function"),
    (y, 5, r"`u` must be an undefined function of t"), (y, sp.Function("u"), r"`u` must be an undefined function of t"),
])
def test_output_and_input_of_the_wrong_type(y_arg, u_arg, shown):
    with pytest.raises(ModelError, match=shown):
        PolynomialODE(D(y, 2) + k * y - u, y_arg, u_arg)


@pytest.mark.parametrize("params", [5, "k", k])
def test_params_not_a_sequence(params):
    with pytest.raises(ModelError, match=r"`params` must be a sequence of sympy Symbols"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y - u, y, u, params=params)


def test_nan_and_infinite_coefficients_are_named():
    with pytest.raises(ModelError, match=r"a NaN coefficient in the equation"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + float("nan") * y**3 - u, y, u)
    with pytest.raises(ModelError, match=r"an infinite coefficient"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + sp.oo * y**3 - u, y, u)


def test_unknown_function_of_the_parameters():
    f = sp.Function("f")
    with pytest.raises(ModelError, match=r"unknown function f\(k\) of the parameters.*replace f\(k\) by a symbol"):
        PolynomialODE(D(y, 2) + zeta * D(y) + k * y + f(k) * y**3 - u, y, u)


def test_parameter_values_is_the_one_unknown_parameter_check():
    ode = duffing()
    assert ode.parameter_values({"k": 1.0, a: 2}) == {k: 1.0, a: 2}
    with pytest.raises(ModelError, match=r"unknown parameter 'q'; the parameters are \['a', 'k', 'zeta'\]"):
        ode.parameter_values({"q": 1.0})
    with pytest.raises(ModelError, match=r"missing value\(s\) for parameter\(s\) k, zeta"):
        ode.parameter_values({"a": 1.0}, complete=True)
    with pytest.raises(ModelError, match=r"parameter values must be a mapping"):
        ode.parameter_values([1.0])
