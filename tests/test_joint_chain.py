"""The chain of compliant joints (issue 12, paper/chain/): model, series, line of maxima, exact references.

Independent methods: the library's ``taylor=3`` expansion of the exact-torque equations (the
Taylor model), the kinetic energy of the rods integrated along their length (the mass
matrix), the paper's one-joint Duffing model (``paper.duffing_model.DUFFING``), converged
simulations of the exact-torque chain (cached in ``paper/data/chain_reference.npz``, rebuilt by
``python -m paper.chain.references``), and a brute-force grid (the line of maxima).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from volterra_sym import PolynomialODE
from volterra_sym.errors import ModelError, OrderError, SimulationError, VolterraError

from paper import duffing_model, joint
from paper.chain import checks, exact, maxima, model, references, series

MAP_OMEGA = 2 * np.pi * references.MAP_HZ


def test_mass_matrix_is_the_rods_kinetic_energy():
    """``M~`` from the rods' kinetic energy integrated along their length, at the straight chain."""
    s, l = sp.symbols("s l", positive=True)
    m = 3 / l**2  # I = m l^2 / 3 = 1: units of I
    for n in (1, 2, 3):
        th = sp.symbols(f"w0:{n}")  # joint rates theta_i'
        phi = [sum(th[: i + 1]) for i in range(n)]  # absolute rates
        ke = 0
        for j in range(n):  # point at distance s along link j: speed sum_{i<j} l phi_i' + s phi_j'
            v = sum(l * phi[i] for i in range(j)) + s * phi[j]
            ke += sp.integrate(m / l * v**2 / 2, (s, 0, l))
        M = sp.hessian(sp.expand(ke), th)
        assert sp.simplify(M - model.mass_matrix(n)) == sp.zeros(n, n)
    assert model.mass_matrix(2).tolist() == [[8, sp.Rational(5, 2)], [sp.Rational(5, 2), 1]]
    assert model.damping_matrix(2).tolist() == [[2, 1], [1, 1]]
    assert list(model.forcing_vector(3)) == [1, 1, 1]


def test_taylor_model_equals_the_exact_torque_expansion():
    """The library's ``taylor=3`` expansion of the exact chain is the Duffing-like chain at the paper's k(F), a(F)."""
    subs = model.polynomial_substitutions(2, 3)
    taylor = model.taylor_system(2, 3).polynomial_equations
    duffing = [e.subs(subs) for e in model.duffing_system(2).polynomial_equations]
    assert [sp.simplify(a - b) for a, b in zip(taylor, duffing)] == [0, 0]
    # the derivation's substitutions (in r, d) are the same coefficients
    geo = {joint.EPS: joint.D - joint.R, joint.RD: joint.R * joint.D}
    for sym, expr in model.duffing_substitutions(2).items():
        assert sp.simplify(expr - subs[sym].subs(geo)) == 0
    # and the cubic coefficient is the paper's alpha(F_2)/I
    alpha = joint.taylor_coefficients(3)[3].subs(joint.F, model.tensions(2)[1]) / joint.I_SYM
    assert sp.simplify(subs[sp.Symbol("a2")] - alpha) == 0


def test_one_joint_chain_is_the_papers_duffing_joint():
    """One joint: the chain's Duffing model is paper.duffing_model.DUFFING, symbol for symbol."""
    y, u = duffing_model.DUFFING.y, duffing_model.DUFFING.u
    k, a, zeta = sp.symbols("k a zeta")
    eq = model.duffing_system(1).equation.subs({model.angles(1)[0]: y, model.GAMMA: u}).subs(
        {sp.Symbol("k1"): k, sp.Symbol("a1"): a, model.ZETA: zeta})
    assert PolynomialODE(eq, y, u) == duffing_model.DUFFING
    # the exact-torque chain of one joint: theta'' + zeta theta' + tau/I = Gamma
    tau = joint.torque_expr().subs({joint.THETA: model.angles(1)[0], joint.F: model.tensions(1)[0]})
    th = model.angles(1)[0]
    expected = th.diff(model.T, 2) + model.ZETA * th.diff(model.T) + tau / joint.I_SYM - model.GAMMA
    assert sp.simplify(model.exact_equations(1)[0] - expected) == 0


