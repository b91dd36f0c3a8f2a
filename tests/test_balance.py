"""Harmonic balance: derivation identities, the paper's Eq. Amplitude, roots, stability, simulation."""

from __future__ import annotations

import inspect

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose
from scipy.integrate import solve_ivp

from conftest import D, a, b, c, derivative_nonlinearity, duffing, g, helmholtz, input_nonlinearity, k, m, third_order, u, y, zeta
from volterra_sym import CodegenError, ModelError, PolynomialODE, VolterraError
from volterra_sym.balance import (
    AMP,
    BRANCHES,
    PSI,
    XSQ,
    HarmonicBalance,
    balance_extra,
    cubic_real_roots,
    line_of_maxima,
    polynomial_real_roots,
)
from volterra_sym._harmonics import OMEGA, Q0
from volterra_sym.balance import _roots

#: A hardening Duffing with a bistable band around Omega = 1.5 at Q0 = 0.3.
PAR = dict(zeta=0.1, k=1.0, a=0.5)
QF = 0.3


@pytest.fixture(scope="module")
def hb() -> HarmonicBalance:
    return HarmonicBalance(duffing())


def quintic() -> PolynomialODE:
    return PolynomialODE(D(y, 2) + zeta * D(y) + k * y + a * y**3 + g * y**5 - u, y, u)


def simulate(rhs, Omega, z0, *, settle=60, periods=10, per=64):
    """First harmonic ``(amplitude, phase psi)`` of the steady state, by projection over whole periods."""
    T = 2 * np.pi / Omega
    tt = settle * T + np.arange(periods * per) * T / per
    sol = solve_ivp(rhs, (0.0, tt[-1]), z0, t_eval=tt, rtol=1e-10, atol=1e-12, method="DOP853")
    assert sol.success, sol.message
    c1 = np.mean(sol.y[0] * np.exp(-1j * Omega * tt))
    c3 = np.mean(sol.y[0] * np.exp(-3j * Omega * tt))
    # y = A sin(Omega t + psi)  <=>  c1 = A exp(j psi) / (2j)
    return 2 * abs(c1), np.angle(2j * c1), abs(c3) / abs(c1)


def duffing_rhs(Omega, zeta=0.1, k=1.0, a=0.5, Q=QF):
    return lambda tt, z: [z[1], Q * np.sin(Omega * tt) - zeta * z[1] - k * z[0] - a * z[0] ** 3]


# ------------------------------------------------------------------ derivation
def test_duffing_amplitude_polynomial_is_the_hand_derived_one(hb):
    A = AMP
    hand = (
        sp.Rational(9, 16) * a**2 * A**6
        + sp.Rational(3, 2) * (k - OMEGA**2) * a * A**4
        + ((k - OMEGA**2) ** 2 + zeta**2 * OMEGA**2) * A**2
        - Q0**2
    )
    assert sp.expand(hb.amplitude_polynomial - hand) == 0
    assert sp.expand(hb.squared_amplitude_polynomial - hand.subs(A, sp.sqrt(XSQ))) == 0
    assert hb.degree == 3
    assert sp.expand(hb.P_s - ((k - OMEGA**2) * A + sp.Rational(3, 4) * a * A**3)) == 0
    assert sp.expand(hb.P_c - zeta * OMEGA * A) == 0


def test_duffing_slow_flow_is_the_textbook_one(hb):
    Adot, psidot = hb.slow_flow
    A = AMP
    assert sp.expand(Adot - (-zeta * A / 2 - Q0 * sp.sin(PSI) / (2 * OMEGA))) == 0
    hand = (k - OMEGA**2) / (2 * OMEGA) + 3 * a * A**2 / (8 * OMEGA) - Q0 * sp.cos(PSI) / (2 * A * OMEGA)
    assert sp.expand(psidot - hand) == 0
    assert sp.simplify(hb.trace + zeta) == 0


