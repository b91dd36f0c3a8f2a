"""Memory-bounded evaluation of generated functions over huge grids.

A generated evaluator broadcasts its arguments, so a map over ``F x Omega`` is one
call with ``F[:, None]`` and ``Omega[None, :]``. Its result, and the temporaries of
the call (broadcast copies of the inputs, the per-order values), are as large as the
grid: at 10^8 points that is gigabytes. :func:`evaluate_chunked` evaluates the same
call in pieces whose working memory stays inside a budget in bytes:

* the broadcast shape is known from the argument shapes alone
  (:func:`numpy.broadcast_shapes`); nothing is broadcast up front;
* the grid is cut into *slabs*, runs of consecutive points in C order that are
  boxes of the grid (a range along one axis, whole extents along the later axes,
  single indices along the earlier ones); each argument is sliced to the slab
  (a view of the argument at its own, un-broadcast shape) and the function does
  the broadcasting on the slab only;
* the slab size comes from the budget: two probe slabs (4096 and 16384 points) are
  evaluated under ``tracemalloc``; the slope of their peaks is the call's memory per
  point, the intercept its fixed working memory, and every later slab has
  ``(budget - fixed) / (bytes per point)`` points (the generated numpy evaluators
  themselves work in cache-sized blocks of up to 8192 points, about 1.5 MiB of
  temporaries at order 7: budgets of a few MiB and more are meaningful);
* results go straight into a preallocated output (``out=``, e.g. a
  :func:`numpy.lib.format.open_memmap` file for maps larger than memory), with a
  progress bar from :mod:`volterra_sym._progress`.

The output itself is not part of the budget (it is the answer); pass ``out=`` a
memory map to keep it on disk.

Example
-------
>>> import numpy as np
>>> from volterra_sym._chunked import evaluate_chunked
>>> from volterra_sym.generated import duffing
>>> Om = np.linspace(0.5, 2.0, 300)[:, None]; a = np.linspace(-0.2, 0.2, 200)[None, :]
>>> A = evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, order=7, budget=2**20, progress=False)
>>> bool(np.allclose(A, duffing.amplitude(Om, 1.0, 0.2, a, 0.1, order=7), rtol=1e-14, atol=0))
True
"""

from __future__ import annotations

import math
import tracemalloc
from typing import Any, Callable, Sequence

import numpy as np

from ._progress import progress_bar
from ._validation import is_integer
from .errors import ChunkError

__all__ = ["evaluate_chunked", "DEFAULT_BUDGET", "PROBE_POINTS", "MIN_POINTS"]

#: Default working-memory budget of :func:`evaluate_chunked` (bytes): 256 MiB.
DEFAULT_BUDGET = 256 * 2**20
#: Points of the probe slab that measures the bytes per point.
PROBE_POINTS = 4096
#: The second probe slab has this many times :data:`PROBE_POINTS` points.
PROBE_FACTOR = 4
#: Fewest points per slab, whatever the budget (the call's fixed overhead dominates below).
MIN_POINTS = 256


def _is_array(x: Any) -> bool:
    return isinstance(x, np.ndarray) and x.ndim > 0


def _slab_of(x: np.ndarray, box: tuple[slice, ...], ndim: int) -> np.ndarray:
    """The part of ``x`` (broadcast right-aligned to ``ndim`` axes) that covers ``box``."""
    x = x.reshape((1,) * (ndim - x.ndim) + x.shape)
    return x[tuple(slice(None) if n == 1 else s for n, s in zip(x.shape, box))]


def _box_shape(shape: Sequence[int], box: tuple[slice, ...]) -> tuple[int, ...]:
    return tuple(len(range(*s.indices(n))) for n, s in zip(shape, box))


class _Grid:
    """The call ``fn(*args, **kwargs)`` and the broadcast grid of its array arguments."""

    def __init__(self, fn: Callable, args: tuple, kwargs: dict) -> None:
        self.fn, self.args, self.kwargs = fn, args, kwargs
        self.arr_pos = {i for i, v in enumerate(args) if _is_array(v)}
        self.arr_kw = {k for k, v in kwargs.items() if _is_array(v)}
        self.arrays = [args[i] for i in sorted(self.arr_pos)] + [kwargs[k] for k in sorted(self.arr_kw)]
        try:
            self.shape = np.broadcast_shapes(*(a.shape for a in self.arrays))
        except ValueError:
            raise ChunkError(
                f"the array arguments do not broadcast: shapes {[a.shape for a in self.arrays]}"
            ) from None

    def call(self, box: tuple[slice, ...]) -> Any:
        """``fn`` on the slab ``box`` (each array argument sliced at its own shape)."""
        ndim = len(self.shape)
        a = [(_slab_of(v, box, ndim) if i in self.arr_pos else v) for i, v in enumerate(self.args)]
        kw = {k: (_slab_of(v, box, ndim) if k in self.arr_kw else v) for k, v in self.kwargs.items()}
        return self.fn(*a, **kw)


