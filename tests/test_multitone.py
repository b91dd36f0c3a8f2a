"""The multi-tone recursion against the definition, the single tone, phases, and its closed forms.

* numerically: ``c_n(m)`` of the multi-index recursion equals the brute-force sum over
  all ``(2K)^n`` tone tuples of the symmetrised kernels times ``prod U`` (``n <= 5``,
  ``K = 2, 3``, a quadratic + cubic oscillator and one with derivative and input
  nonlinearities, at random points, ``rtol = 1e-12``);
* ``K = 1`` reproduces :func:`volterra_sym.harmonic_value` bit for bit on every
  derivation's ODE;
* phases: ``c(m; phi) = c(m; 0) e^{j m.phi}`` and the brute force with phases agree;
* symbolically: :class:`MultitoneSeries` expanded equals the brute force for ``n <= 3``.
"""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from conftest import D, a, b, c, g, k, m, quadratic_cubic, u, y, zeta
from numpy.testing import assert_allclose

from volterra_sym import harmonic_value, kernel, symmetrize
from volterra_sym._model import PolynomialODE, S, s_symbols
from volterra_sym._multitone import (
    MAX_TONES,
    multitone_lines,
    multitone_program,
    multitone_series,
    multitone_value,
    tone_frequency,
    tone_lines,
    tone_symbols,
)
from volterra_sym._simulate import simulate_system
from volterra_sym._spectrum import (
    brute_force_lines,
    line_spectrum,
    output_frequencies,
    periodic_response,
    sine_lines,
)
from volterra_sym._symbols import inverse_symbol
from volterra_sym.codegen import load_derivation
from volterra_sym.errors import ModelError, OrderError, VolterraError

DERIVATIONS = Path(__file__).resolve().parents[1] / "derivations"


def mixed() -> PolynomialODE:
    """Derivative and input nonlinearities: y'' + zeta y' + k y + b y y' + a y'^3 + g y u + c u'^2 = u + m u'."""
    return PolynomialODE(sp.Eq(D(y, 2) + zeta * D(y) + k * y + b * y * D(y) + a * D(y) ** 3 + g * y * u
                               + c * D(u) ** 2, u + m * D(u)), y, u)


ODES = {"quadratic_cubic": quadratic_cubic, "mixed": mixed}


def random_values(ode: PolynomialODE, rng) -> dict:
    """Parameters of a well-damped, non-resonant oscillator (m, k near 1, zeta near 0.4)."""
    base = {"m": 1.0, "k": 1.0, "zeta": 0.4, "c": 0.3}
    return {p.name: base.get(p.name, 0.0) + rng.uniform(0.1, 0.4) * (1 if p.name in base else rng.choice([-1, 1]))
            for p in ode.params}


def tone_line_table(Omegas, Qs, phases=None) -> dict:
    """``+-e_k -> (+-Omega_k, U(+-e_k))`` with ``U(+e_k) = -j Q_k/2 e^{j phi_k}``."""
    K = len(Omegas)
    phases = [0.0] * K if phases is None else phases
    out = {}
    for e in tone_lines(K):
        kk = next(i for i, x in enumerate(e) if x)
        U = -0.5j * Qs[kk] * np.exp(1j * phases[kk])
        out[e] = (e[kk] * Omegas[kk], U if e[kk] > 0 else np.conj(U))
    return out


@pytest.mark.parametrize("name", sorted(ODES))
@pytest.mark.parametrize("K", [2, 3])
def test_recursion_equals_brute_force_over_all_tone_tuples(name, K):
    ode = ODES[name]()
    rng = np.random.default_rng(10 * K + len(name))
    values = random_values(ode, rng)
    Omegas = list(rng.uniform(0.3, 2.5, K))
    Qs = list(rng.uniform(0.2, 0.8, K))
    rec = multitone_lines(ode, Omegas, Qs, values, order=5)
    lines = tone_line_table(Omegas, Qs)
    for n in range(1, 6):
        brute = brute_force_lines(ode, n, lines, values)
        scale = max(abs(v) for v in brute.values())
        assert scale > 0
        ms = set(brute) | {mm for (nn, mm) in rec if nn == n}
        got = np.array([rec.get((n, mm), 0j) for mm in sorted(ms)])
        want = np.array([brute.get(mm, 0j) for mm in sorted(ms)])
        assert_allclose(got, want, rtol=1e-12, atol=1e-13 * scale, err_msg=f"{name}, K={K}, n={n}")
        # the program without conjugate symmetry gives the same numbers
        mm = max(ms)
        assert_allclose(multitone_value(ode, Omegas, Qs, values, m=mm, order=n, per_order=True)[n],
                        brute.get(mm, 0j), rtol=1e-12, atol=1e-13 * scale)