@pytest.mark.parametrize(
    "make",
    [duffing, derivative_nonlinearity, quintic,
     lambda: PolynomialODE(m * D(y, 2) + c * D(y) + k * y + a * y**3 - u - b * D(u), y, u)],
    ids=["duffing", "derivative_nonlinearity", "quintic", "mass_and_input_derivative"],
)
def test_slow_flow_fixed_points_and_jacobian_identities(make):
    hb = HarmonicBalance(make())
    l2 = hb.l2
    # fixed points of the slow flow are the balance equations
    cpsi, spsi = hb.fixed_point_trig
    for f in hb.slow_flow:
        assert sp.simplify(f.subs({sp.cos(PSI): cpsi, sp.sin(PSI): spsi})) == 0
    assert sp.simplify(cpsi**2 + spsi**2 - (hb.P_s**2 + hb.P_c**2) / hb.forcing_modulus2) == 0
    # det J = dG/dX / (4 l2^2 Omega^2): saddle-nodes are the double roots of the amplitude polynomial
    dG = sp.diff(hb.squared_amplitude_polynomial, XSQ).subs(XSQ, AMP**2)
    assert sp.simplify(hb.determinant - dG / (4 * l2**2 * OMEGA**2)) == 0
    assert sp.simplify(hb.trace + (sp.diff(hb.P_c, AMP) + hb.P_c / AMP) / (2 * l2 * OMEGA)) == 0
    # the forcing modulus is that of B(j Omega) Q0, whatever the phase
    assert sp.simplify(hb.F_s**2 + hb.F_c**2 - hb.forcing_modulus2) == 0


def test_mass_normalisation_gives_the_same_roots():
    hb_m = HarmonicBalance(PolynomialODE(m * D(y, 2) + c * D(y) + k * y + a * y**3 - u, y, u))
    hb_1 = HarmonicBalance(duffing())
    Om = np.linspace(0.5, 2.5, 41)
    A_m, s_m = hb_m.roots(Om, 2 * QF, m=2.0, c=0.2, k=2.0, a=1.0)
    A_1, s_1 = hb_1.roots(Om, QF, **PAR)
    assert_allclose(A_m, A_1, rtol=1e-12, atol=0)
    assert np.array_equal(s_m, s_1)


def test_linear_oscillator_is_exact():
    hb = HarmonicBalance(PolynomialODE(m * D(y, 2) + c * D(y) + k * y - u - b * D(u), y, u))
    assert hb.degree == 1
    Om = np.linspace(0.2, 3.0, 15)
    sol = hb.solve(Om, 0.7, m=1.5, c=0.3, k=2.0, b=0.4)
    H = (1 + 0.4j * Om) / (1.5 * (1j * Om) ** 2 + 0.3j * Om + 2.0)
    assert_allclose(sol.amplitude[:, 0], 0.7 * np.abs(H), rtol=1e-12, atol=0)
    assert_allclose(sol.phase[:, 0], np.angle(H), rtol=0, atol=1e-12)
    assert sol.stable[:, 0].all()
    assert_allclose(sol.eigenvalues[:, 0, :].real, -0.1, rtol=1e-12, atol=0)  # -c/(2m)


# ------------------------------------------------------------------ numerics
def test_cubic_solver_matches_numpy_roots_including_vanishing_leading_coefficient():
    rng = np.random.default_rng(1)
    cf = rng.normal(size=(3000, 4))
    cf[:1000, 0] *= 1e-9  # a(F) -> 0: two roots run to infinity
    cf[1000:1500, 3] *= 1e-9  # a root near zero
    got = cubic_real_roots(cf[:, 0], cf[:, 1], cf[:, 2], cf[:, 3])
    for row, r in zip(cf, got):
        ref = np.roots(row)
        ref = np.sort(ref[np.abs(ref.imag) <= 1e-7 * np.abs(ref)].real)
        r = r[np.isfinite(r)]
        assert r.size == ref.size
        assert_allclose(r, ref, rtol=1e-8, atol=1e-12)
    x = got
    p = ((cf[:, :1] * x + cf[:, 1:2]) * x + cf[:, 2:3]) * x + cf[:, 3:]
    scale = np.abs(cf[:, :1] * x**3) + np.abs(cf[:, 1:2] * x**2) + np.abs(cf[:, 2:3] * x) + np.abs(cf[:, 3:])
    assert np.nanmax(np.abs(p) / scale) < 1e-14
    # exactly zero leading coefficient: the quadratic's roots
    assert_allclose(cubic_real_roots(0.0, 1.0, -3.0, 2.0)[:2], [1.0, 2.0], rtol=1e-14, atol=0)
    assert np.isnan(cubic_real_roots(0.0, 1.0, -3.0, 2.0)[2])


