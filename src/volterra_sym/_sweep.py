"""Parallel sweeps of a function over parameter points, through a pluggable executor.

:func:`sweep` calls ``fn(point)`` for every point and returns a :class:`SweepResult`
in input order. The work runs on

* local processes by default (a ``concurrent.futures.ProcessPoolExecutor`` with one
  worker per core, created and shut down by the sweep);
* any executor you pass whose ``submit`` returns a ``concurrent.futures.Future``
  (``ThreadPoolExecutor``, your own ``ProcessPoolExecutor``, ``loky``,
  ``mpi4py.futures``...); the sweep does not shut it down;
* a ``dask.distributed.Client`` (``client.map`` + ``distributed.as_completed``), so a
  sweep outgrows one machine with no change to ``fn``;
* ``"serial"``: in this process, in order (debugging, profiling).

Points are sent in chunks (``chunksize`` points per task) to keep the scheduling
overhead small. An exception raised by ``fn`` at one point is recorded for that point
(:class:`PointError`, with its traceback) and the sweep goes on; nothing is raised
mid-sweep. A :class:`~volterra_sym._simulate.SimulationResult` with ``ok=False`` is an
ordinary value: its ``reason`` travels with it.

Pickling: with processes or dask, ``fn`` and the points travel to other
interpreters, so ``fn`` must be a module-level function (or a picklable callable
object); bind parameters with ``functools.partial(f, param=value)``. Lambdas and
local functions are refused up front for process pools (dask uses cloudpickle and
takes them).

Interrupting (Ctrl-C, ``KeyboardInterrupt``) cancels the work not yet started and
keeps every finished point: by default (``on_interrupt="return"``) the sweep returns
the partial :class:`SweepResult` with ``interrupted=True`` and its ``done`` mask, and
warns; with ``on_interrupt="raise"`` it raises :class:`SweepInterrupted` (a
``KeyboardInterrupt``) whose ``result`` attribute holds the same partial result.
Tasks already running in worker processes finish or die with them; points of a chunk
that was running are not kept, so use a small ``chunksize`` when interrupts matter.
"""

from __future__ import annotations

import concurrent.futures as cf
import itertools
import math
import os
import pickle
import sys
import time
import traceback
import warnings
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable, Mapping, Sequence

import numpy as np

from ._progress import progress_bar
from ._validation import check_positive_int
from .errors import SweepError

__all__ = [
    "sweep",
    "grid",
    "SweepResult",
    "PointError",
    "SweepInterrupted",
    "SweepInterruptedWarning",
]


class SweepInterruptedWarning(UserWarning):
    """A sweep was interrupted; the returned result is partial."""


@dataclass(frozen=True)
class PointError:
    """An exception raised by ``fn`` at one point (recorded, not raised)."""

    type: str
    message: str
    traceback: str = field(repr=False)

    def __str__(self) -> str:
        return f"{self.type}: {self.message}"

    @classmethod
    def from_exception(cls, exc: BaseException) -> "PointError":
        tb = "".join(traceback.format_exception(type(exc), exc, exc.__traceback__))
        return cls(type(exc).__name__, str(exc), tb)


