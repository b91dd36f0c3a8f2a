"""The compliant joint: exact torque, derived Taylor coefficients, F_*, F_0, F_3, generated evaluators."""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from volterra_sym.errors import VolterraError
from volterra_sym.generated import compliant_joint

from paper import duffing_model, joint, printed

TABLE = joint.TABLE


# --------------------------------------------------------------- parameters
def test_table_values_and_derived_quantities():
    assert (TABLE.r, TABLE.d, TABLE.K, TABLE.I, TABLE.zeta_I, TABLE.Q0_I) == (20.24e-3, 27.68e-3, 81.0, 3.1e-5, 2.2e-4, 1e-4)
    np.testing.assert_allclose([TABLE.eps, TABLE.rd, TABLE.zeta, TABLE.Q0], [7.44e-3, 20.24e-3 * 27.68e-3, 2.2e-4 / 3.1e-5, 1e-4 / 3.1e-5],
                               rtol=1e-12, atol=0)
    assert TABLE.uncertainty == {"r": 0.02e-3, "d": 0.02e-3, "K": 1.0, "I": 0.1e-5, "zeta_I": 0.1e-4}


def test_parameter_errors():
    with pytest.raises(VolterraError, match="`K` must be a positive finite number"):
        joint.JointParameters(K=-1.0)
    with pytest.raises(VolterraError, match="`d` must exceed `r`"):
        joint.JointParameters(r=0.03, d=0.02)


def test_sample_spread_matches_uncertainty():
    draws = TABLE.sample(400, np.random.default_rng(0))
    Ks = np.array([p.K for p in draws])
    np.testing.assert_allclose(Ks.std(ddof=1), 1.0, rtol=0.15, atol=0)
    assert all(p.Q0_I == TABLE.Q0_I for p in draws)


# ------------------------------------------------------------------- torque
def test_torque_printed_form_equals_first_principles_geometry():
    geo = joint.torque_expr(geometric=True)
    pr = joint.torque_expr().subs({joint.EPS: joint.D - joint.R, joint.RD: joint.R * joint.D})
    vals = {joint.THETA: 0.7, joint.F: 0.4, joint.R: TABLE.r, joint.D: TABLE.d, joint.K: TABLE.K}
    np.testing.assert_allclose(float(geo.subs(vals)), float(pr.subs(vals)), rtol=1e-13, atol=0)
    th = np.linspace(-3, 3, 7)
    np.testing.assert_allclose(joint.torque(th, 0.4), [float(pr.subs({**vals, joint.THETA: t})) for t in th],
                               rtol=1e-12, atol=1e-18)


def test_torque_is_odd_and_affine_in_F():
    th = np.linspace(0.01, 3, 50)
    np.testing.assert_allclose(joint.torque(-th, 0.3), -joint.torque(th, 0.3), rtol=1e-14, atol=0)
    lin = joint.torque(th, 0.0) + 0.7 * (joint.torque(th, 1.0) - joint.torque(th, 0.0))
    np.testing.assert_allclose(joint.torque(th, 0.7), lin, rtol=1e-12, atol=1e-18)


def test_torque_at_eps_K_is_a_pure_sine():
    th = np.linspace(-3, 3, 31)
    np.testing.assert_allclose(joint.torque(th, TABLE.eps * TABLE.K), TABLE.K * TABLE.rd * np.sin(th), rtol=1e-12, atol=1e-16)


# ------------------------------------------------------------------- Taylor
def test_kappa_alpha_equal_the_printed_formulas():
    c = joint.taylor_coefficients(7)
    assert sp.simplify(c[1] - printed.kappa_printed()) == 0
    assert sp.simplify(c[3] - printed.alpha_printed()) == 0
    assert set(c) == {1, 3, 5, 7}


def test_taylor_truncations_converge_inside_the_radius():
    th = 0.05
    errs = [abs(float(joint.torque(th, 0.4) - joint.taylor_torque(th, 0.4, n))) for n in (1, 3, 5, 7)]
    assert errs[0] > errs[1] > errs[2] > errs[3]
    # the next term is c9 theta^9 ~ (theta / R)^9: tiny at theta = 0.05, R = 0.313
    assert errs[3] / abs(float(joint.torque(th, 0.4))) < (th / joint.taylor_radius()) ** 8


def test_taylor_radius_is_where_the_spring_length_vanishes():
    R = joint.taylor_radius()
    length2 = TABLE.eps**2 + 4 * TABLE.rd * np.sin(1j * R / 2) ** 2
    np.testing.assert_allclose(abs(length2), 0.0, rtol=0, atol=1e-15)
    np.testing.assert_allclose(R, 0.3130492863, rtol=1e-9, atol=0)


