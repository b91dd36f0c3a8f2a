"""Kernels of PolynomialSystem against the textbook probing substitution, PolynomialODE and a linear solve.

The reference (``probe``) substitutes ``u_j = sum_{r: j_r = j} exp(s_r t)`` and
``y_k = sum_A G_{k,A} exp(s_A t)`` (``A`` a non-empty subset of the exponents, each used once)
into the raw equations as written by the user, and solves for the coefficients subset by
subset; the coefficient of ``exp((s_1+...+s_n) t)`` is ``n!`` times the symmetric kernel. It
reads neither ``L``, ``B`` nor the monomials of the parsed model: the linear operator of each
step is found by evaluating the equations at unit coefficient vectors.
"""

from __future__ import annotations

import itertools
import math

import conftest
import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from test_system_model import D, coupled_inputs, g, two_dof, u, y1, y2

from volterra_sym import kernel, kernel_value
from volterra_sym._model import s_symbols
from volterra_sym._system import PolynomialSystem
from volterra_sym._system_probing import (
    system_kernel,
    system_kernel_function,
    system_kernel_relation,
    system_kernel_value,
)
from volterra_sym.errors import ModelError, OrderError

TWO_DOF = {"k1": 1.0, "k2": 2.0, "c1": 0.3, "c2": 0.2, "a": 0.7, "b": 0.4}
COUPLED = {"k1": 1.5, "k2": 0.8, "c1": 0.4, "c2": 0.3, "a": 0.6, "b": 0.5, "g": 0.9}


def _series_value(expr, system, J, svals, G, A, const):
    """``expr`` (a raw equation) as a multilinear series ``{mask: coefficient}`` on the subsets of ``A``."""
    t = system.t
    if isinstance(expr, sp.Add):
        out = {}
        for arg in expr.args:
            for mask, v in _series_value(arg, system, J, svals, G, A, const).items():
                out[mask] = out.get(mask, 0) + v
        return out
    if isinstance(expr, sp.Mul) or (isinstance(expr, sp.Pow) and expr.exp.is_Integer and expr.exp > 0):
        factors = expr.args if isinstance(expr, sp.Mul) else [expr.base] * int(expr.exp)
        out = {0: 1}
        for f in factors:
            right = _series_value(f, system, J, svals, G, A, const)
            new = {}
            for m1, v1 in out.items():
                for m2, v2 in right.items():
                    if not m1 & m2 and (m1 | m2) & ~A == 0:
                        new[m1 | m2] = new.get(m1 | m2, 0) + v1 * v2
            out = new
        return out
    func, order = (expr.expr, int(expr.derivative_count)) if isinstance(expr, sp.Derivative) else (expr, 0)
    mask_sum = lambda mask: sum(svals[r] for r in range(len(J)) if mask >> r & 1)
    if func in system.outputs:
        k = system.outputs.index(func)
        return {mask: mask_sum(mask) ** order * g[k] for mask, g in G.items() if mask & ~A == 0}
    if func in system.inputs:
        j = system.inputs.index(func)
        return {1 << r: svals[r] ** order for r in range(len(J)) if J[r] == j and (1 << r) & A}
    assert not expr.has(t), expr
    return {0: const(expr)}


def probe(system, J, svals, values, const=complex, solve=np.linalg.solve):
    """Textbook harmonic probing of the raw equations: ``n!`` times the symmetric kernels (all outputs)."""
    n, p = len(J), system.p
    eqs = [e.subs(values) for e in system.equations]
    G = {}
    for size in range(1, n + 1):
        for A in (sum(1 << r for r in c) for c in itertools.combinations(range(n), size)):
            def residual(g, A=A):
                G[A] = g
                return [_series_value(e, system, J, svals, G, A, const).get(A, 0) for e in eqs]
            zero = [const(0)] * p
            r = residual(zero)
            cols = [[x - y for x, y in zip(residual([const(int(i == k)) for i in range(p)]), r)] for k in range(p)]
            M = [[cols[k][i] for k in range(p)] for i in range(p)]
            G[A] = list(solve(M, [-x for x in r]))
    return G[(1 << n) - 1]


def _sympy_solve(M, rhs):
    return [sp.cancel(x) for x in sp.Matrix(M).applyfunc(sp.cancel).LUsolve(sp.Matrix(rhs).applyfunc(sp.cancel))]


RNG = np.random.default_rng(12)


def _frequencies(n):
    return list(RNG.uniform(-0.4, 0.1, n) + 1j * RNG.uniform(-2.5, 2.5, n))