@dataclass
class SweepResult:
    """Results of a sweep, in the order of the input points.

    Attributes
    ----------
    points : list
        The input points.
    results : list
        ``fn(point)`` where it returned, else None.
    errors : list of PointError or None
        The exception ``fn`` raised at each point, else None.
    done : numpy.ndarray of bool
        The point finished (with a value or an error). False only after an interrupt.
    interrupted : bool
        The sweep was interrupted before every point finished.
    elapsed : float
        Wall-clock seconds.
    """

    points: list
    results: list
    errors: list
    done: np.ndarray
    interrupted: bool = False
    elapsed: float = 0.0

    def __len__(self) -> int:
        return len(self.points)

    @property
    def ok(self) -> np.ndarray:
        """Mask of the points that returned a value."""
        return self.done & np.array([e is None for e in self.errors], dtype=bool)

    @property
    def failures(self) -> dict[int, PointError]:
        """``index -> PointError`` of the points where ``fn`` raised."""
        return {i: e for i, e in enumerate(self.errors) if e is not None}

    def array(self, name: str | None = None, *, fill: Any = math.nan, shape: Sequence[int] | None = None) -> np.ndarray:
        """The results (or their attribute ``name``) as an array, ``fill`` where missing.

        ``shape`` reshapes (C order, as :func:`grid` lays points out).
        """
        vals = []
        for r, okay in zip(self.results, self.ok):
            if not okay:
                vals.append(fill)
            elif name is not None and not hasattr(r, name):
                raise SweepError(f"`name` {name!r} is not an attribute of the results ({type(r).__name__})")
            else:
                vals.append(r if name is None else getattr(r, name))
        out = np.array(vals)
        if shape is not None and math.prod(shape) != out.size:
            raise SweepError(f"`shape` {tuple(shape)} does not hold the {out.size} results")
        return out.reshape(shape) if shape is not None else out

    def raise_failures(self) -> None:
        """Raise a :class:`SweepError` listing the failed points, if any."""
        fails = self.failures
        if fails:
            first = "; ".join(f"point {i} ({self.points[i]!r}): {e}" for i, e in list(fails.items())[:3])
            raise SweepError(f"{len(fails)} of {len(self)} sweep points raised: {first}")

    def __repr__(self) -> str:
        n_err = len(self.failures)
        state = "interrupted, " if self.interrupted else ""
        return (
            f"SweepResult({len(self)} points: {state}{int(self.done.sum())} done, "
            f"{n_err} raised; {self.elapsed:.3g} s)"
        )


class SweepInterrupted(KeyboardInterrupt):
    """Raised by ``sweep(..., on_interrupt="raise")``; ``result`` holds the finished points."""

    def __init__(self, result: SweepResult) -> None:
        super().__init__(f"sweep interrupted: {int(result.done.sum())} of {len(result)} points done")
        self.result = result


def grid(**axes: Iterable) -> list[dict[str, Any]]:
    """The Cartesian product of named axes as a list of dicts, in C order.

    ``grid(F=[0.5, 1.0], Omega=[1, 2, 3])`` gives 6 points, ``F`` varying slowest;
    reshape results with ``shape=(2, 3)``.
    """
    if not axes:
        raise SweepError("`grid` needs at least one named axis, e.g. grid(F=[0.5, 1.0])")
    names = list(axes)
    values = [list(np.atleast_1d(v)) if not isinstance(v, (list, tuple)) else list(v) for v in axes.values()]
    for n, v in zip(names, values):
        if not v:
            raise SweepError(f"axis `{n}` of the grid is empty")
    return [dict(zip(names, combo)) for combo in itertools.product(*values)]


# ------------------------------------------------------------------- worker
def _run_chunk(fn: Callable, chunk: Sequence[tuple[int, Any]], unpack: bool = False) -> list[tuple[int, bool, Any]]:
    """Run ``fn`` on each ``(index, point)``; exceptions become :class:`PointError` values."""
    out = []
    for i, p in chunk:
        try:
            if not unpack:
                val = fn(p)
            elif isinstance(p, Mapping):
                val = fn(**p)
            else:
                val = fn(*p)
            out.append((i, True, val))
        except Exception as exc:  # recorded per point; KeyboardInterrupt/SystemExit propagate
            out.append((i, False, PointError.from_exception(exc)))
    return out


def _is_dask_client(executor: object) -> bool:
    mod = sys.modules.get("distributed")
    return mod is not None and isinstance(executor, mod.Client)


def _progress_bar(total: int, progress: bool | None, desc: str | None):
    # one switch for the package: volterra_sym._progress (a no-op bar when off)
    return progress_bar(total=total, desc=desc or "sweep", unit="pt", progress=progress, smoothing=0.1)


def _check_picklable(fn: Callable, points: list) -> None:
    try:
        pickle.dumps(fn)
    except Exception as exc:
        raise SweepError(
            f"`fn` cannot be pickled for the worker processes ({type(exc).__name__}: {exc}); define "
            f"it at module level and bind parameters with functools.partial(f, name=value), or pass "
            f"a ThreadPoolExecutor or executor='serial'"
        ) from None
    try:
        pickle.dumps(points[0])
    except Exception as exc:
        raise SweepError(f"`points` cannot be pickled for the worker processes ({type(exc).__name__}: {exc})") from None