def test_duffing_coefficients_per_unit_inertia():
    k, a = joint.duffing_coefficients(0.2)
    np.testing.assert_allclose(k, TABLE.rd * 0.2 / TABLE.eps / TABLE.I, rtol=1e-13, atol=0)
    alpha = float(printed.alpha_printed().subs({joint.RD: TABLE.rd, joint.EPS: TABLE.eps, joint.K: TABLE.K, joint.F: 0.2}))
    np.testing.assert_allclose(a, alpha / TABLE.I, rtol=1e-12, atol=0)
    subs = joint.duffing_substitutions()
    vals = {joint.F: 0.2, joint.R: TABLE.r, joint.D: TABLE.d, joint.K: TABLE.K, joint.I_SYM: TABLE.I}
    np.testing.assert_allclose([float(subs["k"].subs(vals)), float(subs["a"].subs(vals))], [k, a], rtol=1e-12, atol=0)


def test_taylor_order_error():
    with pytest.raises(VolterraError, match="`order` must be a positive integer"):
        joint.taylor_coefficients(0)


# ------------------------------------------------------------------ F_*, F_0
def test_f_star_derived_equals_printed_and_zeroes_alpha():
    assert sp.simplify(joint.f_star_expr() - printed.f_star_printed()) == 0
    fs = joint.f_star()
    np.testing.assert_allclose(fs, 0.58342531, rtol=1e-7, atol=0)
    _, a = joint.duffing_coefficients(fs)
    np.testing.assert_allclose(a, 0.0, rtol=0, atol=1e-9)
    assert joint.duffing_coefficients(0.5 * fs)[1] > 0 > joint.duffing_coefficients(1.5 * fs)[1]


def test_f_zero_tends_to_f_star_and_depends_on_the_criterion():
    fs = joint.f_star()
    np.testing.assert_allclose(joint.f_zero(0.02) / fs, 1.0, rtol=0, atol=1e-4)
    for tm in (0.1, 0.3, 1.0, 3.0):
        assert 0.98 < joint.f_zero(tm) / fs < 1.04
        assert 0.98 < joint.f_zero(tm, norm="max") / fs < 1.04
    np.testing.assert_allclose(joint.f_zero(0.8, source="exact") / fs, 0.9087, rtol=0, atol=5e-4)
    # the L2 minimiser really minimises the L2 norm of the nonlinear part
    th = np.linspace(0, 0.3, 2001)

    def norm(f):
        return np.sum((joint.taylor_torque(th, f, 7) - joint.taylor_torque(th, f, 1)) ** 2)

    f0 = joint.f_zero(0.3)
    assert norm(f0) < min(norm(f0 * 1.001), norm(f0 * 0.999))


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"theta_max": 4.0}, "`theta_max` must lie in"),
        ({"order": 4}, "`order` must be an odd integer >= 5"),
        ({"norm": "L1"}, "`norm` must be 'L2' or 'max'"),
        ({"source": "fit"}, "`source` must be 'taylor' or 'exact'"),
        ({"source": "exact", "norm": "L1"}, "`norm` must be 'L2' or 'max'"),
    ],
)
def test_f_zero_errors(kwargs, match):
    with pytest.raises(VolterraError, match=match):
        joint.f_zero(**{"theta_max": 0.2, **kwargs})


# ---------------------------------------------------------------------- F_3
def test_theta_error_solves_the_defining_equation():
    F = np.array([0.2, 0.45, 0.8])
    th = joint.theta_error(F)
    err = np.abs(joint.torque(th, F) - joint.taylor_torque(th, F, 3))
    np.testing.assert_allclose(err, TABLE.r * joint.DELTA_F, rtol=1e-9, atol=0)
    # and it is the first crossing: below it the error is smaller
    for f, t in zip(F, th):
        below = np.linspace(1e-4, t * (1 - 1e-6), 500)
        assert np.all(np.abs(joint.torque(below, f) - joint.taylor_torque(below, f, 3)) < TABLE.r * joint.DELTA_F)


def test_theta_error_nan_when_never_reached():
    assert np.isnan(joint.theta_error(0.3, delta_F=1e4)[0])


def test_f_three_peak():
    f3, th3 = joint.f_three()
    np.testing.assert_allclose(f3, 0.59967, rtol=0, atol=2e-4)
    side = joint.theta_error([f3 - 0.003, f3 + 0.003])
    assert th3 > side.max()
    assert f3 > 0.590 + 0.005  # the printed 0.590 +- 0.001 N is not the peak at the Table's values