def test_roots_satisfy_the_polynomial_and_bistable_case(hb):
    Om, Q = np.meshgrid(np.linspace(0.3, 3.0, 60), np.linspace(0.05, 1.0, 40))
    A, stable = hb.roots(Om, Q, **PAR)
    assert A.shape == (40, 60, 3) and stable.shape == A.shape
    cf = hb.coefficient_arrays(Om, Q, **PAR)
    X = A**2
    res = sum(cf[..., i : i + 1] * X**i for i in range(4))
    scale = sum(np.abs(cf[..., i : i + 1] * X**i) for i in range(4))
    assert np.nanmax(np.abs(res) / scale) < 1e-13
    # the known bistable point: three real roots, outer two stable, the middle one a saddle
    sol = hb.solve(1.5, QF, **PAR)
    assert np.isfinite(sol.amplitude).sum() == 3
    assert sol.stable.tolist() == [True, False, True]
    assert sol.bistable
    assert_allclose(sol.amplitude, [0.242507730855, 1.766653, 1.867295552778], rtol=1e-6, atol=0)
    assert (sol.eigenvalues[1].real > 0).any()  # a real positive eigenvalue: saddle
    # everywhere on the grid: three roots <=> bistable, middle root always unstable
    three = np.isfinite(A).sum(-1) == 3
    assert three.any() and (~three).any()
    assert not stable[three][:, 1].any()
    assert stable[three][:, [0, 2]].all()
    assert np.array_equal(hb.bistable(Om, Q, **PAR), three)
    assert stable[~three][:, 0].all()


def _loop_reference(hb, Om, Q, params):
    """Per-point numpy.roots and per-root numpy.linalg.eigvals of the symbolic Jacobian."""
    cf = hb.coefficient_arrays(Om, Q, **params)
    J = sp.lambdify([AMP, OMEGA, Q0, *hb.ode.params], hb.jacobian, modules="numpy")
    names = [p.name for p in hb.ode.params]
    flat = {n: np.broadcast_to(params[n], Om.shape).ravel() for n in names}
    Ar = np.full((Om.size, hb.degree), np.nan)
    Sr = np.zeros((Om.size, hb.degree), bool)
    Omf, Qf = np.broadcast_to(Om, Om.shape).ravel(), np.broadcast_to(Q, Om.shape).ravel()
    for i, row in enumerate(cf.reshape(-1, hb.degree + 1)):
        r = np.roots(row[::-1])
        r = np.sort(np.sqrt(r[(np.abs(r.imag) <= 1e-7 * np.abs(r)) & (r.real > 0)].real))
        Ar[i, : r.size] = r
        for j, A in enumerate(r):
            ev = np.linalg.eigvals(np.array(J(A, Omf[i], Qf[i], *(flat[n][i] for n in names)), float))
            Sr[i, j] = np.all(ev.real < 0)
    return Ar.reshape(*Om.shape, hb.degree), Sr.reshape(*Om.shape, hb.degree)


