"""Kernel relations and explicit kernels against independent derivations.

The oracle here is the textbook definition of harmonic probing, implemented from
scratch: substitute ``u = sum_i e^{s_i t}`` and ``y = sum_S A_S e^{(sum_{i in S} s_i) t}``
(``S`` over the non-empty subsets of ``{1..n}``) into the ODE, expand every product,
and extract the coefficient of ``e^{(s_1 + ... + s_n) t}``; then
``H_n^sym(s_1..s_n) = A_{1..n} / n!``. It shares no code with the engine (which
works with compositions and block kernels, not subsets).
"""

from __future__ import annotations

import itertools
import math
import random

import numpy as np
import pytest
import sympy as sp
from sympy import QQ_I

from conftest import ALL, a, b, c, duffing, helmholtz, k, m, quadratic_cubic, zeta
from volterra_sym import ModelError, OrderError, kernel, kernel_relation, kernel_value, s_symbols, symmetrize
from volterra_sym._probing import H, kernel_program

S = sp.Symbol("s")


def probe_exponentials(ode, n, point=None):
    """Symmetric H_n by substituting sums of exponentials: the textbook definition.

    Symbolic when ``point`` is None; otherwise exact Gaussian-rational arithmetic
    at ``point`` (a dict of values for the s's and the parameters).
    """
    svars = s_symbols(n)
    if point is None:
        num = lambda e: e
    else:
        num = lambda e: QQ_I.from_sympy(sp.sympify(e).xreplace(point))
    sv = [num(s) for s in svars]
    full = frozenset(range(n))
    A: dict[frozenset, object] = {}

    def ssum(subset):
        out = num(0)
        for i in subset:
            out = out + sv[i]
        return out

    def series_y(d):
        # D^d y = sum_S A_S (sum s_S)^d x^S  (only subsets solved so far)
        return {S_: A_S * ssum(S_) ** d for S_, A_S in A.items()}

    def series_u(e):
        return {frozenset([i]): sv[i] ** e for i in range(n)}

    def mul(p, q, target):
        out = {}
        for s1, v1 in p.items():
            for s2, v2 in q.items():
                if s1 & s2:
                    continue  # e^{2 s_i t} never reaches the coefficient of x_1..x_n
                key = s1 | s2
                if key <= target:
                    out[key] = out[key] + v1 * v2 if key in out else v1 * v2
        return out

    def poly_at(poly, x):
        out = num(0)
        for (deg,), coeff in sp.Poly(poly, S).terms():
            out = out + num(coeff) * x**deg
        return out

    for size in range(1, n + 1):
        for subset in map(frozenset, itertools.combinations(range(n), size)):
            rhs = poly_at(ode.B, sv[next(iter(subset))]) if size == 1 and ode.B != 0 else num(0)
            nonlinear = num(0)
            for mono in ode.monomials:
                prod = {frozenset(): num(1)}
                for d in mono.y_orders:
                    prod = mul(prod, series_y(d), subset)
                for e in mono.u_orders:
                    prod = mul(prod, series_u(e), subset)
                if subset in prod:
                    nonlinear = nonlinear + num(mono.coeff) * prod[subset]
            A[subset] = (rhs - nonlinear) / poly_at(ode.L, ssum(subset))
    return A[full] / num(math.factorial(n))


def _random_point(ode, n, rng):
    vals = {p: sp.Rational(rng.randint(1, 9), rng.randint(1, 5)) for p in ode.params}
    vals.update({s: sp.Rational(rng.randint(-9, 9), rng.randint(1, 4)) + sp.I * rng.randint(-5, 5) for s in s_symbols(n)})
    return vals


def _symmetric_block_value(ode, n, point):
    """The engine's block kernel averaged over all n! argument orders, exactly in QQ_I."""
    prog = kernel_program(ode, n)
    svars = s_symbols(n)
    const = QQ_I.from_sympy
    env = {p: const(point[p]) for p in ode.params}
    total = QQ_I.zero
    for perm in itertools.permutations([point[s] for s in svars]):
        env.update({s: const(v) for s, v in zip(svars, perm)})
        total += prog.evaluate(env, const)[n]
    return total / QQ_I.from_sympy(sp.Integer(math.factorial(n)))


