"""Parallel sweeps (volterra_sym._sweep): executors, ordering, failures, interrupts."""

from __future__ import annotations

import math
import time
import warnings
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor
from functools import partial

import numpy as np
import pytest
from numpy.testing import assert_allclose

from volterra_sym._simulate import SimulationResult, simulate_ode
from volterra_sym._sweep import (
    PointError,
    SweepError,
    SweepInterrupted,
    SweepInterruptedWarning,
    grid,
    sweep,
)

from conftest import a, duffing, k, zeta

DUFF = {zeta: 0.2, k: 1.0, a: 1.0}
OMEGAS = [0.6, 0.9, 1.2, 1.5]


def _sim_point():
    """A module-level (picklable) point function: Omega -> SimulationResult."""
    return partial(simulate_ode, duffing(), DUFF, Q0=0.05, harmonics=1)


@pytest.fixture(scope="module")
def serial_reference():
    res = sweep(_sim_point(), OMEGAS, executor="serial", progress=False)
    assert res.ok.all() and not res.interrupted
    return res


def _amplitudes(res):
    return res.array("amplitude")


def test_serial_matches_direct_calls(serial_reference):
    direct = [simulate_ode(duffing(), DUFF, om, 0.05, harmonics=1).amplitude for om in OMEGAS]
    assert_allclose(_amplitudes(serial_reference), direct, rtol=0, atol=0)
    assert all(isinstance(r, SimulationResult) for r in serial_reference.results)


def test_process_pool_sweep(serial_reference):
    """The default executor (local processes) gives the serial results in input order."""
    res = sweep(_sim_point(), OMEGAS, progress=False, chunksize=1, max_workers=2)
    assert res.done.all() and res.ok.all()
    assert [r.Omega for r in res.results] == OMEGAS
    assert_allclose(_amplitudes(res), _amplitudes(serial_reference), rtol=1e-13, atol=0)


def test_user_process_pool_is_not_shut_down(serial_reference):
    with ProcessPoolExecutor(max_workers=2) as pool:
        res = sweep(_sim_point(), OMEGAS[:2], executor=pool, progress=False)
        assert_allclose(_amplitudes(res), _amplitudes(serial_reference)[:2], rtol=1e-13, atol=0)
        assert pool.submit(abs, -3).result() == 3  # still usable


def test_dask_local_cluster(serial_reference):
    """A tiny sweep on a 2-worker LocalCluster matches the serial result."""
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0"
    ) as cluster, distributed.Client(cluster) as client:
        res = sweep(_sim_point(), [*OMEGAS, -1.0], executor=client, progress=False, chunksize=2)
    assert res.done.all() and list(res.ok) == [True] * len(OMEGAS) + [False]
    assert_allclose(_amplitudes(res)[:-1], _amplitudes(serial_reference), rtol=1e-13, atol=0)
    assert res.errors[-1].type == "SimulationError" and "`Omega` must be positive" in res.errors[-1].message


def test_failures_are_recorded_per_point():
    """A point where fn raises is recorded with its exception; the others finish."""
    pts = [1.0, -1.0, 1.3]
    with ThreadPoolExecutor(max_workers=2) as pool:
        res = sweep(_sim_point(), pts, executor=pool, progress=False, chunksize=1)
    assert res.done.all()
    assert list(res.ok) == [True, False, True]
    err = res.failures[1]
    assert isinstance(err, PointError) and err.type == "SimulationError"
    assert "`Omega` must be positive" in str(err) and "Traceback" in err.traceback
    amps = res.array("amplitude")
    assert math.isnan(amps[1]) and amps[0] > 0 and amps[2] > 0
    with pytest.raises(SweepError, match=r"1 of 3 sweep points raised: point 1 \(-1.0\): SimulationError"):
        res.raise_failures()


def test_grid_and_reshape():
    pts = grid(x=[1, 2], y=[10, 20, 30])
    assert pts[1] == {"x": 1, "y": 20} and len(pts) == 6
    res = sweep(_add, pts, executor="serial", progress=False)
    assert_allclose(res.array(shape=(2, 3)), [[11, 21, 31], [12, 22, 32]], rtol=0, atol=0)


def _add(p):
    return p["x"] + p["y"]


def test_unpack_dicts_and_tuples():
    """``unpack=True``: fn(**point) for grid dicts, fn(*point) for tuples (here in processes)."""
    res = sweep(pow, grid(base=[2, 3], exp=[1, 2]), unpack=True, progress=False)
    assert res.array(shape=(2, 2)).tolist() == [[2, 4], [3, 9]]
    res = sweep(pow, [(2, 5), (10, 3)], unpack=True, executor="serial", progress=False)
    assert res.results == [32, 1000]


def _square(p):
    return p * p


# --------------------------------------------------------------- interrupts
def _interrupt_from(k_, p):
    if p >= k_:
        raise KeyboardInterrupt
    return p * p