@pytest.mark.parametrize("make", [duffing, quintic], ids=["cubic_closed_form", "quintic_companion"])
def test_vectorised_equals_per_point_loop(make):
    hb = HarmonicBalance(make())
    Om, aa = np.meshgrid(np.linspace(0.4, 2.6, 23), np.linspace(-0.3, 1.2, 17))
    params = dict(zeta=0.1, k=1.0, a=aa)
    if make is quintic:
        params["g"] = 0.05
    A, stable = hb.roots(Om, QF, **params)
    Ar, Sr = _loop_reference(hb, Om, QF, params)
    assert np.array_equal(np.isfinite(A), np.isfinite(Ar))
    assert_allclose(A, Ar, rtol=1e-9, atol=0)
    assert np.array_equal(stable, Sr)


def test_companion_and_closed_form_agree(hb):
    Om, aa = np.meshgrid(np.linspace(0.4, 2.6, 50), np.linspace(-0.3, 1.2, 40))
    cf = hb.coefficient_arrays(Om, QF, zeta=0.1, k=1.0, a=aa)
    X1 = cubic_real_roots(cf[..., 3], cf[..., 2], cf[..., 1], cf[..., 0])
    X2 = polynomial_real_roots(cf)
    assert_allclose(X1, X2, rtol=1e-9, atol=0)
    # a = 0 exactly (the compliant joint at F_*): linear response, the other two roots at infinity
    A, stable = hb.roots(Om[0], QF, zeta=0.1, k=1.0, a=0.0)
    ref = QF / np.abs(1.0 - Om[0] ** 2 + 0.1j * Om[0])
    assert_allclose(A[:, 0], ref, rtol=1e-12, atol=0)
    assert np.isnan(A[:, 1:]).all() and stable[:, 0].all()


def test_branch_choices(hb):
    Om = np.array([1.2, 1.5, 2.0])
    assert_allclose(hb.amplitude(Om, QF, **PAR), [1.302843, 1.867296, 0.099903], rtol=1e-5, atol=0)
    assert_allclose(hb.amplitude(Om, QF, branch="min-stable", **PAR), [1.302843, 0.242508, 0.099903], rtol=1e-5, atol=0)
    uniq = hb.amplitude(Om, QF, branch="unique-stable", **PAR)
    assert np.isnan(uniq[1]) and np.isfinite(uniq[[0, 2]]).all()
    # negative linear damping: the forced Van der Pol-like slow flow can have no stable root
    vdp = HarmonicBalance(PolynomialODE(D(y, 2) - c * D(y) + k * y + b * y**2 * D(y) - u, y, u))
    sol = vdp.solve(1.5, 0.01, c=1.0, k=1.0, b=1.0)  # detuned: quasi-periodic, no stable root
    assert not sol.stable.any() and np.isfinite(sol.amplitude[0])
    assert (sol.eigenvalues[0].real > 0).all()  # an unstable focus (trace > 0)
    assert np.isnan(vdp.amplitude(1.5, 0.01, c=1.0, k=1.0, b=1.0))
    # at resonance the forcing entrains the limit cycle (A ~ 2): one stable root
    assert_allclose(vdp.amplitude(1.0, 0.01, c=1.0, k=1.0, b=1.0), 2.00498137, rtol=1e-7, atol=0)


# ------------------------------------------------------------------ simulation
@pytest.mark.parametrize("Omega,branch", [(0.5, 0), (1.2, 0), (1.5, 0), (1.5, 2), (2.0, 0)])
def test_duffing_simulation_agrees(hb, Omega, branch):
    """HB within 2% of the simulated first harmonic where the 3rd harmonic is < 3% of the first."""
    sol = hb.solve(Omega, QF, **PAR)
    A, psi = sol.amplitude[branch], sol.phase[branch]
    assert sol.stable[branch]
    amp, ph, h3 = simulate(duffing_rhs(Omega), Omega, [A * np.sin(psi), A * Omega * np.cos(psi)])
    assert h3 < 0.03
    assert_allclose(A, amp, rtol=0.02, atol=0)
    assert abs(np.angle(np.exp(1j * (psi - ph)))) < 0.02


