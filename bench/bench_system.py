"""Benchmark: the two_dof system (issue 12) -- generation time and evaluator speed.

One run measures and prints, with the ratios against baselines timed in the same run:

* ``derive``  -- ``derivations/two_dof.py`` at order 9 derived and generated (context, numpy and
  numba texts), wall and CPU time (target: under 20 s);
* ``generated`` -- ``generated/two_dof.py``'s ``harmonic(..., m=1, order=7)`` (both outputs) on
  ``--points`` random points, against ``bare H1``: one numpy pass evaluating ``H_1(j Omega)`` of
  both outputs (the closed-form 2x2 solve, adjugate over determinant) alone (target: within 5x);
* ``numba`` -- ``generated/numba/two_dof.py``'s ``harmonic`` against a plain ``numba.njit(parallel=True)``
  loop calling the same compiled scalar body (``_jit(_c1)``) (target: within 1.5x).

Each ratio is printed for the best and for the median of the interleaved repeats (and, for
numpy, the median CPU time); a target is met when all of them are within it.

The numba body of c(1) compiles in about a minute the first time (not timed). Run with
``PYTHONPATH=. .venv/bin/python -m bench.bench_system`` (``--points``, ``--repeat``, ``--no-numba``).
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import time
from pathlib import Path

import numpy as np

from bench._common import interleaved, machine_line
from volterra_sym.codegen import build_context, load_derivation, render_module, render_numba_module
from volterra_sym.generated import two_dof


def numba_available() -> bool:
    """Whether numba can be imported (the optional ``numba`` extra)."""
    return importlib.util.find_spec("numba") is not None


ROOT = Path(__file__).resolve().parents[1]
TARGET_DERIVE, TARGET_BARE, TARGET_COMPILED = 20.0, 5.0, 1.5


def bare_h1(Omega, k1, k2, c1, c2):
    """``H_1(j Omega)`` of both outputs: ``L(s)^-1 B`` with ``B = (1, 0)^T`` as adjugate over determinant."""
    s = 1j * Omega
    l00 = s * s + (c1 + c2) * s + (k1 + k2)
    l01 = -(c2 * s + k2)
    l11 = s * s + c2 * s + k2
    r = 1.0 / (l00 * l11 - l01 * l01)
    return l11 * r, -l01 * r


def interleaved_cpu(cases: dict, repeat: int) -> dict[str, tuple[float, float, float]]:
    """(wall min, wall median, CPU median) of each case, run in turn: CPU time is what other
    processes on a shared machine disturb least (a loaded machine stretches wall time unevenly)."""
    wall: dict[str, list[float]] = {k: [] for k in cases}
    cpu: dict[str, list[float]] = {k: [] for k in cases}
    for _ in range(repeat):
        for name, fn in cases.items():
            w0, c0 = time.perf_counter(), time.process_time()
            fn()
            wall[name].append(time.perf_counter() - w0)
            cpu[name].append(time.process_time() - c0)
    return {k: (min(wall[k]), statistics.median(wall[k]), statistics.median(cpu[k])) for k in cases}


def derive_time() -> tuple[float, float]:
    """Wall and CPU seconds of deriving and rendering two_dof (numpy and numba texts) in this process."""
    w0, c0 = time.perf_counter(), time.process_time()
    der = load_derivation(ROOT / "derivations" / "two_dof.py")
    ctx = build_context(der, root=ROOT)
    render_module(der, root=ROOT, context=ctx)
    render_numba_module(der, root=ROOT, context=ctx)
    return time.perf_counter() - w0, time.process_time() - c0


def _points(n: int, seed: int) -> tuple:
    rng = np.random.default_rng(seed)
    return (rng.uniform(0.2, 3.0, n), rng.uniform(0.5, 2.0, n), rng.uniform(0.3, 1.5, n), rng.uniform(0.05, 0.4, n),
            rng.uniform(0.03, 0.3, n), rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n), rng.uniform(0.01, 0.2, n))


def numba_cases(p: tuple, repeat: int) -> dict:
    """The numba backend against a plain parallel loop over its own compiled scalar body."""
    import numba as nb

    spec = importlib.util.spec_from_file_location("two_dof_numba", ROOT / "generated" / "numba" / "two_dof.py")
    nbm = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(nbm)
    body = nbm._jit(nbm._c1)  # the scalar compiled body (the module itself runs its SIMD block kernel)

    @nb.njit(parallel=True, error_model="numpy", cache=False)
    def plain(order, Om, k1, k2, c1, c2, a, b, Q0, out):
        for i in nb.prange(Om.shape[0]):
            r = body(order, Om[i], k1[i], k2[i], c1[i], c2[i], a[i], b[i], Q0[i])
            out[0, i] = r[0]
            out[1, i] = r[1]

    out = np.empty((2, p[0].shape[0]), np.complex128)
    t0 = time.perf_counter()
    ref = nbm.harmonic(*p, m=1, order=7)
    plain(7, *p, out)
    print(f"  numba: compiled c(1) and the plain loop in {time.perf_counter() - t0:.0f} s")
    err = max(float(np.max(np.abs(out - ref) / np.abs(ref))),
              float(np.max(np.abs(ref - two_dof.harmonic(*p, m=1, order=7)) / np.abs(ref))))
    print(f"  numba backend vs plain loop vs numpy: max relative difference {err:.1e}")
    return interleaved({"numba": lambda: nbm.harmonic(*p, m=1, order=7), "plain loop": lambda: plain(7, *p, out)},
                       repeat)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10**6)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-numba", action="store_true")
    args = ap.parse_args(argv)
    print(machine_line())
    wall, cpu = derive_time()
    print(f"two_dof, order 9, derived and generated (numpy + numba texts): {wall:.1f} s wall, {cpu:.1f} s CPU "
          f"(target < {TARGET_DERIVE:.0f} s: {'met' if wall < TARGET_DERIVE else 'NOT met'})")
    p = _points(args.points, args.seed)
    t = interleaved_cpu({"generated": lambda: two_dof.harmonic(*p, m=1, order=7), "bare H1": lambda: bare_h1(*p[:5])},
                        args.repeat)
    print(f"{args.points} random points, c(1) of both outputs at order 7, best and median of {args.repeat} (interleaved)")
    for name, (best, median, cpu) in t.items():
        print(f"  {name:12s} {best * 1e3:8.1f} ms (median {median * 1e3:.1f} ms, CPU median {cpu * 1e3:.1f} ms)")
    ratio, median, cpu = (t["generated"][k] / t["bare H1"][k] for k in range(3))
    worst = max(ratio, median, cpu)
    print(f"  generated / bare H1   = {ratio:6.2f} best, {median:6.2f} median, {cpu:6.2f} CPU median   "
          f"(target <= {TARGET_BARE}: {'met' if worst <= TARGET_BARE else 'NOT met'})")
    out = {"derive": wall, "bare": ratio, "bare median": median, "bare cpu": cpu}
    if not args.no_numba and numba_available():
        tn = numba_cases(p, args.repeat)
        for name, (best, median) in tn.items():
            print(f"  {name:12s} {best * 1e3:8.1f} ms (median {median * 1e3:.1f} ms)")
        r3, m3 = tn["numba"][0] / tn["plain loop"][0], tn["numba"][1] / tn["plain loop"][1]
        print(f"  numba / plain loop    = {r3:6.2f} best, {m3:6.2f} median   "
              f"(target <= {TARGET_COMPILED}: {'met' if max(r3, m3) <= TARGET_COMPILED else 'NOT met'})")
        print(f"  numba / bare H1 (numpy) = {tn['numba'][0] / t['bare H1'][0]:6.2f}")
        out["compiled"], out["compiled median"] = r3, m3
    return out


if __name__ == "__main__":
    main()