def test_exact_rhs_solves_the_exact_equations():
    """ExactChain's accelerations satisfy exact_equations at a random state (any joint order)."""
    rng = np.random.default_rng(1)
    F, Om, Q0, t = (0.07, 0.02, 0.15), 5.0, 2.0, 0.3
    p = joint.TABLE
    theta, rate = rng.normal(0, 0.2, 3), rng.normal(0, 1.0, 3)
    rhs = exact.ExactChain(F, Om, Q0, (2, 0, 1))
    x = [v for j in (2, 0, 1) for v in (theta[j], rate[j])]
    out = rhs(t, x)
    acc = {j: out[2 * slot + 1] for slot, j in enumerate((2, 0, 1))}
    th = model.angles(3)
    values = {joint.I_SYM: p.I, joint.K: p.K, joint.EPS: p.eps, joint.RD: p.rd, model.ZETA: p.zeta,
              **dict(zip(model.tensions(3), F)), model.GAMMA: Q0 * np.sin(Om * t)}
    for i, eq in enumerate(model.exact_equations(3)):
        e = eq
        for j in range(3):
            e = e.subs({th[j].diff(model.T, 2): acc[j]}).subs({th[j].diff(model.T): rate[j]}).subs({th[j]: theta[j]})
        assert abs(float(e.subs(values))) < 1e-9 * max(1.0, abs(acc[i]))


def test_full_inertia_is_lagranges_equations():
    """inertia="full": the accelerations solve Lagrange's equations of the rods' exact kinetic energy (sympy)."""
    t, s, l = model.T, *sp.symbols("s l", positive=True)
    q = [sp.Function(f"q{i}")(t) for i in range(2)]
    phi = [q[0], q[0] + q[1]]
    ke = 0
    for j in range(2):  # a point at s along rod j, rods of mass 3/l**2 (inertia 1 about the proximal end)
        x = sum(l * sp.cos(phi[i]) for i in range(j)) + s * sp.cos(phi[j])
        y = sum(l * sp.sin(phi[i]) for i in range(j)) + s * sp.sin(phi[j])
        ke += sp.integrate(sp.expand(3 / l**3 * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2), (s, 0, l))
    lagrange = [sp.diff(ke, qi.diff(t)).diff(t) - sp.diff(ke, qi) for qi in q]
    rng = np.random.default_rng(3)
    th, rate = rng.normal(0, 0.4, 2), rng.normal(0, 2.0, 2)
    F, Om, Q0, time = (0.07, 0.02), 5.0, 2.0, 0.3
    out = exact.ExactChain(F, Om, Q0, (1, 0), inertia="full")(time, [th[1], rate[1], th[0], rate[0]])
    acc = (out[3], out[1])
    p = joint.TABLE
    for i, eq in enumerate(lagrange):
        val = eq.subs({q[k].diff(t, 2): acc[k] for k in range(2)}).subs({q[k].diff(t): rate[k] for k in range(2)})
        val = float(val.subs({q[k]: th[k] for k in range(2)}))
        damping = p.zeta * float(sum(model.damping_matrix(2)[i, k] * rate[k] for k in range(2)))
        residual = val + damping + float(joint.torque(th[i], F[i])) / p.I - Q0 * np.sin(Om * time)
        assert abs(residual) < 1e-10
    with pytest.raises(SimulationError, match="`inertia`"):
        exact.ExactChain(F, Om, Q0, (0, 1), inertia="large")


def test_small_angle_inertia_costs_little_at_the_tables_forcing():
    """The study's claim: the full inertia changes the map points' amplitudes by < 1e-3."""
    res = checks.inertia_check(references.load("inertia"), [references.load("map"), references.load("equal")])
    assert 0 < res["max"] < 1e-3
    with pytest.raises(VolterraError, match="`full`"):
        checks.inertia_check(references.load("inertia"), [references.load("map")])


def test_generated_module_equals_the_program():
    """volterra_sym.generated.joint_chain and the library's system program give the same c_{i,n}(1)."""
    F1, F2 = np.geomspace(3e-3, 0.3, 7)[:, None], np.geomspace(3e-3, 0.3, 6)[None, :]
    gen = series.orders((F1, F2), MAP_OMEGA, 21)
    prog = series.orders((F1, F2), MAP_OMEGA, 21, generated=False)
    for n in gen:
        assert_allclose(gen[n], prog[n], rtol=1e-10, atol=0)


