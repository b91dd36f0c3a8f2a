"""Equilibria, the model about one (`about`) and the double-well module (issue 11).

Proofs: (a) the shifted model, with x = y - y0 put back, is the original equation;
(b) the engine's c_n(m) of the shifted model equal the brute-force tuple sums;
(c) the generated module and the numeric recursion match simulations of the
*original* double well started in its right well (tests/data/double_well_reference.npz,
made by tests/data/make_double_well_reference.py), with the truncation error falling
like Q0**(N + 2).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import volterra_sym as vs
from volterra_sym import ModelError, PolynomialODE, about, equilibria, stability_condition
from volterra_sym.codegen import compile_module
from volterra_sym.codegen._derive import load_derivation
from volterra_sym.generated import double_well as dw
from volterra_sym._harmonics import G

ROOT = Path(__file__).resolve().parents[1]
REF = np.load(ROOT / "tests" / "data" / "double_well_reference.npz")
DER = load_derivation(ROOT / "derivations" / "double_well.py")

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
k, zeta, a, b, c, w = sp.symbols("k zeta a b c w")


def duffing() -> PolynomialODE:
    return PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)


def mixed() -> PolynomialODE:
    """Static quadratic term, y*y' (shifts the damping) and y*u (shifts the input operator)."""
    return PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + c * y * y.diff(t) + k * y + b * y**2 + y * u - u, y, u)


# ------------------------------------------------------------ equilibria
def test_symbolic_equilibria_of_the_duffing_oscillator():
    eqs = equilibria(duffing())
    assert {sp.simplify(e.y0) for e in eqs} == {0, sp.sqrt(-k / a), -sp.sqrt(-k / a)}
    for e in eqs:
        if e.y0 == 0:
            assert sp.expand(e.L - (sp.Symbol("s") ** 2 + zeta * sp.Symbol("s") + k)) == 0
            assert e.condition == sp.And(k > 0, zeta > 0)
        else:
            assert sp.expand(e.L - (sp.Symbol("s") ** 2 + zeta * sp.Symbol("s") - 2 * k)) == 0
            assert e.condition == sp.And(k < 0, zeta > 0)
        assert e.stable is None and e.poles is None
    assert "stable iff" in repr(eqs[0])


def test_numeric_equilibria_of_the_double_well():
    eqs = equilibria(duffing(), {"k": -1, "zeta": 0.2, "a": 1})
    assert_allclose([float(e.y0) for e in eqs], [-1, 0, 1], rtol=0, atol=1e-14)
    assert [e.stable for e in eqs] == [True, False, True]
    well = np.sort_complex(np.array([-0.1 + 1j * np.sqrt(1.99), -0.1 - 1j * np.sqrt(1.99)]))
    for e in (eqs[0], eqs[2]):
        assert_allclose(np.sort_complex(np.array(e.poles)), well, rtol=1e-12)
    # the hump: s**2 + 0.2 s - 1 has roots -0.1 +- sqrt(1.01)
    assert_allclose(sorted(p.real for p in eqs[1].poles), [-0.1 - np.sqrt(1.01), -0.1 + np.sqrt(1.01)], rtol=1e-12)
    assert repr(eqs[2]).startswith("Equilibrium(y0=1, stable, poles=[-0.1+1.41067j")


def test_numeric_equilibria_single_well_and_double_root():
    (only,) = equilibria(duffing(), {k: 1, zeta: 0.1, a: 1})  # hardening: one well
    assert float(only.y0) == 0 and only.stable
    (triple,) = equilibria(duffing(), {k: 0, zeta: 0.1, a: 1})  # y0 = 0 triple root, L = s**2 + 0.1 s
    assert float(triple.y0) == 0 and triple.stable is False


def test_mixed_model_equilibria_and_shift():
    eqs = equilibria(mixed())
    assert {e.y0 for e in eqs} == {0, -k / b}
    shifted = about(mixed(), -k / b)
    s = shifted.s
    assert sp.simplify(shifted.L - (s**2 + (zeta - c * k / b) * s - k)) == 0
    assert sp.simplify(shifted.B - (1 + k / b)) == 0
    assert sp.simplify(shifted.equilibrium + k / b) == 0