CASES = [(two_dof, TWO_DOF, [(0,) * n for n in range(1, 6)]),
         (coupled_inputs, COUPLED, [(0,), (1,), (0, 1), (1, 1), (1, 0, 1), (0, 0, 1), (1, 0, 0, 1), (0, 1, 1, 0, 1)])]


@pytest.mark.parametrize("make, values, tuples", CASES, ids=["two_dof", "coupled_inputs"])
def test_kernels_equal_textbook_probing_numerically(make, values, tuples):
    system = make()
    for J in tuples:
        n = len(J)
        s = _frequencies(n)
        want = probe(system, J, s, values)
        for i in range(system.p):
            got = system_kernel_value(system, n, s, values, output=i, inputs=J) * math.factorial(n)
            assert_allclose(got, want[i], rtol=1e-10, atol=0)


@pytest.mark.parametrize("make, values", [(two_dof, TWO_DOF), (coupled_inputs, COUPLED)], ids=["two_dof", "coupled_inputs"])
def test_symmetric_kernels_equal_exact_sympy_probing(make, values):
    system = make()
    exact = {sp.Symbol(k): sp.nsimplify(v) for k, v in values.items()}
    for J in [(0,), (0, 0), (0, system.q - 1), (system.q - 1, 0, 0), (system.q - 1, 0, 0, system.q - 1)]:
        n = len(J)
        s = [sp.Rational(1, 3), sp.Rational(7, 5), sp.Rational(2, 7), sp.Rational(3, 2)][:n]  # real s > 0: no poles, exact rationals
        want = probe(system, J, s, exact, const=sp.sympify, solve=_sympy_solve)
        for i in range(system.p):
            sym = system_kernel(system, n, output=i, inputs=J, symmetric=True)
            got = sym.xreplace({**exact, **dict(zip(s_symbols(n), s))}) * math.factorial(n)
            assert got.is_Rational and got == want[i]


def test_second_order_probing_symbolic_in_s():
    system = two_dof()
    exact = {sp.Symbol(k): sp.nsimplify(v) for k, v in TWO_DOF.items()}
    s1, s2 = s_symbols(2)
    want = probe(system, (0, 0), [s1, s2], exact, const=sp.sympify, solve=_sympy_solve)
    for i in range(2):
        got = 2 * system_kernel(system, 2, output=i, symmetric=True).xreplace(exact)
        assert sp.cancel(got - want[i]) == 0


def test_first_order_kernel_is_the_linear_solve():
    system = coupled_inputs()
    num = system.substitute(COUPLED)
    f_L, f_B = sp.lambdify(sp.Symbol("s"), num.L), sp.lambdify(sp.Symbol("s"), num.B)
    f_H = sp.lambdify(sp.Symbol("s"), num.H1)
    for s in _frequencies(4):
        X = np.linalg.solve(np.array(f_L(s), dtype=complex), np.array(f_B(s), dtype=complex))
        assert_allclose(np.array(f_H(s), dtype=complex), X, rtol=1e-12)
        for i, j in itertools.product(range(2), range(2)):
            assert_allclose(system_kernel_value(system, 1, [s], COUPLED, output=i, inputs=(j,)), X[i, j], rtol=1e-12)
    s1 = s_symbols(1)[0]
    assert sp.cancel(system_kernel(system, 1, "y2", ("u1",)) - system.H1[1, 0].subs("s", s1)) == 0


ODES = ["duffing", "derivative_nonlinearity", "input_nonlinearity", "third_order"]


@pytest.mark.parametrize("name", ODES)
def test_single_equation_gives_polynomial_ode_kernels(name):
    ode = conftest.ALL[name]()
    system = PolynomialSystem([ode.equation], [ode.y], [ode.u])
    values = {p: 0.3 + 0.2 * k for k, p in enumerate(ode.params)}
    for n in range(1, 6):
        s = _frequencies(n)
        for symmetric in (False, True):
            want = kernel_value(ode, n, s, values, symmetric=symmetric)
            got = system_kernel_value(system, n, s, values, symmetric=symmetric)
            assert_allclose(got, want, rtol=1e-12, atol=1e-15 * abs(want))
    for n in (1, 2, 3):
        assert sp.cancel(system_kernel(system, n) - kernel(ode, n)) == 0


