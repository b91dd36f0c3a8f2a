"""Benchmark: the two-tone generated module at order 7 (issue 13, speed).

One run, with ratios against baselines measured in the same run:

* **evaluation** on ``--points`` (default 10**6) random ``(Omega1, Omega2)`` points (the
  parameters and amplitudes scalars), the cases interleaved, best of ``--repeat``:

  - ``bare 2 x H1`` -- the floor: ``H1(j Omega_k) = 1/(s**2 + zeta s + k)``, ``s = 1j Omega_k``,
    for both tones (two numpy passes);
  - ``harmonic m`` -- ``volterra_sym.generated.duffing_two_tone.harmonic(..., m=m, order=7)``
    for a fundamental, a second-order product, the static offset and third-order products;
  - ``intermod`` -- every generated line's amplitude (12 lines);
  - with ``--numba``: the numba module's ``harmonic(m=m)`` for the same lines, each after
    a warm-up call (compile times printed apart), on ``NUMBA_NUM_THREADS`` threads (default:
    every core; set it to compare per core).

  Target: each single line within 10x of the bare pass.
* **derivation + generation**: ``build_context`` (engine program, CSE, kernels) and the
  rendering of both back ends for ``derivations/duffing_two_tone.py``, wall and CPU
  time (the CPU time is the machine-independent part on a shared machine). Target < 30 s.

Run with ``PYTHONPATH=. .venv/bin/python -m bench.bench_two_tone``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from bench._common import interleaved, machine_line
from volterra_sym import set_progress
from volterra_sym.codegen import build_context
from volterra_sym.codegen._derive import load_derivation
from volterra_sym.codegen._emit import render_module
from volterra_sym.codegen._numba_backend import numba_available, render_numba_module
from volterra_sym.generated import duffing_two_tone as mod

ROOT = Path(__file__).resolve().parents[1]
PARAMS = {"k": 1.0, "zeta": 0.2, "a": 0.3, "b": 0.2}
Q = (0.1, 0.08)
LINES = ((1, 0), (1, -1), (0, 0), (2, -1), (3, 0))


def bare_h1(om1: np.ndarray, om2: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``H1(j Omega_1)`` and ``H1(j Omega_2)``: the least any evaluator of these inputs must do."""
    k, zeta = PARAMS["k"], PARAMS["zeta"]
    s1, s2 = 1j * om1, 1j * om2
    return 1 / (s1 * s1 + zeta * s1 + k), 1 / (s2 * s2 + zeta * s2 + k)


def evaluation(points: int, repeat: int, with_numba: bool) -> None:
    rng = np.random.default_rng(0)
    om1, om2 = rng.uniform(0.2, 3.0, points), rng.uniform(0.2, 3.0, points)
    args = (om1, om2, *PARAMS.values(), *Q)
    cases = {"bare 2 x H1": lambda: bare_h1(om1, om2)}
    for m in LINES:
        cases[f"harmonic m={m}"] = lambda m=m: mod.harmonic(*args, m=m)
    cases["intermod (12 lines)"] = lambda: mod.intermod(*args)
    if with_numba:
        import numba
        from volterra_sym.generated.numba import duffing_two_tone as nmod

        print(f"numba threads: {numba.get_num_threads()}")
        for m in LINES:
            t0 = time.perf_counter()
            nmod.harmonic(*(x[:10] if np.ndim(x) else x for x in args), m=m)
            print(f"numba compile of harmonic m={m}: {time.perf_counter() - t0:.1f} s (first call)")
            cases[f"numba harmonic m={m}"] = lambda m=m: nmod.harmonic(*args, m=m)
    times = interleaved(cases, repeat)
    base = times["bare 2 x H1"][0]
    print(f"\nevaluation on {points:.0e} (Omega1, Omega2) points, order 7, best of {repeat}:")
    print(f"{'case':28s} {'best (s)':>9s} {'median (s)':>11s} {'/ bare':>8s}")
    for name, (best, median) in times.items():
        print(f"{name:28s} {best:9.3f} {median:11.3f} {best / base:8.1f}")
    for prefix in ("", "numba ") if with_numba else ("",):
        worst = max(times[f"{prefix}harmonic m={m}"][0] for m in LINES) / base
        print(f"slowest single line ({prefix or 'numpy '}module): {worst:.1f}x the bare pass (target <= 10x): "
              f"{'met' if worst <= 10 else 'NOT met'}")


def generation() -> None:
    set_progress(False)
    der = load_derivation(ROOT / "derivations" / "duffing_two_tone.py")
    w0, c0 = time.perf_counter(), time.process_time()
    context = build_context(der, root=ROOT)
    w1, c1 = time.perf_counter(), time.process_time()
    render_module(der, root=ROOT, context=context)
    render_numba_module(der, root=ROOT, context=context)
    w2, c2 = time.perf_counter(), time.process_time()
    print("\nderivation + generation of derivations/duffing_two_tone.py (order 7, 13 lines, kernels H1..H7):")
    print(f"  context (program, CSE, kernels): wall {w1 - w0:6.1f} s, CPU {c1 - c0:6.1f} s")
    print(f"  render numpy + numba:            wall {w2 - w1:6.1f} s, CPU {c2 - c1:6.1f} s")
    print(f"  total:                           wall {w2 - w0:6.1f} s, CPU {c2 - c0:6.1f} s "
          f"(target < 30 s: {'met' if c2 - c0 < 30 else 'NOT met'} on CPU time, "
          f"{'met' if w2 - w0 < 30 else 'NOT met'} on wall time)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10**6)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--numba", action="store_true", help="also time the numba module (compiles one body first)")
    ap.add_argument("--skip-generation", action="store_true")
    opts = ap.parse_args()
    print(machine_line())
    evaluation(opts.points, opts.repeat, opts.numba and numba_available())
    if not opts.skip_generation:
        generation()


if __name__ == "__main__":
    main()
