"""Benchmark (issue 14): multi-harmonic balance curves vs tracing them by simulation; cost vs H.

Run: ``PYTHONPATH=. .venv/bin/python -m bench.bench_mhb [--sim-points 6] [--repeat 5]``.

* MHB: :func:`volterra_sym.frequency_response` on the hardening Duffing ``k = 1, zeta = 0.1,
  a = 1, Q0 = 0.3``, ``Omega`` in ``[0.5, 3]``, ``H = 9``, ``max_step`` set so the curve has about
  400 points (every branch, both folds refined, Hill stability at every point), with each
  evaluator: the numba kernels (the default when numba is installed; compiled once and cached
  on disk, the compilation is not timed: it is done before the first timed run), the numpy
  kernels, and the generated module ``generated/numba/balance/duffing.py``. Wall time (min and
  median of ``--repeat`` runs) and the process CPU time of the fastest run.
* Baseline: the same curve traced by simulating to steady state at each frequency
  (``simulate(method="converged")``: DOP853 1e-10, run until periodic to 1e-10, Fourier
  projection), sweeping up and then down, each point started from the previous steady state
  (that is how a sweep finds both stable branches; it never finds the unstable one). Timed on
  ``--sim-points`` points spread over the range, swept up and down, and **extrapolated**
  linearly to 400 points per sweep (said in the output): the converged method waits a
  transient fixed by the decay rate, so a closer start barely shortens a point.
* Cost growth with H: the same curve (same steps) for H = 3, 5, 9, 15 (numba kernels), time
  per curve point, and the fitted exponent of time vs H.

Every ratio is between numbers measured in this run.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import sympy as sp

from bench._common import machine_line

from volterra_sym import PolynomialODE, frequency_response
from volterra_sym import simulate

VALUES = dict(zeta=0.1, k=1.0, a=1.0)
Q0, RANGE, H, MAX_STEP = 0.3, (0.5, 3.0), 9, 0.012


def duffing() -> PolynomialODE:
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    zeta, k, a = sp.symbols("zeta k a")
    return PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)


def time_curve(ode: PolynomialODE, h: int, repeat: int, evaluator: object = "auto") -> tuple[float, float, float, int]:
    """(min wall, median wall, CPU of the fastest, points) of one frequency-response curve."""
    frequency_response(ode, VALUES, RANGE, Q0, H=h, max_step=MAX_STEP, evaluator=evaluator)  # compile, build once
    runs = []
    for _ in range(repeat):
        t0, c0 = time.perf_counter(), time.process_time()
        fr = frequency_response(ode, VALUES, RANGE, Q0, H=h, max_step=MAX_STEP, evaluator=evaluator)
        runs.append((time.perf_counter() - t0, time.process_time() - c0))
    runs.sort()
    return runs[0][0], float(np.median([r[0] for r in runs])), runs[0][1], len(fr)


def time_sweep(ode: PolynomialODE, omegas: np.ndarray) -> tuple[float, float, list[float]]:
    """Wall and CPU time of a simulated sweep over ``omegas`` (each point from the previous steady state)."""
    x0, amps = None, []
    t0, c0 = time.perf_counter(), time.process_time()
    for om in omegas:
        res = simulate(ode, VALUES, float(om), Q0, method="converged", harmonics=3, x0=x0)
        m = np.arange(len(res.c))
        c = res.c
        # the steady state at t = 0 (a multiple of the period) from its Fourier coefficients
        x0 = [float(2 * np.sum(c[1:].real) + c[0].real), float(np.sum(-2 * m[1:] * om * c[1:].imag))]
        amps.append(res.amplitude)
    return time.perf_counter() - t0, time.process_time() - c0, amps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sim-points", type=int, default=6)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    ode = duffing()
    print(machine_line())
    from volterra_sym.generated.numba.balance import duffing as generated

    fr = frequency_response(ode, VALUES, RANGE, Q0, H=H, max_step=MAX_STEP)
    print(f"MHB curve, H = {H}: {len(fr)} points, {len(fr.folds)} folds "
          f"({', '.join(f'{f.value:.6f}' for f in fr.folds)}), {int(np.sum(~fr.stable))} unstable points")
    timings = {}
    for label, ev in (("numba kernels", "numba"), ("numpy kernels", "numpy"), ("generated numba module", generated)):
        wall, med, cpu, n = time_curve(ode, H, args.repeat, ev)
        timings[label] = (wall, cpu)
        print(f"  {label:23s}: wall {wall * 1e3:6.0f} ms (median {med * 1e3:6.0f} ms), CPU {cpu * 1e3:6.0f} ms, "
              f"{wall / n * 1e6:5.0f} us/point")
    wall, cpu = timings["numba kernels"]
    grid = np.linspace(*RANGE, 400)
    sample = grid[np.linspace(0, len(grid) - 1, args.sim_points).round().astype(int)]
    up, up_cpu, _ = time_sweep(ode, sample)
    down, down_cpu, _ = time_sweep(ode, sample[::-1])
    per_point, per_cpu = (up + down) / (2 * args.sim_points), (up_cpu + down_cpu) / (2 * args.sim_points)
    sim_total, sim_cpu = per_point * 800, per_cpu * 800
    print(f"simulated sweep: {per_point:.3f} s/point wall, {per_cpu:.3f} s/point CPU (measured on {args.sim_points} "
          f"points spread over the range, swept up then down); EXTRAPOLATED to 400 points "
          f"up + 400 down: {sim_total:.0f} s wall, {sim_cpu:.0f} s CPU")
    print(f"ratio simulated sweeps / MHB curve (numba kernels): {sim_total / wall:.3g}x wall/wall, "
          f"{sim_cpu / cpu:.3g}x CPU/CPU; numpy kernels: {sim_total / timings['numpy kernels'][0]:.3g}x wall/wall")
    print("cost vs H (same curve, same step bounds, numba kernels):")
    hs, ts = [], []
    for h in (3, 5, 9, 15):
        w, _, c, npts = time_curve(ode, h, max(2, args.repeat // 2))
        hs.append(h)
        ts.append(w / npts)
        print(f"  H = {h:2d}: {npts} points, wall {w * 1e3:6.0f} ms, CPU {c * 1e3:6.0f} ms, {w / npts * 1e6:6.0f} us/point")
    slope = np.polyfit(np.log(hs), np.log(ts), 1)[0]
    print(f"time per point grows like H^{slope:.2f} over H = 3..15 (H = 15 over H = 3: {ts[-1] / ts[0]:.1f}x)")


if __name__ == "__main__":
    main()
