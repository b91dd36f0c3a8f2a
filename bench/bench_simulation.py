"""Benchmark 4 (issue 6): the paper's simulation method against the generated evaluators.

Run: ``PYTHONPATH=. .venv/bin/python -m bench.bench_simulation [--sample 12] [--map 200]``.

The alternative users have today is the paper's method: integrate the compliant
joint (RK45, ``rtol = atol = 1e-6``, the transient discarded) and take the mean
Hilbert envelope of the steady response, one ``(F, Omega)`` point at a time
(:func:`volterra_sym.joint.simulate_point` with ``method="paper"``, the Duffing
model of Eq. DuffingO: the model the evaluators implement). That is timed on a
random ``--sample`` of the points of the paper's ``--map`` x ``--map`` amplitude
map (``F`` in [2e-3, 0.3] N, ``Omega/2pi`` in [0.02, 3] Hz, ``paper/reproduce.py``'s
grid) and extrapolated to the full map, for one core and for every core of the
machine (ideal parallel speed-up, as ``volterra_sym._sweep`` would give at best).

Against it, on the full map: ``generated/compliant_joint.py``'s ``amplitude``
(Volterra series, order 7), ``convergence`` (orders 11 and 21), ``amplitude_hb``
(harmonic balance, stable branch), and the numba backend's ``amplitude`` if numba
is installed. The sampled simulations are also compared with ``amplitude`` (median
relative difference), so the speed is that of the same answer.
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np

from bench._common import machine_line, mib, peak_memory, timed

from paper import joint
from volterra_sym.generated import compliant_joint as cj

try:
    from volterra_sym.generated.numba import compliant_joint as cj_nb
except ImportError:
    cj_nb = None

F_RANGE = (2e-3, 0.3)
FREQ_RANGE = (0.02, 3.0)


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sample", type=int, default=12, help="simulated points (random, seeded)")
    ap.add_argument("--map", type=int, default=200, help="map side (the paper's 200 x 200)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    print(machine_line())
    n = args.map
    F = np.linspace(*F_RANGE, n)
    W = 2 * np.pi * np.linspace(*FREQ_RANGE, n)
    rng = np.random.default_rng(args.seed)
    picks = rng.choice(n * n, size=args.sample, replace=False)
    times, sims, ser, hb = [], [], [], []
    for p in picks:
        i, j = divmod(int(p), n)
        t0 = time.perf_counter()
        res = joint.simulate_point(("duffing", float(F[i]), float(W[j]), "paper"))
        times.append(time.perf_counter() - t0)
        sims.append(res.amplitude if res.ok else np.nan)
        ser.append(float(cj.amplitude(F[i], W[j])))
        hb.append(float(cj.amplitude_hb(F[i], W[j])))
    times = np.array(times)
    sims, ser, hb = np.array(sims), np.array(ser), np.array(hb)
    per_point = float(times.mean())
    cores = os.cpu_count() or 1
    full_1 = per_point * n * n
    full_p = full_1 / cores
    ok = np.isfinite(sims)
    rel = np.abs(sims[ok] - ser[ok]) / sims[ok]
    rel_hb = np.abs(sims[ok] - hb[ok]) / sims[ok]
    print(f"paper method (RK45 1e-6 + Hilbert, Duffing model) on {args.sample} random points of the {n} x {n} map:")
    print(f"  per point: mean {per_point:.3f} s, min {times.min():.3f} s, max {times.max():.3f} s "
          f"({int(ok.sum())}/{len(ok)} ok)")
    print(f"  vs amplitude (order 7) at the same points: median relative difference {np.median(rel):.1e}, "
          f"max {rel.max():.1e} (where the order-7 series has not converged); vs amplitude_hb: median "
          f"{np.median(rel_hb):.1e}, max {rel_hb.max():.1e}")
    print(f"  extrapolated to {n * n} points: {full_1:.0f} s on 1 core, {full_p:.0f} s on {cores} cores (ideal)")
    Fg, Wg = F[:, None], W[None, :]
    cases = {
        "amplitude (order 7)": lambda: cj.amplitude(Fg, Wg),
        "convergence (11, 21)": lambda: cj.convergence(Fg, Wg),
        "amplitude_hb": lambda: cj.amplitude_hb(Fg, Wg),
    }
    if cj_nb is not None:
        cj_nb.amplitude(Fg[:2], Wg)  # compile
        np.testing.assert_allclose(cj_nb.amplitude(Fg, Wg), cj.amplitude(Fg, Wg), rtol=1e-12)
        cases["numba amplitude (order 7)"] = lambda: cj_nb.amplitude(Fg, Wg)
    print(f"generated evaluators on the full {n} x {n} map (min of {args.repeat}):")
    out = {"per_point": per_point, "full_1core": full_1}
    for name, fn in cases.items():
        tmin, tmed = timed(fn, args.repeat)
        peak, _ = peak_memory(fn)
        out[name] = tmin
        print(f"  {name:26s} {tmin * 1e3:8.2f} ms ({tmed * 1e3:.2f})  peak {mib(peak)}   "
              f"simulation / this = {full_1 / tmin:9.3g} (1 core), {full_p / tmin:9.3g} ({cores} cores)")
    return out


if __name__ == "__main__":
    main()
