"""volterra_sym._chunked: memory-bounded evaluation equals the direct call, within its budget."""

from __future__ import annotations

import tracemalloc

import numpy as np
import pytest

from volterra_sym._chunked import MIN_POINTS, ChunkError, _slab_from, evaluate_chunked
from volterra_sym.generated import compliant_joint as cj
from volterra_sym.generated import duffing


def _grid(n0=300, n1=2000):
    Om = np.linspace(0.5, 2.0, n0)[:, None]
    a = np.linspace(-0.2, 0.2, n1)[None, :]
    return Om, a


def test_amplitude_map_equals_direct_and_peak_memory_is_bounded():
    Om, a = _grid()
    ref = duffing.amplitude(Om, 1.0, 0.2, a, 0.1, order=7)
    out = np.empty(ref.shape)  # the answer is not part of the budget
    budget = 2**21  # above the generated evaluators' own working block (_CHUNK points)
    tracemalloc.start()
    try:
        got = evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, order=7, budget=budget, out=out, progress=False)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert got is out
    np.testing.assert_allclose(got, ref, rtol=0, atol=0)
    # the direct call needs > 4x the output in temporaries (broadcast copies of the
    # inputs, the complex result); the chunked one stays near the budget
    assert peak < 2 * budget, peak
    tracemalloc.start()
    try:
        duffing.amplitude(Om, 1.0, 0.2, a, 0.1, order=7)
        _, direct = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert direct > 4 * peak


def test_peak_memory_does_not_grow_with_the_grid():
    peaks = []
    for n1 in (1000, 4000):
        Om, a = _grid(200, n1)
        out = np.empty((200, n1))
        tracemalloc.start()
        try:
            evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, order=5, budget=2**19, out=out, progress=False)
            _, peak = tracemalloc.get_traced_memory()
        finally:
            tracemalloc.stop()
        peaks.append(peak)
    assert peaks[1] < 1.5 * peaks[0], peaks


def test_leading_axis_results_keywords_and_1d_grids():
    Om, a = _grid(50, 400)
    got = evaluate_chunked(duffing.harmonic_orders, Om, 1.0, 0.2, a, 0.1, order=5, budget=2**16, progress=False)
    np.testing.assert_array_equal(got, duffing.harmonic_orders(Om, 1.0, 0.2, a, 0.1, order=5))
    x = np.linspace(0.5, 2.0, 30_000)
    k = np.linspace(1.0, 2.0, 30_000)
    got = evaluate_chunked(duffing.harmonic, x, k=k, zeta=0.2, a=0.1, Q0=0.1, m=3, budget=2**18, progress=False)
    np.testing.assert_array_equal(got, duffing.harmonic(x, k=k, zeta=0.2, a=0.1, Q0=0.1, m=3))


def test_tuple_results_with_trailing_axes_and_memmap_output(tmp_path):
    F = np.linspace(0.01, 0.3, 120)[:, None]
    W = np.linspace(0.5, 18.0, 90)[None, :]
    A_ref, s_ref = cj.amplitude_hb_roots(F, W)
    outs = (
        np.lib.format.open_memmap(tmp_path / "A.npy", mode="w+", dtype=A_ref.dtype, shape=A_ref.shape),
        np.lib.format.open_memmap(tmp_path / "s.npy", mode="w+", dtype=s_ref.dtype, shape=s_ref.shape),
    )
    A, s = evaluate_chunked(cj.amplitude_hb_roots, F, W, budget=2**18, out=outs, progress=False)
    np.testing.assert_array_equal(A, A_ref)
    np.testing.assert_array_equal(s, s_ref)
    np.testing.assert_array_equal(np.load(tmp_path / "A.npy"), A_ref)


def test_three_axis_grid_slabs_cover_every_point_once():
    shape = (7, 5, 300)
    seen = np.zeros(shape, dtype=int)
    start, size = 0, 7 * 5 * 300
    while start < size:
        box = _slab_from(shape, 700, start)
        n = seen[box].size
        assert 0 < n <= 700
        assert np.ravel_multi_index(tuple(s.start for s in box), shape) == start  # consecutive in C order
        seen[box] += 1
        start += n
    assert (seen == 1).all()
    F = np.linspace(0.05, 0.3, 7)[:, None, None]
    zeta = np.linspace(0.1, 0.3, 5)[None, :, None]
    Om = np.linspace(0.5, 2.0, 300)
    got = evaluate_chunked(duffing.amplitude, Om, F, zeta, 0.1, 0.1, order=7, budget=MIN_POINTS * 100, progress=False)
    np.testing.assert_array_equal(got, duffing.amplitude(Om, F, zeta, 0.1, 0.1, order=7))


def test_small_grids_and_scalars_go_straight_through():
    assert evaluate_chunked(duffing.amplitude, 1.0, 1.0, 0.2, 0.1, 0.1, progress=False) == duffing.amplitude(1.0, 1.0, 0.2, 0.1, 0.1)
    x = np.linspace(0.5, 2.0, 10)
    np.testing.assert_array_equal(evaluate_chunked(duffing.amplitude, x, 1.0, 0.2, 0.1, 0.1), duffing.amplitude(x, 1.0, 0.2, 0.1, 0.1))


def test_errors_name_the_argument():
    Om, a = _grid(100, 100)
    with pytest.raises(ChunkError, match=r"`budget` must be a positive number of bytes"):
        evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, budget=0)
    with pytest.raises(ChunkError, match=r"`fn` must be callable"):
        evaluate_chunked("amplitude", Om)
    with pytest.raises(ChunkError, match=r"`bytes_per_point` must be a positive number"):
        evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, bytes_per_point=-1.0)
    with pytest.raises(ChunkError, match=r"the array arguments do not broadcast"):
        evaluate_chunked(duffing.amplitude, np.ones(10_000), 1.0, 0.2, np.ones(3), 0.1)
    with pytest.raises(ChunkError, match=r"`out` must be a numpy array of shape \(100, 100\) and dtype float64"):
        evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, out=np.empty((100, 100), dtype=np.float32))
    with pytest.raises(ChunkError, match=r"`out` must be 1 array\(s\)"):
        evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, out=[np.empty((100, 100))] * 2)
    with pytest.raises(ChunkError, match=r"`out` must be C-contiguous"):
        evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, out=np.empty((100, 100)).T)
    with pytest.raises(ChunkError, match=r"`fn` returned shape \(3,\)"):
        evaluate_chunked(lambda x: np.zeros(3), np.ones((100, 100)))
