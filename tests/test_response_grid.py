"""Parameter grids of frequency-response curves (``response_grid``) through every sweep executor.

Each executor must give the curves a serial loop of ``frequency_response`` gives, array for
array, and complete ones (``solutions_at`` works on a curve that travelled from a worker).
"""

from __future__ import annotations

import pytest
import sympy as sp
from numpy.testing import assert_allclose, assert_array_equal

import volterra_sym as vs
from volterra_sym import response_grid
from volterra_sym.errors import VolterraError

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
k, zeta, a = sp.symbols("k zeta a")
DUFFING = vs.PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)
BASE = {"k": 1.0, "a": 1.0}
GRID = {"Q0": [0.3, 0.5], "zeta": [0.1, 0.2]}  # 4 curves, Q0 slowest
RANGE = (0.5, 3.0)


@pytest.fixture(scope="module")
def serial_loop():
    """The reference: a plain loop of frequency_response over the same grid, in grid order."""
    return [vs.frequency_response(DUFFING, {**BASE, "zeta": p["zeta"]}, RANGE, p["Q0"], H=5)
            for p in vs.grid(**GRID)]


def _same(curves, reference):
    assert len(curves) == len(reference)
    for c, r in zip(curves, reference):
        assert_array_equal(c.values, r.values)
        assert_allclose(c.coefficients, r.coefficients, rtol=1e-13, atol=1e-15)
        assert_array_equal(c.stable, r.stable)
        assert [f.value for f in c.folds] == pytest.approx([f.value for f in r.folds], rel=1e-13, abs=0)
        assert c.status == r.status and c.H == r.H


def test_serial_grid_equals_loop(serial_loop):
    res = response_grid(DUFFING, GRID, RANGE, values=BASE, H=5, executor="serial")
    assert res.ok.all() and res.points == vs.grid(**GRID)
    _same(res.results, serial_loop)
    # the grid is the point of the issue: the bistable curves have both folds
    assert [len(c.folds) for c in res.results] == [len(c.folds) for c in serial_loop]
    assert len(res.results[2].folds) == 2  # Q0 = 0.5, zeta = 0.1: hardening with two folds


def test_process_grid_equals_loop_and_curves_are_complete(serial_loop):
    res = response_grid(DUFFING, vs.grid(**GRID), RANGE, values=BASE, H=5, max_workers=2)
    assert res.ok.all()
    _same(res.results, serial_loop)
    got, ref = res.results[2].solutions_at(1.5), serial_loop[2].solutions_at(1.5)
    assert [s.stable for s in got] == [s.stable for s in ref] == [True, False, True]
    assert_allclose([s.amplitude for s in got], [s.amplitude for s in ref], rtol=1e-12, atol=0)


def test_dask_grid_equals_loop(serial_loop):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as cluster, distributed.Client(cluster) as client:
        res = response_grid(DUFFING, GRID, RANGE, values=BASE, H=5, executor=client)
    assert res.ok.all()
    _same(res.results, serial_loop)


def test_point_values_override_and_q0_default():
    """``Q0`` from the argument where a point lacks it; a point's own value beats ``values``."""
    res = response_grid(DUFFING, [{"zeta": 0.2}], RANGE, 0.3, values={**BASE, "zeta": 0.1}, H=3,
                        executor="serial")
    ref = vs.frequency_response(DUFFING, {**BASE, "zeta": 0.2}, RANGE, 0.3, H=3)
    _same(res.results, [ref])


def test_failing_curve_is_recorded_not_raised():
    """A curve whose parameters are bad is a per-point error; the others finish."""
    res = response_grid(DUFFING, [{"zeta": 0.1}, {"zeta": "x"}], RANGE, 0.3, values=BASE, H=3, executor="serial")
    assert list(res.ok) == [True, False]
    assert "zeta" in res.errors[1].message


@pytest.mark.parametrize("kwargs, match", [
    ({"values_grid": []}, "`values_grid` must be a non-empty list"),
    ({"values_grid": [0.3]}, "`values_grid` entry 0 is not a mapping"),
    ({"values_grid": {"zeta": []}}, "`values_grid`: axis `zeta` of the grid is empty"),
    ({"values_grid": [{"zeta": 0.1}], "Q0": None}, "`Q0` is neither given nor a key"),
    ({"values_grid": [{"zeta": 0.1}], "bogus": 1}, "unknown option\\(s\\) `bogus`"),
    ({"values_grid": [{"zeta": 0.1}], "values": [1.0]}, "`values` must be a mapping"),
])
def test_bad_arguments(kwargs, match):
    args = {"Q0": 0.3, "values": BASE, "executor": "serial", "H": 3, **kwargs}
    grid_arg = args.pop("values_grid")
    with pytest.raises(VolterraError, match=match):
        response_grid(DUFFING, grid_arg, RANGE, **args)


def test_bad_ode():
    with pytest.raises(VolterraError, match="`ode` must be a PolynomialODE"):
        response_grid("y'' + y", [{"zeta": 0.1}], RANGE, 0.3, executor="serial")


def test_system_grid_equals_loop_and_solutions_at_works():
    """A one-input system's curves through the grid equal frequency_response point by point."""
    t = sp.Symbol("t")
    y1, y2, u = (sp.Function(n)(t) for n in ("y1", "y2", "u"))
    system = vs.PolynomialSystem([y1.diff(t, 2) + 0.1 * y1.diff(t) + 2 * y1 - y2 + sp.Symbol("a") * y1**3 - u,
                                  y2.diff(t, 2) + 0.1 * y2.diff(t) + y2 - y1], [y1, y2], [u])
    points = [{"a": 0.2}, {"a": 0.5}]
    res = response_grid(system, points, (0.4, 1.2), 0.05, H=5, executor="serial")
    res.raise_failures()
    for point, curve in zip(points, res.results):
        direct = vs.frequency_response(system, point, (0.4, 1.2), 0.05, H=5)
        assert_array_equal(curve.values, direct.values)
        assert_allclose(curve.coefficients, direct.coefficients, rtol=1e-13, atol=1e-15)
        assert curve.coefficients.shape[1:] == (2, 6)  # (points, outputs, harmonics 0..H)
        sols = curve.solutions_at(0.8)
        assert sols and sols[0].coefficients.shape == (2, 6)