# -------------------------------------------------------------- simulation laws
def test_restoring_laws():
    np.testing.assert_allclose(joint.exact_restoring(0.3, 0.1, 0.2), TABLE.zeta * 0.1 + float(joint.torque(0.3, 0.2)) / TABLE.I,
                               rtol=1e-13, atol=0)
    k, a = joint.duffing_coefficients(0.2)
    np.testing.assert_allclose(joint.duffing_restoring(0.3, 0.1, 0.2), TABLE.zeta * 0.1 + k * 0.3 + a * 0.027,
                               rtol=1e-13, atol=0)


def test_simulate_point_errors():
    with pytest.raises(VolterraError, match="`model` must be 'exact' or 'duffing'"):
        joint.simulate_point(("taylor5", 0.1, 3.0, "converged"))
    with pytest.raises(VolterraError, match="`F` must be a positive finite tension"):
        joint.simulate_point(("exact", -0.1, 3.0, "converged"))


def test_generated_amplitude_matches_simulation_small_amplitude():
    F, Om = 0.2, 2 * np.pi * 1.5
    sim = joint.simulate_point(("duffing", F, Om, "converged"))
    assert sim.ok, sim.reason
    np.testing.assert_allclose(compliant_joint.amplitude(F, Om, order=21), sim.amplitude, rtol=1e-7, atol=0)
    exact = joint.simulate_point(("exact", F, Om, "converged"))
    np.testing.assert_allclose(exact.amplitude, sim.amplitude, rtol=1e-4, atol=0)


# ------------------------------------------------------------ generated module
def test_generated_module_imports_numpy_only():
    tree = ast.parse(Path(compliant_joint.__file__).read_text())
    imports = {a.name.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.Import) for a in node.names}
    imports |= {node.module.split(".")[0] for node in ast.walk(tree) if isinstance(node, ast.ImportFrom)}
    assert imports == {"numpy"}


def test_generated_matches_engine_on_a_grid():
    F = np.linspace(0.003, 0.3, 9)[None, :]
    Om = 2 * np.pi * np.linspace(0.1, 3, 7)[:, None]
    eng = duffing_model.volterra_orders(F, Om, 21)
    for order in (1, 7, 21):
        ref = 2 * np.abs(sum(v for n, v in eng.items() if n <= order))
        np.testing.assert_allclose(compliant_joint.amplitude(F, Om, order=order), ref, rtol=1e-10, atol=0)
    np.testing.assert_allclose(compliant_joint.convergence(F, Om), duffing_model.convergence_engine(F, Om), rtol=1e-10, atol=0)
    hb = duffing_model._hb().amplitude(Om, TABLE.Q0, **duffing_model.duffing_params(F))
    np.testing.assert_allclose(compliant_joint.amplitude_hb(F, Om), hb, rtol=1e-9, atol=0)
    A, stable = compliant_joint.amplitude_hb_roots(F, Om)
    assert A.shape == (7, 9, 3) and stable.shape == (7, 9, 3)
    assert np.all(stable.sum(axis=-1) == 1)  # no bistability with the Table's values


def test_generated_defaults_are_the_table():
    a1 = compliant_joint.amplitude(0.1, 5.0)
    a2 = compliant_joint.amplitude(0.1, 5.0, r=TABLE.r, d=TABLE.d, K=TABLE.K, I=TABLE.I, zeta_I=TABLE.zeta_I, Q0_I=TABLE.Q0_I)
    assert a1 == a2 and isinstance(a1, np.floating)
    assert compliant_joint.amplitude(0.1, 5.0, K=90.0) != a1
    np.testing.assert_allclose(compliant_joint.amplitude(0.1, 5.0), compliant_joint.amplitude(0.1, 5.0, order=7), rtol=0, atol=0)