@pytest.mark.parametrize("n", [2, 3, 4])
def test_stability_condition_matches_the_roots(n):
    """Lienard-Chipart conditions against numpy's roots on random real polynomials."""
    s = sp.Symbol("s")
    cs = sp.symbols(f"c0:{n + 1}")
    cond = stability_condition(sum(ci * s**i for i, ci in enumerate(cs)))
    rng = np.random.default_rng(n)
    agree = 0
    for _ in range(200):
        vals = rng.uniform(-0.5, 2.0, n + 1)
        vals[n] = abs(vals[n]) + 0.1
        stable = bool(np.all(np.roots(vals[::-1]).real < 0))
        assert bool(cond.subs(dict(zip(cs, vals)))) == stable, vals
        agree += stable
    assert 0 < agree < 200  # both outcomes occur


# -------------------------------------------------------------- about
@pytest.mark.parametrize("model, y0", [
    (duffing, sp.sqrt(-k / a)),
    (duffing, -sp.sqrt(-k / a)),
    (lambda: PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) - a * w**2 * y + a * y**3 - u, y, u), w),
    (mixed, -k / b),
])
def test_shifted_model_is_the_original_equation(model, y0):
    """(a) Put x = y - y0 back into the shifted model: the original equation, term by term."""
    ode = model()
    shifted = about(ode, y0)
    x = sp.Function("x")(t)
    back = shifted.equation.subs(y, x).subs(x, y - y0).doit()
    assert sp.simplify(sp.expand(back - ode.equation)) == 0
    assert sp.simplify(shifted.equilibrium - y0) == 0


def test_double_well_shifted_form():
    shifted = about(duffing(), sp.sqrt(-k / a))
    x = y  # same function symbol, now the deviation
    expected = x.diff(t, 2) + zeta * x.diff(t) - 2 * k * x + 3 * a * sp.sqrt(-k / a) * x**2 + a * x**3 - u
    assert sp.simplify(shifted.equation - expected) == 0
    assert shifted.params == (a, k, zeta)
    assert "about the equilibrium y0 = sqrt(-k/a)" in shifted.summary()


def test_about_twice_adds_the_equilibria_and_numeric_shift():
    ode = duffing().substitute({"k": -4, "a": 1})  # wells at +-2
    right = about(ode, 2)
    assert right.equilibrium == 2
    assert [float(e.y0) for e in equilibria(right, {"zeta": 0.3})] == pytest.approx([-4, -2, 0], abs=1e-12)
    back = about(right, -2)  # to the hump, in two steps
    assert back.equilibrium == 0 and sp.expand(back.equation - ode.equation) == 0
    assert about(ode, 2.0000000000001).equilibrium == pytest.approx(2)  # numeric tolerance 1e-9


def test_equilibrium_in_substitute_equality_and_hash():
    ode = about(duffing(), sp.sqrt(-k / a))
    num = ode.substitute({"k": -1, "a": 4})
    assert num.equilibrium == sp.Rational(1, 2)
    plain = PolynomialODE(num.equation, y, u)
    assert plain.equilibrium == 0 and plain != num
    same = PolynomialODE(num.equation, y, u, equilibrium=sp.sqrt(sp.Rational(1, 4)))
    assert same == num and hash(same) == hash(num)
    assert "about the equilibrium" not in plain.summary()


def test_about_refuses_a_non_equilibrium():
    with pytest.raises(ModelError, match=r"`y0` = 1 is not an equilibrium of .*leaves a \+ k"):
        about(duffing(), 1)
    with pytest.raises(ModelError, match=r"`y0` = 1.10* is not an equilibrium .* leaves 0.231"):
        about(duffing().substitute({"k": -1, "a": 1}), 1.1)
    with pytest.raises(ModelError, match=r"`y0` must be a constant"):
        about(duffing(), t)
    with pytest.raises(ModelError, match=r"`y0` must be a number or a sympy expression"):
        about(duffing(), object())
    with pytest.raises(ModelError, match=r"`ode` must be a PolynomialODE"):
        about("y'' + y = u", 0)


def test_equilibria_bad_input():
    with pytest.raises(ModelError, match=r"`values` must give a real number for every parameter; missing a"):
        equilibria(duffing(), {"k": -1, "zeta": 0.1})
    with pytest.raises(ModelError, match=r"`values` must be a mapping"):
        equilibria(duffing(), [1, 2, 3])
    with pytest.raises(ModelError, match=r"complex coefficient .* not real"):
        equilibria(duffing(), {"k": -1, "zeta": 0.1, "a": 1j})
    with pytest.raises(ModelError, match=r"unknown parameter 'q'"):
        equilibria(duffing(), {"q": 1})
    with pytest.raises(ModelError, match=r"`ode` must be a PolynomialODE"):
        equilibria(None)
    flat = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + b * y.diff(t) ** 3 - u, y, u)
    with pytest.raises(ModelError, match=r"every constant y is an equilibrium .* not isolated"):
        equilibria(flat)