def test_middle_root_is_not_observed(hb):
    sol = hb.solve(1.5, QF, **PAR)
    A, psi = sol.amplitude[1], sol.phase[1]
    amp, _, _ = simulate(duffing_rhs(1.5), 1.5, [A * np.sin(psi), A * 1.5 * np.cos(psi)], settle=150)
    outer = sol.amplitude[[0, 2]]
    assert np.min(np.abs(amp / outer - 1)) < 0.02
    assert abs(amp / A - 1) > 0.05


def test_derivative_nonlinearity_against_simulation():
    hb = HarmonicBalance(derivative_nonlinearity())  # y'' + zeta y' + k y + b y^2 y' + a y y'^2 = u
    par = dict(zeta=0.05, k=1.0, b=0.3, a=0.1)
    for Om in (0.9, 1.0, 1.3):
        A, stable = hb.roots(Om, 0.2, **par)
        (Ast,) = A[stable]
        rhs = lambda tt, z, Om=Om: [z[1], 0.2 * np.sin(Om * tt) - 0.05 * z[1] - z[0] - 0.3 * z[0] ** 2 * z[1] - 0.1 * z[0] * z[1] ** 2]
        amp, _, h3 = simulate(rhs, Om, [0.0, 0.0], settle=150)
        assert h3 < 0.03
        assert_allclose(Ast, amp, rtol=0.02, atol=0)


# ------------------------------------------------------------------ line of maxima
def test_line_of_maxima_beats_the_grid_on_a_known_peak():
    target = lambda Om: 0.3 + 0.7 * Om**2
    fn = lambda F, Om: 1.0 / ((F - target(Om)) ** 2 + 0.01)
    Om = np.linspace(0.5, 1.5, 7)
    res = line_of_maxima(fn, Om, (0.0, 3.0), grid=16)
    assert_allclose(res.control, target(Om), rtol=0, atol=1e-6)
    assert (res.amplitude >= res.grid_amplitude).all()
    assert np.abs(res.grid_control - target(Om)).max() > 1e-3  # the grid alone is coarse
    assert not res.at_bound.any()


def test_line_of_maxima_with_controlled_balance(hb):
    # k = F (a linear restoring force set by the control): the peak is at F = Omega^2
    amp = hb.controlled(lambda F: {"k": F, "a": 0.0 * F}, QF, zeta=0.1)
    Om = np.array([0.8, 1.0, 1.3])
    res = line_of_maxima(amp, Om, (0.1, 3.0), grid=40)
    assert_allclose(res.control, Om**2, rtol=0, atol=1e-5)
    assert_allclose(res.amplitude, QF / (0.1 * Om), rtol=1e-9, atol=0)
    # hardening, k = F and a = 0.5: the optimiser is at least as high as a 20001-point grid
    amp = hb.controlled(lambda F: {"k": F}, QF, zeta=0.1, a=0.5)
    res = line_of_maxima(amp, Om, (0.1, 3.0), grid=40)
    Ff = np.linspace(0.1, 3.0, 20001)
    fine = amp(Ff[None, :], Om[:, None])
    assert (res.amplitude >= np.nanmax(fine, axis=1) - 1e-9).all()
    assert_allclose(res.control, Ff[np.nanargmax(fine, axis=1)], rtol=0, atol=3e-4)


# ------------------------------------------------------------------ errors
@pytest.mark.parametrize(
    "make,match",
    [
        (third_order, r"second-order linear part: L\(s\) = .* has order 3"),
        (input_nonlinearity, r"input nonlinearity"),
        (helmholtz, r"even degree 2: it creates a static offset"),
        (lambda: PolynomialODE(D(y, 2) + zeta * D(y) + k * y + a * y**2 * D(y, 2) - u, y, u),
         r"derivative of order 2"),
        (lambda: PolynomialODE(D(y, 2) + zeta * D(y) + sp.Symbol("psi") * y + a * y**3 - u, y, u),
         r"parameter name 'psi' is reserved"),
    ],
)
def test_unsupported_odes(make, match):
    with pytest.raises(ModelError, match=match):
        HarmonicBalance(make())


