"""NOFRFs from the recursion against their definition from the kernels (Lang & Billings 2005).

``G_n(m) = Y_n(m)/U_n(m)`` with ``Y_n`` from the recursion must equal ``Y_n`` by
definition -- the sum over all input-line tuples of the symmetrised kernel times
``prod U`` (:func:`volterra_sym._spectrum.brute_force_lines`) -- divided by ``U_n``,
itself checked against the plain product over tuples; ``sum_n G_n U_n`` is the
output spectrum.
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from volterra_sym._model import PolynomialODE
from volterra_sym._nofrf import NOFRF, input_power_spectrum, nofrf
from volterra_sym._spectrum import brute_force_lines, periodic_response, sine_lines
from volterra_sym.errors import OrderError, VolterraError

from conftest import D, a, b, c, duffing, g, k, m, quadratic_cubic, u, y, zeta

VALUES = {"m": 1.0, "c": 0.35, "k": 1.2, "b": 0.4, "a": -0.3, "g": 0.25, "zeta": 0.4}


def mixed() -> PolynomialODE:
    """Derivative and input nonlinearities: y'' + zeta y' + k y + b y y' + a y'^3 + g y u + c u'^2 = u + m u'."""
    return PolynomialODE(sp.Eq(D(y, 2) + zeta * D(y) + k * y + b * y * D(y) + a * D(y) ** 3 + g * y * u
                               + c * D(u) ** 2, u + m * D(u)), y, u)


def _values(ode):
    return {p.name: VALUES[p.name] for p in ode.params}


def _table(U: dict, frequency) -> dict:
    closed = {**U, **{tuple(-x for x in l) if isinstance(l, tuple) else -l: np.conj(v) for l, v in U.items()}}
    return {l: (frequency(l), v) for l, v in closed.items()}


CASES = {
    # a periodic input with harmonics 1..3 and phases (integer lines, spacing 0.9 rad/s)
    "periodic": (0.9, sine_lines([0.3, 0.2, 0.1], [0.1, 0.5, -0.3]), lambda l: 0.9 * l),
    # two incommensurate tones (multi-index lines)
    "two tones": ((0.7, 1.9 ** 0.5), {(1, 0): -0.15j, (0, 1): 0.1 + 0.05j}, lambda l: 0.7 * l[0] + 1.9 ** 0.5 * l[1]),
}


def test_input_power_spectrum_is_the_product_over_tuples():
    U = sine_lines([0.3, 0.2, 0.1], [0.1, 0.5, -0.3])
    closed = {**U, **{-r: np.conj(v) for r, v in U.items()}}
    for n in (1, 2, 3, 4):
        want: dict = {}
        for tup in itertools.product(closed, repeat=n):
            want[sum(tup)] = want.get(sum(tup), 0j) + np.prod([closed[l] for l in tup])
        got = input_power_spectrum(U, n)
        assert sorted(got) == sorted(want)
        assert_allclose([got[M] for M in sorted(want)], [want[M] for M in sorted(want)], rtol=1e-13, atol=1e-17)


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.parametrize("make", [quadratic_cubic, mixed], ids=["quadratic_cubic", "mixed"])
def test_nofrfs_from_the_recursion_equal_those_from_the_kernels_by_definition(case, make):
    ode = make()
    Omega, U, frequency = CASES[case]
    result = nofrf(ode, Omega, U, _values(ode), order=4)
    table = _table(U, frequency)
    for n in range(1, 5):
        Yn = brute_force_lines(ode, n, table, _values(ode))
        Un = input_power_spectrum(U, n)
        G_def = {mm: Yn[mm] / Un[mm] for mm in Yn if abs(Un[mm]) > 0}
        assert set(result.G[n]) == set(G_def)
        scale = max(abs(v) for v in G_def.values())
        for mm, want in G_def.items():
            assert_allclose(result.G[n][mm], want, rtol=1e-11, atol=1e-13 * scale, err_msg=f"{case} n={n} m={mm}")


def test_output_is_the_sum_of_nofrfs_times_input_power_spectra():
    ode = quadratic_cubic()
    amps, phases = [0.2, 0.1, 0.05], [0.0, 0.4, 1.0]
    result = nofrf(ode, 0.8, sine_lines(amps, phases), _values(ode), order=5)
    want = periodic_response(ode, 0.8, amps, phases, _values(ode), order=5, harmonics=15)
    got = np.array([result.output(M) for M in range(16)])
    assert_allclose(got, want, rtol=1e-12, atol=1e-15)
    assert_allclose(result.output(2, order=3), sum(
        periodic_response(ode, 0.8, amps, phases, _values(ode), order=3, harmonics=2, per_order=True)[n][2]
        for n in (1, 2, 3)), rtol=1e-12)
    assert result.frequency(3) == pytest.approx(2.4)
    assert np.isnan(result.table(1, [0, 1])[0]) and result.table(1, [1])[0] == result.G[1][1]
    assert result.unresolved() == {n: {} for n in range(1, 6)}
    assert "order=5" in repr(result)


def test_odd_system_has_zero_even_order_nofrfs():
    ode = duffing()
    result = nofrf(ode, 0.6, sine_lines([0.3, 0.1]), {"k": 1.0, "zeta": 0.3, "a": 0.5}, order=4)
    assert all(v == 0 for v in result.G[2].values()) and all(v == 0 for v in result.G[4].values())
    assert result.Y[2] == {} and len(result.G[2]) > 0
    assert all(v != 0 for v in result.G[3].values())


def test_a_line_where_u_n_cancels_is_reported_unresolved():
    # U_2(2) = U(1)^2 + 2 U(3) conj(U(1)) vanishes for U(3) = -U(1)^2 / (2 conj(U(1))), Y_2(2) does not
    U1 = 0.2 - 0.1j
    U = {1: U1, 3: -U1**2 / (2 * np.conj(U1))}
    ode = quadratic_cubic()
    result = nofrf(ode, 0.7, U, _values(ode), order=2)
    assert 2 not in result.G[2] and 2 in result.unresolved()[2]
    assert abs(result.unresolved()[2][2]) > 1e-3 * max(abs(v) for v in result.Y[2].values())


def test_errors_name_the_argument():
    ode = quadratic_cubic()
    with pytest.raises(VolterraError, match="`lines` must be a non-empty mapping"):
        input_power_spectrum([], 2)
    with pytest.raises(OrderError, match="`n` must be a positive integer order"):
        input_power_spectrum({1: 1.0}, 0)
    with pytest.raises(OrderError, match="`order` must be a positive integer order"):
        nofrf(ode, 1.0, {1: 1.0}, _values(ode), order=0)
    result = nofrf(ode, 1.0, {1: 0.1j}, _values(ode), order=2)
    with pytest.raises(OrderError, match="`order` = 3 exceeds the maximum 2"):
        result.output(1, order=3)
    assert isinstance(result, NOFRF)
