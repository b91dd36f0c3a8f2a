"""Time-domain references for systems (volterra_sym._simulate_system) against independent linear solves."""

from __future__ import annotations

import math
import pickle
import sys
from functools import partial
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from volterra_sym._simulate import SimulationError, simulate_ode
from volterra_sym._simulate_system import (
    SystemSimulationResult,
    compile_equations,
    input_amplitudes,
    model_equations,
    system_first_order,
)
from volterra_sym._sweep import grid, sweep
from volterra_sym._system import PolynomialSystem

from conftest import D, b, c, g, input_nonlinearity, k, t, u, y, zeta

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
from make_two_dof_reference import PARAMS as REF_PARAMS  # noqa: E402
from make_two_dof_reference import two_dof  # noqa: E402

y1, y2 = sp.Function("y1")(t), sp.Function("y2")(t)
u1, u2 = sp.Function("u1")(t), sp.Function("u2")(t)
#: well damped: short transients, fast tests
LIN = {"k1": 1.0, "k2": 1.5, "c1": 0.4, "c2": 0.3, "a": 0.0, "b": 0.0}


@pytest.fixture(scope="module")
def system() -> PolynomialSystem:
    return two_dof()


def _L(values: dict, s: complex) -> np.ndarray:
    """The two_dof L(s), written out by hand (independent of the model's parsing)."""
    v = values
    return np.array([[s**2 + (v["c1"] + v["c2"]) * s + v["k1"] + v["k2"], -v["c2"] * s - v["k2"]],
                     [-v["c2"] * s - v["k2"], s**2 + v["c2"] * s + v["k2"]]])


# ----------------------------------------------------------- linear: exact
@pytest.mark.parametrize("Omega", [0.7, 1.9])
def test_linear_two_dof_is_the_exact_solve(system, Omega):
    """a = b = 0: c(1) = L(j Omega)^-1 B U with U = -j Q0/2 per output; no other harmonic."""
    Q0 = 0.4
    res = simulate_ode(system, LIN, Omega, Q0, harmonics=3)
    assert res.ok and res.c.shape == (2, 4)
    exact = np.linalg.solve(_L(LIN, 1j * Omega), np.array([1.0, 0.0]) * (-0.5j * Q0))
    assert_allclose(res.harmonic(1), exact, rtol=1e-8, atol=0)
    assert_allclose(res.amplitude, 2 * np.abs(exact), rtol=1e-8, atol=0)
    assert_allclose(np.abs(res.c[:, [0, 2, 3]]), 0, atol=1e-10 * np.abs(exact).max())


def test_two_inputs_any_subset_and_input_derivatives():
    """q = 2 with u2' in B: each forcing pattern (sequence, mapping, subset) is the exact linear solve."""
    eqs = [D(y1, 2) + 0.5 * D(y1) + 2 * y1 - y2 - u1, D(y2, 2) + 0.4 * D(y2) + y2 - 0.5 * y1 - u2 - 0.3 * D(u2)]
    sysm = PolynomialSystem(eqs, [y1, y2], [u1, u2])
    Om = 1.3
    L = np.array([[(1j * Om) ** 2 + 0.5j * Om + 2, -1], [-0.5, (1j * Om) ** 2 + 0.4j * Om + 1]])
    B = np.array([[1, 0], [0, 1 + 0.3j * Om]])
    for Q0, amps in [((0.2, 0.1), (0.2, 0.1)), ({"u2": 0.3}, (0.0, 0.3)), ({u1: 0.5, 1: -0.2}, (0.5, -0.2))]:
        res = simulate_ode(sysm, {}, Om, Q0, harmonics=1)
        assert res.Q0 == amps and res.input_names == ("u1", "u2")
        exact = np.linalg.solve(L, B @ (-0.5j * np.array(amps)))
        assert_allclose(res.harmonic(1), exact, rtol=1e-8, atol=0)


