"""Routh-Hurwitz conditions (volterra_sym._stability) and the generated ``stable()`` (issue 11 item 3)."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import sympy as sp

from volterra_sym._stability import hurwitz_conditions, hurwitz_matrix, is_stable
from volterra_sym.errors import ModelError

s = sp.Symbol("s")
duffing = importlib.import_module("volterra_sym.generated.duffing")


def _roots_stable(coeffs) -> bool:
    return bool(np.all(np.roots(coeffs).real < 0))


@pytest.mark.parametrize("degree", [1, 2, 3, 4, 5])
def test_symbolic_conditions_agree_with_numpy_roots(degree):
    a = sp.symbols(f"a0:{degree + 1}")  # a0 leading
    L = sum(a[i] * s ** (degree - i) for i in range(degree + 1))
    conds = [sp.lambdify(a, c, "numpy") for c in hurwitz_conditions(L, s)]
    rng = np.random.default_rng(degree)
    agree = stable_seen = unstable_seen = 0
    for _ in range(400):
        # real parts of the roots around zero: both stable and unstable polynomials
        roots = rng.normal(-0.4, 1.0, degree).astype(complex)
        if degree >= 2 and rng.random() < 0.5:
            re, im = rng.normal(-0.4, 1.0), rng.uniform(0.2, 2.0)
            roots[:2] = re + 1j * im, re - 1j * im
        coeffs = np.real(np.poly(roots)) * rng.choice([-1.0, 1.0]) * rng.uniform(0.5, 2.0)
        want = _roots_stable(coeffs)
        got = all(float(c(*coeffs)) > 0 for c in conds)
        assert got == want, (coeffs, np.roots(coeffs))
        agree += 1
        stable_seen += want
        unstable_seen += not want
    assert stable_seen > 20 and unstable_seen > 20


def test_numeric_operator_gives_numbers_and_marginal_is_unstable():
    conds = hurwitz_conditions(s**3 + 2 * s**2 + 3 * s + 1, s)
    assert all(c.is_number for c in conds)
    assert is_stable(s**3 + 2 * s**2 + 3 * s + 1, s)
    assert not is_stable(s**2 + 1, s)  # roots +-1j: marginal
    assert not is_stable(s**2 + s, s)  # a root at 0
    assert not is_stable(-(s**2) - s + 1, s)
    zeta, k = sp.symbols("zeta k")
    assert hurwitz_conditions(s**2 + zeta * s + k, s) == [zeta, k]
    assert hurwitz_matrix([1, 2, 3]) == sp.Matrix([[2, 0], [1, 3]])


def test_errors_name_the_argument():
    with pytest.raises(ModelError, match="`L` is identically zero"):
        hurwitz_conditions(sp.S.Zero, s)
    with pytest.raises(ModelError, match="`L` must be a polynomial"):
        hurwitz_conditions(1 / s, s)
    with pytest.raises(ModelError, match="give `values`"):
        is_stable(s**2 + sp.Symbol("k") * s + 1, s)


def test_generated_stable_agrees_with_roots():
    rng = np.random.default_rng(7)
    k = rng.uniform(-1, 1, 200)
    zeta = rng.uniform(-0.5, 0.5, 200)
    got = duffing.stable(k, zeta, 0.1)
    want = np.array([_roots_stable([1.0, z, kk]) for kk, z in zip(k, zeta)])
    assert got.dtype == bool and got.shape == (200,)
    np.testing.assert_array_equal(got, want)
    assert not duffing.stable(np.nan, 0.2, 0.1) and not duffing.stable(1.0, np.nan, 0.1)
    assert not duffing.stable(1.0, 0.0, 0.1)  # marginal: undamped
    assert isinstance(duffing.stable(1.0, 0.2, 0.1), np.bool_)


def test_evaluators_are_nan_where_no_series_exists():
    args = dict(k=-1.0, zeta=0.2, a=0.1, Q0=0.3)
    assert np.isnan(duffing.amplitude(1.0, **args))  # was 0.149 about an unstable equilibrium
    assert np.isinf(duffing.convergence(1.0, **args))
    assert np.isnan(duffing.harmonic(1.0, **args, m=-1))
    assert np.isnan(duffing.harmonic_orders(1.0, **args)).all()
    k = np.array([1.0, -1.0, 1.0])
    zeta = np.array([0.2, 0.2, 0.0])  # stable, unstable, marginal
    c = duffing.harmonic(0.7, k, zeta, 0.1, 0.3)
    assert np.isfinite(c[0]) and np.isnan(c[1:]).all()
    np.testing.assert_allclose(c[0], duffing.harmonic(0.7, 1.0, 0.2, 0.1, 0.3), rtol=1e-15, atol=0)
    assert np.isnan(duffing.harmonic_orders(0.7, k, zeta, 0.1, 0.3)[:, 1:]).all()