# ----------------------------------------------- engine on the shifted model
SHIFTED = DER.ode  # x'' + zeta x' + 2 a y_e**2 x + 3 a y_e x**2 + a x**3 = u


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5])
def test_engine_equals_brute_force_on_the_shifted_model(n):
    """(b) Ring-expanded c_n(m) of the recursion == plain sum over the 2**n input tuples."""
    hs = vs.harmonic_series(SHIFTED, 5)
    ex = hs.expansion
    static = 1 / SHIFTED.L.subs(SHIFTED.s, 0)
    for m in range(-n, n + 1):
        brute = vs.brute_force_contribution(SHIFTED, n, m)
        ours = ex.expression(ex.polynomial(n, m))
        # the brute force writes 1/L(0) = 1/(2 a y_e**2) out instead of G_0: compare with it explicit
        assert sp.expand((ours - brute).subs(G(0), static)) == 0, (n, m)
    assert hs.contribution(2, 0) != 0  # the quadratic term: a static offset at order 2


def _public(Omega, q):
    return dict(Omega=Omega, k=float(REF["k"]), zeta=float(REF["zeta"]), a=float(REF["a"]), Q0=q)


def _internal_values():
    kk, zz, aa = float(REF["k"]), float(REF["zeta"]), float(REF["a"])
    return {"zeta": zz, "a": aa, "y_e": np.sqrt(-kk / aa)}


def test_generated_kernels_match_the_engine():
    vals = _internal_values()
    rng = np.random.default_rng(3)
    svals = 1j * rng.uniform(-3, 3, 3) + rng.uniform(-0.2, 0.2, 3)
    args = (float(REF["k"]), float(REF["zeta"]), float(REF["a"]))
    for n in (1, 2, 3):
        expr = vs.kernel(SHIFTED, n).subs({sp.Symbol(p): v for p, v in vals.items()})
        ref = complex(expr.subs(dict(zip(vs.s_symbols(n), svals[:n]))))
        assert_allclose(getattr(dw, f"H{n}")(*svals[:n], *args), ref, rtol=1e-12)


def test_second_kernel_of_the_well_by_hand():
    """H2 = -3 a y_e H1(s1) H1(s2) H1(s1 + s2): the quadratic term 3 a y_e x**2 alone."""
    s1, s2 = vs.s_symbols(2)
    L = SHIFTED.L
    a_, y_e = sp.Symbol("a"), sp.Symbol("y_e")
    by_hand = -3 * a_ * y_e / (L.subs(SHIFTED.s, s1) * L.subs(SHIFTED.s, s2) * L.subs(SHIFTED.s, s1 + s2))
    assert sp.cancel(vs.kernel(SHIFTED, 2) - by_hand) == 0
    assert sp.cancel(vs.kernel_relation(SHIFTED, 2).explicit() - by_hand) == 0


def test_in_memory_module_equals_generated():
    mod = compile_module(DER)
    p = _public(np.array([0.5, 1.3, 2.5]), 0.02)
    for m in (0, 1, 2, 3):
        assert_allclose(mod.harmonic(**p, m=m), dw.harmonic(**p, m=m), rtol=1e-13, atol=1e-16)


# -------------------------------------------- simulations started in the well
def _points(close_to_resonance_max_q0=0.01):
    """(i, j) grid points used for the tight comparison (near resonance only small Q0)."""
    for i, Om in enumerate(REF["Omega"]):
        for j, q in enumerate(REF["Q0"]):
            if abs(Om - 1.3) > 1e-9 or q <= close_to_resonance_max_q0:
                yield i, j, float(Om), float(q)


def test_generated_module_matches_simulations_in_the_well():
    """(c) c(0) = y0 + series offset, c(1), c(2), c(3) at order 9 vs the converged simulations."""
    y0 = np.sqrt(-float(REF["k"]) / float(REF["a"]))
    for i, j, Om, q in _points():
        sim = REF["c"][i, j]
        offset = dw.harmonic_orders(**_public(Om, q), m=0).sum(axis=0)
        assert_allclose(y0 + offset, sim[0], rtol=0, atol=1e-11, err_msg=f"c(0) at {Om}, {q}")
        for m in (1, 2, 3):
            assert_allclose(dw.harmonic(**_public(Om, q), m=m), sim[m], rtol=1e-7, atol=1e-11,
                            err_msg=f"c({m}) at {Om}, {q}")