@pytest.mark.parametrize("name", sorted(ALL))
@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_recursion_matches_exponential_probing(name, n):
    """Symmetrised block kernels equal the textbook probing result exactly.

    For n <= 2 the identity is proven symbolically (cancel of the difference); for
    every n <= 5 the two rational functions are also compared exactly (Gaussian
    rational arithmetic, no rounding) at random rational complex points: a
    randomised polynomial identity test (Schwartz-Zippel).
    """
    ode = ALL[name]()
    if n <= 2:
        ours = symmetrize(kernel(ode, n), s_symbols(n))
        assert sp.cancel(sp.together(ours - probe_exponentials(ode, n))) == 0
    rng = random.Random(1000 * n + len(name))
    for _ in range(3):
        point = _random_point(ode, n, rng)
        assert _symmetric_block_value(ode, n, point) == probe_exponentials(ode, n, point)


def test_worden_tomlinson_gfrfs():
    """Worden & Tomlinson, Nonlinearity in Structural Dynamics (2001), §8.3: for
    m y'' + c y' + k1 y + k2 y^2 + k3 y^3 = x,
    H2 = -k2 H1(w1) H1(w2) H1(w1+w2),
    H3 = (1/6) H1(w1) H1(w2) H1(w3) H1(w1+w2+w3) {4 k2^2 [H1(w1+w2) + H1(w2+w3) + H1(w3+w1)] - 6 k3}
    (here k1 = k, k2 = b, k3 = a, in the Laplace variable s = j w).

    Both sides are written with H1 as an unevaluated function, so the identity is
    checked as a polynomial identity in the independent values H1(.), which is
    stronger than equality of the rational functions; the explicit H1 is checked
    against 1/(m s^2 + c s + k) separately.
    """
    ode = quadratic_cubic()
    h1 = H(1)
    s1, s2, s3 = s_symbols(3)
    H2 = -b * h1(s1) * h1(s2) * h1(s1 + s2)
    H3 = sp.Rational(1, 6) * h1(s1) * h1(s2) * h1(s3) * h1(s1 + s2 + s3) * (
        4 * b**2 * (h1(s1 + s2) + h1(s2 + s3) + h1(s3 + s1)) - 6 * a
    )
    assert sp.cancel(ode.H1 - 1 / (m * S**2 + c * S + k)) == 0
    assert sp.expand(symmetrize(kernel(ode, 2, h1=True), (s1, s2)) - H2) == 0
    assert sp.expand(symmetrize(kernel(ode, 3, h1=True), (s1, s2, s3)) - H3) == 0


def test_duffing_relations_block_form():
    ode = duffing()
    s1, s2, s3 = s_symbols(3)
    rel = kernel_relation(ode, 3)
    h1 = H(1)
    assert rel.rhs == -a * h1(s1) * h1(s2) * h1(s3) * h1(s1 + s2 + s3)
    assert str(rel) == "H_3(s1, s2, s3) = -a*H_1(s1)*H_1(s2)*H_1(s3)*H_1(s1 + s2 + s3)"
    outer5 = h1(sum(s_symbols(5)))
    # H5: the three compositions (1,1,3), (1,3,1), (3,1,1) of the cubic term
    rel5 = kernel_relation(ode, 5)
    assert len(sp.Add.make_args(sp.expand(rel5.rhs / outer5))) == 3
    assert "H_3(s3, s4, s5)" in str(rel5.rhs)
    # H7: compositions of 7 into three odd parts: 3 x (1,1,5) and 3 x (1,3,3)
    rel7 = kernel_relation(ode, 7)
    assert len(sp.Add.make_args(sp.expand(rel7.rhs / h1(sum(s_symbols(7)))))) == 6
    # a dynamic input operator keeps 1/L explicit
    rel2 = kernel_relation(ALL["input_nonlinearity"](), 2)
    assert not rel2.rhs.has(h1(sum(s_symbols(2))))


def test_odd_system_even_kernels_vanish_and_say_so():
    rel = kernel_relation(duffing(), 4)
    assert rel.rhs == 0
    assert "odd in (y, u)" in rel.note and "even-order kernel vanishes" in rel.note
    assert "[zero: the system is odd" in str(rel)
    assert kernel(duffing(), 4) == 0


def test_quadratic_terms_give_even_orders():
    ode = helmholtz()
    assert ode.kernel_is_nonzero(2) and ode.kernel_is_nonzero(4)
    assert kernel_relation(ode, 2).rhs != 0


