"""Harmonic outputs of systems (issue 12): the one recursion with L(j m Omega)^{-1} as adjugate/determinant.

Proofs: a p = 1 system reproduces harmonic_value bit for bit; the recursion equals the plain sum of
block kernels over frequency and input tuples (n <= 7) on two_dof and on a system with derivative
nonlinearities; the order-3 closed forms equal the nested program symbolically; every error names
its argument.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym._convolution import OMEGA, Q0
from volterra_sym._harmonics import harmonic_value
from volterra_sym._system import PolynomialSystem
from volterra_sym._system_harmonics import (
    amplitude_symbols,
    system_brute_force_value,
    system_harmonic_program,
    system_harmonic_series,
    system_harmonic_value,
)
from volterra_sym.codegen._derive import load_derivation
from volterra_sym.errors import ModelError, OrderError, VolterraError

TWO_DOF = load_derivation(Path(__file__).resolve().parents[1] / "derivations" / "two_dof.py").ode
TWO_DOF_VALUES = {"k1": 1.0, "k2": 0.6, "c1": 0.1, "c2": 0.08, "a": 0.3, "b": 0.2}

t = sp.Symbol("t")
y, y1, y2, u, u1, u2 = (sp.Function(n)(t) for n in ("y", "y1", "y2", "u", "u1", "u2"))
k, zeta, a, b, g = sp.symbols("k zeta a b g")


def derivative_system() -> PolynomialSystem:
    """Two outputs with derivative nonlinearities: y1 y2', y1'**2 y2 and a cubic y2'**3."""
    return PolynomialSystem(
        [y1.diff(t, 2) + zeta * y1.diff(t) + k * y1 - y2 + b * y1 * y2.diff(t) + a * y1.diff(t) ** 2 * y2 - u,
         y2.diff(t) + 2 * y2 - y1 + g * y2.diff(t) ** 3],
        [y1, y2], [u])


DERIVATIVE_VALUES = {"k": 1.3, "zeta": 0.3, "a": 0.4, "b": -0.5, "g": 0.2}


def two_input_system() -> PolynomialSystem:
    """Two outputs, two inputs (one of them also inside a nonlinear term)."""
    return PolynomialSystem(
        [y1.diff(t, 2) + zeta * y1.diff(t) + k * y1 - y2 + a * y1 ** 3 - u1,
         y2.diff(t) + y2 - y1 + b * y1 * y2 - u2 + g * y2 * u1],
        [y1, y2], [u1, u2])


TWO_INPUT_VALUES = {"k": 1.1, "zeta": 0.25, "a": 0.3, "b": 0.4, "g": -0.3}


@pytest.mark.parametrize("m", [0, 1, 2, 3])
def test_single_equation_system_is_bit_identical_to_harmonic_value(m):
    """The same ODE as a PolynomialODE and as a p = 1 system: the same program, the same bits."""
    expr = y.diff(t, 2) + zeta * y.diff(t) + k * y + b * y * y.diff(t) + a * y ** 3 - u
    ode, system = PolynomialODE(expr, y, u), PolynomialSystem([expr], [y], [u])
    vals = {"k": 1.0, "zeta": 0.2, "a": 0.5, "b": 0.3}
    Om = np.linspace(0.4, 1.8, 11)
    ref = harmonic_value(ode, Om, 0.4, vals, m=m, order=8)
    got = system_harmonic_value(system, Om, 0.4, vals, m=m, order=8, output=0)
    assert np.array_equal(got, ref)
    per = system_harmonic_value(system, Om, 0.4, vals, m=m, order=8, output="y", per_order=True)
    ref_per = harmonic_value(ode, Om, 0.4, vals, m=m, order=8, per_order=True)
    # (a structurally zero order is a 0j scalar there, broadcast zeros here)
    assert all(np.array_equal(per[n], np.broadcast_to(ref_per[n], Om.shape)) for n in range(1, 9))