def test_generated_outputs_per_joint():
    """output= picks a joint by index or name; the default stacks both; an unstable chain gives nan."""
    from volterra_sym.generated import joint_chain

    both = joint_chain.amplitude(MAP_OMEGA, 0.05, [0.01, 0.02], order=7)
    assert both.shape == (2, 2) and joint_chain.OUTPUTS == ("theta1", "theta2")
    assert_allclose(joint_chain.amplitude(MAP_OMEGA, 0.05, [0.01, 0.02], order=7, output="theta2"), both[1], rtol=0)
    assert_allclose(joint_chain.amplitude(MAP_OMEGA, 0.05, [0.01, 0.02], order=7, output=0), both[0], rtol=0)
    assert np.all(np.isnan(joint_chain.amplitude(MAP_OMEGA, -0.05, 0.02)))  # k1 < 0: no series about rest
    with pytest.raises(joint_chain.ArgumentError, match="`output`"):
        joint_chain.amplitude(MAP_OMEGA, 0.05, 0.02, output="theta3")


def test_series_agrees_with_the_exact_chain():
    """Order-7 amplitudes within AGREE_TOL of converged exact-torque simulations wherever rho < AGREE_RHO."""
    groups = {name: references.load(name) for name in (*checks.CHECKED, "three")}
    assert all(g.cached and g.ok.all() for g in groups.values())
    summary = checks.exact_checks(groups)["summary"]
    assert summary["n_trusted"] >= 30
    assert summary["max_rel7_trusted"] < checks.AGREE_TOL
    # and where the series diverges it is no description (the study's claim that rho >= 1 means it)
    assert all(err > 0.02 for _, err in summary["diverged"])
    three = groups["three"]  # three joints: the program path
    amp = series.amplitude(tuple(three.F.T), three.Omega, 21)
    assert_allclose(amp.T, three.amplitude, rtol=1e-3, atol=0)


def test_truncation_error_falls_like_Q0_to_the_N_plus_2():
    """Degree-N Taylor chain, series to order N, vs the exact chain: local slope N + 2 at small forcing."""
    res = checks.scaling_check(references.load("scaling"))
    for N, slopes in res["slopes"].items():
        assert_allclose(np.array(slopes)[:, 0], N + 2, atol=0.1)
        assert np.all(res["errors"][N][:, 0] > 0)


def test_line_of_maxima_is_a_maximum():
    """Each maximiser beats its in-box neighbours (1 %) and every point of a fine brute-force grid."""
    Om = 2 * np.pi * np.array([2.0, 2.5, 3.0])
    line = maxima.line_of_maxima(references.distal_objective, Om, references.BOUNDS)
    obj = references.distal_objective
    lo, hi = references.BOUNDS
    for k, (F, value) in enumerate(zip(line.F, line.value)):
        assert value == pytest.approx(float(obj(*F, Om[k])), rel=1e-14)
        for j in range(2):
            for step in (0.99, 1.01):
                G = F.copy()
                G[j] *= step
                if lo <= G[j] <= hi:
                    assert float(obj(*G, Om[k])) <= value * (1 + 1e-13)
        grid = np.geomspace(lo, hi, 60)
        assert np.max(obj(grid[:, None], grid[None, :], Om[k])) <= value * (1 + 1e-13)
    assert np.all(line.at_bound[:, 0]) and not np.any(line.at_bound[:, 1])  # F1* = F_min, F2* interior


def test_reference_cache_is_current():
    """Every group of paper/data/chain_reference.npz matches the points the study asks for."""
    for name in references.groups():
        assert references.load(name).cached, f"{name}: rebuild with `python -m paper.chain.references`"


def test_errors_name_the_argument():
    with pytest.raises(ModelError, match="`n`"):
        model.angles(0)
    with pytest.raises(ModelError, match="`degree`"):
        model.polynomial_system(2, 4)
    with pytest.raises(OrderError, match="`order`"):
        series.amplitude((0.1, 0.1), 10.0, order=6)
    with pytest.raises(ModelError, match="`n` must be >= 2"):
        series.amplitude((0.1,), 10.0)
    with pytest.raises(VolterraError, match="`bounds`"):
        maxima.line_of_maxima(references.distal_objective, [10.0], (0.3, 0.1))
    with pytest.raises(VolterraError, match="`shrink`"):
        maxima.line_of_maxima(references.distal_objective, [10.0], (0.01, 0.1), shrink=1.5)
    with pytest.raises(SimulationError, match="`joints`"):
        exact.ExactChain((0.1, 0.1), 10.0, 1.0, (0, 0))
    with pytest.raises(SimulationError, match="`F`"):
        exact.simulate_point(((0.1, -0.1), 10.0, 1.0))