def test_not_an_ode():
    with pytest.raises(ModelError, match=r"`ode` must be a PolynomialODE"):
        HarmonicBalance("y'' + y = u")


def test_complex_coefficients_are_rejected():
    with pytest.raises(ModelError, match=r"not real"):
        HarmonicBalance(PolynomialODE(D(y, 2) + zeta * D(y) + k * y + sp.I * a * y**3 - u, y, u))


def test_bad_numeric_arguments(hb):
    with pytest.raises(VolterraError, match=r"unknown parameter\(s\) 'kk'"):
        hb.roots(1.0, 0.3, zeta=0.1, k=1.0, a=0.5, kk=1)
    with pytest.raises(VolterraError, match=r"missing parameter\(s\) 'a'"):
        hb.roots(1.0, 0.3, zeta=0.1, k=1.0)
    with pytest.raises(VolterraError, match=r"`Omega` must be > 0"):
        hb.roots(np.array([1.0, 0.0]), 0.3, **PAR)
    with pytest.raises(VolterraError, match=r"`Q0` must be non-zero"):
        hb.roots(1.0, 0.0, **PAR)
    with pytest.raises(VolterraError, match=r"`k` must be finite"):
        hb.roots(1.0, 0.3, zeta=0.1, k=np.nan, a=0.5)
    with pytest.raises(VolterraError, match=r"`branch` must be one of"):
        hb.amplitude(1.0, 0.3, branch="stable", **PAR)
    with pytest.raises(VolterraError, match=r"`param_map` must be callable"):
        hb.controlled({"k": 1.0}, 0.3)


def test_line_of_maxima_errors():
    fn = lambda F, Om: F * 0 + Om
    with pytest.raises(VolterraError, match=r"`bounds` must satisfy lo < hi"):
        line_of_maxima(fn, [1.0], (2.0, 1.0))
    with pytest.raises(VolterraError, match=r"`bounds` must be a pair"):
        line_of_maxima(fn, [1.0], 3.0)
    with pytest.raises(VolterraError, match=r"`grid` must be an integer >= 3"):
        line_of_maxima(fn, [1.0], (0.0, 1.0), grid=2)
    with pytest.raises(VolterraError, match=r"`Omega_values` must be a non-empty 1-D"):
        line_of_maxima(fn, [[1.0]], (0.0, 1.0))
    with pytest.raises(VolterraError, match=r"`amplitude_fn` must broadcast"):
        line_of_maxima(lambda F, Om: 1.0, [1.0, 2.0], (0.0, 1.0))
    res = line_of_maxima(lambda F, Om: np.nan * F * Om, [1.0], (0.0, 1.0))
    assert np.isnan(res.control).all() and np.isnan(res.amplitude).all()


def test_softening_large_branch_is_a_known_limitation(hb):
    """For a < 0 the 'stable' large root lies beyond the escape amplitude sqrt(-k/a): the motion escapes."""
    sol = hb.solve(0.6, QF, zeta=0.1, k=1.0, a=-0.3)
    A, psi = sol.amplitude[2], sol.phase[2]
    assert sol.stable[2] and A > np.sqrt(1.0 / 0.3)
    rhs = lambda tt, z: [z[1], QF * np.sin(0.6 * tt) - 0.1 * z[1] - z[0] + 0.3 * z[0] ** 3]
    escape = lambda tt, z: abs(z[0]) - 50.0
    escape.terminal = True
    run = solve_ivp(rhs, (0.0, 400.0), [A * np.sin(psi), A * 0.6 * np.cos(psi)], rtol=1e-9, atol=1e-11, events=escape)
    assert run.status == 1 and run.t[-1] < 50.0


# --------------------------------------------- the generic codegen extension point
@pytest.fixture(scope="module")
def hb_module():
    """A quintic oscillator in physical arguments (stiffness through a substitution) with balance_extra."""
    from dataclasses import replace

    from volterra_sym import Derivation
    from volterra_sym.codegen import compile_module

    base = Derivation(name="quintic_hb", ode=quintic(), orders=3, arguments=("Omega", "zeta", "k0", "a", "g", "Q0"),
                      substitutions={"k": sp.Symbol("k0") ** 2})
    return compile_module(replace(base, extras=(balance_extra(base),)))