class _Store:
    """The output array(s), written slab by slab."""

    def __init__(self, shape: tuple[int, ...], results: tuple[np.ndarray, ...], first_shape: tuple[int, ...],
                 out: Any, single: bool) -> None:
        self.shape, self.single = shape, single
        self.layouts = [_layout(r, first_shape) for r in results]
        self.outs = _outputs(out, results, self.layouts, shape, single)
        self.views = [o.reshape(lead + shape + trail) for o, (lead, trail) in zip(self.outs, self.layouts)]

    def put(self, box: tuple[slice, ...], result: Any, bar: Any) -> int:
        """Write ``fn``'s result on ``box``; return its number of points."""
        rs = (result,) if self.single else tuple(result)
        for v, r, (lead, trail) in zip(self.views, rs, self.layouts):
            v[tuple(slice(None) for _ in lead) + box + tuple(slice(None) for _ in trail)] = r
        n = math.prod(_box_shape(self.shape, box))
        bar.update(n)
        return n

    def result(self) -> np.ndarray | tuple[np.ndarray, ...]:
        return self.outs[0] if self.single else tuple(self.outs)


def _measure(thunk: Callable[[], Any]) -> tuple[Any, int]:
    """Run ``thunk`` and return its result with the peak traced memory (bytes) it needed."""
    if tracemalloc.is_tracing():
        before, _ = tracemalloc.get_traced_memory()
        tracemalloc.reset_peak()
        result = thunk()
        _, peak = tracemalloc.get_traced_memory()
        return result, max(0, peak - before)
    tracemalloc.start()
    try:
        result = thunk()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return result, peak