# ------------------------------------------------- p = 1 is the ODE path
def test_one_equation_system_is_the_ode():
    """A p = 1 system (input nonlinearity, u') gives the PolynomialODE's c(m) to 1e-12."""
    sysm = PolynomialSystem([sp.Eq(D(y, 2) + zeta * D(y) + k * y + b * y * u + g * u**2, u + c * D(u))], [y], [u])
    vals = {zeta: 0.3, k: 1.0, b: 0.6, g: 0.4, c: 0.3}
    for Om in (0.7, 1.6):
        ode_res = simulate_ode(input_nonlinearity(), vals, Om, 0.3)
        sys_res = simulate_ode(sysm, vals, Om, 0.3)
        assert sys_res.periods == ode_res.periods
        assert_allclose(sys_res.c[0], ode_res.c, rtol=0, atol=1e-12 * abs(ode_res.c[1]))
        assert sys_res.harmonic(2, output="y") == sys_res.c[0, 2]


def test_first_order_right_hand_side_of_the_polynomial_model():
    """Mixed orders, a non-unit mass, a Taylor-expanded term and parameters named like internal symbols."""
    h0, m0 = sp.symbols("h0 m0")
    eqs = [2 * D(y1, 2) + h0 * D(y1) + sp.sin(y1) + m0 * (y1 - y2) - u, D(y2) + y2 - y1**2]
    sysm = PolynomialSystem(eqs, [y1, y2], [u], taylor=3)
    f = system_first_order(sysm, {h0: 0.3, m0: 0.7}, 0.5, 2.0)
    tt, (x0, x1, x2) = 0.4, (0.2, -0.1, 0.3)
    uu = 0.5 * math.sin(2.0 * tt)
    expect = [x1, (uu - 0.3 * x1 - (x0 - x0**3 / 6) - 0.7 * (x0 - x2)) / 2, x0**2 - x2]
    assert_allclose(f(tt, [x0, x1, x2]), expect, rtol=1e-14, atol=1e-16)
    assert f.output_states == (0, 2) and f.n_state == 3
    compiled = compile_equations(model_equations(sysm), sysm.outputs, sysm.inputs, sysm.t, sysm.params)
    assert compiled.orders == sysm.highest_orders and compiled.mass == sp.Matrix(sysm.mass_matrix)


def test_decay_rate_is_the_slowest_eigenvalue_of_the_state_matrix(system):
    """min(-Re) over the roots of det L equals that over the eigenvalues of the linear first-order system."""
    f = system_first_order(system, LIN, 0.0, 1.0)  # unforced and linear: f(0, x) = A x
    A = np.array([f(0.0, e) for e in np.eye(4)]).T
    assert f.decay_rate == pytest.approx(np.min(-np.linalg.eigvals(A).real), rel=1e-10)