def _derivation_cases():
    """The single-equation derivations (systems have their own multi-tone path, tests/test_system_tones.py)."""
    names = sorted(p.name for p in DERIVATIONS.glob("*.py") if not p.name.startswith("_"))
    return [n for n in names if isinstance(load_derivation(DERIVATIONS / n).ode, PolynomialODE)]


@pytest.mark.parametrize("filename", _derivation_cases())
def test_one_tone_is_bit_identical_to_the_single_tone_engine(filename):
    ode = load_derivation(DERIVATIONS / filename).ode
    rng = np.random.default_rng(len(filename))
    # real values the model accepts: every parameter near 1 (an equilibrium offset y_e near 1 too)
    values = {p.name: 1.0 + rng.uniform(-0.2, 0.2) for p in ode.params}
    Omega = np.linspace(0.3, 2.0, 5)
    Q = 0.5
    for mm in range(8):
        single = harmonic_value(ode, values, Omega, Q, m=mm, order=7, per_order=True)
        multi = multitone_value(ode, [Omega], [Q], values, m=(mm,), order=7, per_order=True)
        for n in range(1, 8):
            assert np.array_equal(np.asarray(single[n]), np.asarray(multi[n])), (filename, n, mm)
    assert any(np.any(np.asarray(v) != 0) for v in single.values())


def test_phases_shift_every_line_by_exp_j_m_phi_and_match_the_brute_force():
    ode = quadratic_cubic()
    rng = np.random.default_rng(3)
    values = random_values(ode, rng)
    Omegas, Qs, phases = [0.7, 1.9], [0.5, 0.3], [0.4, -1.1]
    plain = multitone_lines(ode, Omegas, Qs, values, order=4)
    shifted = multitone_lines(ode, Omegas, Qs, values, order=4, phases=phases)
    lines = tone_line_table(Omegas, Qs, phases)
    for n in range(1, 5):
        brute = brute_force_lines(ode, n, lines, values)
        for mm, want in brute.items():
            factor = np.exp(1j * np.dot(mm, phases))
            assert_allclose(shifted.get((n, mm), 0j), want, rtol=1e-12, atol=1e-15)
            assert_allclose(plain.get((n, mm), 0j) * factor, want, rtol=1e-12, atol=1e-15)
    one = multitone_value(ode, Omegas, Qs, values, m=(2, -1), order=4, phases=phases)
    assert_allclose(one, sum(shifted.get((n, (2, -1)), 0j) for n in range(1, 5)), rtol=1e-13)


def _symbolic_brute_force(ode: PolynomialODE, K: int, n: int) -> dict:
    """``c_n(m)`` as the expanded sum over the ``(2K)^n`` tuples of the symbolic symmetric kernel."""
    omegas, amps = tone_symbols(K)
    svars = s_symbols(n)
    sym = symmetrize(kernel(ode, n), svars)
    inverse = {}
    for mm in itertools.product(range(-n, n + 1), repeat=K):
        if sum(map(abs, mm)) <= n:
            inverse[sp.expand(ode.L.subs(S, sp.I * tone_frequency(mm, omegas)))] = inverse_symbol(mm)

    def to_g(e):
        return inverse[sp.expand(e.base)] ** (-e.exp) if sp.expand(e.base) in inverse else e

    out: dict = {}
    for tup in itertools.product(tone_lines(K), repeat=n):
        ks = [next(i for i, x in enumerate(e) if x) for e in tup]
        val = sym.xreplace({s: sp.I * e[kk] * omegas[kk] for s, e, kk in zip(svars, tup, ks)})
        val = val.replace(lambda e: isinstance(e, sp.Pow) and e.exp.is_Integer and e.exp < 0, to_g)
        weight = sp.Mul(*(-e[kk] * sp.I * amps[kk] / 2 for e, kk in zip(tup, ks)))
        mm = tuple(map(sum, zip(*tup)))
        out[mm] = out.get(mm, 0) + val * weight
    return {mm: sp.expand(v) for mm, v in out.items()}