def test_relation_explicit_equals_kernel():
    """The printed relation, with lower kernels substituted, is the block kernel (exactly, at random points)."""
    rng = random.Random(7)
    for ode in (duffing(), quadratic_cubic()):
        for n in (2, 3, 4):
            diff = kernel_relation(ode, n).explicit() - kernel(ode, n)
            for _ in range(2):
                assert sp.nsimplify(sp.expand(diff.xreplace(_random_point(ode, n, rng)))) == 0


def test_kernel_with_h1_symbols():
    expr = kernel(duffing(), 3, h1=True)
    s1, s2, s3 = s_symbols(3)
    assert expr == -a * H(1)(s1) * H(1)(s2) * H(1)(s3) * H(1)(s1 + s2 + s3)


def test_high_order_program_is_polynomial_in_size():
    sizes = {n: len(kernel_program(duffing(), n).assignments) for n in (5, 9, 13)}
    # interval DP: one kernel per interval, n(n+1)/2 of them (even-length ones vanish)
    assert sizes[13] <= 13 * 14 // 2
    assert sizes[5] < sizes[9] < sizes[13]


def test_kernel_value_numeric_symmetric_and_block():
    ode = duffing()
    vals = {"k": 2.0, "zeta": 0.1, "a": 0.7}
    point = (1j, 2j, -1j, 0.5j, -3j)
    block = symmetrize(kernel(ode, 5), s_symbols(5))
    expected = complex(block.xreplace({**dict(zip(s_symbols(5), point)), k: 2.0, zeta: 0.1, a: 0.7}))
    np.testing.assert_allclose(kernel_value(ode, 5, point, vals), expected, rtol=1e-12, atol=0)
    perm = kernel_value(ode, 5, point[::-1], vals)
    np.testing.assert_allclose(perm, expected, rtol=1e-12, atol=0)
    single = kernel_value(ode, 5, point, vals, symmetric=False)
    assert abs(single - expected) > 1e-6 * abs(expected)  # the block kernel is not symmetric


def test_bad_orders():
    ode = duffing()
    for bad, msg in [(0, r">= 1; got 0"), (-2, "got -2"), (2.5, "got 2.5"), ("3", "got '3'"), (True, "got True")]:
        with pytest.raises(OrderError, match=rf"`n` must be a positive integer order.*{msg}"):
            kernel_relation(ode, bad)
    with pytest.raises(OrderError, match=r"`s` must hold 3 frequencies for H_3; got 2"):
        kernel_value(ode, 3, (1j, 2j), {"k": 1, "zeta": 1, "a": 1})
    with pytest.raises(ModelError, match=r"`values` lacks the parameter\(s\) a"):
        kernel_value(ode, {"k": 1, "zeta": 1}, (1j,))
    with pytest.raises(OrderError, match=r"symbolic symmetrisation of order 8 needs 40320 terms"):
        symmetrize(sp.Integer(1), s_symbols(8))


def test_numpy_integer_orders_are_accepted():
    ode = duffing()
    assert kernel_relation(ode, np.int64(3)).n == 3 and kernel_relation(ode, np.int64(3)).rhs == kernel_relation(ode, 3).rhs


@pytest.mark.parametrize("bad", ["x", None, [1, 2], sp.Symbol("y")])
def test_entry_points_refuse_what_is_not_an_ode(bad):
    """Issue 11, item 7: a ModelError naming `ode`, never an AttributeError from sympy or Python."""
    from volterra_sym import brute_force_contribution, harmonic_program, harmonic_series, harmonic_value

    calls = [
        lambda: kernel_relation(bad, 3),
        lambda: kernel(bad, 3),
        lambda: kernel_program(bad, 3),
        lambda: kernel_value(bad, {}, (1j,)),
        lambda: harmonic_program(bad, 3),
        lambda: harmonic_series(bad, 3),
        lambda: harmonic_value(bad, {}, 1.0, 0.1, order=3),
        lambda: brute_force_contribution(bad, 3, 1),
    ]
    for call in calls:
        with pytest.raises(ModelError, match=r"`(ode|model)` must be a PolynomialODE(, e\.g\.| or a PolynomialSystem, e\.g\.) PolynomialODE\(.*got "):
            call()
