"""generated/duffing.py against the engine: lambdify of the symbolic result, the numeric
recursion, the brute-force tuple sum, and simulation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import volterra_sym as vs
from volterra_sym.codegen._derive import load_derivation
from volterra_sym.generated import duffing as mod
from volterra_sym._harmonics import G
from volterra_sym._simulate import simulate_ode

DER = load_derivation(Path(__file__).resolve().parents[1] / "derivations" / "duffing.py")
ODE = DER.ode
SYMS = {p.name: p for p in ODE.params}


def _grid(n=300, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "Omega": rng.uniform(0.2, 3.0, n),
        "k": rng.uniform(0.5, 2.0, n),
        "zeta": rng.uniform(0.05, 0.6, n),
        "a": rng.uniform(-0.5, 0.5, n),
        "Q0": rng.uniform(0.01, 0.4, n),
    }


@pytest.fixture(scope="module")
def series():
    return vs.harmonic_series(ODE, 7)


@pytest.mark.parametrize("m", [1, 3, 5])
def test_against_lambdify_of_the_symbolic_result(series, m):
    """Orders 1..7 of c(m): the generated evaluator equals the engine's explicit expression."""
    g = _grid()
    args = [vs.OMEGA, SYMS["k"], SYMS["zeta"], SYMS["a"], vs.Q0]
    for order in range(max(m, 1), 8):
        expr = series.total(m=m, order=order, form="explicit")
        f = sp.lambdify(args, expr, modules="numpy")
        ref = f(g["Omega"], g["k"], g["zeta"], g["a"], g["Q0"]) + 0j * g["Omega"]
        got = mod.harmonic(**g, m=m, order=order)
        np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-14 * np.abs(ref).max())


def test_against_numeric_recursion_up_to_order_15():
    rng = np.random.default_rng(5)
    for _ in range(4):
        vals = {"k": rng.uniform(0.5, 2), "zeta": rng.uniform(0.05, 0.5), "a": rng.uniform(-0.5, 0.5)}
        Om, Q = rng.uniform(0.3, 2.5), rng.uniform(0.05, 0.3)
        for m in (1, 3, 5):
            ref = vs.harmonic_value(ODE, Om, Q, vals, m=m, order=15, per_order=True)
            got = mod.harmonic_orders(Om, **vals, Q0=Q, m=m, order=15)
            np.testing.assert_allclose(got, [ref[n] for n in range(1, 16)], rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("n, m", [(1, 1), (3, 1), (3, 3), (5, 1), (5, 3), (5, 5)])
def test_against_brute_force_tuple_sum(n, m):
    poly = vs.brute_force_contribution(ODE, n, m)
    vals = {"k": 1.3, "zeta": 0.25, "a": -0.4}
    Om, Q = 0.9, 0.2
    L = lambda s: s**2 + vals["zeta"] * s + vals["k"]
    env = {G(j): 1 / L(1j * j * Om) for j in range(-n, n + 1)}
    env.update({vs.OMEGA: Om, vs.Q0: Q, **{SYMS[p]: v for p, v in vals.items()}})
    ref = complex(poly.xreplace(env))
    got = mod.harmonic_orders(Om, **vals, Q0=Q, m=m, order=n)[n - 1]
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0)


def test_kernels_against_engine():
    rng = np.random.default_rng(2)
    vals = {"k": 1.1, "zeta": 0.3, "a": 0.7}
    for n in (1, 3, 5, 7):
        s = list(rng.normal(size=n) + 1j * rng.normal(size=n))
        ref = vs.kernel_value(ODE, n, s, vals, symmetric=False)
        np.testing.assert_allclose(mod.KERNELS[n](*s, **vals), ref, rtol=1e-12, atol=0)
    assert mod.H4(0.1j, 0.2j, 0.3j, 0.4j, **vals) == 0  # odd system


def test_against_simulation():
    """At small forcing the order-15 series matches the converged steady state to ~1e-10."""
    for vals, Om, Q in [(dict(k=1.0, zeta=0.2, a=0.5), 1.3, 0.1), (dict(k=2.0, zeta=0.3, a=-0.3), 0.9, 0.1)]:
        sim = simulate_ode(ODE, vals, Om, Q, harmonics=3)
        assert sim.ok
        scale = abs(sim.harmonic(1))
        for m in (1, 3):
            np.testing.assert_allclose(mod.harmonic(Om, **vals, Q0=Q, m=m), sim.harmonic(m), rtol=0, atol=1e-9 * scale)
        np.testing.assert_allclose(mod.amplitude(Om, **vals, Q0=Q), sim.amplitude, rtol=1e-9)