@pytest.mark.parametrize("name", sorted(ODES))
def test_closed_forms_equal_the_symbolic_brute_force(name):
    ode = ODES[name]()
    series = multitone_series(ode, 2, 3)
    assert "2 tones" in repr(series)
    for n in range(1, 4):
        brute = _symbolic_brute_force(ode, 2, n)
        for mm, want in brute.items():
            got = series.contribution(n, mm, form="expanded")
            assert sp.expand(got - want) == 0, (name, n, mm)
    # the nested form is the same function (numerically, at a point)
    point = {s: sp.Rational(v) for s, v in zip((*tone_symbols(2)[0], *tone_symbols(2)[1]),
                                                ("7/10", "19/10", "1/2", "3/10"))}
    point.update({p: sp.Rational(3, 10) + i * sp.Rational(1, 10) for i, p in enumerate(ode.params)})
    nested = series.contribution(3, (2, -1)).xreplace(point)
    expanded = series.contribution(3, (2, -1), "expanded").xreplace(
        {**point, **{s: v.xreplace(point) for s, v in series.inverses.items()}})
    assert sp.simplify(nested - expanded) == 0 and nested != 0
    assert series.contribution(2, (1, 0)) == 0  # parity: order 2 has no line at e_1
    assert series.total((1, 0), form="nested") == series.contribution(1, (1, 0)) + series.contribution(3, (1, 0))


def test_program_lines_follow_the_order_parity_and_size():
    prog = multitone_program(quadratic_cubic(), 2, 3)
    for n, mm in prog.outputs:
        assert sum(map(abs, mm)) <= n and (n - sum(map(abs, mm))) % 2 == 0


def test_errors_name_the_argument():
    ode = quadratic_cubic()
    vals = {"m": 1, "c": 0.3, "k": 1, "b": 0.1, "a": 0.1}
    with pytest.raises(OrderError, match="`m` must be a tuple of 2 integers"):
        multitone_value(ode, [1.0, 2.0], [0.1, 0.1], vals, m=1, order=3)
    with pytest.raises(OrderError, match=f"`tones` must be at most {MAX_TONES}"):
        multitone_program(ode, MAX_TONES + 1, 2)
    with pytest.raises(OrderError, match="`tones` must be a positive number of tones"):
        multitone_program(ode, 0, 2)
    with pytest.raises(VolterraError, match="`Qs` must be a sequence of 2 values"):
        multitone_value(ode, [1.0, 2.0], [0.1], vals, m=(1, 0), order=3)
    with pytest.raises(VolterraError, match=r"`phases\[1\]` must be real"):
        multitone_lines(ode, [1.0, 2.0], [0.1, 0.1], vals, order=3, phases=[0.0, 1j])
    with pytest.raises(OrderError, match="`form` must be 'nested' or 'expanded'"):
        multitone_series(ode, 2, 2).contribution(1, (1, 0), form="H1")
    with pytest.raises(OrderError, match="`n` = 6: the expanded form is limited"):
        multitone_series(ode, 1, 6).contribution(6, (0,), form="expanded")
    Omega1 = sp.Symbol("Omega1")
    bad = PolynomialODE(D(y, 2) + Omega1 * D(y) + y + a * y**3 - u, y, u)
    with pytest.raises(ModelError, match="'Omega1' is reserved for the 2-tone forcing"):
        multitone_program(bad, 2, 1)


# ----------------------------------------------------------------- periodic (commensurate) inputs
def helmholtz_duffing() -> PolynomialODE:
    return PolynomialODE(D(y, 2) + zeta * D(y) + k * y + b * y**2 + a * y**3 - u, y, u)


HD_VALUES = {"zeta": 0.4, "k": 1.0, "b": 0.5, "a": 0.8}
FIN = {"Omega": 0.8, "amplitudes": [0.06, 0.03, 0.02], "phases": [0.0, 0.7, -1.2]}