def _layout(r: np.ndarray, box_shape: tuple[int, ...]) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Leading and trailing extra axes of a result ``r`` computed on a box of ``box_shape``."""
    n = len(box_shape)
    if r.ndim >= n and tuple(r.shape[r.ndim - n :]) == box_shape:
        return tuple(r.shape[: r.ndim - n]), ()
    if r.ndim >= n and tuple(r.shape[:n]) == box_shape:
        return (), tuple(r.shape[n:])
    raise ChunkError(
        f"`fn` returned shape {r.shape} on a block of shape {box_shape}: the result must have the "
        f"broadcast shape of the arguments, with extra axes only before or after it"
    )


def evaluate_chunked(
    fn: Callable,
    *args: Any,
    budget: int = DEFAULT_BUDGET,
    out: np.ndarray | Sequence[np.ndarray] | None = None,
    progress: bool | None = None,
    bytes_per_point: float | None = None,
    **kwargs: Any,
) -> np.ndarray | tuple[np.ndarray, ...]:
    """``fn(*args, **kwargs)`` over the broadcast grid of the arguments, in memory-bounded slabs.

    Parameters
    ----------
    fn : callable
        A generated evaluator (``duffing.amplitude``, ``compliant_joint.amplitude_hb``,
        a numba-backend function, ...) or any function that broadcasts its array
        arguments and returns an array of their broadcast shape (possibly with extra
        axes before it, like ``harmonic_orders``, or after it, like
        ``amplitude_hb_roots``), or a tuple of such arrays.
    *args, **kwargs
        Passed to ``fn``. numpy arrays with at least one axis (positional or keyword)
        are the grid arguments and are sliced per slab; everything else (scalars,
        ``m=``, ``order=``) is passed unchanged.
    budget : int
        Working memory per slab in bytes (default 256 MiB); the output is not counted.
    out : numpy.ndarray or tuple of them, optional
        Preallocated output(s) of the full result shape and dtype (e.g. memory maps);
        default: allocated here.
    progress : bool, optional
        Progress bar over the points (:func:`volterra_sym._progress.progress_bar`);
        ``None`` uses the package default.
    bytes_per_point : float, optional
        Skip the probe and use this working-memory estimate.

    Returns
    -------
    numpy.ndarray or tuple of numpy.ndarray
        ``out`` (or the allocated result), equal to ``fn(*args, **kwargs)``.

    Raises
    ------
    ChunkError
        A bad ``budget``, ``out`` or ``bytes_per_point``, arguments that do not
        broadcast, or a result whose shape does not follow the arguments.

    Notes
    -----
    The probe slabs (:data:`PROBE_POINTS` and ``PROBE_FACTOR`` times as many points) run
    under ``tracemalloc`` (if tracing is already on, its peak is reset by the probes). Memory that numpy
    does not report to ``tracemalloc`` (compiled numba loops allocate nothing
    proportional to the slab) is not measured.
    """
    _check_arguments(fn, budget, bytes_per_point)
    grid = _Grid(fn, args, kwargs)
    size = math.prod(grid.shape)
    if not grid.arrays or size == 0 or (size <= PROBE_POINTS and out is None):
        return fn(*args, **kwargs)
    first = _slab_from(grid.shape, PROBE_POINTS, 0)
    result, peak = _measure(lambda: grid.call(first))
    single = not isinstance(result, tuple)
    results = tuple(np.asarray(r) for r in ((result,) if single else result))
    del result
    store = _Store(grid.shape, results, _box_shape(grid.shape, first), out, single)
    with progress_bar(total=size, desc=getattr(fn, "__name__", "points"), progress=progress) as bar:
        start = store.put(first, results[0] if single else results, bar)
        del results
        if bytes_per_point is not None:
            fixed, per_point = 0.0, float(bytes_per_point)
        else:
            fixed, per_point, start = _second_probe(grid, store, peak, start, bar)
        points = max(MIN_POINTS, int((budget - fixed) // per_point))
        while start < size:
            box = _slab_from(grid.shape, points, start)
            start += store.put(box, grid.call(box), bar)  # the slab's result is freed before the next
    return store.result()


def _check_arguments(fn: object, budget: object, bytes_per_point: object) -> None:
    if not callable(fn):
        raise ChunkError(f"`fn` must be callable; got {type(fn).__name__}")
    if not is_integer(budget) or budget <= 0:
        raise ChunkError(f"`budget` must be a positive number of bytes, e.g. 2**28; got {budget!r}")
    if bytes_per_point is not None and (
        isinstance(bytes_per_point, bool) or not isinstance(bytes_per_point, (int, float, np.integer, np.floating))
        or not bytes_per_point > 0
    ):
        raise ChunkError(f"`bytes_per_point` must be a positive number or None; got {bytes_per_point!r}")


def _second_probe(grid: _Grid, store: _Store, peak: int, start: int, bar: Any) -> tuple[float, float, int]:
    """``(fixed bytes, bytes per point, next start)`` from a second, larger probe slab.

    The slope of peak memory against points is the per-point cost, its intercept the
    call's fixed working memory (e.g. cache blocks).
    """
    n1 = start
    if start >= math.prod(grid.shape):
        return 0.0, max(peak, 1) / n1, start
    box = _slab_from(grid.shape, PROBE_FACTOR * PROBE_POINTS, start)
    r, peak2 = _measure(lambda: grid.call(box))
    n2 = store.put(box, r, bar)
    del r
    if n2 > n1 and peak2 > peak:
        per_point = (peak2 - peak) / (n2 - n1)
        return max(0.0, peak - per_point * n1), per_point, start + n2
    return 0.0, max(peak, peak2, 1) / max(n1, n2), start + n2


def _slab_from(shape: tuple[int, ...], points: int, start: int) -> tuple[slice, ...]:
    """The largest box starting at flat index ``start`` with at most ``points`` points."""
    idx = list(np.unravel_index(start, shape))
    # the box may span whole trailing axes only where start is aligned to them
    k = len(shape) - 1
    while k > 0 and idx[k] == 0 and math.prod(shape[k:]) <= points:
        k -= 1
    block = math.prod(shape[k + 1 :])
    step = max(1, min(points // block, shape[k] - idx[k]))
    box = tuple(slice(i, i + 1) for i in idx[:k]) + (slice(idx[k], idx[k] + step),)
    return box + tuple(slice(0, n) for n in shape[k + 1 :])


def _outputs(out, results, layouts, shape, single):
    wanted = [(lead + shape + trail, r.dtype) for r, (lead, trail) in zip(results, layouts)]
    if out is None:
        return [np.empty(s, dtype=d) for s, d in wanted]
    outs = list(out) if isinstance(out, (list, tuple)) else [out]
    if len(outs) != len(wanted):
        raise ChunkError(f"`out` must be {len(wanted)} array(s), one per result of `fn`; got {len(outs)}")
    for o, (s, d) in zip(outs, wanted):
        if not isinstance(o, np.ndarray) or o.shape != s or o.dtype != d:
            got = f"{o.shape} {o.dtype}" if isinstance(o, np.ndarray) else type(o).__name__
            raise ChunkError(f"`out` must be a numpy array of shape {s} and dtype {d} (a memmap works); got {got}")
        if not o.flags.c_contiguous:
            raise ChunkError("`out` must be C-contiguous (np.empty, np.lib.format.open_memmap)")
    return outs
