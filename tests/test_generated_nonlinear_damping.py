"""generated/nonlinear_damping.py (a derivative nonlinearity, c y**2 y') against the engine:
lambdify of the symbolic result, the numeric recursion, the brute-force sum, simulation."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import volterra_sym as vs
from volterra_sym.codegen._derive import load_derivation
from volterra_sym.generated import nonlinear_damping as mod
from volterra_sym._harmonics import G
from volterra_sym._simulate import simulate_ode

DER = load_derivation(Path(__file__).resolve().parents[1] / "derivations" / "nonlinear_damping.py")
ODE = DER.ode
SYMS = {p.name: p for p in ODE.params}
NAMES = ("k", "zeta", "c")


def _grid(n=300, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "Omega": rng.uniform(0.2, 3.0, n),
        "k": rng.uniform(0.5, 2.0, n),
        "zeta": rng.uniform(0.05, 0.6, n),
        "c": rng.uniform(-0.5, 0.5, n),
        "Q0": rng.uniform(0.01, 0.4, n),
    }


@pytest.fixture(scope="module")
def series():
    return vs.harmonic_series(ODE, 7)


@pytest.mark.parametrize("m", [1, 3])
def test_against_lambdify_of_the_symbolic_result(series, m):
    g = _grid()
    args = [vs.OMEGA, *(SYMS[n] for n in NAMES), vs.Q0]
    for order in range(m, 8):
        expr = series.total(m=m, order=order, form="explicit")
        f = sp.lambdify(args, expr, modules="numpy")
        ref = f(g["Omega"], *(g[n] for n in NAMES), g["Q0"]) + 0j * g["Omega"]
        got = mod.harmonic(**g, m=m, order=order)
        np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-14 * np.abs(ref).max())


def test_against_numeric_recursion_up_to_order_9():
    rng = np.random.default_rng(5)
    for _ in range(4):
        vals = {"k": rng.uniform(0.5, 2), "zeta": rng.uniform(0.05, 0.5), "c": rng.uniform(-0.5, 0.5)}
        Om, Q = rng.uniform(0.3, 2.5), rng.uniform(0.05, 0.3)
        for m in (1, 3):
            ref = vs.harmonic_value(ODE, Om, Q, vals, m=m, order=9, per_order=True)
            got = mod.harmonic_orders(Om, **vals, Q0=Q, m=m, order=9)
            np.testing.assert_allclose(got, [ref[n] for n in range(1, 10)], rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("n, m", [(3, 1), (3, 3), (5, 1), (5, 3)])
def test_against_brute_force_tuple_sum(n, m):
    poly = vs.brute_force_contribution(ODE, n, m)
    vals = {"k": 1.3, "zeta": 0.25, "c": 0.6}
    Om, Q = 0.9, 0.2
    L = lambda s: s**2 + vals["zeta"] * s + vals["k"]
    env = {G(j): 1 / L(1j * j * Om) for j in range(-n, n + 1)}
    env.update({vs.OMEGA: Om, vs.Q0: Q, **{SYMS[p]: v for p, v in vals.items()}})
    ref = complex(poly.xreplace(env))
    got = mod.harmonic_orders(Om, **vals, Q0=Q, m=m, order=n)[n - 1]
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=0)


def test_kernel_carries_block_frequency_sums():
    """H3 = -c H1(s1+s2+s3) H1(s1) H1(s2) s3 H1(s3) for the block order (y, y, y')."""
    vals = {"k": 1.1, "zeta": 0.3, "c": 0.7}
    s = (0.3 + 0.2j, -0.1 + 0.9j, 0.5 - 0.4j)
    H1 = lambda x: 1 / (x**2 + vals["zeta"] * x + vals["k"])
    ref = -vals["c"] * H1(sum(s)) * H1(s[0]) * H1(s[1]) * s[2] * H1(s[2])
    np.testing.assert_allclose(mod.H3(*s, **vals), ref, rtol=1e-14)
    for n in (5, 7):
        z = list(np.random.default_rng(n).normal(size=n) * (1 + 1j))
        np.testing.assert_allclose(mod.KERNELS[n](*z, **vals), vs.kernel_value(ODE, n, z, vals, symmetric=False),
                                   rtol=1e-12)


def test_against_simulation():
    for vals, Om, Q in [(dict(k=1.0, zeta=0.2, c=0.5), 1.1, 0.03), (dict(k=2.0, zeta=0.4, c=1.0), 1.6, 0.05)]:
        sim = simulate_ode(ODE, vals, Om, Q, harmonics=3)
        assert sim.ok
        scale = abs(sim.harmonic(1))
        for m in (1, 3):
            np.testing.assert_allclose(mod.harmonic(Om, **vals, Q0=Q, m=m), sim.harmonic(m), rtol=0, atol=1e-8 * scale)