@pytest.mark.parametrize("executor", ["serial", "threads"])
def test_interrupt_keeps_finished_points(executor):
    """fn raises KeyboardInterrupt from point 5 on: points 0..4 are kept, the rest are not done."""
    fn = partial(_interrupt_from, 5)
    pts = list(range(20))
    if executor == "threads":
        with ThreadPoolExecutor(max_workers=1) as pool:
            with pytest.warns(SweepInterruptedWarning, match=r"sweep interrupted: 5 of 20 points done"):
                res = sweep(fn, pts, executor=pool, progress=False, chunksize=1)
    else:
        with pytest.warns(SweepInterruptedWarning, match=r"sweep interrupted: 5 of 20 points done"):
            res = sweep(fn, pts, executor="serial", progress=False, chunksize=1)
    assert res.interrupted
    assert list(res.done) == [True] * 5 + [False] * 15
    assert res.results[:5] == [0, 1, 4, 9, 16] and res.results[5:] == [None] * 15
    assert "interrupted" in repr(res)


def test_interrupt_raise_carries_the_result():
    with ThreadPoolExecutor(max_workers=1) as pool:
        with pytest.raises(SweepInterrupted, match=r"3 of 10 points done") as info:
            sweep(partial(_interrupt_from, 3), range(10), executor=pool, progress=False,
                  chunksize=1, on_interrupt="raise")
    assert isinstance(info.value, KeyboardInterrupt)
    assert info.value.result.done.sum() == 3 and info.value.result.results[:3] == [0, 1, 4]


def test_pending_work_is_cancelled():
    """After the interrupt the pool does not run the remaining points."""
    calls: list[int] = []

    def fn(p):
        calls.append(p)
        time.sleep(0.002)
        if p == 2:
            raise KeyboardInterrupt
        return p

    with ThreadPoolExecutor(max_workers=1) as pool:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", SweepInterruptedWarning)
            res = sweep(fn, range(200), executor=pool, progress=False, chunksize=1)
    assert res.done.sum() <= 3 + 1 and len(calls) < 20


# --------------------------------------------------------------- progress
def test_progress_false_prints_nothing(capsys):
    sweep(_square, range(5), executor="serial", progress=False)
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""


def test_progress_bar_reaches_total(capsys):
    pytest.importorskip("tqdm")
    sweep(_square, range(7), executor="serial", progress=True, desc="squares")
    err = capsys.readouterr().err
    assert "squares" in err and "7/7" in err


# ---------------------------------------------------------- bad arguments
def test_lambda_refused_for_processes():
    with pytest.raises(SweepError, match=r"`fn` cannot be pickled .* define it at module level .*functools.partial"):
        sweep(lambda p: p, [1, 2], progress=False)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"fn": 3}, r"`fn` must be callable"),
        ({"points": {"a": [1]}}, r"`points` is a mapping; pass a list of points, e.g. grid"),
        ({"executor": "cluster"}, r"`executor` as a string must be 'serial'"),
        ({"executor": object()}, r"`executor` must be None \(local processes\), 'serial'"),
        ({"chunksize": 0}, r"`chunksize` must be a positive integer"),
        ({"max_workers": -2}, r"`max_workers` must be a positive integer"),
        ({"on_interrupt": "ignore"}, r"`on_interrupt` must be 'return' or 'raise'"),
    ],
)
def test_bad_arguments(kwargs, match):
    args = {"fn": _square, "points": [1, 2], "executor": "serial", "progress": False, **kwargs}
    with pytest.raises(SweepError, match=match):
        sweep(args.pop("fn"), args.pop("points"), **args)


def test_grid_errors():
    with pytest.raises(SweepError, match=r"`grid` needs at least one named axis"):
        grid()
    with pytest.raises(SweepError, match=r"axis `F` of the grid is empty"):
        grid(F=[])


def test_empty_sweep():
    res = sweep(_square, [], progress=False)
    assert len(res) == 0 and not res.interrupted


def test_integer_arguments_are_uniform_and_points_must_be_iterable():
    res = sweep(abs, [-1, 2], executor="serial", progress=False, chunksize=np.int64(1))
    assert res.results == [1, 2]
    with pytest.raises(SweepError, match=r"`chunksize` must be a positive integer; got True"):
        sweep(abs, [-1, 2], executor="serial", progress=False, chunksize=True)
    with pytest.raises(SweepError, match=r"`max_workers` must be a positive integer >= 1; got 0"):
        sweep(abs, [-1, 2], progress=False, max_workers=0)
    with pytest.raises(SweepError, match=r"`points` must be an iterable of points"):
        sweep(abs, 5, executor="serial", progress=False)
    with pytest.raises(SweepError, match=r"`name` 'real' is not an attribute"):
        sweep(str, [1], executor="serial", progress=False).array("real")


def test_array_shape_must_hold_the_results():
    with pytest.raises(SweepError, match=r"`shape` \(3,\) does not hold the 2 results"):
        sweep(abs, [1, 2], executor="serial", progress=False).array(shape=(3,))