def test_convergence_indicator_separates_the_paper_regimes():
    # paper: the Volterra expansion diverges at low tension at 0.5 Hz, not at 1.5 Hz
    assert compliant_joint.convergence(0.005, 2 * np.pi * 0.5) > 1
    assert compliant_joint.convergence(0.2, 2 * np.pi * 0.5) < 0.1
    assert compliant_joint.convergence(0.005, 2 * np.pi * 1.5) < 1


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: compliant_joint.amplitude(0.0, 1.0), "`F` must be > 0 everywhere"),
        (lambda: compliant_joint.amplitude(np.array([0.1, -0.2]), 1.0), "`F` must be > 0 everywhere"),
        (lambda: compliant_joint.amplitude(0.1, 0.0), "`Omega` must be > 0 everywhere"),
        (lambda: compliant_joint.convergence(0.1, np.array([1.0, np.inf])), "`Omega` must be finite"),
        (lambda: compliant_joint.harmonic(0.0, 3.14), "`F` must be > 0 everywhere"),
        (lambda: compliant_joint.harmonic(0.1, 3.14, m=-1, d=0.01), "`d` must exceed `r` everywhere"),
        (lambda: compliant_joint.harmonic_orders(0.1, -1.0), "`Omega` must be > 0 everywhere"),
        (lambda: compliant_joint.harmonic_orders(0.1, 1.0, I=np.array([3e-5, 0.0])), "`I` must be > 0 everywhere"),
        (lambda: compliant_joint.amplitude_hb(np.inf, 1.0), "`F` must be finite"),
        (lambda: compliant_joint.amplitude_hb_roots(0.1, 1.0, K=-1.0), "`K` must be > 0 everywhere"),
        (lambda: compliant_joint.amplitude(0.1, 1.0, r=0.03), "`d` must exceed `r` everywhere"),
        (lambda: compliant_joint.amplitude(0.1, 1.0, order=23), "`order` = 23 is outside"),
        (lambda: compliant_joint.convergence(0.1, 1.0, orders=(11, 10)), "`orders` must be odd orders M < N"),
        (lambda: compliant_joint.convergence(0.1, 1.0, orders=7), "`orders` must be a pair"),
        (lambda: compliant_joint.amplitude_hb(0.1, 1.0, branch="upper"), "`branch` must be one of"),
        (lambda: compliant_joint.amplitude(0.1 + 0j, 1.0), "`F` must be real"),
    ],
)
def test_generated_errors_name_the_argument(call, match):
    with pytest.raises(compliant_joint.ArgumentError, match=match):
        call()


def test_generated_nan_in_gives_nan_out_at_that_point_only():
    F = np.array([0.1, np.nan, 0.3])
    Om = np.array([3.0, 6.0, np.nan])
    ok = np.array([True, False, False])
    for fn in (compliant_joint.harmonic, compliant_joint.amplitude, compliant_joint.convergence,
               compliant_joint.amplitude_hb):
        got = fn(F, Om)
        assert np.array_equal(np.isnan(got), ~ok), fn.__name__
        np.testing.assert_allclose(got[0], fn(0.1, 3.0), rtol=1e-15, atol=0)
    orders = compliant_joint.harmonic_orders(F, Om, order=5)
    assert np.all(np.isnan(orders[:, ~ok])) and np.all(np.isfinite(orders[:, ok]))
    A, stable = compliant_joint.amplitude_hb_roots(F, Om)
    assert np.all(np.isnan(A[~ok])) and not stable[~ok].any() and stable[0].sum() == 1


def test_generated_harmonic_equals_the_engine_and_conjugates():
    F, Om = np.array([0.05, 0.2, 0.6]), np.array([2.0, 7.0, 15.0])
    eng = duffing_model.volterra_orders(F, Om, 9)
    np.testing.assert_allclose(compliant_joint.harmonic(F, Om, order=9), sum(eng.values()), rtol=1e-11, atol=0)
    np.testing.assert_allclose(compliant_joint.harmonic(F, Om, m=-1, order=9), np.conj(sum(eng.values())),
                               rtol=1e-11, atol=0)
    per = compliant_joint.harmonic_orders(F, Om, order=9)
    np.testing.assert_allclose(per[2], eng[3], rtol=1e-11, atol=0)
    assert np.all(compliant_joint.harmonic(F, Om, m=0) == 0)


def test_convergence_orders_are_one_value():
    assert joint.CONVERGENCE_ORDERS == compliant_joint.CONVERGENCE_ORDERS == (11, 21)
    assert compliant_joint.DEFAULT_ORDER == joint.DEFAULT_ORDER == 7
    F, Om = np.array([0.01, 0.1]), np.array([3.0, 9.0])
    np.testing.assert_allclose(duffing_model.convergence(F, Om), duffing_model.convergence_engine(F, Om),
                               rtol=1e-10, atol=0)


def test_simulate_points_through_the_sweep():
    res = duffing_model.simulate_points([("exact", 0.1, 6.0, "converged"), ("duffing", 0.1, 6.0, "paper")], executor="serial",
                            progress=False)
    assert res.ok.all()
    a = res.array("amplitude")
    np.testing.assert_allclose(a[0], a[1], rtol=2e-3, atol=0)
    part = functools.partial(joint.simulate_point, params=TABLE)
    assert part(("exact", 0.1, 6.0, "converged")).amplitude == res.results[0].amplitude