# ------------------------------------------- nonlinear: perturbation check
def _perturbation(values: dict, Omega: float, Q0: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """c(1) to first order, c(0) and c(2) to second order, by linear solves of the two_dof equations.

    Order 1: L(j Omega) c1 = (U, 0), U = -j Q0/2. Order 2: only b y1**2 is quadratic, and
    y1**2 = c11**2 e^{2 j Omega t} + 2 |c11|**2 + conj., so L(0) c0 = -(2 b |c11|^2, 0)
    and L(2 j Omega) c2 = -(b c11^2, 0).
    """
    c1 = np.linalg.solve(_L(values, 1j * Omega), np.array([-0.5j * Q0, 0]))
    b_ = values["b"]
    c0 = np.linalg.solve(_L(values, 0), np.array([-2 * b_ * abs(c1[0]) ** 2, 0]))
    c2 = np.linalg.solve(_L(values, 2j * Omega), np.array([-b_ * c1[0] ** 2, 0]))
    return c0, c1, c2


def test_two_dof_small_forcing_is_the_perturbation_solution(system):
    """Relative errors of c(0), c(1), c(2) against the low-order solves fall like Q0^2."""
    Om, errs = 1.3, []
    for Q0 in (0.01, 0.02):
        res = simulate_ode(system, REF_PARAMS, Om, Q0, harmonics=2)
        assert res.ok
        pert = _perturbation(REF_PARAMS, Om, Q0)
        errs.append([np.max(np.abs(res.c[:, m] - pert[m]) / np.abs(pert[m])) for m in range(3)])
    errs = np.array(errs)
    assert np.all(errs[0] < 5e-3), errs  # O(Q0^2) with Q0 = 0.01
    assert_allclose(errs[1] / errs[0], 4.0, rtol=0.05)  # doubling Q0 quadruples the relative error


def test_stored_reference_agrees_with_the_perturbation_solution():
    """tests/data/two_dof_reference.npz: every point ok; at Q0 = 0.02, 0.05 it is the solve to O(Q0^2)."""
    ref = np.load(DATA / "two_dof_reference.npz")
    assert ref["ok"].all() and np.all(ref["periodicity"] <= 1e-11)
    assert ref["c"].shape == (len(ref["Q0"]), len(ref["Omega"]), 2, 4)
    values = {n: float(ref[n]) for n in REF_PARAMS}
    assert values == REF_PARAMS
    rel = np.zeros((2, len(ref["Omega"]), 3))
    for i, Q0 in enumerate((0.02, 0.05)):
        row = list(ref["Q0"]).index(Q0)
        for j, Om in enumerate(ref["Omega"]):
            pert = _perturbation(values, Om, Q0)
            rel[i, j] = [np.max(np.abs(ref["c"][row, j, :, m] - pert[m]) / np.abs(pert[m])) for m in range(3)]
    assert np.all(rel[0] < 0.03), rel[0]
    ratio = rel[1, :, 1] / rel[0, :, 1]  # c(1): the relative error grows like Q0^2, (0.05/0.02)^2 = 6.25
    assert np.all((5.8 < ratio) & (ratio < 6.5)), ratio


# --------------------------------------------------- result and sweeps
def test_result_accessors_and_pickling(system):
    res = simulate_ode(system, LIN, 1.0, 0.1, harmonics=2)
    assert isinstance(res, SystemSimulationResult) and res.output_names == ("y1", "y2")
    assert res.harmonic(1, output="y2") == res.harmonic(1, output=1) == res.c[1, 1]
    assert_allclose(res.harmonic(-1), np.conj(res.c[:, 1]), rtol=0, atol=0)
    back = pickle.loads(pickle.dumps(res))
    assert np.array_equal(back.c, res.c) and back.output_names == res.output_names and "y2=" in repr(back)
    with pytest.raises(SimulationError, match=r"`output` must be an index in 0..1 or one of the output names \['y1', 'y2'\]; got 'y3'"):
        res.harmonic(1, output="y3")
    with pytest.raises(SimulationError, match=r"`m` must be an integer with \|m\| <= 2"):
        res.harmonic(3)
    first = system_first_order(system, LIN, 0.1, 1.0)
    again = pickle.loads(pickle.dumps(first))
    assert again(0.3, [0.1, 0.2, -0.1, 0.05]) == first(0.3, [0.1, 0.2, -0.1, 0.05])
    assert first.output_states == (0, 2) and first.n_state == 4


def test_paper_method_per_output(system):
    """The paper method's envelope per output matches 2|c(1)| of a linear response to its tolerance."""
    conv = simulate_ode(system, LIN, 1.0, 0.1)
    paper = simulate_ode(system, LIN, 1.0, 0.1, method="paper")
    assert paper.ok and paper.c is None and paper.ripple.shape == (2,)
    assert_allclose(paper.amplitude, conv.amplitude, rtol=2e-3)
    with pytest.raises(SimulationError, match=r"use `method='converged'`"):
        paper.harmonic(1)


def test_sweep_serial_equals_processes(system):
    """A sweep over a grid of system simulations gives the same numbers here and in worker processes."""
    fn = partial(simulate_ode, system, LIN, harmonics=1)
    points = grid(Q0=[0.1, 0.2], Omega=[0.8, 1.4])
    serial = sweep(fn, points, executor="serial", unpack=True, progress=False)
    procs = sweep(fn, points, max_workers=2, chunksize=1, unpack=True, progress=False)
    assert not serial.failures and not procs.failures
    for r, q in zip(serial.results, procs.results):
        assert r.ok and np.array_equal(r.c, q.c) and np.array_equal(r.amplitude, q.amplitude)
    amp = serial.array("amplitude", shape=(2, 2, 2))  # Q0 x Omega x output
    assert_allclose(amp[1], 2 * amp[0], rtol=1e-8)  # linear: amplitude proportional to Q0


# ------------------------------------------------------------ bad input
def test_singular_mass_matrix_names_the_outputs():
    m = sp.Symbol("m")
    eqs = [D(y1, 2) + D(y2, 2) + D(y1) + y1 - u, m * D(y1, 2) + D(y2, 2) + D(y2) + 2 * y2]
    sysm = PolynomialSystem(eqs, [y1, y2], [u])
    with pytest.raises(SimulationError, match=r"mass matrix \[\[1.0, 1.0\], \[1.0, 1.0\]\] of the highest "
                       r"derivatives is singular .*Derivative\(y1\(t\), \(t, 2\)\), Derivative\(y2\(t\), \(t, 2\)\) "
                       r"\(outputs y1, y2\)"):
        simulate_ode(sysm, {m: 1.0}, 1.0, 0.1)


def test_highest_derivative_in_a_nonlinear_term():
    eqs = [D(y1, 2) + 0.3 * y1 * D(y1, 2) + D(y1) + 2 * y1 - y2 - u, D(y2) + y2 - y1]
    sysm = PolynomialSystem(eqs, [y1, y2], [u])
    with pytest.raises(SimulationError, match=r"the term 0\.3\*y1\(t\)\*Derivative\(y1\(t\), \(t, 2\)\) of "
                       r"equation 0 multiplies the highest derivative"):
        simulate_ode(sysm, {}, 1.0, 0.1)


def test_algebraic_output():
    sysm = PolynomialSystem([D(y1, 2) + D(y1) + y1 + y2 - u, 2 * y2 - y1], [y1, y2], [u])
    with pytest.raises(SimulationError, match=r"the output y2\(t\) appears in no derivative"):
        simulate_ode(sysm, {}, 1.0, 0.1)


def test_unstable_at_values_needs_decay_rate(system):
    with pytest.raises(SimulationError, match=r"det L\(s\) = .* non-negative real part.*pass `decay_rate=`"):
        simulate_ode(system, {**LIN, "k1": -3.0}, 1.0, 0.1)


@pytest.mark.parametrize(
    "Q0, match",
    [
        (0.1, r"`Q0` is a single number but the system has 2 inputs \['u1', 'u2'\]; give one amplitude per input"),
        ((0.1,), r"`Q0` must give 2 amplitudes, one per input \['u1', 'u2'\]; got 1"),
        ({"w": 0.1}, r"`Q0` names an unknown input 'w'; the inputs are \['u1', 'u2'\]"),
        ({"u1": math.nan}, r"`Q0\[u1\]` must be a finite real number"),
        ((0.1, 1j), r"`Q0\[u2\]` must be a finite real number"),
    ],
)
def test_bad_amplitudes(Q0, match):
    sysm = PolynomialSystem([D(y1, 2) + D(y1) + y1 - u1, D(y2, 2) + D(y2) + y2 - u2], [y1, y2], [u1, u2])
    with pytest.raises(SimulationError, match=match):
        input_amplitudes(sysm, Q0)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"foo": 1}, r"unknown option\(s\) 'foo'; the options are"),
        ({"x0": [0.0, 0.0]}, r"`x0` must be 4 finite numbers"),
        ({"Omega": -1.0}, r"`Omega` must be positive"),
        ({"values": {**LIN, "a": 1j}}, r"`values\[a\]` must be a finite real number"),
        ({"method": "ode45"}, r"`method` must be one of \['converged', 'paper'\]"),
    ],
)
def test_bad_arguments(system, kwargs, match):
    args = {"values": LIN, "Omega": 1.0, **kwargs}
    with pytest.raises(SimulationError, match=match):
        simulate_ode(system, args.pop("values"), args.pop("Omega"), 0.1, **args)


def test_not_a_model():
    with pytest.raises(SimulationError, match=r"`ode` must be a PolynomialODE; got str \(or a PolynomialSystem\)"):
        simulate_ode("x", {}, 1.0, 0.1)