def test_balance_extra_matches_harmonic_balance_and_runs_the_library_solver(hb_module):
    """Generated companion-matrix roots vs HarmonicBalance (quintic: degree 5 in X), same solver source."""
    hb5 = HarmonicBalance(quintic())
    rng = np.random.default_rng(5)
    Om, z, k0 = rng.uniform(0.5, 2.0, 200), rng.uniform(0.05, 0.3, 200), rng.uniform(0.8, 1.2, 200)
    par = dict(zeta=z, k=k0**2, a=0.3, g=0.02)
    A_lib, st_lib = hb5.roots(Om, 0.4, **par)
    A_gen, st_gen = hb_module.amplitude_hb_roots(Om, z, k0, 0.3, 0.02, 0.4)
    assert A_gen.shape == (200, hb5.degree) == A_lib.shape
    assert_allclose(A_gen, A_lib, rtol=1e-12, atol=0, equal_nan=True)
    assert np.array_equal(st_gen, st_lib)
    for branch in BRANCHES:
        assert_allclose(hb_module.amplitude_hb(Om, z, k0, 0.3, 0.02, 0.4, branch=branch),
                        hb5.amplitude(Om, 0.4, branch=branch, **par), rtol=1e-12, atol=0, equal_nan=True)
    assert inspect.getsource(_roots._companion_real_roots) in hb_module.__source__
    assert inspect.getsource(_roots._stable_branch) in hb_module.__source__
    assert {"amplitude_hb", "amplitude_hb_roots"} <= set(hb_module.__all__)


def test_balance_extra_nan_in_nan_out_and_errors(hb_module):
    A, stable = hb_module.amplitude_hb_roots(np.array([1.0, np.nan]), 0.1, 1.0, 0.3, 0.02, 0.4)
    assert np.isfinite(A[0]).any() and np.all(np.isnan(A[1])) and not stable[1].any()
    assert np.isnan(hb_module.amplitude_hb(1.0, 0.1, 1.0, 0.3, 0.02, 0.0))  # no forcing: no root
    assert np.ndim(hb_module.amplitude_hb(1.0, 0.1, 1.0, 0.3, 0.02, 0.4)) == 0
    with pytest.raises(hb_module.ArgumentError, match="`branch` must be one of"):
        hb_module.amplitude_hb(1.0, 0.1, 1.0, 0.3, 0.02, 0.4, branch="upper")
    with pytest.raises(hb_module.ArgumentError, match="`zeta` must be real"):
        hb_module.amplitude_hb_roots(1.0, 0.1j, 1.0, 0.3, 0.02, 0.4)


def test_balance_extra_refuses_what_it_cannot_generate():
    from volterra_sym import Derivation

    with pytest.raises(CodegenError, match="`derivation` must be a volterra_sym.Derivation"):
        balance_extra(duffing())
    der = Derivation(name="duffing_hb", ode=duffing())
    with pytest.raises(CodegenError, match="`check` must be the name of a function"):
        balance_extra(der, check="not a name")
    with pytest.raises(ModelError, match="has even degree 2"):
        balance_extra(Derivation(name="helmholtz_hb", ode=helmholtz()))


def test_stable_branch_choices():
    A = np.array([[0.1, 0.5, 0.9], [0.2, np.nan, np.nan], [0.3, 0.4, np.nan]])
    st = np.array([[True, False, True], [False, False, False], [True, False, False]])
    assert_allclose(_roots._stable_branch(A, st, "max-stable"), [0.9, np.nan, 0.3], equal_nan=True)
    assert_allclose(_roots._stable_branch(A, st, "min-stable"), [0.1, np.nan, 0.3], equal_nan=True)
    assert_allclose(_roots._stable_branch(A, st, "unique-stable"), [np.nan, np.nan, 0.3], equal_nan=True)