def test_relations_print_and_expand_to_the_kernels():
    system = coupled_inputs()
    rel = system_kernel_relation(system, 2, output="y2", inputs=("u1", "u2"))
    H1 = lambda out, inp, arg: system_kernel_function(1, out, (inp,))(arg)
    s1, s2 = s_symbols(2)
    assert rel.lhs == system_kernel_function(2, "y2", ("u1", "u2"))(s1, s2)
    assert rel.rhs.has(H1("y1", "u1", s1) * H1("y2", "u2", s2)) and rel.rhs.has(H1("y2", "u1", s1))
    assert str(rel).startswith("H_2^{y2;u1,u2}(s1, s2) = ") and rel.note == ""
    assert sp.latex(rel).startswith(r"H_2^{y2;u1,u2}{\left(s_{1},s_{2} \right)} = ")
    point = {**{sp.Symbol(k): sp.nsimplify(v) for k, v in COUPLED.items()},
             **dict(zip(s_symbols(3), (sp.Rational(1, 3), sp.Rational(7, 5), sp.Rational(2, 7))))}
    for n, J in [(1, (1,)), (2, (0, 1)), (3, (1, 0, 0))]:
        for i in range(2):
            rel = system_kernel_relation(system, n, output=i, inputs=J)
            want = system_kernel(system, n, output=i, inputs=J).xreplace(point)
            assert want.is_Rational and rel.explicit().xreplace(point) == want
    rels = [system_kernel_relation(system, 2, k, (0, 1)) for k in range(2)]
    assert rels[0].residuals == rels[1].residuals
    lhs = system.L.subs("s", s1 + s2) * sp.Matrix([r.rhs for r in rels])
    assert (lhs - rels[0].residuals).applyfunc(lambda e: sp.cancel(e.xreplace(point))) == sp.zeros(2, 1)


def test_odd_system_has_zero_even_relations():
    s1, s2 = s_symbols(2)
    odd = two_dof().substitute({"b": 0})
    rel = system_kernel_relation(odd, 2, output=1)
    assert rel.rhs == 0 and rel.note.startswith("zero: the system is odd")
    assert not system_kernel_relation(odd, 5, output=0).rhs.has(system_kernel_function(2, "y1", ("u", "u")))
    square = PolynomialSystem([D(y1) + y1 + g * u**2, D(y2) + y2 - y1], [y1, y2], [u])
    assert system_kernel_relation(square, 3).note == "zero: no term produces this order and input tuple"
    assert sp.cancel(system_kernel(square, 2, output=1) + g / ((s1 + s2 + 1) ** 2)) == 0
    assert system_kernel(odd, 4, output=0) == 0
    assert len(repr(system_kernel_relation(two_dof(), 5, output=0))) <= 240


BAD = [
    (ModelError, "`system` must be a PolynomialSystem", lambda: system_kernel(conftest.duffing(), 2)),
    (OrderError, "`n` must be a positive integer order", lambda: system_kernel(two_dof(), 0)),
    (OrderError, r"`output` must be an output index 0..1 or one of the names y1, y2; got 2", lambda: system_kernel(two_dof(), 2, output=2)),
    (OrderError, "`output` must be .* got 'y3'", lambda: system_kernel_relation(two_dof(), 2, output="y3")),
    (OrderError, r"`inputs` must name the 2 input channels of H_2 \(the system has 2 inputs: u1, u2\)",
     lambda: system_kernel(coupled_inputs(), 2)),
    (OrderError, "`inputs` must hold 3 input channels for H_3; got 2", lambda: system_kernel(coupled_inputs(), 3, inputs=(0, 1))),
    (OrderError, "`inputs` must be an input index 0..1 or one of the names u1, u2; got 'u'",
     lambda: system_kernel(coupled_inputs(), 1, inputs=("u",))),
    (OrderError, "`inputs` must be a sequence of 1 input channels", lambda: system_kernel(coupled_inputs(), 1, inputs=0)),
    (OrderError, "`s` must hold 2 frequencies for H_2", lambda: system_kernel_value(two_dof(), 2, [1j], TWO_DOF)),
    (ModelError, "missing value", lambda: system_kernel_value(two_dof(), 1, [1j], {"a": 1})),
    (OrderError, "symbolic symmetrisation of order 8", lambda: system_kernel(two_dof(), 8, symmetric=True)),
    (OrderError, "symmetrising H_10 numerically", lambda: system_kernel_value(two_dof(), 10, [1j] * 10, TWO_DOF)),
]


@pytest.mark.parametrize("error, match, call", BAD, ids=[m[:40] for _, m, _ in BAD])
def test_errors_name_the_argument(error, match, call):
    with pytest.raises(error, match=match):
        call()