def _fin_rhs(t, x, A, ph, Om):
    uu = sum(Ar * np.sin(r * Om * t + p) for r, (Ar, p) in enumerate(zip(A, ph), start=1))
    return [x[1], uu - 0.4 * x[1] - x[0] - 0.5 * x[0] ** 2 - 0.8 * x[0] ** 3]


def test_periodic_response_as_summed_tones_equals_the_recursion_on_harmonic_lines():
    ode = helmholtz_duffing()
    kw = {"order": 5, "harmonics": 12, "per_order": True}
    lines = periodic_response(ode, FIN["Omega"], FIN["amplitudes"], FIN["phases"], HD_VALUES, **kw)
    tones = periodic_response(ode, FIN["Omega"], FIN["amplitudes"], FIN["phases"], HD_VALUES, method="tones", **kw)
    for n in range(1, 6):
        scale = np.max(np.abs(lines[n]))
        assert scale > 0
        assert_allclose(tones[n], lines[n], rtol=1e-12, atol=1e-13 * scale)
    # at order 3 the line at 3 Omega sums the 3-tone lines (3,0,0), (0,0,1) and (-1,2,0)
    raw = multitone_lines(ode, [0.8, 1.6, 2.4], FIN["amplitudes"], HD_VALUES, order=3, phases=FIN["phases"])
    at3 = [v for (n, mm), v in raw.items() if n == 3 and mm[0] + 2 * mm[1] + 3 * mm[2] == 3]
    assert len(at3) == 3
    assert_allclose(sum(at3), lines[3][3], rtol=1e-12)


def test_periodic_response_recursion_equals_brute_force_on_the_lines():
    ode = mixed()
    values = random_values(ode, np.random.default_rng(5))
    U = sine_lines([0.3, 0.2, 0.1], [0.1, 0.5, -0.3])
    table = {r: (r * 0.9, U[r]) for r in U} | {-r: (-r * 0.9, np.conj(U[r])) for r in U}
    rec = line_spectrum(ode, 0.9, U, values, order=4)
    for n in range(1, 5):
        brute = brute_force_lines(ode, n, table, values)
        scale = max(abs(v) for v in brute.values())
        for M, want in brute.items():
            assert_allclose(rec.get((n, M), 0j), want, rtol=1e-12, atol=1e-13 * scale)


def test_periodic_response_matches_a_converged_simulation_and_the_truncation_falls_like_A8():
    ode = helmholtz_duffing()
    errors = {}
    for s in (1.0, 0.5):
        A = [s * x for x in FIN["amplitudes"]]
        sim = simulate_system(_fin_rhs, 2, FIN["Omega"], decay_rate=0.2, harmonics=8,
                              args=(A, FIN["phases"], FIN["Omega"]), samples_per_period=128)
        assert sim.ok
        c9 = periodic_response(ode, FIN["Omega"], A, FIN["phases"], HD_VALUES, order=9, harmonics=8)
        c7 = periodic_response(ode, FIN["Omega"], A, FIN["phases"], HD_VALUES, order=7, harmonics=8)
        errors[s] = np.max(np.abs(c7 - sim.c))
        if s == 0.5:
            assert_allclose(c9, sim.c, rtol=0, atol=1e-11)  # |c(1)| ~ 3e-2
    # the first omitted order of c7 is 8 (the quadratic term feeds every order): error ~ A^8
    assert 2**7 < errors[1.0] / errors[0.5] < 2**9


@pytest.mark.parametrize("R", [1, 2, 3])
def test_output_frequencies_are_the_support_of_the_computed_lines(R):
    ode = helmholtz_duffing()
    U = sine_lines([0.3] * R)
    c = line_spectrum(ode, 0.7, U, HD_VALUES, order=5)
    for n in range(1, 6):
        support = sorted(M for (nn, M), v in c.items() if nn == n and abs(v) > 0)
        # one tone: -n, -n+2, .., n; harmonics 1..R: every integer of [-nR, nR] (but 0 at order 1)
        want = [M for M in range(-R * n, R * n + 1) if ((M - n) % 2 == 0 if R == 1 else (n > 1 or M != 0))]
        assert support == output_frequencies(range(1, R + 1), n, ode) == want


