"""The paper's printed equations (Eq. H1, Eq. RecursiveRel, Eq. OutputFT) against the engine.

The transcription lives in one place, ``paper/printed.py`` (:mod:`paper.printed`) (exactly as printed,
nothing corrected); here it is compared with the engine, order by order. Where
they disagree the exact difference is pinned, and an independent check (a
converged time-domain simulation, which shares nothing with either) decides.

Relations used (see ``volterra_sym._harmonics`` for the conventions): the paper's
``Y(Omega)`` coefficient of ``delta(omega - Omega)`` is ``Y_n = -2 pi c_n(1)`` for
odd ``n`` (``Y_n = (-1)^n 2 pi c_n(1)``: the paper's ``X_{+-1} = +-j pi Q0`` is
``-2 pi U_{+-1}``), and ``H_1(x)`` in the paper means ``H_1(j x)``.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from conftest import a, duffing, k, zeta
from volterra_sym import OMEGA, Q0, harmonic_series, harmonic_value, kernel, s_symbols, symmetrize
from volterra_sym._probing import H
from volterra_sym._simulate import simulate_ode
from volterra_sym.balance import AMP, XSQ, HarmonicBalance

from paper import printed as printed_eqs

h1 = H(1)
TO_ENGINE = {
    printed_eqs.H1p: h1(sp.I * OMEGA),
    printed_eqs.H1m: h1(-sp.I * OMEGA),
    printed_eqs.H3p: h1(3 * sp.I * OMEGA),
    printed_eqs.H3m: h1(-3 * sp.I * OMEGA),
    printed_eqs.a: a,
    printed_eqs.Q0: Q0,
    printed_eqs.k: k,
    printed_eqs.zeta: zeta,
}


@pytest.fixture(scope="module")
def series():
    return harmonic_series(duffing(), 7)


def printed_c(n: int) -> sp.Expr:
    """The printed Y_n expressed as the engine's c_n(1): c_n = Y_n / (-2 pi)."""
    return sp.expand(printed_eqs.output_ft_orders()[n].xreplace(TO_ENGINE) / (-2 * sp.pi))


def test_eq_h1_agrees():
    s = sp.Symbol("s")
    assert sp.cancel(duffing().H1 - printed_eqs.h1_printed(s).xreplace(TO_ENGINE)) == 0


@pytest.mark.parametrize("n", [3, 5, 7])
def test_eq_recursive_rel_agrees_after_symmetrisation(n):
    """Printed H3, H5, H7 (partly compacted block forms) equal the engine's kernels once symmetrised.

    Written with H1 as an unevaluated function, both sides are polynomials in the
    values H1(.), so for n = 3 the identity is checked symbolically; for n = 5, 7
    (120 and 5040 orderings) numerically at random complex frequencies.
    """
    ode = duffing()
    if n == 3:
        sv = s_symbols(3)
        printed = printed_eqs.recursive_relations(h1, None, None, (*sv, 0, 0, 0, 0), a, (3,))[3]
        assert sp.expand(symmetrize(kernel(ode, 3, h1=True), sv) - symmetrize(printed, sv)) == 0
        return
    vals = {"k": 1.3, "zeta": 0.4, "a": 0.7}
    kern = printed_eqs.printed_kernels(vals["k"], vals["zeta"], vals["a"])
    rng = np.random.default_rng(n)
    s = rng.normal(size=n) + 1j * rng.normal(size=n)
    from volterra_sym import kernel_value

    printed_sym = sum(kern[n](*perm) for perm in itertools.permutations(s)) / math.factorial(n)
    np.testing.assert_allclose(kernel_value(ode, n, list(s), vals), printed_sym, rtol=1e-11, atol=0)


@pytest.mark.parametrize("n", [1, 3, 5])
def test_eq_output_ft_orders_1_3_5_agree(series, n):
    assert sp.expand(series.contribution(n, 1) - printed_c(n)) == 0


def test_eq_output_ft_order_7_differs_by_one_sign(series):
    """Order 7: the printed '- 15 H1(3W) H1^3(-W) H1^6(W)' must read '+ 15'. Pinned exactly."""
    diff = sp.expand(series.contribution(7, 1) - printed_c(7))
    bracket_term = h1(3 * sp.I * OMEGA) * h1(-sp.I * OMEGA) ** 3 * h1(sp.I * OMEGA) ** 6
    # Y_7 = (-j pi/64) 3 a^3 Q0^7 [...]; a bracket term coefficient change from -15 to +15 is
    # 30 * (-j pi/64) * 3 a^3 Q0^7 / (-2 pi) = 45 j a^3 Q0^7 / 64 in c_7(1).
    assert diff == sp.Rational(45, 64) * sp.I * a**3 * Q0**7 * bracket_term
    # and with that one sign flipped, the printed equation is exactly the engine's
    fixed = printed_eqs.output_ft_orders()[7].xreplace(TO_ENGINE) + (-sp.I * sp.pi / 64) * 3 * a**3 * Q0**7 * 30 * bracket_term
    assert sp.expand(series.contribution(7, 1) - fixed / (-2 * sp.pi)) == 0


