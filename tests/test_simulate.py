"""Time-domain references (volterra_sym._simulate) against the series, and the series against them."""

from __future__ import annotations

import math
import pickle
from functools import partial

import numpy as np
import pytest
from numpy.testing import assert_allclose

from volterra_sym import ModelError, PolynomialODE, harmonic_value
from volterra_sym._simulate import (
    METHODS,
    SimulationError,
    first_order_system,
    simulate_ode,
    simulate_second_order,
    simulate_system,
)

from conftest import ALL, D, a, b, c, duffing, g, helmholtz, k, m, u, y, zeta

#: One value per conftest parameter; every conftest ODE is asymptotically stable at these
#: (the third-order one needs 2 zeta > k).
VALUES = {zeta: 1.0, k: 1.0, a: 0.7, b: 0.6, c: 0.3, m: 1.3, g: 0.4}
DUFF = {zeta: 0.2, k: 1.0, a: 1.0}


def _values(ode):
    return {p: VALUES[p] for p in ode.params}


def _log_slope(x, e):
    return np.polyfit(np.log(x), np.log(e), 1)[0]


# ------------------------------------------------------- against the engine
@pytest.mark.parametrize("name", sorted(ALL))
def test_weak_forcing_matches_series(name):
    """At Q0 = 0.01 the order-8 series and the converged simulation agree on c(0..3)."""
    ode = ALL[name]()
    vals = _values(ode)
    res = simulate_ode(ode, vals, 0.9, 0.01, harmonics=3)
    assert res.ok and res.reason == ""
    series = np.array([harmonic_value(ode, vals, 0.9, 0.01, m=mm, order=8) for mm in range(4)])
    # simulation accuracy ~1e-10 relative (periodic_tol), series truncation ~Q0^8 ~ 1e-16
    assert_allclose(res.c, series, rtol=0, atol=2e-9 * abs(series[1]))
    assert res.amplitude == pytest.approx(2 * abs(series[1]), rel=2e-9)


def test_linear_oscillator_is_exact():
    """No nonlinearity: c(1) = H1(j Omega) U_1 with U_1 = -j Q0/2, and no other harmonic."""
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + k * y - u, y, u)
    Om, Q0 = 1.3, 0.7
    res = simulate_ode(ode, {zeta: 0.3, k: 2.0}, Om, Q0, harmonics=4)
    H1 = 1 / ((1j * Om) ** 2 + 0.3j * Om + 2.0)
    assert_allclose(res.c[1], H1 * (-0.5j * Q0), rtol=1e-9, atol=0)
    assert_allclose(np.abs(res.c[[0, 2, 3, 4]]), 0, atol=1e-10 * abs(res.c[1]))


def test_duffing_truncation_error_slope():
    """The order-N truncation error of c(1) shrinks like Q0^(N+2) (N = 1, 3; odd Duffing)."""
    ode = duffing()
    Q0s = np.array([0.005, 0.01, 0.02, 0.04])
    sims = np.array([simulate_ode(ode, DUFF, 1.2, q, harmonics=1).c[1] for q in Q0s])
    for N, lo, hi in ((1, 2.9, 3.1), (3, 4.85, 5.15)):
        series = np.array([harmonic_value(ode, DUFF, 1.2, q, m=1, order=N) for q in Q0s])
        err = np.abs(series - sims)
        # far above the simulation's own error (~1e-10 |c1|)
        assert np.all(err > 100 * 1e-10 * np.abs(sims)), (N, err)
        slope = _log_slope(Q0s, err)
        assert lo < slope < hi, (N, slope, err)


def test_helmholtz_offset_and_second_harmonic():
    """Quadratic oscillator: c(0) and c(2) from even orders; errors of truncations scale right."""
    ode = helmholtz()
    vals = {zeta: 0.2, k: 1.0, b: 0.8}
    Om = 0.8
    tight = simulate_ode(ode, vals, Om, 0.01, harmonics=3)
    for mm in range(4):
        ref = harmonic_value(ode, vals, Om, 0.01, m=mm, order=10)
        assert_allclose(tight.c[mm], ref, rtol=0, atol=1e-9 * abs(tight.c[1]))
    assert abs(tight.c[0]) > 1e-3 * abs(tight.c[1])  # the offset is really there
    Q0s = np.array([0.005, 0.01, 0.02, 0.04])
    sims = [simulate_ode(ode, vals, Om, q, harmonics=2) for q in Q0s]
    # c(0) and c(2) start at order 2; truncating at N = 2 leaves an O(Q0^4) error
    for mm, N, expect in ((0, 2, 4), (2, 2, 4), (1, 1, 3), (1, 3, 5)):
        series = np.array([harmonic_value(ode, vals, Om, q, m=mm, order=N) for q in Q0s])
        err = np.abs(series - np.array([s.c[mm] for s in sims]))
        slope = _log_slope(Q0s, err)
        assert abs(slope - expect) < 0.15, (mm, N, slope)