def test_output_frequencies_of_an_odd_system_keep_the_parity():
    ode = load_derivation(DERIVATIONS / "duffing.py").ode  # odd: y'' + zeta y' + k y + a y^3 = u
    vals = {"k": 1.0, "zeta": 0.3, "a": 0.5}
    # a fin forcing with harmonics 1 and 3 only: every order is odd, every output harmonic odd
    c = line_spectrum(ode, 0.6, {1: 0.2j, 3: 0.05}, vals, order=7)
    for n in range(1, 8):
        support = sorted(M for (nn, M), v in c.items() if nn == n and abs(v) > 0)
        assert support == output_frequencies([1, 3], n, ode)
        assert all(M % 2 for M in support) and (support == []) == (n % 2 == 0)
    # two tones: order n reaches the multi-indices with |m|_1 <= n of n's parity, none at even n
    rec = multitone_lines(ode, [0.6, 1.7], [0.3, 0.2], vals, order=5)
    for n in range(1, 6):
        support = sorted(mm for (nn, mm), v in rec.items() if nn == n and abs(v) > 0)
        want = output_frequencies(tone_lines(2), n, ode)
        assert support == want
        assert want == ([] if n % 2 == 0 else sorted(mm for mm in itertools.product(range(-n, n + 1), repeat=2)
                                                     if sum(map(abs, mm)) <= n and (n - sum(map(abs, mm))) % 2 == 0))


def test_spectrum_errors_name_the_argument():
    ode = helmholtz_duffing()
    with pytest.raises(VolterraError, match="`lines` must be a non-empty mapping"):
        line_spectrum(ode, 1.0, {}, HD_VALUES, order=2)
    with pytest.raises(VolterraError, match="`lines` has a line at harmonic 0"):
        line_spectrum(ode, 1.0, {0: 1.0}, HD_VALUES, order=2)
    with pytest.raises(OrderError, match="`lines` must be keyed by integer harmonics"):
        line_spectrum(ode, 1.0, {1.5: 1.0}, HD_VALUES, order=2)
    with pytest.raises(VolterraError, match="`Omega` must hold one frequency per tone"):
        line_spectrum(ode, 1.0, {(1, 0): 1.0, (0, 1): 1.0}, HD_VALUES, order=2)
    with pytest.raises(OrderError, match="`lines` mixes harmonics of different kinds"):
        line_spectrum(ode, 1.0, {1: 1.0, (0, 1): 1.0}, HD_VALUES, order=2)
    with pytest.raises(VolterraError, match=r"`amplitudes\[1\]` must be a finite real number"):
        sine_lines([0.1, 0.2j])
    with pytest.raises(VolterraError, match="`values` must be real"):
        line_spectrum(ode, 1.0, {1: 1.0}, {**HD_VALUES, "b": 0.5j}, order=2)
    with pytest.raises(VolterraError, match="`phases` must hold one phase per amplitude"):
        periodic_response(ode, 1.0, [0.1, 0.2], [0.0], HD_VALUES, order=2, harmonics=2)
    with pytest.raises(VolterraError, match="`method` must be 'lines' or 'tones'"):
        periodic_response(ode, 1.0, [0.1], None, HD_VALUES, order=2, harmonics=2, method="fft")
    with pytest.raises(OrderError, match="`harmonics` must be a non-negative integer"):
        periodic_response(ode, 1.0, [0.1], None, HD_VALUES, order=2, harmonics=-1)
    # input frequencies in rad/s: the n-fold sums of +-1.0, +-2.7
    assert output_frequencies([1.0, 2.7], 2) == [-5.4, -3.7, -2.0, -1.7, 0.0, 1.7, 2.0, 3.7, 5.4]
    assert output_frequencies([1.0, 2.7], 2, load_derivation(DERIVATIONS / "duffing.py").ode) == []
    with pytest.raises(VolterraError, match="`lines` must be a finite real number"):
        output_frequencies([1.0, 2j], 2)
    with pytest.raises(VolterraError, match="`lines` must be a non-empty iterable"):
        output_frequencies([], 2)
    with pytest.raises(OrderError, match="`n` must be a positive integer order"):
        output_frequencies([1], 0)
    with pytest.raises(OrderError, match="`n` = 5 with 12 lines needs"):
        brute_force_lines(ode, 5, {r: (r, 1.0) for r in range(-6, 7) if r}, HD_VALUES)
