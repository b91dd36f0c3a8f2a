"""Benchmark: speed of the symbolic side (issue 10), against baselines measured in the same run.

Run: ``PYTHONPATH=. .venv/bin/python -m bench.bench_symbolic [--orders 7 11] [--total-order 11] [--baseline-order 9]``.

Measured, each with sympy's cache cleared first:

* ``compile_module(ode, orders=N, harmonics=(1,))`` for every single-equation
  oscillator of ``derivations/`` (duffing, helmholtz_duffing -- which is the quadratic +
  cubic ``y'' + zeta y' + k y + b y**2 + a y**3 = u`` --, nonlinear_damping and the
  compliant joint's ODE); targets: under 3 s at order 7 and 10 s at order 11;
* ``harmonic_series(ode, N).total(m=1)`` (the expanded closed form of ``c(1)``) for the
  quadratic + cubic; target under 10 s at order 11;
* baselines in the same run: the expansion as it was before issue 10 (the harmonic
  program interpreted in a :mod:`sympy.polys.rings` ring over ``QQ_I``, then
  ``as_expr``) at ``--baseline-order``, against the engine's expansion at the same order;
  and a fixed sympy workload (``expand((x + y + z + 1)**14)``) that every time is also
  printed as a multiple of, to compare runs on machines of different speed or load.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import sympy as sp
from sympy.polys.rings import ring

from bench._common import machine_line

from volterra_sym import OMEGA, Q0, harmonic_program, harmonic_series, set_progress
from volterra_sym._program import interpret
from volterra_sym._symbols import inverse_index
from volterra_sym._expansion import Poly
from volterra_sym.codegen import compile_module, load_derivation

ROOT = Path(__file__).resolve().parents[1]
OSCILLATORS = ("duffing", "helmholtz_duffing", "nonlinear_damping", "compliant_joint")
TARGETS = {7: 3.0, 11: 10.0}
TOTAL_TARGET = 10.0


def _seconds(fn) -> tuple[float, object]:
    sp.core.cache.clear_cache()
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def calibration() -> float:
    """Seconds of a fixed sympy workload (the unit of the ratios)."""
    x, y, z = sp.symbols("x y z")
    return min(_seconds(lambda: sp.expand((x + y + z + 1) ** 14))[0] for _ in range(3))


def old_total(ode, order: int, m: int = 1) -> sp.Expr:
    """``c(m)`` expanded as before issue 10: the program interpreted in a QQ_I ring, then ``as_expr``."""
    full = harmonic_program(ode, order)
    prog = full.pruned([key for key in full.outputs if key[1] == m])
    gsyms = [s for s, _ in prog.assignments if inverse_index(s) is not None]
    R, *gens = ring([*gsyms, OMEGA, Q0, *ode.params], sp.QQ_I)
    env = dict(zip([*gsyms, OMEGA, Q0, *ode.params], R.gens))
    const = lambda e: R.ground_new(R.domain.from_sympy(e))
    cache: dict = {}
    for sym, expr in prog.assignments:
        if sym not in env:
            env[sym] = interpret(expr, env, const, cache)
    total = sum((interpret(sp.sympify(e), env, const, cache) for e in prog.outputs.values() if e != 0), R.zero)
    return total.as_expr()


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--orders", type=int, nargs="+", default=[7, 11])
    ap.add_argument("--total-order", type=int, default=11)
    ap.add_argument("--baseline-order", type=int, default=9)
    args = ap.parse_args(argv)
    set_progress(False)
    print(machine_line())
    unit = calibration()
    print(f"unit: expand((x + y + z + 1)**14) = {unit:.3f} s (ratios below are multiples of it)\n")
    odes = {name: load_derivation(ROOT / "derivations" / f"{name}.py").ode for name in OSCILLATORS}
    rows = {}
    print(f"{'oscillator':<18} {'order':>5} {'compile s':>9} {'x unit':>7} {'target':>7}  verdict")
    for name, ode in odes.items():
        for N in args.orders:
            t, _ = _seconds(lambda: compile_module(ode, orders=N, harmonics=(1,)))
            target = TARGETS.get(N)
            verdict = "" if target is None else ("met" if t < target else "NOT met")
            rows[(name, N)] = t
            print(f"{name:<18} {N:5d} {t:9.2f} {t / unit:7.1f} {target or '-':>7}  {verdict}", flush=True)
    quad = odes["helmholtz_duffing"]
    B = args.baseline_order
    t_old, e_old = _seconds(lambda: old_total(quad, B))
    t_new, hs = _seconds(lambda: _new_total(quad, B))
    exp = hs.expansion
    e_new = exp.expression(Poly.sum(exp.polynomial(n, 1) for n in range(1, B + 1) if n % 2))
    same = sp.expand(e_old - e_new) == 0
    print(f"\nexpanded c(1), quadratic + cubic, order {B}: before issue 10 {t_old:.2f} s, now {t_new:.2f} s "
          f"(x{t_old / t_new:.1f} faster; {len(sp.Add.make_args(e_new))} terms; identical: {same})")
    T = args.total_order
    t_tot, e = _seconds(lambda: harmonic_series(quad, T).total(m=1))
    verdict = "met" if t_tot < TOTAL_TARGET else "NOT met"
    print(f"harmonic_series(quadratic + cubic, {T}).total(m=1): {t_tot:.2f} s = {t_tot / unit:.1f} units, "
          f"{len(sp.Add.make_args(e))} terms (target < {TOTAL_TARGET:g} s: {verdict})")
    return {"unit": unit, "compile": rows, "old": t_old, "new": t_new, "total": t_tot}


def _new_total(ode, order: int):
    hs = harmonic_series(ode, order)
    hs.total(m=1)
    return hs


if __name__ == "__main__":
    main()