def sweep(
    fn: Callable[[Any], Any],
    points: Iterable[Any],
    *,
    executor: Any = None,
    progress: bool | None = None,
    chunksize: int | None = None,
    max_workers: int | None = None,
    on_interrupt: str = "return",
    desc: str | None = None,
    unpack: bool = False,
) -> SweepResult:
    """Run ``fn(point)`` over ``points`` in parallel; results in input order.

    Parameters
    ----------
    fn : callable
        One argument, the point. Module-level (picklable) for processes and dask.
    points : iterable
        The points (e.g. from :func:`grid`, or a list of tuples or numbers).
    executor : None, "serial", concurrent.futures executor or dask.distributed.Client
        Where to run (see the module docstring). None: a local process pool.
    progress : bool or None
        Show a ``tqdm.auto`` bar; False prints nothing; None follows the package
        default (:mod:`volterra_sym._progress`).
    chunksize : int, optional
        Points per task. Default: ``ceil(n / (8 * workers))``, at most 64.
    max_workers : int, optional
        Size of the default process pool (default: the number of cores).
    on_interrupt : {"return", "raise"}
        On ``KeyboardInterrupt``: return the partial result (and warn), or raise
        :class:`SweepInterrupted` carrying it.
    desc : str, optional
        Label of the progress bar.
    unpack : bool
        Call ``fn(**point)`` for mapping points (as :func:`grid` makes) and ``fn(*point)``
        for sequences, instead of ``fn(point)``.

    Returns
    -------
    SweepResult

    Examples
    --------
    >>> res = sweep(pow, grid(base=[2, 3], exp=[1, 2]), unpack=True, progress=False)
    >>> res.array(shape=(2, 2)).tolist()
    [[2, 4], [3, 9]]

    A simulation sweep over frequencies (``law`` a module-level function ``(y, ydot) -> float``):
    ``sweep(partial(simulate_second_order, law, Q0=0.1, decay_rate=0.1), [0.5, 1.0, 1.5])``.
    """
    pts = _check_sweep(fn, points, on_interrupt)
    n = len(pts)
    if max_workers is not None:
        max_workers = check_positive_int(max_workers, "max_workers", error=SweepError)
    if chunksize is not None:
        chunksize = check_positive_int(chunksize, "chunksize", error=SweepError)
    kind, own = _executor_kind(executor)
    workers = _workers(executor, kind, max_workers)
    if chunksize is None:
        chunksize = max(1, min(64, math.ceil(n / (8 * workers)))) if n else 1
    result = SweepResult(pts, [None] * n, [None] * n, np.zeros(n, dtype=bool))
    if n == 0:
        return result
    if kind == "processes":
        _check_picklable(fn, pts)
    indexed = list(enumerate(pts))
    chunks = [indexed[i : i + chunksize] for i in range(0, n, chunksize)]
    start = time.perf_counter()
    with _progress_bar(n, progress, desc) as bar:
        recorder = _Recorder(result, bar)
        pool = cf.ProcessPoolExecutor(max_workers=workers) if own and kind == "processes" else executor
        try:
            _run(kind, pool, fn, chunks, unpack, recorder)
        except KeyboardInterrupt:
            result.interrupted = True
        finally:
            if own and pool is not None:
                pool.shutdown(wait=not result.interrupted, cancel_futures=True)
            result.elapsed = time.perf_counter() - start
    if result.interrupted:
        if on_interrupt == "raise":
            raise SweepInterrupted(result)
        warnings.warn(
            f"sweep interrupted: {int(result.done.sum())} of {n} points done; the result is partial "
            f"(see .done)",
            SweepInterruptedWarning,
            stacklevel=2,
        )
    return result


def _check_sweep(fn: object, points: object, on_interrupt: object) -> list:
    """The points as a list, once ``fn``, ``points`` and ``on_interrupt`` are checked."""
    if not callable(fn):
        raise SweepError(f"`fn` must be callable with one argument, the point; got {fn!r}")
    if on_interrupt not in ("return", "raise"):
        raise SweepError(f"`on_interrupt` must be 'return' or 'raise'; got {on_interrupt!r}")
    if isinstance(points, Mapping):
        raise SweepError("`points` is a mapping; pass a list of points, e.g. grid(**axes) for a grid of named axes")
    if isinstance(points, (str, bytes)) or not isinstance(points, Iterable):
        raise SweepError(f"`points` must be an iterable of points, e.g. a list or grid(**axes); got {points!r}")
    return list(points)


