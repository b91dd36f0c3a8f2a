"""generated/helmholtz_duffing.py against the engine: lambdify of the symbolic result, the
numeric recursion, the brute-force tuple sum, and simulation (even orders, c(0), c(2))."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import volterra_sym as vs
from volterra_sym.codegen._derive import load_derivation
from volterra_sym.generated import helmholtz_duffing as mod
from volterra_sym._harmonics import G
from volterra_sym._simulate import simulate_ode

DER = load_derivation(Path(__file__).resolve().parents[1] / "derivations" / "helmholtz_duffing.py")
ODE = DER.ode
SYMS = {p.name: p for p in ODE.params}
NAMES = ("k", "zeta", "b", "a")


def _grid(n=300, seed=0):
    rng = np.random.default_rng(seed)
    return {
        "Omega": rng.uniform(0.2, 3.0, n),
        "k": rng.uniform(0.5, 2.0, n),
        "zeta": rng.uniform(0.05, 0.6, n),
        "b": rng.uniform(-0.5, 0.5, n),
        "a": rng.uniform(-0.5, 0.5, n),
        "Q0": rng.uniform(0.01, 0.4, n),
    }


@pytest.fixture(scope="module")
def series():
    return vs.harmonic_series(ODE, 6)


def test_structure():
    """c_n(m) vanishes unless m = n mod 2: offset and second harmonic at even orders."""
    assert mod.HARMONICS == (0, 1, 2, 3)
    assert mod.NONZERO_ORDERS == {0: (2, 4, 6, 8), 1: (1, 3, 5, 7, 9), 2: (2, 4, 6, 8), 3: (3, 5, 7, 9)}
    assert mod.H2(0.1j, 0.2j, 1.0, 0.1, 0.3, 0.2) != 0


@pytest.mark.parametrize("m", [0, 1, 2, 3])
def test_against_lambdify_of_the_symbolic_result(series, m):
    g = _grid()
    args = [vs.OMEGA, *(SYMS[n] for n in NAMES), vs.Q0]
    for order in range(max(m, 1), 7):
        expr = series.total(m=m, order=order, form="explicit")
        f = sp.lambdify(args, expr, modules="numpy")
        ref = f(g["Omega"], *(g[n] for n in NAMES), g["Q0"]) + 0j * g["Omega"]
        got = mod.harmonic(**g, m=m, order=order)
        np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-14 * max(np.abs(ref).max(), 1e-300))


def test_static_offset_is_real():
    g = _grid(50, seed=3)
    c0 = mod.harmonic(**g, m=0)
    np.testing.assert_allclose(c0.imag, 0, atol=1e-15 * np.abs(c0).max())


def test_against_numeric_recursion_up_to_order_9():
    rng = np.random.default_rng(5)
    for _ in range(4):
        vals = {"k": rng.uniform(0.5, 2), "zeta": rng.uniform(0.05, 0.5), "b": rng.uniform(-0.5, 0.5),
                "a": rng.uniform(-0.5, 0.5)}
        Om, Q = rng.uniform(0.3, 2.5), rng.uniform(0.05, 0.3)
        for m in (0, 1, 2, 3):
            ref = vs.harmonic_value(ODE, Om, Q, vals, m=m, order=9, per_order=True)
            got = mod.harmonic_orders(Om, **vals, Q0=Q, m=m, order=9)
            np.testing.assert_allclose(got, [ref[n] for n in range(1, 10)], rtol=1e-12, atol=1e-300)


@pytest.mark.parametrize("n, m", [(2, 0), (2, 2), (3, 1), (4, 0), (4, 2), (5, 3)])
def test_against_brute_force_tuple_sum(n, m):
    poly = vs.brute_force_contribution(ODE, n, m)
    vals = {"k": 1.3, "zeta": 0.25, "b": 0.3, "a": -0.4}
    Om, Q = 0.9, 0.2
    L = lambda s: s**2 + vals["zeta"] * s + vals["k"]
    env = {G(j): 1 / L(1j * j * Om) for j in range(-n, n + 1)}
    env.update({vs.OMEGA: Om, vs.Q0: Q, **{SYMS[p]: v for p, v in vals.items()}})
    ref = complex(poly.xreplace(env))
    got = mod.harmonic_orders(Om, **vals, Q0=Q, m=m, order=n)[n - 1]
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-18)


def test_kernels_against_engine():
    rng = np.random.default_rng(2)
    vals = {"k": 1.1, "zeta": 0.3, "b": 0.4, "a": 0.7}
    for n in (1, 2, 3, 4, 5):
        s = list(rng.normal(size=n) + 1j * rng.normal(size=n))
        ref = vs.kernel_value(ODE, n, s, vals, symmetric=False)
        np.testing.assert_allclose(mod.KERNELS[n](*s, **vals), ref, rtol=1e-12, atol=0)


def test_against_simulation():
    for vals, Om, Q in [(dict(k=1.0, zeta=0.2, b=0.3, a=0.2), 0.8, 0.05), (dict(k=1.5, zeta=0.3, b=-0.4, a=0.1), 1.4, 0.08)]:
        sim = simulate_ode(ODE, vals, Om, Q, harmonics=3)
        assert sim.ok
        scale = abs(sim.harmonic(1))
        for m in (0, 1, 2, 3):
            np.testing.assert_allclose(mod.harmonic(Om, **vals, Q0=Q, m=m), sim.harmonic(m), rtol=0, atol=1e-8 * scale)
