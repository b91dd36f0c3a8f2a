"""Benchmark 3 (issue 6): harmonic balance on a grid, vectorised vs a per-point numpy.roots loop.

Run: ``PYTHONPATH=. .venv/bin/python -m bench.bench_balance [--points 1000000] [--loop-points 20000]``.

* Vectorised: :meth:`HarmonicBalance.roots` on the whole grid (coefficients, Blinn's
  closed-form cubic in ``A^2``, slow-flow stability, plus phases and eigenvalues).
* Loop: for each point, ``numpy.roots`` of the same (precomputed, not timed)
  coefficients, the real positive roots, and the stability test ``trace < 0 and
  det > 0`` from the same lambdified expressions on scalars. Timed on
  ``--loop-points`` points and extrapolated linearly to ``--points`` (said in the output).
* Also: the stacked-companion ``numpy.linalg.eigvals`` path on the same grid (what a
  higher-degree polynomial uses), and ``tracemalloc`` peaks of the vectorised call.
"""

from __future__ import annotations

import argparse
import os
import platform
import time
import tracemalloc

import numpy as np
import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym.balance import HarmonicBalance, polynomial_real_roots

TARGET = 100.0


def duffing() -> HarmonicBalance:
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    zeta, k, a = sp.symbols("zeta k a")
    return HarmonicBalance(PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u))


def grid(n: int) -> tuple[np.ndarray, np.ndarray]:
    """An (Omega, a) grid of about ``n`` points over a hardening Duffing with a bistable band."""
    side = int(round(np.sqrt(n)))
    Om, a = np.meshgrid(np.linspace(0.3, 3.0, side), np.linspace(-0.2, 1.5, n // side))
    return Om, a


def best_of(fn, repeat: int = 3) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def loop(hb: HarmonicBalance, Om: np.ndarray, a: np.ndarray, Q0: float) -> tuple[np.ndarray, np.ndarray]:
    cf = hb.coefficient_arrays(Om, Q0, zeta=0.1, k=1.0, a=a).reshape(-1, hb.degree + 1)
    stab = hb._funcs["stab"]
    Omf, af = Om.ravel(), a.ravel()
    A = np.full((cf.shape[0], hb.degree), np.nan)
    S = np.zeros(A.shape, bool)
    t0 = time.perf_counter()
    for i in range(cf.shape[0]):
        r = np.roots(cf[i, ::-1])
        r = np.sort(np.sqrt(r[(np.abs(r.imag) <= 1e-7 * np.abs(r)) & (r.real > 0)].real))
        A[i, : r.size] = r
        for j, Aj in enumerate(r):
            tr, det = stab(Aj, Omf[i], Q0, af[i], 1.0, 0.1)  # params sorted: a, k, zeta
            S[i, j] = tr < 0 and det > 0
    return A, S, time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=1_000_000)
    ap.add_argument("--loop-points", type=int, default=20_000)
    args = ap.parse_args()
    Q0 = 0.3
    print(f"# bench_balance  machine: {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cpus, numpy {np.__version__}, python {platform.python_version()}")
    t0 = time.perf_counter()
    hb = duffing()
    hb.roots(1.0, Q0, zeta=0.1, k=1.0, a=0.5)  # derive and lambdify once
    print(f"derivation + lambdify (Duffing): {time.perf_counter() - t0:.2f} s")

    Om, a = grid(args.points)
    n = Om.size
    t_vec = best_of(lambda: hb.roots(Om, Q0, zeta=0.1, k=1.0, a=a))
    A, S = hb.roots(Om, Q0, zeta=0.1, k=1.0, a=a)
    bist = (S.sum(-1) >= 2).mean()
    print(f"vectorised roots+stability, {n:.1e} points: {t_vec:.3f} s "
          f"({t_vec / n * 1e9:.0f} ns/point; bistable fraction {bist:.3f})")
    cf = hb.coefficient_arrays(Om, Q0, zeta=0.1, k=1.0, a=a)
    t_comp = best_of(lambda: polynomial_real_roots(cf), repeat=1)
    print(f"stacked companion eigvals (roots only), {n:.1e} points: {t_comp:.3f} s "
          f"(closed form is {t_comp / t_vec:.1f}x faster including stability)")

    # per-point loop on a sub-sample spread over the same grid, extrapolated
    idx = np.linspace(0, n - 1, min(args.loop_points, n)).astype(int)
    Oms, As = Om.ravel()[idx], a.ravel()[idx]
    Al, Sl, t_loop = loop(hb, Oms, As, Q0)
    t_loop_full = t_loop * n / idx.size
    agree = np.allclose(Al, A.reshape(-1, 3)[idx], rtol=1e-8, atol=0, equal_nan=True) and np.array_equal(
        Sl, S.reshape(-1, 3)[idx]
    )
    print(f"per-point numpy.roots loop: {t_loop:.2f} s on {idx.size:.1e} points "
          f"-> {t_loop_full:.1f} s extrapolated linearly to {n:.1e} points; results agree: {agree}")
    ratio = t_loop_full / t_vec
    print(f"RATIO loop/vectorised = {ratio:.0f}x  (target >= {TARGET:.0f}x: {'met' if ratio >= TARGET else 'NOT met'})")

    for m in (100_000, args.points):
        Omm, am = grid(m)
        tracemalloc.start()
        hb.roots(Omm, Q0, zeta=0.1, k=1.0, a=am)
        _, peak = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        print(f"peak memory (tracemalloc), vectorised, {Omm.size:.1e} points: {peak / 2**20:.1f} MiB "
              f"({peak / Omm.size:.0f} B/point)")


if __name__ == "__main__":
    main()