def test_program_keys_and_solver_assignments():
    prog = system_harmonic_program(TWO_DOF, 3)
    assert {(i, n, m) for i, n, m in prog.outputs} == {(i, n, m) for i in (0, 1) for n in (1, 2, 3)
                                                       for m in range(-n, n + 1, 2)}
    names = [s.name for s, _ in prog.assignments]
    # one determinant, its reciprocal and the adjugate entries per harmonic: no matrix inverse
    for m in ("1", "m1", "0", "2", "m2", "3", "m3"):
        assert names.count(f"Det_{m}") == 1 and names.count(f"DetInv_{m}") == 1
    assert not any(isinstance(e, sp.MatrixBase) for _, e in prog.assignments)


@pytest.mark.parametrize("n", range(1, 8))
def test_two_dof_recursion_equals_brute_force_tuple_sums(n):
    Om, q0 = 0.9, 0.3
    for m in range(n % 2, min(n, 3) + 1, 2):
        rec = system_harmonic_value(TWO_DOF, Om, q0, TWO_DOF_VALUES, m=m, order=n, per_order=True)[n]
        ref = system_brute_force_value(TWO_DOF, Om, q0, TWO_DOF_VALUES, n=n, m=m)
        np.testing.assert_allclose(rec, ref, rtol=1e-11, atol=1e-13 * np.abs(ref).max())


@pytest.mark.parametrize("n", range(1, 8))
def test_derivative_system_recursion_equals_brute_force_tuple_sums(n):
    system, Om, q0 = derivative_system(), 1.2, 0.25
    for m in range(-min(n, 2), min(n, 3) + 1):
        if (n - m) % 2:
            continue
        rec = system_harmonic_value(system, Om, q0, DERIVATIVE_VALUES, m=m, order=n, per_order=True)[n]
        ref = system_brute_force_value(system, Om, q0, DERIVATIVE_VALUES, n=n, m=m)
        np.testing.assert_allclose(rec, ref, rtol=1e-11, atol=1e-13 * max(np.abs(ref).max(), 1e-300))


@pytest.mark.parametrize("n", range(1, 6))
def test_two_inputs_recursion_equals_brute_force_over_input_tuples(n):
    system, Om, amps = two_input_system(), 0.8, [0.3, -0.2]
    for m in range(n % 2, min(n, 3) + 1, 2):
        rec = system_harmonic_value(system, Om, amps, TWO_INPUT_VALUES, m=m, order=n, per_order=True)[n]
        ref = system_brute_force_value(system, Om, amps, TWO_INPUT_VALUES, n=n, m=m)
        np.testing.assert_allclose(rec, ref, rtol=1e-11, atol=1e-13 * max(np.abs(ref).max(), 1e-300))


def test_amplitudes_per_input_sequence_mapping_and_unforced_inputs():
    system = two_input_system()
    assert amplitude_symbols(system) == (sp.Symbol("Q0_1", real=True), sp.Symbol("Q0_2", real=True))
    Om = np.linspace(0.5, 1.5, 5)
    seq = system_harmonic_value(system, Om, [0.3, 0.0], TWO_INPUT_VALUES, m=1, order=5)
    by_name = system_harmonic_value(system, Om, {"u1": 0.3}, TWO_INPUT_VALUES, m=1, order=5)
    by_index = system_harmonic_value(system, Om, {0: 0.3, 1: 0.0}, TWO_INPUT_VALUES, m=1, order=5)
    assert seq.shape == (2, 5)
    np.testing.assert_array_equal(seq, by_name)
    np.testing.assert_array_equal(seq, by_index)
    # order 1 is linear in the amplitudes: both inputs together give the sum
    both = system_harmonic_value(system, Om, [0.3, -0.2], TWO_INPUT_VALUES, m=1, order=1)
    only1 = system_harmonic_value(system, Om, {"u1": 0.3}, TWO_INPUT_VALUES, m=1, order=1)
    only2 = system_harmonic_value(system, Om, {"u2": -0.2}, TWO_INPUT_VALUES, m=1, order=1)
    np.testing.assert_allclose(both, only1 + only2, rtol=1e-14)


def test_outputs_broadcast_and_select():
    Om = np.linspace(0.5, 1.5, 4)[:, None]
    q0 = np.array([0.1, 0.2, 0.3])
    both = system_harmonic_value(TWO_DOF, Om, q0, TWO_DOF_VALUES, m=1, order=5)
    assert both.shape == (2, 4, 3)
    for i, name in enumerate(("y1", "y2")):
        np.testing.assert_array_equal(system_harmonic_value(TWO_DOF, Om, q0, TWO_DOF_VALUES, m=1, order=5,
                                                            output=name), both[i])