def _printed_truncation(vals, Om, q, sign_fixed=False):
    H1n = lambda x: 1 / ((1j * x) ** 2 + vals["zeta"] * 1j * x + vals["k"])
    subs = {printed_eqs.a: vals["a"], printed_eqs.Q0: q, printed_eqs.H1p: H1n(Om), printed_eqs.H1m: H1n(-Om), printed_eqs.H3p: H1n(3 * Om), printed_eqs.H3m: H1n(-3 * Om)}
    Y = complex(printed_eqs.output_ft().subs(subs))
    return Y / (-2 * math.pi)


def test_simulation_decides_order_7_sign():
    """Independent proof: a converged simulation (DOP853, rtol 1e-10, Fourier projection over
    whole periods) shares nothing with either formula. The error of a correct order-7
    truncation must shrink like Q0^9; the printed one, off by a term of order Q0^7,
    only like Q0^7. Fit both log-log slopes."""
    ode = duffing()
    vals = {"k": 1.0, "zeta": 0.2, "a": 1.0}
    Om = 0.4
    qs = np.array([0.06, 0.085, 0.12])
    err_engine, err_printed = [], []
    for q in qs:
        sim = simulate_ode(ode, vals, Om, q, method="converged", harmonics=1)
        assert sim.ok, sim.reason
        c_sim = sim.harmonic(1)
        err_engine.append(abs(harmonic_value(ode, vals, Om, q, order=7) - c_sim))
        err_printed.append(abs(_printed_truncation(vals, Om, q) - c_sim))
    slope_engine = np.polyfit(np.log(qs), np.log(err_engine), 1)[0]
    slope_printed = np.polyfit(np.log(qs), np.log(err_printed), 1)[0]
    print(f"slopes: engine {slope_engine:.3f}, printed {slope_printed:.3f}; errors {err_engine} {err_printed}")
    assert 8.5 < slope_engine < 9.6, slope_engine
    assert 6.7 < slope_printed < 7.3, slope_printed
    assert max(np.array(err_printed) / np.array(err_engine)) > 20


def test_amplitude_rule_is_twice_the_amplitude():
    """'The amplitude is twice the modulus of Y/pi': Y = -2 pi c(1), so 2|Y/pi| = 4|c(1)|,
    twice the amplitude 2|c(1)| that a simulation measures (here the nearly linear case)."""
    ode = duffing()
    vals = {"k": 1.0, "zeta": 0.2, "a": 1.0}
    Om, q = 0.7, 0.01
    sim = simulate_ode(ode, vals, Om, q, method="converged", harmonics=1)
    Y = -2 * math.pi * harmonic_value(ode, vals, Om, q, order=7)
    np.testing.assert_allclose(printed_eqs.amplitude_rule(Y), 2 * sim.amplitude, rtol=1e-8, atol=0)
    np.testing.assert_allclose(abs(Y) / math.pi, sim.amplitude, rtol=1e-8, atol=0)


# ------------------------------------------------------------ Eq. Amplitude (harmonic balance)
@pytest.fixture(scope="module")
def balance():
    return HarmonicBalance(duffing())


def test_amplitude_printed_is_a_cubic_in_the_squared_amplitude(balance):
    printed, A_printed = printed_eqs.amplitude_polynomial_printed()
    # pinned: the printed polynomial with its "A" replaced by A^2 is the derived one ...
    assert sp.expand(printed.subs(A_printed, AMP**2) - balance.amplitude_polynomial) == 0
    assert sp.expand(printed.subs(A_printed, XSQ) - balance.squared_amplitude_polynomial) == 0
    # ... and read literally (its "A" the amplitude of theta = A sin(Omega t + psi)) it is not
    assert sp.expand(printed.subs(A_printed, AMP) - balance.amplitude_polynomial) != 0


@pytest.mark.parametrize("Omega", [0.8, 1.5, 2.2])
def test_amplitude_printed_roots_are_squared_amplitudes(balance, Omega):
    """numpy.roots of the printed cubic vs the balance solver (closed-form cubic): root = A^2, not A."""
    par = dict(zeta=0.1, k=1.0, a=0.5)
    A = balance.roots(Omega, 0.3, **par)[0]
    printed, Ap = printed_eqs.amplitude_polynomial_printed()
    coeffs = sp.Poly(printed.subs({OMEGA: Omega, Q0: 0.3, zeta: 0.1, k: 1, a: sp.Rational(1, 2)}), Ap).all_coeffs()
    r = np.roots(np.array(coeffs, float))
    r = np.sort(r[(np.abs(r.imag) < 1e-9) & (r.real > 0)].real)
    assert_allclose(np.sqrt(r), A[np.isfinite(A)], rtol=1e-9, atol=0)
    assert np.all(np.abs(r / A[np.isfinite(A)] - 1) > 0.3)
