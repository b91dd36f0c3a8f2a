"""Benchmark 2 (issue 6): evaluator throughput at 10^6 and 10^7 points, orders 7 and 15.

Run: ``PYTHONPATH=. .venv/bin/python -m bench.bench_throughput [--points 1000000 10000000] [--orders 7 15]``.

The Duffing first harmonic ``c(1)`` truncated at ``order`` on random points
``(Omega, k, zeta, a, Q0)`` (the ranges of ``bench/bench_evaluator.py``), timed as the
minimum (and median) of ``--repeat`` interleaved runs, one process, one run:

* ``numpy``      -- ``volterra_sym.generated.duffing.harmonic(..., m=1, order=N)``;
* ``bare H1``    -- one ``H1(j Omega) = 1/(s**2 + zeta*s + k)`` pass, ``s = 1j*Omega``: the
  floor for any numpy evaluator (issue 6 target: numpy within 3x of it);
* ``hand-fused`` -- a hand-written numba kernel (``parallel=True``) of the same
  recursion, ``c_n(m) = -a G_m sum c_n1(m1) c_n2(m2) c_n3(m3)``, with small per-thread
  work arrays: the practical limit of a compiled evaluator written by a person;
* ``plain loop`` -- the generated scalar body (``generated/numba/duffing.py``'s
  ``_s_c1``) in a bare ``prange`` loop over contiguous arrays: the backend without
  its broadcasting;
* ``numba``      -- ``volterra_sym.generated.numba.duffing.harmonic``, the compiled
  backend (target: within 1.5x of the hand-fused kernel; the plain loop is shown too).

All compiled kernels are compiled (and checked against numpy, rtol 1e-12) before timing.
Peak memory (tracemalloc) of each case is printed for every grid size.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from bench._common import interleaved, machine_line, mib, peak_memory

from volterra_sym.generated import duffing

try:
    import numba as nb

    from volterra_sym.generated.numba import duffing as duffing_nb
except ImportError:  # the optional extra
    nb = None
    duffing_nb = None

TARGET_NUMPY = 3.0
TARGET_COMPILED = 1.5


def points(n: int, seed: int = 0) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    return (rng.uniform(0.2, 3.0, n), rng.uniform(0.5, 2.0, n), rng.uniform(0.05, 0.5, n),
            rng.uniform(-0.3, 0.3, n), rng.uniform(0.01, 0.3, n))


def bare_h1(Omega, k, zeta):
    """One pass of ``H1(j Omega)`` (as in bench/bench_evaluator.py)."""
    s = 1j * Omega
    return 1 / (s**2 + zeta * s + k)


def make_hand_fused():
    """The hand-written numba kernel: the Duffing harmonic recursion for ``c(1)`` at any odd order."""

    @nb.njit(parallel=True, error_model="numpy", cache=False)
    def kernel(order, Om, k, zeta, a, Q0, out):
        n_pts = Om.shape[0]
        N = order
        W = 2 * N + 1  # harmonic index m is stored at m + N
        block = 1024
        nblocks = (n_pts + block - 1) // block
        for b in nb.prange(nblocks):
            Y = np.empty((N + 1, W), np.complex128)
            P2 = np.empty((N + 1, W), np.complex128)
            G = np.empty(N + 1, np.complex128)
            for i in range(b * block, min((b + 1) * block, n_pts)):
                w, kk, z, aa = Om[i], k[i], zeta[i], a[i]
                for m in range(1, N + 1, 2):
                    re = kk - (m * w) * (m * w)
                    im = m * w * z
                    r = 1.0 / (re * re + im * im)
                    G[m] = complex(re * r, -im * r)
                y11 = -0.5j * Q0[i] * G[1]
                Y[1, N + 1] = y11
                Y[1, N - 1] = y11.conjugate()
                c = y11
                for n in range(3, N + 1, 2):
                    q = n - 1  # new quadratic products P2_q(mu) = sum Y_n1(m1) Y_n2(mu - m1)
                    for mu in range(-q, q + 1, 2):
                        s = 0j
                        for n1 in range(1, q, 2):
                            n2 = q - n1
                            lo = max(-n1, mu - n2)
                            hi = min(n1, mu + n2)
                            for m1 in range(lo, hi + 1, 2):
                                s += Y[n1, m1 + N] * Y[n2, mu - m1 + N]
                        P2[q, mu + N] = s
                    for m in range(1, n + 1, 2):
                        s = 0j
                        for q2 in range(2, n, 2):
                            n3 = n - q2
                            lo = max(-q2, m - n3)
                            hi = min(q2, m + n3)
                            for mu in range(lo, hi + 1, 2):
                                s += P2[q2, mu + N] * Y[n3, m - mu + N]
                        v = -aa * G[m] * s
                        Y[n, m + N] = v
                        Y[n, N - m] = v.conjugate()
                    c += Y[n, N + 1]
                out[i] = c

    return kernel


def make_plain_loop(body):
    @nb.njit(parallel=True, error_model="numpy", cache=False)
    def plain(order, Om, k, zeta, a, Q0, out):
        for i in nb.prange(Om.shape[0]):
            out[i] = body(order, Om[i], k[i], zeta[i], a[i], Q0[i])

    return plain


def _compile_and_check(args) -> dict:
    """Compile the numba kernels and check them against the numpy module (2000 points)."""
    t0 = time.perf_counter()
    hand = make_hand_fused()
    plain = make_plain_loop(duffing_nb._s_c1)
    p = points(2000, seed=1)
    for order in args.orders:
        ref = duffing.harmonic(*p, m=1, order=order)
        out = np.empty(2000, np.complex128)
        hand(order, *p, out)
        err_hand = float(np.max(np.abs(out - ref) / np.abs(ref)))
        plain(order, *p, out)
        err_plain = float(np.max(np.abs(out - ref) / np.abs(ref)))
        got = duffing_nb.harmonic(*p, m=1, order=order)
        err_nb = float(np.max(np.abs(got - ref) / np.abs(ref)))
        assert max(err_nb, err_plain) < 1e-12 and err_hand < 1e-10, (err_nb, err_plain, err_hand)
        print(f"order {order}: max relative difference to numpy: numba backend {err_nb:.1e}, plain loop "
              f"{err_plain:.1e}, hand-fused {err_hand:.1e} (a different summation order)")
    print(f"numba compilation (all kernels, both orders): {time.perf_counter() - t0:.1f} s")
    return {"hand": hand, "plain": plain}


def _memory(args, kernels: dict, have_nb: bool) -> None:
    """Peak memory per call of each evaluator (tracemalloc)."""
    print("\npeak memory per call (tracemalloc; maxrss is the process high-water mark)")
    order = min(args.orders)
    for n in args.memory_points:
        p = points(n)
        out = np.empty(n, np.complex128)
        row = {"numpy": lambda: duffing.harmonic(*p, m=1, order=order), "bare H1": lambda: bare_h1(p[0], p[1], p[2])}
        if have_nb:
            row["numba"] = lambda: duffing_nb.harmonic(*p, m=1, order=order)
            row["plain loop"] = lambda: kernels["plain"](order, *p, out)
        parts = []
        for name, fn in row.items():
            peak, rss = peak_memory(fn)
            parts.append(f"{name} {mib(peak)} ({peak / n:.0f} B/pt)")
        print(f"  {n:.0e} points, order {order}: " + "; ".join(parts) + f"; maxrss {mib(rss)}")
        p = out = None  # release before the next size
    print("  (inputs: 5 float64 arrays, 40 B/point, not counted; the complex128 result is 16 B/point)")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, nargs="+", default=[10**6, 10**7])
    ap.add_argument("--orders", type=int, nargs="+", default=[7, 15])
    ap.add_argument("--repeat", type=int, default=5, help="runs per case at 10^6 points (fewer above)")
    ap.add_argument("--memory-points", type=int, nargs="+", default=[10**5, 10**6, 10**7])
    ap.add_argument("--hand-max-points", type=int, default=10**6,
                    help="time the (slow) hand-fused kernel up to this size only (its cost per point is flat)")
    args = ap.parse_args(argv)
    print(machine_line())
    print("times: min (median) of interleaved runs; ratios from the minima")
    have_nb = nb is not None
    if not have_nb:
        print("numba not installed: compiled cases skipped (pip install 'volterra-sym[numba]')")
    kernels = _compile_and_check(args) if have_nb else {}
    results = {}
    for n in args.points:
        p = points(n)
        out = np.empty(n, np.complex128)
        repeat = args.repeat if n <= 10**6 else max(2, args.repeat // 2)
        for order in args.orders:
            cases = {
                "numpy": lambda: duffing.harmonic(*p, m=1, order=order),
                "bare H1": lambda: bare_h1(p[0], p[1], p[2]),
            }
            hand_here = have_nb and n <= args.hand_max_points
            if hand_here:
                cases["hand-fused"] = lambda: kernels["hand"](order, *p, out)
            if have_nb:
                cases["plain loop"] = lambda: kernels["plain"](order, *p, out)
                cases["numba"] = lambda: duffing_nb.harmonic(*p, m=1, order=order)
            t = interleaved(cases, repeat)
            results[(n, order)] = t
            print(f"\n{n:.0e} points, order {order}, {repeat} runs each:")
            for name, (tmin, tmed) in t.items():
                print(f"  {name:11s} {tmin * 1e3:9.1f} ms ({tmed * 1e3:.1f})   {tmin / n * 1e9:7.1f} ns/point")
            r = t["numpy"][0] / t["bare H1"][0]
            print(f"  numpy / bare H1       = {r:6.2f}   (target <= {TARGET_NUMPY}: {'met' if r <= TARGET_NUMPY else 'NOT met'})")
            if hand_here:
                r2 = t["numba"][0] / t["hand-fused"][0]
                print(f"  numba / hand-fused    = {r2:6.2f}   (target <= {TARGET_COMPILED}: {'met' if r2 <= TARGET_COMPILED else 'NOT met'})")
            elif have_nb:
                print(f"  (hand-fused not timed above {args.hand_max_points:.0e} points: see the 1e6 rows)")
            if have_nb:
                r3 = t["numba"][0] / t["plain loop"][0]
                print(f"  numba / plain loop    = {r3:6.2f}   (target <= {TARGET_COMPILED}: {'met' if r3 <= TARGET_COMPILED else 'NOT met'})")
                print(f"  numpy / numba         = {t['numpy'][0] / t['numba'][0]:6.2f}   "
                      f"(numba on {nb.get_num_threads()} threads)")
                print(f"  numba / bare H1       = {t['numba'][0] / t['bare H1'][0]:6.2f}")
        p = out = None  # release before the next size
    _memory(args, kernels, have_nb)
    return results


if __name__ == "__main__":
    main()
