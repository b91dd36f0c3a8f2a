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
from conftest import D, a, b, c, duffing, g, k, m, quadratic_cubic, u, y, zeta
from numpy.testing import assert_allclose

from volterra_sym._model import PolynomialODE
from volterra_sym._nofrf import NOFRF, band_lines, input_power_spectrum, nofrf
from volterra_sym._spectrum import (
    brute_force_lines,
    output_frequencies,
    output_frequency_bands,
    periodic_response,
    sine_lines,
)
from volterra_sym.errors import OrderError, VolterraError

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


# --------------------------------------------------- a band-limited continuous spectrum on a grid
BAND, TAU = (0.5, 1.5), 0.7


def _density(w):
    """``U(jw) = sin^2(pi (w - a)/(b - a)) e^{-j w tau}`` on the band (zero with its slope at the edges)."""
    w = np.asarray(w, dtype=float)
    a_, b_ = BAND
    return np.where((w >= a_) & (w <= b_), np.sin(np.pi * (w - a_) / (b_ - a_)) ** 2 * np.exp(-1j * w * TAU), 0)


def _continuous_G2(ode, values, w):
    """``G_2(jw)`` of the continuous spectrum: the ratio of the two convolution integrals, by quadrature."""
    from scipy.integrate import quad

    from volterra_sym import kernel
    from volterra_sym._model import s_symbols

    s1, s2 = s_symbols(2)
    block = sp.lambdify((s1, s2), kernel(ode, 2).subs({sp.Symbol(n): v for n, v in values.items()}))
    H2 = lambda x, z: (block(1j * x, 1j * z) + block(1j * z, 1j * x)) / 2
    U = lambda x: _density(x) if x > 0 else np.conj(_density(-x))
    def integral(f, lo, hi):
        re_, im_ = (quad(lambda x, part=part: part(f(x)), lo, hi, epsabs=1e-15, epsrel=1e-13)[0]
                    for part in (np.real, np.imag))
        return re_ + 1j * im_

    a_, b_ = BAND
    num = den = 0j
    for lo, hi in [(max(a_, w - b_), min(b_, w - a_)), (max(a_, w + a_), min(b_, w + b_)),
                   (max(-b_, w - b_), min(-a_, w - a_)), (max(-b_, w + a_), min(-a_, w + b_))]:
        if hi > lo:  # the pieces of the line x + z = w with |x| and |z| in the band
            num += integral(lambda x: H2(x, w - x) * U(x) * U(w - x), lo, hi)
            den += integral(lambda x: U(x) * U(w - x), lo, hi)
    return num / den


@pytest.mark.parametrize("w", [0.0, 0.5, 2.0])
def test_a_sampled_band_spectrum_converges_to_the_continuous_nofrf(w):
    from conftest import helmholtz

    ode, values = helmholtz(), {"zeta": 0.4, "k": 1.0, "b": 0.6}
    ref = _continuous_G2(ode, values, w)
    errors = []
    for dw in (0.05, 0.025, 0.0125):
        G = nofrf(ode, dw, band_lines(_density, BAND, dw), values, order=2).G[2]
        errors.append(abs(G[round(w / dw)] - ref) / abs(ref))
    # the discretisation error of the input falls like dw^4 (dw^6 on these sum-band lines, measured)
    assert errors[0] / errors[1] > 14 and errors[1] / errors[2] > 14
    assert errors[2] < 5e-7


def test_band_lines_and_output_frequency_bands():
    lines = band_lines(_density, BAND, 0.1)
    assert sorted(lines) == list(range(5, 16)) and abs(lines[5]) < 1e-30  # the edges: U = 0
    assert_allclose(lines[10], _density(1.0) * 0.1 / (2 * np.pi), rtol=1e-14)
    # Lang & Billings: the order-n output bands hold exactly the grid lines order n reaches
    grid = band_lines(lambda x: np.ones_like(x), BAND, 0.1)
    for n in range(1, 5):
        bands = output_frequency_bands(BAND, n)
        reach = [M for M in output_frequencies(grid, n) if M >= 0]
        inside = [M for M in range(16 * n) if any(lo - 1e-9 <= M * 0.1 <= hi + 1e-9 for lo, hi in bands)]
        assert reach == inside, n
    assert output_frequency_bands((1.0, 1.2), 2) == [(0.0, 0.19999999999999996), (2.0, 2.4)]
    assert output_frequency_bands((1.0, 3.0), 2) == [(0.0, 6.0)]
    with pytest.raises(VolterraError, match="`band` must be a pair"):
        output_frequency_bands((2.0, 1.0), 2)
    with pytest.raises(VolterraError, match="`band` must be a pair"):
        band_lines(_density, (0.5,), 0.1)
    with pytest.raises(VolterraError, match="must be multiples of `spacing`"):
        band_lines(_density, BAND, 0.3)
