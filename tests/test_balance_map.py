"""The balance-map extension of the paper (``paper.balance_map``) against independent checks.

* the multi-harmonic balance equals the joint's Volterra series (generated module, order 21)
  where the series converges, and Eq. Amplitude's verdict of no bistable zone for the Table;
* at a bistable point of ten times the Table's forcing, Duffing-model simulations started on
  the balance's stable solutions stay there and the one started on the unstable solution
  leaves it (cached simulations, ``paper/data/balance_map_sims.npz``), while the exact torque
  has one attractor there;
* the branch map counts two stable solutions exactly between the refined folds; the
  convergence test in H flags the slow corner; the cache is the one the current solver gives.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from volterra_sym import harmonic_balance
from volterra_sym.errors import SimulationError, VolterraError

from paper import duffing_model as dm
from paper import joint
from paper.balance_map import simulations as S
from paper.balance_map.curves import H_MAP, branch_map, coefficient_change, trace_tension

STRONG, TABLE = S.FORCINGS["strong"], S.FORCINGS["table"]
BISTABLE = ("strong", 0.002, 2.9)  #: the first bistable check point


@pytest.fixture(scope="module")
def cache():
    return S.load_cache()


@pytest.fixture(scope="module")
def bistable_curve():
    _, F, fz = BISTABLE
    return trace_tension(F, (fz,), params=STRONG, f_range_hz=S.F_RANGE_HZ["strong"])


def _values(F, p):
    k, a = joint.duffing_coefficients(F, p)
    return {"zeta": p.zeta, "k": float(k), "a": float(a)}


def _cached(cache, forcing, model, F, fz, label):
    sel = ((cache["spec"][:, 0] == forcing) & (cache["spec"][:, 1] == model) & np.isclose(cache["num"][:, 0], F)
           & np.isclose(cache["num"][:, 1], fz) & (cache["labels"] == f"check|{label}"))
    assert sel.sum() == 1, (forcing, model, F, fz, label)
    return cache["out"][sel][0], cache["num"][sel][0]


@pytest.mark.parametrize("F, fz", [(0.2, 2.5), (0.3, 1.0)])
def test_balance_equals_volterra_series_where_it_converges(F, fz):
    W = 2 * np.pi * fz
    rho = float(dm.convergence(F, W, TABLE))
    assert rho < 0.2  # the series converges fast: order 21 is exact to ~rho^22
    mhb = harmonic_balance(dm.DUFFING, _values(F, TABLE), W, TABLE.Q0, H=H_MAP)
    assert_allclose(mhb.amplitude, dm.volterra_amplitude(F, W, 21, TABLE), rtol=1e-8, atol=0)


def test_table_forcing_has_no_fold_as_eq_amplitude_says():
    F = np.array([0.002, 0.03, 0.3])
    for f in F:
        c = trace_tension(float(f), params=TABLE, f_range_hz=S.F_RANGE_HZ["table"])
        assert c.folds.size == 0 and c.stable.all()
    W = 2 * np.pi * np.linspace(*S.F_RANGE_HZ["table"], 300)
    assert not dm.hb_solution(F[None, :], W[:, None], TABLE).bistable.any()


def test_bistable_point_branches_match_duffing_simulations(cache, bistable_curve):
    """Started on each stable solution the Duffing model stays (1e-6); on the unstable one it leaves."""
    forcing, F, fz = BISTABLE
    amp, stable = bistable_curve.probe_amplitude[0], bistable_curve.probe_stable[0]
    assert list(stable) == [1, 0, 1] and np.all(bistable_curve.probe_dH[0] < 1e-10)
    for j in (0, 2):
        out, _ = _cached(cache, forcing, "duffing", F, fz, f"stable {j}")
        assert_allclose(out[0], amp[j], rtol=1e-6, atol=0)
    out, _ = _cached(cache, forcing, "duffing", F, fz, "unstable 1")
    assert abs(out[0] / amp[1] - 1) > 0.1
    assert_allclose(out[0], amp[0], rtol=1e-6, atol=0)  # it falls to the small-amplitude solution


def test_exact_torque_has_one_attractor_at_the_duffing_bistable_point(cache, bistable_curve):
    forcing, F, fz = BISTABLE
    ends = [_cached(cache, forcing, "exact", F, fz, label)[0][0] for label in ("stable 0", "stable 2", "rest")]
    assert_allclose(ends, ends[0], rtol=1e-6, atol=0)
    assert ends[0] < 0.5 * bistable_curve.probe_amplitude[0, 2]  # the resonant Duffing branch is absent


def test_sweeps_show_the_duffing_hysteresis_between_the_folds(cache, bistable_curve):
    f = cache["sweep_f_hz"]
    sw = dict(zip(cache["sweep_keys"], cache["sweep_amp"]))
    differ = f[np.abs(sw["duffing|up"] - sw["duffing|down"]) > 1e-3]
    lo, hi = sorted(bistable_curve.folds[:, 0] / (2 * np.pi))
    step = np.min(np.diff(f))
    assert differ.size and lo - step <= differ.min() and differ.max() <= hi + step
    assert differ.min() < lo + step and differ.max() > hi - step


def test_branch_map_is_bistable_exactly_between_the_folds(bistable_curve):
    lo, hi = sorted(bistable_curve.folds[:, 0])
    W = np.r_[np.linspace(lo + 1e-3, hi - 1e-3, 20), lo - 0.05, hi + 0.05]
    bm = branch_map(bistable_curve, W)
    assert list(bm["n_stable"]) == [2] * 20 + [1, 1]
    assert list(bm["n_solutions"]) == [3] * 20 + [1, 1]
    assert np.all(bm["min_stable"][:20] < bm["unstable"][:20]) and np.all(bm["unstable"][:20] < bm["max_stable"][:20])
    probe = branch_map(bistable_curve, bistable_curve.probe_Omega)
    assert_allclose([probe["min_stable"][0], probe["unstable"][0], probe["max_stable"][0]],
                    bistable_curve.probe_amplitude[0], rtol=2e-3, atol=0)


def test_convergence_in_h_flags_the_slow_corner():
    slow = harmonic_balance(dm.DUFFING, _values(0.002, TABLE), 2 * np.pi * 0.1, TABLE.Q0, H=H_MAP)
    fast = harmonic_balance(dm.DUFFING, _values(0.2, TABLE), 2 * np.pi * 2.5, TABLE.Q0, H=H_MAP)
    assert coefficient_change(_values(0.002, TABLE), slow, H_MAP) > 1e-7
    assert coefficient_change(_values(0.2, TABLE), fast, H_MAP) < 1e-15


def test_cache_starting_states_are_the_current_solver_s(cache, bistable_curve):
    forcing, F, fz = BISTABLE
    for j in (0, 1, 2):
        kind = "unstable" if j == 1 else "stable"
        _, num = _cached(cache, forcing, "duffing", F, fz, f"{kind} {j}")
        assert_allclose(num[2:], bistable_curve.probe_state[0, j], rtol=1e-8, atol=1e-10)


def test_missing_or_stale_cache_is_a_clear_error(tmp_path):
    with pytest.raises(SimulationError, match="no simulation cache .*: run `python -m paper.balance_map.simulations`"):
        S.load_cache(tmp_path / "none.npz")
    d = dict(np.load(S.CACHE))
    d["num"] = d["num"] + 1.0
    np.savez(tmp_path / "stale.npz", **d)
    with pytest.raises(SimulationError, match="is for other points"):
        S.load_cache(tmp_path / "stale.npz")


def test_unknown_model_is_refused():
    with pytest.raises(VolterraError, match="`model` must be 'exact' or 'duffing'"):
        S.simulate(("table", "cubic", 0.1, 1.0, 0.0, 0.0))


@pytest.mark.slow
def test_quick_study_writes_the_section(tmp_path):
    """The whole section at the quick sizes: figures, and the verdicts the checks above prove."""
    from paper.balance_map.study import run_study

    res = run_study(tmp_path, quick=True, executor="serial")
    for path in res["figures"].values():
        data = open(path, "rb").read()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000
    md = res["markdown"]
    assert md.startswith("## Beyond the paper: the amplitude map by multi-harmonic balance")
    assert "No curve has a fold" in md and "ends at one amplitude: the joint is not bistable there" in md
    assert "leave them for a stable one" in md
    assert not (res["maps"]["table"]["n_stable"] >= 2).any() and (res["maps"]["strong"]["n_stable"] >= 2).any()


@pytest.fixture(scope="module")
def exact_fit_curve():
    from paper.balance_map.exact_fit import fit_curve

    return fit_curve(S.SWEEP["F"], STRONG, (1.5, max(S.SWEEP["f_hz"])))


def test_fitted_exact_torque_balance_matches_the_exact_torque_simulations(cache, exact_fit_curve):
    """The balance of the fitted torque: folds where the exact-torque sweeps are bistable, amplitudes equal."""
    curve, fit, peak = exact_fit_curve
    assert fit.max_rel_error < 5e-5 and peak < fit.theta_max
    f = cache["sweep_f_hz"]
    sw = dict(zip(cache["sweep_keys"], cache["sweep_amp"]))
    differ = f[np.abs(sw["exact|up"] - sw["exact|down"]) > 1e-3]
    lo, hi = sorted(b.value / (2 * np.pi) for b in curve.folds)
    step = np.min(np.diff(f))
    assert lo - step <= differ.min() and differ.max() <= hi + step and differ.size >= 2
    # away from the folds: one solution, equal to the exact-torque simulations from every start
    (only,) = curve.solutions_at(2 * np.pi * 2.9)
    ends = [_cached(cache, "strong", "exact", 0.002, 2.9, label)[0][0] for label in ("rest", "stable 2")]
    assert_allclose(ends, only.amplitude, rtol=1e-4, atol=0)


def test_torque_fit_arguments_are_checked():
    from paper.balance_map.exact_fit import fit_ode, torque_fit

    with pytest.raises(VolterraError, match="`degree` must be an odd integer >= 3"):
        fit_ode(4)
    with pytest.raises(VolterraError, match=r"`theta_max` must lie in \(0, pi\)"):
        torque_fit(0.01, TABLE, theta_max=4.0)