def test_second_order_callable_matches_ode_path():
    """simulate_second_order with the Duffing law gives what simulate_ode gives."""
    law = partial(_duffing_law, zeta=0.2, k=1.0, a=1.0)
    via_callable = simulate_second_order(law, 1.2, 0.3, decay_rate=0.1)
    via_ode = simulate_ode(duffing(), DUFF, 1.2, 0.3)
    assert_allclose(via_callable.c, via_ode.c, rtol=0, atol=1e-9 * abs(via_ode.c[1]))
    assert via_callable.Q0 == 0.3


def _duffing_law(y_, v, *, zeta, k, a):
    return zeta * v + k * y_ + a * y_**3


# ---------------------------------------------------- paper vs converged
#: (a, Q0, Omega); the measured paper/converged - 1 is tabulated in the simulate module docstring
PAPER_POINTS = [(1.0, 0.3, 1.2), (1.0, 1.0, 1.5), (-0.1, 0.5, 1.0), (1.0, 0.001, 1.0)]


@pytest.mark.parametrize("point", PAPER_POINTS)
def test_paper_vs_converged(point):
    """The paper's RK45 1e-6 + Hilbert amplitude vs 2|c(1)|.

    The envelope of ``c1 e^{j w t} + c3 e^{3 j w t}`` has mean ``2|c1| (1 + |c3/c1|^2/4 + ...)``:
    that bias dominates for large responses; for tiny ones the absolute tolerance 1e-6 does.
    """
    av, Q0, Om = point
    vals = {zeta: 0.2, k: 1.0, a: av}
    conv = simulate_ode(duffing(), vals, Om, Q0, harmonics=3)
    paper = simulate_ode(duffing(), vals, Om, Q0, method="paper")
    assert conv.ok and paper.ok
    assert paper.c is None and paper.window == 20 and paper.periods >= 40
    diff = paper.amplitude / conv.amplitude - 1
    bias = abs(conv.c[3] / conv.c[1]) ** 2 / 4
    if conv.amplitude > 0.1:
        assert diff == pytest.approx(bias, rel=0.02, abs=1e-6), (diff, bias)
    assert abs(diff) < 1e-3


@pytest.mark.parametrize("F, freq", [(0.3, 0.5), (1.0, 0.5), (0.3, 1.5)])
def test_paper_vs_converged_on_the_joint(F, freq):
    """The compliant joint (exact torque, Table values): the two methods agree to a few 1e-6.

    Heavily damped and forced far below its ~5 Hz resonance, the joint's response is
    nearly sinusoidal (no Hilbert bias) and RK45 takes small steps (set by the stiffness).
    """
    joint = pytest.importorskip("paper.joint")
    law = partial(joint.exact_restoring, F=F)
    kw = dict(decay_rate=joint.TABLE.zeta / 2)
    conv = simulate_second_order(law, 2 * math.pi * freq, joint.TABLE.Q0, **kw)
    paper = simulate_second_order(law, 2 * math.pi * freq, joint.TABLE.Q0, method="paper", **kw)
    assert conv.ok and paper.ok
    assert abs(paper.amplitude / conv.amplitude - 1) < 5e-6


def test_paper_method_has_documented_settings():
    assert METHODS["paper"] == {"solver": "RK45", "rtol": 1e-6, "atol": 1e-6}
    assert METHODS["converged"] == {"solver": "DOP853", "rtol": 1e-10, "atol": 1e-12}
    res = simulate_ode(duffing(), DUFF, 2.0, 0.1, method="paper")
    # transient max(20 periods, 10/lambda = 100 s = 31.8 periods) -> 32, plus the window of 20
    assert res.periods == 32 + 20


# --------------------------------------------------------------- failures
def _double_well(y_, v):
    return 0.3 * v - y_ + y_**3


def _nan_law(y_, v):
    return math.nan if abs(y_) > 0.5 else 0.2 * v + y_


@pytest.mark.parametrize("method", ["converged", "paper"])
def test_blow_up_is_reported(method):
    """A softening Duffing pushed over its potential barrier escapes to infinity."""
    res = simulate_ode(duffing(), {zeta: 0.2, k: 1.0, a: -1.0}, 1.0, 1.0, method=method)
    assert not res.ok and math.isnan(res.amplitude)
    assert res.reason.startswith("blow-up: a state component exceeded 1e+08")


