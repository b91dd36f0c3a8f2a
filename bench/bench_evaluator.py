"""Benchmark: the generated Duffing evaluator against the alternatives (issue 3).

One run on ``--points`` (default 10**6) random points ``(Omega, k, zeta, a, Q0)``
times, with the best of ``--repeat`` runs each:

* ``generated``   -- ``volterra_sym.generated.duffing.harmonic(..., m=1, order=7)``;
* ``transcribed`` -- a straightforward numpy transcription of the paper's Eq. OutputFT
  (the ``H1`` values, then the printed polynomial as a person would type it);
* ``lambdify``    -- ``sympy.lambdify`` of the un-eliminated explicit expression
  ``HarmonicSeries.total(m=1, order=7, form="explicit")``;
* ``bare H1``     -- one ``H1(j Omega)`` pass, ``1/(s**2 + zeta*s + k)`` with ``s = 1j*Omega``:
  the floor for any numpy evaluator of these inputs.

It prints the times and the ratios (targets: generated >= 10x faster than the
transcription and within 5x of the bare ``H1`` pass) and checks that the generated
values agree with ``lambdify``. Run with ``make bench`` or
``PYTHONPATH=. .venv/bin/python -m bench.bench_evaluator``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import sympy as sp

from volterra_sym import PolynomialODE, harmonic_series
from volterra_sym.generated import duffing


def transcribed_output_ft(Omega, k, zeta, a, Q0):
    """Paper Eq. OutputFT typed in, returned as ``c(1) = -Y(Omega)/(2 pi)``.

    The paper's input spectrum ``X(+-1) = +-j Q0 pi`` is ``-2 pi`` times ours
    (``U(+-1) = -+j Q0/2``) and its ``Y_n`` carries ``(2 pi)^(1-n)``, so for odd ``n``
    ``Y_n = -2 pi c_n(1)``; the paper's amplitude ``2|Y/pi|`` is twice ``2|c(1)|``.
    """

    def H1(x):
        s = 1j * x
        return 1 / (s**2 + zeta * s + k)

    h1, h1m, h3, h3m = H1(Omega), H1(-Omega), H1(3 * Omega), H1(-3 * Omega)
    Y = (-1j * np.pi / 64) * (
        3 * a**3 * Q0**7 * (
            2 * h3 * h3m * h1m**3 * h1**5
            + 6 * h3 * h1m**4 * h1**5
            + 6 * h3**2 * h1m**3 * h1**5
            + 3 * h3m * h1m**4 * h1**5
            - 15 * h3 * h1m**3 * h1**6
            + 45 * h1m**3 * h1**7
            + 45 * h1m**4 * h1**6
            + 18 * h1m**5 * h1**5
        )
        - 12 * a**2 * Q0**5 * (h3 * h1m**2 * h1**4 + 6 * h1m**2 * h1**5 + 3 * h1m**3 * h1**4)
        + 48 * a * Q0**3 * h1m * h1**3
        - 64 * Q0 * h1
    )
    return -Y / (2 * np.pi)


def bare_h1(Omega, k, zeta):
    """One pass of ``H1(j Omega)``."""
    s = 1j * Omega
    return 1 / (s**2 + zeta * s + k)


def lambdified(order: int = 7):
    """``sympy.lambdify`` of the explicit (un-eliminated) ``c(1)`` truncated at ``order``."""
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    k, zeta, a = sp.symbols("k zeta a")
    ode = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u, params=(k, zeta, a))
    expr = harmonic_series(ode, order).total(m=1, order=order, form="explicit")
    Om, Q = sp.Symbol("Omega", real=True), sp.Symbol("Q0", real=True)
    return sp.lambdify((Om, k, zeta, a, Q), expr, modules="numpy"), sp.count_ops(expr)


def _once(fn, args) -> tuple[float, float]:
    """Wall-clock and CPU (process) time of one call."""
    w0, c0 = time.perf_counter(), time.process_time()
    fn(*args)
    return time.perf_counter() - w0, time.process_time() - c0


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=10**6)
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    n = args.points
    Omega = rng.uniform(0.2, 3.0, n)
    k = rng.uniform(0.5, 2.0, n)
    zeta = rng.uniform(0.05, 0.5, n)
    a = rng.uniform(-0.3, 0.3, n)
    Q0 = rng.uniform(0.01, 0.3, n)
    point = (Omega, k, zeta, a, Q0)
    fn_lambdify, ops = lambdified(7)

    cases = {
        "generated": (lambda *p: duffing.harmonic(*p, m=1, order=7), point),
        "transcribed": (transcribed_output_ft, point),
        "lambdify": (fn_lambdify, point),
        "bare H1": (bare_h1, (Omega, k, zeta)),
    }
    wall = {name: float("inf") for name in cases}
    cpu = {name: float("inf") for name in cases}
    for _ in range(args.repeat):  # interleaved, so that machine load hits every case alike
        for name, (fn, fargs) in cases.items():
            w, c = _once(fn, fargs)
            wall[name], cpu[name] = min(wall[name], w), min(cpu[name], c)

    gen = duffing.harmonic(*point, m=1, order=7)
    ref = fn_lambdify(*point)
    agree = float(np.max(np.abs(gen - ref) / np.abs(ref)))
    paper = transcribed_output_ft(*point)
    paper_diff = float(np.median(np.abs(paper - gen) / np.abs(gen)))
    linear = float(np.max(np.abs(transcribed_output_ft(Omega, k, zeta, 0 * a, Q0) - duffing.harmonic(Omega, k, zeta, 0 * a, Q0, order=7))
                          / np.abs(duffing.harmonic(Omega, k, zeta, 0 * a, Q0, order=7))))

    print(f"{n} random points, best of {args.repeat} (interleaved); numpy {np.__version__}")
    print(f"  {'':12s} {'wall':>9s} {'cpu':>9s}")
    for name in cases:
        print(f"  {name:12s} {wall[name] * 1e3:7.1f}ms {cpu[name] * 1e3:7.1f}ms")
    for label, t in (("wall", wall), ("cpu", cpu)):
        print(f"  [{label}] transcribed / generated = {t['transcribed'] / t['generated']:6.1f} (target >= 10); "
              f"generated / bare H1 = {t['generated'] / t['bare H1']:5.2f} (target <= 5)")
    times = wall
    print(f"  lambdify / generated    = {times['lambdify'] / times['generated']:6.1f}   (explicit expression: {ops} operations)")
    print(f"  generated vs lambdify: max relative difference {agree:.1e}")
    print(f"  paper Eq. OutputFT vs generated: median relative difference {paper_diff:.1e} "
          f"(at a = 0: {linear:.1e}); the verdict on the printed equation is in tests/test_paper_equations.py")
    return {"wall": wall, "cpu": cpu, "agree": agree}


if __name__ == "__main__":
    main()