def test_numeric_recursion_matches_simulations_in_the_well():
    """harmonic_value (the engine's interpreter, no code generation) on the shifted model."""
    vals = _internal_values()
    y0 = vals["y_e"]
    for i, j, Om, q in _points():
        sim = REF["c"][i, j]
        per = vs.harmonic_value(SHIFTED, Om, q, vals, m=0, order=9, per_order=True)
        assert_allclose(y0 + sum(per.values()), sim[0], rtol=0, atol=1e-11)
        c1 = vs.harmonic_value(SHIFTED, Om, q, vals, m=1, order=9, per_order=True)
        assert_allclose(sum(c1.values()), sim[1], rtol=1e-7, atol=1e-11)


@pytest.mark.parametrize("m, N", [(1, 1), (1, 3), (0, 2), (0, 4), (2, 2), (2, 4)])
def test_truncation_error_falls_like_q0_to_the_next_order(m, N):
    """Away from resonance, |sim - series_N| ~ Q0**(N + 2) (the next non-zero order of c(m))."""
    y0 = np.sqrt(-float(REF["k"]) / float(REF["a"]))
    fitted = 0
    for i, Om in enumerate(REF["Omega"]):
        if abs(Om - 1.3) < 1e-9:
            continue
        qs, errs = [], []
        for j, q in enumerate(REF["Q0"]):
            series = dw.harmonic_orders(**_public(Om, q), m=m, order=N).sum(axis=0) + (y0 if m == 0 else 0)
            err = abs(series - REF["c"][i, j, m])
            if err > 1e-12:  # above the simulations' accuracy (~1e-13 here)
                qs.append(q)
                errs.append(err)
        if len(qs) >= 2:
            slope = np.polyfit(np.log(qs), np.log(errs), 1)[0]
            assert abs(slope - (N + 2)) < 0.15, (Om, m, N, slope)
            fitted += 1
    assert fitted >= 1


def test_generated_c0_includes_the_equilibrium():
    y0 = np.sqrt(-float(REF["k"]) / float(REF["a"]))
    p = _public(0.5, 0.01)
    assert_allclose(dw.harmonic(**p, m=0), y0 + dw.harmonic_orders(**p, m=0).sum(axis=0), rtol=1e-14)


def test_docstring_examples():
    import doctest

    from volterra_sym import _equilibria

    result = doctest.testmod(_equilibria)
    assert result.attempted >= 8 and result.failed == 0


def test_equilibria_of_the_shifted_model_are_the_originals_moved():
    """In deviation coordinates the wells and the hump sit at x = 0, -2 y_e and -y_e."""
    eqs = equilibria(SHIFTED, {"zeta": 0.2, "a": 1.0, "y_e": 1.5})
    assert_allclose([float(SHIFTED.equilibrium.subs("y_e", 1.5) + e.y0) for e in eqs], [-1.5, 0, 1.5], atol=1e-13)
    assert [e.stable for e in eqs] == [True, False, True]


@pytest.mark.slow
def test_numba_module_matches_numpy_module():
    pytest.importorskip("numba")
    from volterra_sym.generated.numba import double_well as nb

    Om = np.linspace(0.3, 3.0, 11)
    for m in (0, 1, 2, 3):
        assert_allclose(nb.harmonic(Om, -1.0, 0.2, 1.0, 0.05, m=m), dw.harmonic(Om, -1.0, 0.2, 1.0, 0.05, m=m),
                        rtol=1e-12, atol=1e-18)


def test_numeric_double_well_is_refused_about_zero_with_its_stable_wells_named():
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    eq = y.diff(t, 2) + sp.Rational(1, 5) * y.diff(t) - y + y**3 - u
    with pytest.raises(ModelError, match=r"unstable or marginal.*`about=y0`.*-1\.0+, 1\.0+"):
        PolynomialODE(eq, y, u)


def test_about_keyword_builds_the_model_in_a_well_of_a_numeric_double_well():
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    eq = y.diff(t, 2) + sp.Rational(1, 5) * y.diff(t) - y + y**3 - u
    ode = PolynomialODE(eq, y, u, about=1)
    assert ode.equilibrium == 1
    assert sp.expand(ode.L - (ode.s**2 + ode.s / 5 + 2)) == 0
    assert "about the equilibrium y0 = 1" in ode.summary()
    with pytest.raises(ModelError, match="unstable or marginal"):
        PolynomialODE(eq, y, u, about=0)