@pytest.mark.parametrize("method", ["converged", "paper"])
def test_chaos_is_not_periodic(method):
    """The double-well Duffing y'' + 0.3 y' - y + y^3 = 0.5 sin(1.2 t) is chaotic."""
    res = simulate_second_order(_double_well, 1.2, 0.5, decay_rate=0.15, method=method, max_periods=80)
    assert not res.ok and math.isnan(res.amplitude)
    assert "not periodic with period 2 pi/Omega" in res.reason
    if method == "converged":
        assert "quasi-periodic or chaotic" in res.reason and res.periods == 80
        assert np.all(np.isnan(res.c))


def test_period_two_subharmonic_is_named():
    """At Q0 = 0.28 the double well has a period-doubled orbit."""
    res = simulate_second_order(_double_well, 1.2, 0.28, decay_rate=0.15, max_periods=120)
    assert not res.ok
    assert "a period-2 sub-harmonic (the state repeats after two periods)" in res.reason


def test_solver_failure_is_reported():
    res = simulate_second_order(_nan_law, 1.0, 1.0, decay_rate=0.1)
    assert not res.ok
    assert res.reason.startswith("solver failed at t = ")
    assert "Required step size is less than spacing between numbers" in res.reason


def test_hilbert_envelope_measures_the_offset():
    """In one well of the double well (offset ~1) the paper's envelope is not the first harmonic."""
    conv = simulate_second_order(_double_well, 1.2, 0.2, decay_rate=0.15)
    paper = simulate_second_order(_double_well, 1.2, 0.2, decay_rate=0.15, method="paper")
    assert conv.ok and paper.ok
    assert abs(conv.c[0]) > conv.amplitude  # the offset dominates
    assert paper.amplitude > 1.5 * conv.amplitude


# ---------------------------------------------------------- error messages
def test_nonlinear_term_with_highest_derivative():
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + k * y + a * y * D(y, 2) - u, y, u)
    with pytest.raises(SimulationError, match=r"nonlinear term a\*y\(t\)\*Derivative\(y\(t\), \(t, 2\)\).*highest derivative"):
        first_order_system(ode, {zeta: 0.2, k: 1.0, a: 0.1}, 0.1, 1.0)


def test_zero_leading_coefficient():
    ode = PolynomialODE(m * D(y, 2) + zeta * D(y) + k * y + a * y**3 - u, y, u)
    with pytest.raises(SimulationError, match=r"leading coefficient m of L\(s\).*is zero"):
        simulate_ode(ode, {m: 0.0, zeta: 0.2, k: 1.0, a: 1.0}, 1.0, 0.1)


def test_unstable_linear_part_needs_decay_rate():
    with pytest.raises(SimulationError, match=r"non-negative real part.*pass `decay_rate=`"):
        simulate_ode(duffing(), {zeta: 0.2, k: -1.0, a: 1.0}, 1.0, 0.1)


@pytest.mark.parametrize(
    "values, match",
    [
        ({zeta: 0.2, k: 1.0, a: 1 + 2j}, r"`values\[a\]` must be a finite real number"),
        ({zeta: 0.2, k: 1.0, a: math.inf}, r"`values\[a\]` must be a finite real number"),
        ({zeta: 0.2, k: 1.0, a: "x"}, r"`values\[a\]` must be a real number"),
    ],
)
def test_bad_values(values, match):
    with pytest.raises(SimulationError, match=match):
        simulate_ode(duffing(), values, 1.0, 0.1)


