"""Multi-tone and periodic inputs of systems (issue 13 on the systems of issue 12): the one recursion in numbers.

Proofs: one tone on one input equals system_harmonic_value (rtol 1e-13); a p = 1 system equals
multitone_value / periodic_response of the same PolynomialODE; the recursion equals the plain sum over
all (2K)^n tone tuples of the symmetrised system kernels (n <= 4) on two_dof with two tones and on a
two-input system with a tone on each input; the p > 3 path (numpy.linalg.solve) equals the adjugate
program; a periodic input equals its tones summed where they coincide; a converged simulation of two_dof
under two commensurate tones (11/7) agrees line by line; every error names its argument.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from volterra_sym import (
    PolynomialODE,
    multitone_lines,
    multitone_value,
    periodic_response,
    system_kernel_value,
)
from volterra_sym._system import PolynomialSystem
from volterra_sym._system_harmonics import system_harmonic_value
from volterra_sym._system_tones import (
    system_multitone_lines,
    system_multitone_value,
    system_periodic_response,
)
from volterra_sym.errors import ModelError, OrderError, VolterraError

DATA = Path(__file__).resolve().parent / "data"
t = sp.Symbol("t")
y, y1, y2, y3, y4, u, u1, u2 = (sp.Function(n)(t) for n in ("y", "y1", "y2", "y3", "y4", "u", "u1", "u2"))
k1, k2, c1, c2, a, b, k, zeta, g = sp.symbols("k1 k2 c1 c2 a b k zeta g")
D = lambda f: f.diff(t)

TWO_DOF = PolynomialSystem(
    [D(D(y1)) + (c1 + c2) * D(y1) - c2 * D(y2) + (k1 + k2) * y1 - k2 * y2 + b * y1**2 + a * (y1 - y2) ** 3 - u,
     D(D(y2)) + c2 * (D(y2) - D(y1)) + k2 * (y2 - y1) + a * (y2 - y1) ** 3],
    [y1, y2], [u])
TWO_DOF_VALUES = {"k1": 1.0, "k2": 0.6, "c1": 0.1, "c2": 0.08, "a": 0.3, "b": 0.2}

TWO_INPUT = PolynomialSystem(
    [D(D(y1)) + zeta * D(y1) + k * y1 - y2 + a * y1**3 - u1,
     D(y2) + y2 - y1 + b * y1 * y2 - u2 + g * y2 * u1],
    [y1, y2], [u1, u2])
TWO_INPUT_VALUES = {"k": 1.1, "zeta": 0.25, "a": 0.3, "b": 0.4, "g": -0.3}


def brute_force(system, tones, values, n):
    """``c_{i,n}(m)`` for every output and ``m``: the sum over all ``(2K)^n`` line tuples of symmetric kernels.

    A line is ``(k, sign)``: frequency ``sign Omega_k`` on input ``j_k`` with
    ``U = -sign j Q_k/2 e^{sign j phi_k}``; the symmetric kernel of a tuple depends only on its
    multiset, so each multiset is evaluated once (by system_kernel_value) and reused.
    """
    lines = [(k, sign) for k in range(len(tones)) for sign in (1, -1)]
    cache, out = {}, {}
    for tup in itertools.product(range(len(lines)), repeat=n):
        key = tuple(sorted(tup))
        if key not in cache:
            J = [tones[lines[r][0]][0] for r in key]
            s = [1j * lines[r][1] * tones[lines[r][0]][1] for r in key]
            cache[key] = np.array([system_kernel_value(system, n, s, values, output=i, inputs=J)
                                   for i in range(system.p)])
        weight = 1.0 + 0j
        m = [0] * len(tones)
        for r in tup:
            kk, sign = lines[r]
            _, _, Q, phi = tones[kk]
            weight *= -sign * 0.5j * Q * np.exp(sign * 1j * phi)
            m[kk] += sign
        out[tuple(m)] = out.get(tuple(m), 0) + weight * cache[key]
    return out


@pytest.mark.parametrize("m", [0, 1, 2, 3])
def test_one_tone_equals_system_harmonic_value(m):
    Om = np.linspace(0.3, 2.2, 9)
    vals = {**TWO_DOF_VALUES, "a": np.array([[0.2], [0.4]])}  # an array parameter broadcasts
    ref = system_harmonic_value(TWO_DOF, Om, 0.3, vals, m=m, order=7)
    got = system_multitone_value(TWO_DOF, [("u", Om, 0.3)], vals, m=(m,), order=7)
    assert got.shape == (2, 2, 9)
    np.testing.assert_allclose(got, ref, rtol=1e-13, atol=1e-13 * np.max(abs(ref)))
    per = system_multitone_value(TWO_DOF, [(0, Om, 0.3)], vals, m=m, order=7, output="y2", per_order=True)
    ref_per = system_harmonic_value(TWO_DOF, Om, 0.3, vals, m=m, order=7, output=1, per_order=True)
    for n in range(1, 8):
        np.testing.assert_allclose(per[n], ref_per[n], rtol=1e-13, atol=1e-16)


def test_single_equation_system_equals_multitone_value():
    expr = D(D(y)) + zeta * D(y) + k * y + b * y * D(y) + a * y**3 - u
    ode, system = PolynomialODE(expr, y, u), PolynomialSystem([expr], [y], [u])
    vals = {"k": 1.0, "zeta": 0.2, "a": 0.5, "b": 0.3}
    Om1, Om2 = np.linspace(0.4, 1.6, 5), np.full(5, 1.3)  # (multitone_value needs equal shapes)
    tones = [("u", Om1, 0.2, 0.3), ("u", Om2, 0.15, -0.7)]
    ref = multitone_lines(ode, [Om1, Om2], [0.2, 0.15], vals, order=7, phases=[0.3, -0.7])
    got = system_multitone_lines(system, tones, vals, order=7)
    assert set(ref) <= {(n, m) for _, n, m in got}  # (the program also drops lines that cancel, e.g. (y y')(0))
    for (_, n, m), value in got.items():
        np.testing.assert_allclose(value, ref.get((n, m), 0), rtol=1e-12, atol=1e-15)
    for m in [(2, -1), (0, 0)]:
        total = sum(ref[(n, m)] for n in range(1, 8) if (n, m) in ref)
        np.testing.assert_allclose(system_multitone_value(system, tones, vals, m=m, order=7, output=0), total,
                                   rtol=1e-12, atol=1e-15)
    one = multitone_value(ode, [Om1, Om2], [0.2, 0.15], vals, m=(1, -2), order=5, phases=[0.3, -0.7], per_order=True)
    got = system_multitone_value(system, tones, vals, m=(1, -2), order=5, output="y", per_order=True)
    for n in range(1, 6):
        np.testing.assert_allclose(got[n], one[n], rtol=1e-12, atol=1e-15)
    ref = periodic_response(ode, 0.9, [0.2, 0.1, 0.05], [0.0, 0.4, 1.0], vals, order=6, harmonics=7)
    got = system_periodic_response(system, 0.9, [0.2, 0.1, 0.05], [0.0, 0.4, 1.0], vals, order=6, harmonics=7,
                                   output="y")
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15)


@pytest.mark.parametrize("system, values, tones", [
    (TWO_DOF, TWO_DOF_VALUES, [(0, 0.7, 0.3, 0.2), (0, 1.3, 0.25, -0.5)]),
    (TWO_INPUT, TWO_INPUT_VALUES, [(0, 0.8, 0.3, 0.4), (1, 1.7, 0.5, 0.0)]),
], ids=["two_dof", "two_input"])
def test_recursion_equals_brute_force_over_tone_tuples(system, values, tones):
    lines = system_multitone_lines(system, tones, values, order=4)
    for n in range(1, 5):
        ref = brute_force(system, tones, values, n)
        assert {m for _, order, m in lines if order == n} == set(ref)
        for m, value in ref.items():
            got = np.array([lines[(i, n, m)] for i in range(system.p)])
            np.testing.assert_allclose(got, value, rtol=1e-11, atol=1e-14 * max(1.0, np.max(abs(value))))
    got = system_multitone_value(system, tones, values, m=(2, -1), order=4, per_order=True)
    np.testing.assert_allclose(got[3], np.array([lines[(i, 3, (2, -1))] for i in range(system.p)]), rtol=1e-14)
    assert np.all(got[2] == 0) and np.all(got[4] == 0)  # (2, -1) has the parity of odd orders only


def test_more_than_three_outputs_solve_numerically():
    """p = 4 (numpy.linalg.solve) equals the adjugate/determinant program of system_harmonic_value."""
    chain = PolynomialSystem(
        [D(D(y1)) + zeta * D(y1) + 2 * y1 - y2 + b * y1**2 - u,
         D(y2) + 2 * y2 - y1 - y3 + a * y2**3,
         D(y3) + 2 * y3 - y2 - y4,
         D(y4) + y4 - y3 + b * y4 * y1],
        [y1, y2, y3, y4], [u])
    vals = {"zeta": 0.3, "a": 0.4, "b": 0.5}
    Om = np.linspace(0.2, 2.0, 6)
    for m in (0, 1, 2, 3):
        ref = system_harmonic_value(chain, Om, 0.4, vals, m=m, order=5)
        got = system_multitone_value(chain, [("u", Om, 0.4)], vals, m=m, order=5)
        np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15)


def test_periodic_input_equals_its_tones_summed_where_they_coincide():
    """Two inputs with harmonics 1..2 and 1: the line M is the sum of the tone lines with sum_r r m_r = M."""
    Om, A, B, phA = np.array([0.6, 1.1]), [0.3, 0.2], [0.25], [0.5, -0.3]
    got = system_periodic_response(TWO_INPUT, Om, {"u1": A, 1: B}, {"u1": phA}, TWO_INPUT_VALUES, order=5,
                                   harmonics=4)
    tones = [("u1", Om, A[0], phA[0]), ("u1", 2 * Om, A[1], phA[1]), ("u2", Om, B[0])]
    ref = np.zeros((2, 2, 5), complex)
    for (i, n, m), value in system_multitone_lines(TWO_INPUT, tones, TWO_INPUT_VALUES, order=5).items():
        M = m[0] + 2 * m[1] + m[2]
        if 0 <= M <= 4:
            ref[i, :, M] += value
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-15)
    per = system_periodic_response(TWO_INPUT, Om, {"u1": A, 1: B}, None, TWO_INPUT_VALUES, order=3, harmonics=8,
                                   per_order=True, output=0)
    assert np.all(per[2][..., 5:] == 0) and np.all(per[2][..., 4] != 0)  # order 2 reaches M <= 2 * 2


def test_two_tones_agree_with_a_converged_simulation_line_by_line():
    """two_dof under Omega2/Omega1 = 11/7 (tests/data/make_two_dof_two_tone_reference.py): each line
    (m1, m2) is the harmonic 7 m1 + 11 m2 of the common fundamental; the truncation error falls by more
    than 3x per two orders (about 50x from order 5 on) and order 9 agrees to 5e-7."""
    ref = np.load(DATA / "two_dof_two_tone_reference.npz")
    vals = {name: float(ref[name]) for name in TWO_DOF_VALUES}
    w0 = float(ref["w0"])
    assert np.all(ref["periodicity"] < 1e-11)
    tones = [("u", 7 * w0, float(ref["Q1"])), ("u", 11 * w0, float(ref["Q2"]))]
    lines = system_multitone_lines(TWO_DOF, tones, vals, order=9)
    checked = [(1, 0), (0, 1), (2, 0), (1, 1), (1, -1), (2, -1), (-1, 2), (0, 0), (3, 0)]
    errors = np.zeros((4, len(checked), 2))
    for r, order in enumerate((3, 5, 7, 9)):
        for q, m in enumerate(checked):
            M = 7 * m[0] + 11 * m[1]
            sim = ref["c"][:, abs(M)] if M >= 0 else np.conj(ref["c"][:, -M])
            series = np.array([sum(v for (i, n, mm), v in lines.items() if i == out and mm == m and n <= order)
                               for out in (0, 1)])
            errors[r, q] = abs(series - sim) / abs(sim)
    assert np.all(errors[1:] < errors[:-1] / 3) and np.all(errors[-1] < errors[1] / 300)
    assert np.all(errors[-1] < 5e-7)


def test_errors_name_their_argument():
    tone = [("u", 0.7, 0.1)]
    with pytest.raises(ModelError, match="`system` must be a PolynomialSystem"):
        system_multitone_value(PolynomialODE(D(D(y)) + D(y) + y + y**3 - u, y, u), tone, {}, m=1, order=3)
    with pytest.raises(OrderError, match="`order`"):
        system_multitone_value(TWO_DOF, tone, TWO_DOF_VALUES, m=1, order=0)
    with pytest.raises(VolterraError, match="`tones` must be a non-empty sequence"):
        system_multitone_lines(TWO_DOF, [], TWO_DOF_VALUES, order=2)
    with pytest.raises(OrderError, match="`tones` holds 7 tones; at most 6"):
        system_multitone_lines(TWO_DOF, tone * 7, TWO_DOF_VALUES, order=2)
    with pytest.raises(VolterraError, match=r"`tones\[1\]` must be \(input, Omega_k, Q_k\)"):
        system_multitone_lines(TWO_DOF, [tone[0], (0, 1.0)], TWO_DOF_VALUES, order=2)
    with pytest.raises(OrderError, match=r"`tones\[0\]\[0\]` must be an input index 0..0 or one of the names u"):
        system_multitone_lines(TWO_DOF, [("v", 0.7, 0.1)], TWO_DOF_VALUES, order=2)
    with pytest.raises(VolterraError, match=r"`tones\[0\]\[1\]` must be real \(a frequency in rad/s\)"):
        system_multitone_lines(TWO_DOF, [("u", 0.7j, 0.1)], TWO_DOF_VALUES, order=2)
    with pytest.raises(VolterraError, match=r"`tones\[0\]\[3\]` must be real \(a phase in rad\)"):
        system_multitone_lines(TWO_DOF, [("u", 0.7, 0.1, "x")], TWO_DOF_VALUES, order=2)
    with pytest.raises(OrderError, match="`m` must be a tuple of 2 integers"):
        system_multitone_value(TWO_DOF, tone * 2, TWO_DOF_VALUES, m=(1,), order=2)
    with pytest.raises(OrderError, match="`output` must be an output index 0..1 or a name in"):
        system_multitone_value(TWO_DOF, tone, TWO_DOF_VALUES, m=1, order=2, output="y3")
    with pytest.raises(VolterraError, match=r"`values\['a'\]` must be real"):
        system_multitone_value(TWO_DOF, tone, {**TWO_DOF_VALUES, "a": 0.3 + 0.1j}, m=1, order=2)
    with pytest.raises(ModelError, match="unknown parameter .zeta."):
        system_multitone_value(TWO_DOF, tone, {**TWO_DOF_VALUES, "zeta": 1.0}, m=1, order=2)


def test_periodic_errors_name_their_argument():
    call = lambda system, amps, phases=None, **kw: system_periodic_response(
        system, kw.pop("Omega", 0.7), amps, phases, kw.pop("values", TWO_INPUT_VALUES), order=2,
        harmonics=kw.pop("harmonics", 2), **kw)
    with pytest.raises(ModelError, match="`system` must be a PolynomialSystem"):
        call("two_dof", [0.1])
    with pytest.raises(OrderError, match="`harmonics` must be a non-negative integer"):
        call(TWO_INPUT, {"u1": [0.1]}, harmonics=-1)
    with pytest.raises(VolterraError, match="`Omega` must be real"):
        call(TWO_INPUT, {"u1": [0.1]}, Omega=1j)
    with pytest.raises(VolterraError, match=r"`amplitudes` must be a mapping \{input: sequence of harmonics"):
        call(TWO_INPUT, [0.1, 0.2])
    with pytest.raises(VolterraError, match="`amplitudes` must give a non-empty sequence .* for input u2"):
        call(TWO_INPUT, {"u2": []})
    with pytest.raises(OrderError, match=r"`amplitudes\['u3'\]` must be an input index"):
        call(TWO_INPUT, {"u3": [0.1]})
    with pytest.raises(VolterraError, match=r"`amplitudes\[u1\]\[1\]` must be real"):
        call(TWO_INPUT, {"u1": [0.1, 0.2j]})
    with pytest.raises(VolterraError, match="`phases` must hold one phase per amplitude of input u1 \\(2\\); got 1"):
        call(TWO_INPUT, {"u1": [0.1, 0.2]}, {"u1": [0.0]})
    with pytest.raises(VolterraError, match="`phases` must hold one phase per amplitude of input u2 \\(0\\)"):
        call(TWO_INPUT, {"u1": [0.1]}, {"u2": [0.0]})
    with pytest.raises(OrderError, match="`output`"):
        call(TWO_INPUT, {"u1": [0.1]}, output=2)