class _Recorder:
    """Stores each chunk's results (or errors) in the :class:`SweepResult` and counts them."""

    def __init__(self, result: SweepResult, bar: Any) -> None:
        self.result, self.bar = result, bar

    def record(self, out: list[tuple[int, bool, Any]]) -> None:
        for i, okay, val in out:
            if okay:
                self.result.results[i] = val
            else:
                self.result.errors[i] = val
            self.result.done[i] = True
        self.bar.update(len(out))

    def task_failed(self, chunk: list, exc: BaseException) -> None:
        err = PointError.from_exception(exc)
        self.record([(i, False, err) for i, _ in chunk])


def _run(kind: str, pool: Any, fn: Callable, chunks: list, unpack: bool, recorder: _Recorder) -> None:
    if kind == "serial":
        for chunk in chunks:
            recorder.record(_run_chunk(fn, chunk, unpack))
    elif kind == "dask":
        _run_dask(pool, fn, chunks, unpack, recorder.record, recorder.task_failed)
    else:
        _run_futures(pool, fn, chunks, unpack, recorder.record, recorder.task_failed)


def _executor_kind(executor: Any) -> tuple[str, bool]:
    if executor is None:
        return "processes", True
    if isinstance(executor, str):
        if executor == "serial":
            return "serial", False
        raise SweepError(f"`executor` as a string must be 'serial'; got {executor!r}")
    if _is_dask_client(executor):
        return "dask", False
    if isinstance(executor, cf.ProcessPoolExecutor):
        return "processes", False
    if callable(getattr(executor, "submit", None)):
        return "futures", False
    raise SweepError(
        f"`executor` must be None (local processes), 'serial', a concurrent.futures executor "
        f"(with .submit) or a dask.distributed.Client; got {executor!r}"
    )


def _workers(executor: Any, kind: str, max_workers: int | None) -> int:
    if kind == "serial":
        return 1
    if executor is None:
        return max_workers or os.cpu_count() or 1
    if kind == "dask":
        try:
            return max(1, sum(executor.nthreads().values()))
        except Exception:  # scheduler not answering: a modest default
            return 1
    return int(getattr(executor, "_max_workers", None) or os.cpu_count() or 1)


def _run_futures(pool, fn, chunks, unpack, record, record_task_failure) -> None:
    futures = {pool.submit(_run_chunk, fn, chunk, unpack): chunk for chunk in chunks}
    seen: set = set()
    try:
        for fut in cf.as_completed(futures):
            seen.add(fut)
            try:
                out = fut.result()
            except KeyboardInterrupt:
                raise
            except BaseException as exc:  # the task itself failed (pickling, dead worker)
                record_task_failure(futures[fut], exc)
            else:
                record(out)
    except KeyboardInterrupt:
        for fut in futures:
            fut.cancel()
        _collect_finished(futures, seen, record)
        raise


def _collect_finished(futures, seen, record) -> None:
    """Keep the results of tasks that finished while we were being interrupted."""
    for fut, _chunk in futures.items():
        if fut in seen or fut.cancelled() or not fut.done():
            continue
        try:
            record(fut.result())
        except BaseException:  # a failed or interrupted task is simply not done
            pass


def _run_dask(client, fn, chunks, unpack, record, record_task_failure) -> None:
    from distributed import as_completed

    futures = client.map(_run_chunk, [fn] * len(chunks), chunks, [unpack] * len(chunks), pure=False)
    by_key = {f.key: chunk for f, chunk in zip(futures, chunks)}
    try:
        for fut in as_completed(futures):
            try:
                out = fut.result()
            except KeyboardInterrupt:
                raise
            except BaseException as exc:  # the task failed on the worker (pickling, dead worker)
                record_task_failure(by_key[fut.key], exc)
            else:
                record(out)
    except KeyboardInterrupt:
        client.cancel(futures)
        raise