@pytest.mark.parametrize(
    "values, match",
    [
        ({zeta: 0.2, k: 1.0}, r"missing value\(s\) for parameter\(s\) a"),
        ({zeta: 0.2, k: 1.0, a: 1.0, "q": 2.0}, r"unknown parameter 'q'; the parameters are \['a', 'k', 'zeta'\]"),
        ([0.2, 1.0, 1.0], r"parameter values must be a mapping"),
    ],
)
def test_parameter_names_are_checked_by_the_model(values, match):
    with pytest.raises(ModelError, match=match):
        simulate_ode(duffing(), values, 1.0, 0.1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"Omega": 0.0}, r"`Omega` must be positive"),
        ({"Omega": math.nan}, r"`Omega` must be a finite real number"),
        ({"Q0": 1j}, r"`Q0` must be a finite real number"),
        ({"method": "ode45"}, r"`method` must be one of \['converged', 'paper'\]"),
        ({"rtol": -1e-6}, r"`rtol` must be positive"),
        ({"atol": 0}, r"`atol` must be positive"),
        ({"harmonics": 64}, r"`harmonics` = 64 needs `samples_per_period` > 128"),
        ({"harmonics": -1}, r"`harmonics` must be an integer >= 0"),
        ({"max_periods": 2.5}, r"`max_periods` must be an integer; got 2.5 \(float\)"),
        ({"max_periods": True}, r"`max_periods` must be an integer; got True \(bool\)"),
        ({"max_periods": 1}, r"`max_periods` must be an integer >= 2"),
        ({"fourier_periods": 0}, r"`fourier_periods` must be an integer >= 1"),
        ({"periodic_tol": -1}, r"`periodic_tol` must be positive"),
        ({"decay_rate": -0.1}, r"`decay_rate` must be positive"),
        ({"x0": [0.0]}, r"`x0` must be 2 finite numbers"),
    ],
)
def test_bad_arguments(kwargs, match):
    args = {"Omega": 1.0, "Q0": 0.1, **kwargs}
    with pytest.raises(SimulationError, match=match):
        simulate_ode(duffing(), DUFF, args.pop("Omega"), args.pop("Q0"), **args)


def test_bad_callables():
    with pytest.raises(SimulationError, match=r"`restoring` must be a callable"):
        simulate_second_order(3.0, 1.0, 0.1, decay_rate=0.1)
    with pytest.raises(SimulationError, match=r"`rhs` must be callable"):
        simulate_system(None, 2, 1.0, decay_rate=0.1)
    with pytest.raises(SimulationError, match=r"`n_state` must be an integer >= 1"):
        simulate_system(lambda t_, x: x, 0, 1.0, decay_rate=0.1)


def test_paper_method_needs_enough_periods():
    res = simulate_ode(duffing(), DUFF, 1.0, 0.1, method="paper", max_periods=30)
    assert not res.ok and "more than `max_periods` = 30" in res.reason


def test_harmonic_accessor():
    conv = simulate_ode(duffing(), DUFF, 1.0, 0.1, harmonics=3)
    assert conv.harmonic(-1) == pytest.approx(np.conj(conv.c[1]), rel=0, abs=0)
    assert conv.harmonic(3) == conv.c[3]
    with pytest.raises(SimulationError, match=r"`m` must be an integer with \|m\| <= 3"):
        conv.harmonic(4)
    paper = simulate_ode(duffing(), DUFF, 1.0, 0.1, method="paper")
    with pytest.raises(SimulationError, match=r"use `method='converged'` for the Fourier coefficients"):
        paper.harmonic(1)


# -------------------------------------------------------------- the system
def test_first_order_system_with_input_derivatives_and_pickling():
    """u' and u*y terms are evaluated from the analytic forcing; the system pickles."""
    ode = ALL["input_nonlinearity"]()  # y'' + zeta y' + k y + b y u + g u^2 = u + c u'
    vals = _values(ode)
    f = first_order_system(ode, vals, 0.5, 2.0)
    tt, x = 0.3, [0.2, -0.1]
    uu, du = 0.5 * math.sin(2.0 * tt), 0.5 * 2.0 * math.cos(2.0 * tt)
    expect = uu + vals[c] * du - vals[zeta] * x[1] - vals[k] * x[0] - vals[b] * x[0] * uu - vals[g] * uu**2
    assert_allclose(f(tt, x), [x[1], expect], rtol=1e-14, atol=0)
    assert f.n_state == 2 and f.decay_rate == pytest.approx(0.5, rel=1e-12)
    g2 = pickle.loads(pickle.dumps(f))
    assert_allclose(g2(tt, x), f(tt, x), rtol=0, atol=0)


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: simulate_ode("x", DUFF, 1.0, 0.1), r"`ode` must be a PolynomialODE; got str"),
        (lambda: simulate_ode(duffing(), DUFF, 1.0, 0.1, foo=1), r"unknown option\(s\) 'foo'; the options are"),
        (lambda: simulate_second_order(lambda y_, v: y_, 1.0, 0.1, decay_rate=0.1, rtl=1), r"unknown option\(s\) 'rtl'"),
        (lambda: simulate_system(lambda t_, x: x, 2, 1.0, decay_rate=0.1, args=5), r"`args` must be a tuple"),
        (lambda: simulate_system(lambda t_, x: x, 2, 1.0, decay_rate=0.1, x0="ab"), r"`x0` must be 2 finite numbers"),
    ],
)
def test_malformed_calls_are_simulation_errors(call, match):
    with pytest.raises(SimulationError, match=match):
        call()
