"""Benchmark 1 (issue 6): derivation cost against order, and the brute-force tuple sum.

Run: ``PYTHONPATH=. .venv/bin/python -m bench.bench_derivation [--max-order 21] [--brute-cap 60]``.

For the Duffing oscillator ``y'' + zeta y' + k y + a y^3 = u`` and odd orders
``N = 3, 5, ..., --max-order``, each measured with sympy's cache cleared first:

* ``engine``   -- :func:`volterra_sym.harmonic_program` to order ``N`` (the polynomial-cost
  recursion); its size: the assignments and ``count_ops`` of the program pruned to
  ``c(1)`` (the closed form of the first harmonic as a straight-line program), and
  ``count_ops`` of the single flattened expression of ``c_N(1)`` (unexpanded; ``N <= 11``
  only, as that tree grows exponentially);
* ``generate`` -- :func:`volterra_sym.codegen._emit.render_module` of a derivation with
  ``orders=N, harmonics=(1,)`` (engine, kernels ``H1..HN``, CSE, printing, templates):
  seconds, module bytes and lines;
* ``brute``    -- :func:`volterra_sym.brute_force_contribution` (the symbolic sum of
  the block kernel over the ``2^N`` input frequency tuples) for ``c_N(1)``: seconds
  and ``count_ops`` of the expanded result. Each order runs in a subprocess with a
  time limit of ``--brute-cap`` seconds (60 by default, 30 in ``make bench``); the
  first order over the limit stops the column. ``brute_force_contribution`` itself
  refuses ``N > 10``: above that the same sum is done here by the same steps.

Growth per order is the ratio to the previous (``N - 2``) row; the log-log slope of
the last rows estimates the polynomial degree of the cost. Also timed: the
checked-in ``derivations/duffing.py`` (orders 15, harmonics 1, 3, 5), the target
being derivation + generation of order 15 under 10 s.
"""

from __future__ import annotations

import argparse
import dataclasses
import itertools
import math
import multiprocessing as mp
import time
from pathlib import Path

import sympy as sp

from bench._common import machine_line

from volterra_sym import OMEGA, PolynomialODE, brute_force_contribution, harmonic_program, kernel
from volterra_sym.codegen import load_derivation, render_module
from volterra_sym import Derivation

ROOT = Path(__file__).resolve().parents[1]
TARGET_SECONDS = 10.0
#: Highest order whose flattened single expression is counted (it grows exponentially).
FLAT_MAX = 11


def duffing_ode() -> PolynomialODE:
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    k, zeta, a = sp.symbols("k zeta a")
    return PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u, params=(k, zeta, a))


def _brute_any_order(ode: PolynomialODE, n: int, m: int) -> sp.Expr:
    """The steps of :func:`brute_force_contribution`, without its ``n <= 10`` guard."""
    if n <= 10:
        return brute_force_contribution(ode, n, m)
    from volterra_sym._harmonics import G, _input_coeff  # the oracle's steps, without its guard

    S = ode.s
    block = kernel(ode, n)
    svars = sp.symbols(f"s1:{n + 1}")
    lvals = {sp.expand(ode.L.subs(S, sp.I * k * OMEGA)): G(k) for k in range(-n, n + 1)}

    def repl(e):
        base = sp.expand(e.base)
        return lvals[base] ** (-e.exp) if base in lvals else e

    total = sp.Integer(0)
    for ks in itertools.product((1, -1), repeat=n):
        if sum(ks) != m:
            continue
        val = block.xreplace({s: sp.I * k * OMEGA for s, k in zip(svars, ks)})
        val = val.replace(lambda e: isinstance(e, sp.Pow) and e.exp.is_Integer and e.exp < 0, repl)
        total += val * sp.Mul(*(_input_coeff(k) for k in ks))
    return sp.expand(total)


def _brute_worker(n: int, queue) -> None:
    ode = duffing_ode()
    t0 = time.perf_counter()
    expr = _brute_any_order(ode, n, 1)
    queue.put((time.perf_counter() - t0, sp.count_ops(expr)))


def brute(n: int, cap: float) -> tuple[float, int] | None:
    """(seconds, count_ops) of the brute-force ``c_n(1)``, or None past ``cap`` seconds."""
    ctx = mp.get_context("fork")
    q = ctx.Queue()
    p = ctx.Process(target=_brute_worker, args=(n, q))
    p.start()
    p.join(cap)
    if p.is_alive():
        p.terminate()
        p.join()
        return None
    return q.get() if not q.empty() else None


