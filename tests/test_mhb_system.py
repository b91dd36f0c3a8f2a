"""Multi-harmonic balance of polynomial systems (volterra_sym._mhb._system), issue 14 item 1.

Independent references: the system Volterra series ``system_harmonic_value`` where it converges
(small ``Q0``); the single-equation balance for a ``p = 1`` system; central finite differences of
the residual (the Jacobian and every ``theta`` derivative are exact); ``simulate_ode`` started on
each coexisting solution (a stable one stays, an unstable one leaves); Floquet multipliers of the
integrated variational equation (Hill's method of the first-order form).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from volterra_sym import ModelError, PolynomialODE, VolterraError, simulate_ode
from volterra_sym._mhb import frequency_response, harmonic_balance, parameter_response
from volterra_sym._mhb._system import SystemBalanceProblem, system_floquet_multipliers
from volterra_sym._system import PolynomialSystem
from volterra_sym._system_harmonics import system_harmonic_value

t = sp.Symbol("t")
y1, y2, y, u, v = (sp.Function(n)(t) for n in ("y1", "y2", "y", "u", "v"))
k1, k2, c1, c2, a, b, zeta = sp.symbols("k1 k2 c1 c2 a b zeta")
VALUES = {"k1": 1.0, "k2": 1.5, "c1": 0.1, "c2": 0.05, "a": 0.5, "b": 0.3}


def D(f, n=1):
    return f.diff(t, n)


def two_dof(second_input: bool = False) -> PolynomialSystem:
    """The two-mass chain of issue 12 (``second_input``: a second input on mass 2)."""
    extra = -v if second_input else 0
    return PolynomialSystem(
        [D(y1, 2) + (c1 + c2) * D(y1) - c2 * D(y2) + (k1 + k2) * y1 - k2 * y2 + b * y1**2 + a * (y1 - y2)**3 - u,
         D(y2, 2) + c2 * (D(y2) - D(y1)) + k2 * (y2 - y1) + a * (y2 - y1)**3 + extra],
        [y1, y2], [u, v] if second_input else [u])


SYSTEM = two_dof()


@pytest.mark.parametrize("Omega", [0.5, 1.3, 2.2])
def test_balance_equals_volterra_series_where_it_converges(Omega):
    Q0 = 0.02
    pt = harmonic_balance(SYSTEM, VALUES, Omega, Q0, H=10)
    assert pt.coefficients.shape == (2, 11) and pt.amplitude.shape == (2,)
    for m in range(4):
        ref = system_harmonic_value(SYSTEM, Omega, Q0, VALUES, m=m, order=9)
        assert_allclose(pt.coefficients[:, m], ref, rtol=0, atol=1e-9)
    if Omega != 1.3:
        return
    series = harmonic_balance(SYSTEM, VALUES, Omega, Q0, H=10, start="series")
    assert series.start.startswith("Volterra series")
    assert_allclose(series.coefficients, pt.coefficients, rtol=0, atol=1e-14)


@pytest.mark.parametrize("quadratic", [True, False])
def test_one_output_system_equals_single_equation(quadratic):
    eq = D(y, 2) + zeta * D(y) + k1 * y + (b * y**2 if quadratic else 0) + a * y**3 - u
    vals = dict(zeta=0.1, k1=1.0, a=1.0, **({"b": 0.5} if quadratic else {}))
    single = frequency_response(PolynomialODE(eq, y, u), vals, (0.5, 1.0), 2.0, H=7, evaluator="numpy")
    system = frequency_response(PolynomialSystem([eq], [y], [u]), vals, (0.5, 1.0), 2.0, H=7)
    assert system.odd == single.odd == (not quadratic)
    assert len(system) == len(single) and len(system.folds) == len(single.folds) >= 2
    assert_allclose(system.coefficients[:, 0], single.coefficients, rtol=0, atol=1e-12)
    assert_allclose(system.values, single.values, rtol=0, atol=1e-12)
    # Liouville at every point (the product of the multipliers is exp(-zeta T)): both paths choose the same
    # exponents everywhere, also where the multipliers are real and the Hill copies meet at the edge
    T = 2 * np.pi / single.values
    for curve in (single, system):
        assert_allclose(np.prod(curve.multipliers, axis=1), np.exp(-0.1 * T), rtol=0, atol=1e-9)
    assert_allclose(system.multipliers, single.multipliers, rtol=0, atol=1e-9)
    assert np.array_equal(system.stability, single.stability)
    assert [single.stability[f.index] for f in single.folds] == ["marginal"] * len(single.folds)
    assert {"stable", "unstable"} <= set(single.stability) <= {"stable", "unstable", "marginal"}
    assert [bp.kind for bp in system.branch_points] == [bp.kind for bp in single.branch_points]


def test_jacobian_and_parameter_derivatives_are_exact():
    pb = SystemBalanceProblem(SYSTEM, VALUES, 0.9, 0.4, 4)
    rng = np.random.default_rng(1)
    x, theta = 0.3 * rng.standard_normal(pb.system.size), pb.theta(0.9)
    _, J, Dt = pb.system.evaluate(x, theta, 4, None, True, True)
    h = 1e-6
    Jfd = np.array([(pb.system.evaluate(x + h * e, theta, 4, None, False, False)[0]
                     - pb.system.evaluate(x - h * e, theta, 4, None, False, False)[0]) / (2 * h)
                    for e in np.eye(len(x))]).T
    Dfd = np.array([(pb.system.evaluate(x, theta + h * e, 4, None, False, False)[0]
                     - pb.system.evaluate(x, theta - h * e, 4, None, False, False)[0]) / (2 * h)
                    for e in np.eye(len(theta))]).T
    assert_allclose(J, Jfd, rtol=0, atol=1e-7)
    assert_allclose(Dt, Dfd, rtol=0, atol=1e-7)
    A0 = pb.system.hill(x, theta, 4, None)[0]
    assert_allclose(A0, J, rtol=0, atol=1e-13)  # the Hill matrix at lambda^0 is the balance Jacobian


@pytest.fixture(scope="module")
def curve():
    return frequency_response(SYSTEM, VALUES, (0.4, 1.0), 0.12, H=7)


def test_frequency_response_folds_and_simulations(curve):
    assert curve.evaluator == "numpy"  # evaluator='auto' falls back to numpy for systems
    assert curve.coefficients.shape[1:] == (2, 8) and curve.amplitude.shape == (len(curve), 2)
    assert [round(f.value, 3) for f in curve.folds] == [0.593, 0.485]
    assert curve.folds[0].amplitude.shape == (2,)
    assert not curve.stable.all() and curve.stable[0] and curve.stable[-1]
    sols = curve.solutions_at(0.55)
    assert [s.stable for s in sols] == [True, False, True]
    pb = curve._problem
    for s, stays in ((sols[0], True), (sols[1], False)):
        Y, m = pb.system.spectra(pb.system.to_real(s.coefficients)), pb.system.m
        x0 = [np.sum((1j * m * 0.55) ** d * Y[i]).real for i in range(2) for d in range(2)]
        sim = simulate_ode(SYSTEM, VALUES, 0.55, 0.12, x0=x0)
        assert sim.ok
        gap = np.max(np.abs(sim.c[:, :4] - s.coefficients[:, :4]))
        assert (gap < 1e-6) if stays else (gap > 0.1)
    # the simulation started on the unstable solution (the last one) lands on the upper stable one
    assert_allclose(sim.c[:, :4], sols[2].coefficients[:, :4], rtol=0, atol=1e-3)


def test_hill_exponents_match_floquet_multipliers(curve):
    pt = harmonic_balance(SYSTEM, VALUES, 0.55, 0.12, H=14, start=curve.solutions_at(0.55)[1].coefficients)
    assert not pt.stable and len(pt.exponents) == 4
    pb = SystemBalanceProblem(SYSTEM, VALUES, 0.55, 0.12, 14)
    mu = system_floquet_multipliers(pb.system, pb.system.to_real(pt.coefficients), 0.55, 0.12, VALUES)
    assert np.max(np.abs(mu)) > 1
    for hill in pt.multipliers:
        assert np.min(np.abs(mu - hill)) < 1e-6


def test_odd_system_hill_on_the_odd_block_matches_floquet():
    vals = {**VALUES, "b": 0.0}  # every term odd: the odd harmonics of both outputs are solved for
    pt = harmonic_balance(SYSTEM, vals, 1.4, 0.6, H=13)
    assert_allclose(pt.coefficients[:, ::2], 0, rtol=0, atol=0)
    pb = SystemBalanceProblem(SYSTEM, vals, 1.4, 0.6, 13, odd=False)
    x = pb.system.to_real(pt.coefficients)
    full = pb.system.exponents(pb.system.hill(x, pb.theta(1.4), 13, None), pb.theta(1.4), False)
    mu = system_floquet_multipliers(pb.system, x, 1.4, 0.6, vals)
    for hill in (*pt.multipliers, *np.exp(full * 2 * np.pi / 1.4)):
        assert np.min(np.abs(mu - hill)) < 1e-6


def test_parameter_response_in_a_system_parameter():
    curve = parameter_response(SYSTEM, VALUES, "k2", (1.0, 2.0), Omega=0.9, Q0=0.2, H=6)
    end = harmonic_balance(SYSTEM, {**VALUES, "k2": 2.0}, 0.9, 0.2, H=6)
    assert curve.values[-1] == pytest.approx(2.0, abs=1e-12)
    assert_allclose(curve.coefficients[-1], end.coefficients, rtol=0, atol=1e-10)


def test_errors():
    with pytest.raises(VolterraError, match=r"`ode` is a system with 2 inputs"):
        harmonic_balance(two_dof(second_input=True), VALUES, 1.0, 0.1)
    with pytest.raises(VolterraError, match=r"`evaluator` must be 'auto' or 'numpy' for a system"):
        harmonic_balance(SYSTEM, VALUES, 1.0, 0.1, evaluator="numba")
    with pytest.raises(VolterraError, match=r"`start` must be 2 rows \(one per output\)"):
        harmonic_balance(SYSTEM, VALUES, 1.0, 0.1, start=[0.0, 0.1j])
    with pytest.raises(VolterraError, match=r"`parameter` must be 'Omega', 'Q0' or one of the system's"):
        parameter_response(SYSTEM, VALUES, "zz", (0.0, 1.0), Omega=1.0, Q0=0.1)
    singular = PolynomialSystem([D(y1, 2) + D(y1) + y1 + D(y2) + y2 + y1**3 - u,
                                 D(y1, 2) + D(y1) + 2 * y1 + D(y2) + 3 * y2], [y1, y2], [u])
    with pytest.raises(ModelError, match=r"mass matrix .* is singular"):
        harmonic_balance(singular, {}, 1.0, 0.1)
    implicit = PolynomialSystem([D(y1, 2) + D(y1) + y1 + 0.1 * y1 * D(y1, 2) - u, D(y2) + y2 - y1], [y1, y2], [u])
    with pytest.raises(ModelError, match=r"equation 0 holds the highest derivative \(order 2\) of y1"):
        harmonic_balance(implicit, {}, 1.0, 0.1)
