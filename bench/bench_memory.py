"""Benchmark 5 (issue 6): peak memory against grid size, and a 10^8-point map in bounded memory.

Run: ``PYTHONPATH=. .venv/bin/python -m bench.bench_memory [--big 10000] [--budget 67108864]``.

2. Direct calls on ``n x n`` maps ``(Omega, a)`` (inputs ``n + n`` values, broadcast by
   the evaluator) of ``duffing.amplitude`` (order 7), ``harmonic_orders`` and the numba
   backend: ``tracemalloc`` peak (numpy's allocations) and bytes per point, for growing
   ``n``: the direct call grows linearly with the grid.
3. :func:`volterra_sym.evaluate_chunked` on the same maps with a fixed budget:
   the working memory stays flat.
1. (first, so that maxrss means something) The ``--big`` x ``--big`` map (10^8 points by default) of ``duffing.amplitude`` at
   order 7, through ``evaluate_chunked`` into a ``.npy`` memory map under
   ``build/bench/``, with the numpy and (if installed) the numba backend: time,
   ``tracemalloc`` peak and the process maxrss (``resource.getrusage``). The result
   (800 MB on disk) is spot-checked against direct evaluation of a few rows, then deleted.
"""

from __future__ import annotations

import argparse
import resource
import time
import tracemalloc
from pathlib import Path

import numpy as np

from bench._common import machine_line, mib, peak_memory

from volterra_sym import evaluate_chunked
from volterra_sym.generated import duffing

try:
    from volterra_sym.generated.numba import duffing as duffing_nb
except ImportError:
    duffing_nb = None

ROOT = Path(__file__).resolve().parents[1]


def axes(n: int):
    return np.linspace(0.3, 2.5, n)[:, None], np.linspace(-0.3, 0.3, n)[None, :]


def maxrss() -> int:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[300, 1000, 3000])
    ap.add_argument("--big", type=int, default=10_000, help="side of the big map (10^4: 10^8 points)")
    ap.add_argument("--budget", type=int, default=64 * 2**20, help="evaluate_chunked budget in bytes")
    args = ap.parse_args(argv)
    print(machine_line())
    if duffing_nb is not None:
        Om4, a4 = axes(4)
        duffing_nb.amplitude(Om4, 1.0, 0.2, a4, 0.1, order=7)  # compile
    n = args.big
    Om, a = axes(n)
    folder = ROOT / "build" / "bench"
    folder.mkdir(parents=True, exist_ok=True)
    runs = [("numpy", duffing.amplitude)] + ([("numba", duffing_nb.amplitude)] if duffing_nb is not None else [])
    print(f"{n} x {n} = {n * n:.1e} points, amplitude order 7, evaluate_chunked budget {mib(args.budget)}, "
          f"output: a .npy memory map ({mib(8 * n * n)} on disk)")
    res = {}
    for name, fn in runs:
        path = folder / f"big_map_{name}.npy"
        out = np.lib.format.open_memmap(path, mode="w+", dtype=np.float64, shape=(n, n))
        rss0 = maxrss()
        tracemalloc.start()
        t0 = time.perf_counter()
        evaluate_chunked(fn, Om, 1.0, 0.2, a, 0.1, order=7, budget=args.budget, out=out, progress=False)
        secs = time.perf_counter() - t0
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        rows = [0, n // 2, n - 1]
        ref = duffing.amplitude(Om[rows], 1.0, 0.2, a, 0.1, order=7)
        err = float(np.max(np.abs(out[rows] - ref) / ref))
        out.flush()
        del out
        path.unlink()
        res[name] = (secs, peak)
        print(f"  {name:6s}: {secs:7.1f} s ({secs / (n * n) * 1e9:.1f} ns/point); tracemalloc peak {mib(peak)}; "
              f"maxrss {mib(rss0)} before, {mib(maxrss())} after (the memory map's pages count once touched); "
              f"spot check vs direct: {err:.1e}")

    print(f"\npeak memory (tracemalloc) of one call on n x n maps, Duffing amplitude order 7; chunked budget {mib(args.budget)}")
    for n in args.sizes:
        Om, a = axes(n)
        pts = n * n
        cases = {
            "amplitude": lambda: duffing.amplitude(Om, 1.0, 0.2, a, 0.1, order=7),
            "harmonic_orders": lambda: duffing.harmonic_orders(Om, 1.0, 0.2, a, 0.1, order=7),
            "chunked amplitude": lambda: evaluate_chunked(duffing.amplitude, Om, 1.0, 0.2, a, 0.1, order=7,
                                                          budget=args.budget, out=out, progress=False),
        }
        out = np.empty((n, n))
        if duffing_nb is not None:
            cases["numba amplitude"] = lambda: duffing_nb.amplitude(Om, 1.0, 0.2, a, 0.1, order=7)
        parts = []
        for name, fn in cases.items():
            peak, _ = peak_memory(fn)
            parts.append(f"{name} {mib(peak)} ({peak / pts:.1f} B/pt)")
        print(f"  {pts:9.1e} points: " + "; ".join(parts))
    print("  (the float64 result is 8 B/point; chunked writes into a preallocated out, not counted)")

    return res


if __name__ == "__main__":
    main()