def test_order3_closed_forms_equal_the_nested_program_symbolically():
    series = system_harmonic_series(TWO_DOF, 3)
    params = {p: sp.Rational(v).limit_denominator(100) for p, v in
              zip(TWO_DOF.params, (TWO_DOF_VALUES[p.name] for p in TWO_DOF.params))}
    for i in (0, 1):
        for n, m in ((1, 1), (2, 0), (2, 2), (3, 1), (3, 3)):
            nested = series.contribution(i, n, m, form="nested").xreplace(params)
            explicit = series.contribution(i, n, m, form="explicit").xreplace(params)
            assert sp.cancel(sp.together(nested - explicit)) == 0, (i, n, m)
    # the H1 form is a polynomial in the H_1 entries (and the L^-1 entry H_1 does not hold:
    # B = (1, 0)^T, so H_1 is the first column of L^-1)
    c31 = series.contribution("y2", 3, 1)
    names = {f.func.__name__ for f in c31.atoms(sp.core.function.AppliedUndef)}
    assert names == {"H1_y1_u", "H1_y2_u", "Linv_22"}
    assert c31.is_polynomial(*c31.atoms(sp.core.function.AppliedUndef))
    assert series.contribution(0, 2, 1) == 0  # wrong parity


def test_order1_closed_form_is_h1_times_the_input_line():
    series = system_harmonic_series(TWO_DOF, 1)
    c = series.contribution("y2", 1, 1, form="explicit")
    H12 = TWO_DOF.H1[1, 0].subs(TWO_DOF.s, sp.I * OMEGA)
    assert sp.simplify(c - H12 * (-sp.I * Q0 / 2)) == 0


def test_errors_name_their_argument():
    with pytest.raises(ModelError, match="`system` must be a PolynomialSystem"):
        system_harmonic_program(PolynomialODE(y.diff(t) + y - u, y, u), 3)
    with pytest.raises(OrderError, match="`order`"):
        system_harmonic_program(TWO_DOF, 0)
    with pytest.raises(OrderError, match="`output` must be an output index 0..1 or a name in"):
        system_harmonic_value(TWO_DOF, 1.0, 0.1, TWO_DOF_VALUES, order=3, output="y3")
    with pytest.raises(OrderError, match="`output`"):
        system_harmonic_value(TWO_DOF, 1.0, 0.1, TWO_DOF_VALUES, order=3, output=2)
    with pytest.raises(OrderError, match="`m`"):
        system_harmonic_value(TWO_DOF, 1.0, 0.1, TWO_DOF_VALUES, order=3, m=1.5)
    with pytest.raises(VolterraError, match="`Omega` must be real"):
        system_harmonic_value(TWO_DOF, 1.0j, 0.1, TWO_DOF_VALUES, order=3)
    with pytest.raises(VolterraError, match="`Q0` must give one amplitude per input"):
        system_harmonic_value(two_input_system(), 1.0, 0.1, TWO_INPUT_VALUES, order=3)
    with pytest.raises(VolterraError, match="`Q0` has 1 entries but the system has 2 inputs"):
        system_harmonic_value(two_input_system(), 1.0, [0.1], TWO_INPUT_VALUES, order=3)
    with pytest.raises(VolterraError, match="`Q0` has the key 'u3'"):
        system_harmonic_value(two_input_system(), 1.0, {"u3": 0.1}, TWO_INPUT_VALUES, order=3)
    with pytest.raises(VolterraError, match=r"`Q0\[1\]` must be real"):
        system_harmonic_value(two_input_system(), 1.0, [0.1, 1j], TWO_INPUT_VALUES, order=3)
    with pytest.raises(OrderError, match="`n`"):
        system_brute_force_value(TWO_DOF, 1.0, 0.1, TWO_DOF_VALUES, n=8, m=0)
    with pytest.raises(OrderError, match="`form` must be"):
        system_harmonic_series(TWO_DOF, 2).contribution(0, 1, 1, form="expanded")
