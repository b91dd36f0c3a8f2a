"""Solver coefficients of generated system bodies in real arithmetic (codegen/_system_solver.py).

* the rewrite is an identity: every rewritten assignment equals the original at random real
  points (rtol 1e-13), for coefficients with real, imaginary and general adjugate factors;
* what it cannot rewrite (a coefficient without a determinant inverse, the static harmonic) is
  left as it was;
* the printed helper and its operation count;
* the generated two_dof bodies carry no complex Horner form, complex division or mixed
  complex-by-real solver arithmetic of a harmonic m != 0 (the speed design, issue 12).
"""

from __future__ import annotations

import inspect

import numpy as np
import pytest
import sympy as sp

from volterra_sym._convolution import OMEGA
from volterra_sym.codegen._cost import operation_count
from volterra_sym.codegen._printer import ScaledComplex, StrictNumPyPrinter
from volterra_sym.codegen._system_solver import real_coefficients
from volterra_sym.generated import two_dof

k1, k2, c1, c2, a, b, q = sp.symbols("k1 k2 c1 c2 a b Q0", real=True)
D1, A00, A01, A20, S1 = sp.symbols("_DetInv_2 _Adj00_2 _Adj01_2 _Adj20_2 _s_2")
D0 = sp.Symbol("_DetInv_0")
P0, P1 = sp.symbols("_P0_2_3_2 _P1_3_3_2")
M = 2  # the harmonic of the toy solver


def _poly(expr):
    return sp.expand(expr.xreplace({sp.Symbol("s"): sp.I * M * OMEGA}))


s = sp.Symbol("s")
DET = _poly(s**4 + (c1 + 2 * c2) * s**3 + (k1 + 2 * k2 + c1 * c2) * s**2 + (c1 * k2 + c2 * k1) * s + k1 * k2)
SOLVER = {
    D1: ("determinant inverse", M, 1 / DET),
    A00: ("adjugate", M, _poly(s**2 + c2 * s + k2)),
    A01: ("adjugate", M, _poly(c2 * s + k2)),
    A20: ("adjugate", M, _poly(s**2)),
    S1: ("frequency", 0, sp.I * M * OMEGA),
    D0: ("determinant inverse", 0, 1 / (k1 * k2)),
}


def _values(rng) -> dict:
    names = (OMEGA, k1, k2, c1, c2, a, b, q, P0, P1)
    vals = {x: float(v) for x, v in zip(names, rng.uniform(0.3, 1.7, len(names)))}
    vals[P1] = complex(vals[P1], 0.4)
    return vals


def _evaluate(asg: list, values: dict) -> dict:
    """Every assignment evaluated in order (``ScaledComplex`` as ``(re + I im) scale``)."""
    env = dict(values)
    for sym, expr in asg:
        e = expr.replace(ScaledComplex, lambda re, im, scale: (re + sp.I * im) * scale)
        env[sym] = complex(sp.N(e.xreplace(env), 30))
    return env


def _solver_defs(values: dict) -> dict:
    return {sym: complex(sp.N(e.xreplace(values), 30)) for sym, (_, _, e) in SOLVER.items()}


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_the_rewrite_is_an_identity(seed):
    y = sp.symbols("_Y0_3_2 _Y2_3_2 _Y0_1_2 _Y9_2_0")
    asg = [
        (y[0], -2 * b * A00 * D1 * P0 + 2 * a * (A01 - A00) * D1 * P1),  # general and real (-s**2) factors
        (y[1], -2 * b * A20 * D1 * P0),  # a real factor
        (y[2], -sp.I * q * A01 * D1 / 2),  # no table: the whole term is a coefficient
        (y[3], -2 * b * k2 * D0 * P0),  # the static harmonic stays as it is
    ]
    invariant = {D1, A00, A01, A20, S1, D0, k1, k2, c1, c2, a, b, q}
    out = real_coefficients(list(asg), SOLVER, invariant)
    values = _values(np.random.default_rng(seed))
    ref = _evaluate(asg, {**values, **_solver_defs(values)})
    got = _evaluate(out, {**values, D0: 1 / (values[k1] * values[k2])})
    for sym in y:
        np.testing.assert_allclose(got[sym], ref[sym], rtol=1e-13)
    read = set().union(*(e.free_symbols for _, e in out))
    assert not read & {D1, A00, A01, A20, S1}  # the complex solver entries are gone
    assert dict(out)[y[3]] == asg[3][1]
    assert {sp.Symbol("_Dinv_2"), sp.Symbol("_w_2", real=True)} <= {x for x, _ in out}
    assert sp.Symbol("_Dinv_2") in invariant


def test_what_it_cannot_rewrite_is_left_alone():
    t = sp.Symbol("_Y0_3_2")
    # no determinant inverse; a factor that is not a polynomial in real arguments
    expr = 2 * a * A00 * P0 + sp.exp(sp.I * k1) * D1 * P1
    out = real_coefficients([(t, expr)], SOLVER, {D1, A00, k1, a})
    assert dict(out)[t] == expr
    # a determinant that is not a polynomial in real arguments: its harmonic keeps the complex form
    solver = {**SOLVER, D1: ("determinant inverse", M, sp.exp(-sp.I * OMEGA))}
    expr = 2 * b * A00 * D1 * P0
    assert dict(real_coefficients([(t, expr)], solver, {D1, A00, b}))[t] == expr


def test_scaled_complex_prints_as_the_runtime_helper_with_two_operations():
    x, y, z = sp.symbols("x y z", real=True)
    assert StrictNumPyPrinter().doprint(ScaledComplex(x, y, z)) == "_inverse(x, y, z)"
    assert operation_count(ScaledComplex(x * y, y, z)) == 3


def test_generated_two_dof_solves_in_real_arithmetic():
    src = inspect.getsource(two_dof._c1)
    assert "_Dinv_1 = _inverse(_Dre_1, _Dni_1, _Rd_1)" in src
    for pattern in ("_s_1", "_DetInv_1", "_Adj00_1", "1j*Omega", "Omega*1.0j"):
        assert pattern not in src, pattern
    rng = np.random.default_rng(3)
    args = [rng.uniform(0.3, 1.5, 64) for _ in range(8)]
    with np.errstate(all="ignore"):
        rows = two_dof._c1(7, *args)
    assert all(r.dtype == np.complex128 for r in rows)