def print_growth(rows: list[dict]) -> None:
    """Growth per order step and the log-log slopes of the last rows."""
    print("\ngrowth per order step (N-2 -> N), ratio of consecutive rows:")
    for prev, row in zip(rows, rows[1:]):
        parts = [f"engine x{row['engine'] / prev['engine']:.2f}", f"ops c(1) x{row['ops'] / prev['ops']:.2f}",
                 f"generate x{row['generate'] / prev['generate']:.2f}", f"bytes x{row['bytes'] / prev['bytes']:.2f}"]
        if row.get("brute") and prev.get("brute"):
            parts.append(f"brute x{row['brute'] / prev['brute']:.1f}, brute ops x{row['brute_ops'] / prev['brute_ops']:.1f}")
        print(f"  {prev['N']:2d} -> {row['N']:2d}: " + ", ".join(parts))
    if len(rows) >= 3:
        a, b = rows[len(rows) // 2], rows[-1]
        for key in ("engine", "ops", "generate", "bytes"):
            slope = math.log(b[key] / a[key]) / math.log(b["N"] / a["N"])
            print(f"  log-log slope of {key} over N = {a['N']}..{b['N']}: {slope:.2f} (cost ~ N^{slope:.1f})")
        bs = [r for r in rows if r.get("brute")]
        if len(bs) >= 2:
            f = (bs[-1]["brute_ops"] / bs[-2]["brute_ops"]) ** 0.5
            print(f"  brute-force result size grows x{f:.2f} per order (exponential: the 2^N tuple sum; "
                  f"program ops at the same N: {next(r['ops'] for r in rows if r['N'] == bs[-1]['N'])} vs "
                  f"{bs[-1]['brute_ops']})")


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-order", type=int, default=21)
    ap.add_argument("--brute-cap", type=float, default=60.0, help="seconds per brute-force order before giving up")
    args = ap.parse_args(argv)
    print(machine_line())
    ode = duffing_ode()
    base = Derivation(name="duffing_bench", ode=ode, params=("k", "zeta", "a"), orders=3, harmonics=(1,))
    rows = []
    brute_on = True
    print(f"{'N':>3} {'engine s':>9} {'asg':>5} {'ops c(1)':>9} {'ops c_N flat':>12} {'generate s':>10} "
          f"{'module kB':>9} {'lines':>6} | {'brute s':>9} {'brute ops':>10}")
    for N in range(3, args.max_order + 1, 2):
        sp.core.cache.clear_cache()
        t0 = time.perf_counter()
        prog = harmonic_program(ode, N, conjugate=True)
        t_engine = time.perf_counter() - t0
        c1 = prog.pruned([(n, 1) for n in range(1, N + 1, 2)])
        # the flattened tree grows exponentially (each use of a shared name is a copy): small N only
        flat_ops = sp.count_ops(prog.pruned([(N, 1)]).expressions()[(N, 1)]) if N <= FLAT_MAX else -1
        sp.core.cache.clear_cache()
        t0 = time.perf_counter()
        text = render_module(dataclasses.replace(base, orders=N))
        t_gen = time.perf_counter() - t0
        row = {"N": N, "engine": t_engine, "assignments": len(c1.assignments), "ops": c1.count_ops(),
               "flat_ops": flat_ops, "generate": t_gen, "bytes": len(text.encode()), "lines": text.count("\n")}
        if brute_on:
            r = brute(N, args.brute_cap)
            if r is None:
                brute_on = False
                row["brute"] = None
            else:
                row["brute"], row["brute_ops"] = r
        rows.append(row)
        b = row.get("brute")
        bcol = (f"{b:9.2f} {row['brute_ops']:10d}" if b is not None else
                (f"{'> ' + format(args.brute_cap, 'g'):>9} {'stopped':>10}" if "brute" in row else f"{'':>9} {'':>10}"))
        print(f"{N:3d} {t_engine:9.3f} {row['assignments']:5d} {row['ops']:9d} {flat_ops if flat_ops >= 0 else '-':>12} {t_gen:10.2f} "
              f"{row['bytes'] / 1e3:9.1f} {row['lines']:6d} | {bcol}", flush=True)
    print_growth(rows)
    sp.core.cache.clear_cache()
    t0 = time.perf_counter()
    der = load_derivation(ROOT / "derivations" / "duffing.py")
    render_module(der, root=ROOT)
    t15 = time.perf_counter() - t0
    verdict = "met" if t15 < TARGET_SECONDS else "NOT met"
    print(f"\nderivations/duffing.py (orders {der.orders}, harmonics {der.harmonics}): derivation + generation "
          f"{t15:.2f} s (target < {TARGET_SECONDS:g} s: {verdict})")
    import resource

    print(f"process maxrss after all orders (derivation memory high-water mark): "
          f"{resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MiB")
    return {"rows": rows, "duffing15": t15}


if __name__ == "__main__":
    main()
