"""The one public face (issue 21, items 2-3): Forcing, model-first calls for equations and systems.

The face dispatches to the engines; these tests pin that it returns their numbers for
every model and forcing kind, that its conventions hold (phase, negative harmonics,
``c(0)`` with the equilibrium), and that every wave-2 name still works with a
DeprecationWarning naming the new call.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
import sympy as sp

import volterra_sym as vs
from volterra_sym import Forcing, PolynomialODE, PolynomialSystem
from volterra_sym._deprecated import DEPRECATED, SUPPORTING
from volterra_sym._harmonics import HarmonicSeries, harmonic_value as engine_value
from volterra_sym._multitone import MultitoneSeries, multitone_value
from volterra_sym._spectrum import output_frequencies as engine_lines, periodic_response
from volterra_sym._system_harmonics import SystemHarmonicSeries, system_harmonic_value
from volterra_sym._system_probing import system_kernel, system_kernel_value
from volterra_sym._system_tones import system_multitone_value, system_periodic_response

t = sp.Symbol("t")
y, u, y1, y2, u1, u2 = (sp.Function(n)(t) for n in ("y", "u", "y1", "y2", "u1", "u2"))
k, zeta, a, b, c = sp.symbols("k zeta a b c")
ODE = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 + b * y**2 - u, y, u)
VALUES = {"k": 1.0, "zeta": 0.15, "a": 0.2, "b": 0.1}
SYSTEM = PolynomialSystem([y1.diff(t) + c * y1 + a * y1**3 - u1, y2.diff(t) + y2 - y1 + b * y1 * y2 - u2],
                          [y1, y2], [u1, u2])
SYSTEM_VALUES = {"c": 1.0, "a": 0.2, "b": 0.3}
WELL = PolynomialODE(y.diff(t, 2) + 0.3 * y.diff(t) - y + y**3 - u, y, u, about=1)
TOL = dict(rtol=1e-12, atol=1e-15)


def test_the_root_holds_at_most_35_names_and_each_resolves():
    assert len(vs.__all__) <= 35 and len(set(vs.__all__)) == len(vs.__all__)
    for name in vs.__all__:
        assert getattr(vs, name) is not None
    assert dir(vs) == sorted(vs.__all__)


@pytest.mark.parametrize("name", sorted(DEPRECATED))
def test_each_wave2_name_still_imports_with_a_warning_naming_the_new_call(name):
    module, attr, new = DEPRECATED[name]
    with pytest.warns(DeprecationWarning, match=rf"volterra_sym\.{name} is deprecated; use "):
        obj = getattr(vs, name)
    assert callable(obj) and new.split("(")[0] in {n for n in vs.__all__} | {"volterra_sym.balance.HarmonicBalance"}


@pytest.mark.parametrize("name", sorted(SUPPORTING))
def test_supporting_names_import_without_a_warning(name):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert getattr(vs, name) is not None
    assert name not in vs.__all__


def test_unknown_root_names_raise_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        vs.no_such_name  # noqa: B018


def test_the_face_returns_the_engine_numbers_for_an_equation():
    Om, Q = np.array([0.8, 1.3]), 0.2
    np.testing.assert_allclose(vs.harmonic_value(ODE, VALUES, Forcing.sine(Om, Q), m=2, order=5),
                               engine_value(ODE, Om, Q, VALUES, m=2, order=5), **TOL)
    np.testing.assert_allclose(vs.harmonic_value(ODE, VALUES, Forcing.tones([1.0, 1.6], [0.2, 0.1], [0.3, -0.2]),
                                                 m=(1, -1), order=5),
                               multitone_value(ODE, [1.0, 1.6], [0.2, 0.1], VALUES, m=(1, -1), order=5,
                                               phases=[0.3, -0.2]), **TOL)
    np.testing.assert_allclose(vs.harmonic_value(ODE, VALUES, Forcing.periodic(1.0, [0.2, 0.1], [0.0, 0.4]),
                                                 m=3, order=5),
                               periodic_response(ODE, 1.0, [0.2, 0.1], [0.0, 0.4], VALUES, order=5,
                                                 harmonics=3)[3], **TOL)


def test_the_face_returns_the_engine_numbers_for_a_system():
    sine = Forcing.sine(1.1, {"u1": 0.2, "u2": 0.1})
    np.testing.assert_allclose(vs.harmonic_value(SYSTEM, SYSTEM_VALUES, sine, m=1, order=5),
                               system_harmonic_value(SYSTEM, 1.1, [0.2, 0.1], SYSTEM_VALUES, m=1, order=5), **TOL)
    np.testing.assert_allclose(vs.harmonic_value(SYSTEM, SYSTEM_VALUES, 1.1, [0.2, 0.1], m=1, order=5),
                               vs.harmonic_value(SYSTEM, SYSTEM_VALUES, sine, m=1, order=5), **TOL)
    tones = Forcing.tones([1.0, 1.6], [0.2, 0.1], inputs=["u1", "u2"])
    np.testing.assert_allclose(vs.harmonic_value(SYSTEM, SYSTEM_VALUES, tones, m=(1, 1), order=5, output="y2"),
                               system_multitone_value(SYSTEM, [(0, 1.0, 0.2), (1, 1.6, 0.1)], SYSTEM_VALUES,
                                                      m=(1, 1), order=5, output="y2"), **TOL)
    periodic = Forcing.periodic(1.0, {"u1": [0.2, 0.1]})
    np.testing.assert_allclose(vs.harmonic_value(SYSTEM, SYSTEM_VALUES, periodic, m=2, order=5),
                               system_periodic_response(SYSTEM, 1.0, {"u1": [0.2, 0.1]}, None, SYSTEM_VALUES,
                                                        order=5, harmonics=2)[..., 2], **TOL)
    assert vs.kernel(SYSTEM, 2, output=1, inputs=[0, 0]) == system_kernel(SYSTEM, 2, 1, [0, 0])
    assert vs.kernel_value(SYSTEM, SYSTEM_VALUES, [1j, 2j], output=1, inputs=[0, 0]) == pytest.approx(
        system_kernel_value(SYSTEM, 2, [1j, 2j], SYSTEM_VALUES, 1, [0, 0]), rel=1e-12)


def test_a_phase_and_a_negative_harmonic_follow_the_conventions():
    """``u = Q0 sin(Omega t + phi)`` shifts ``c(m)`` by ``e^{j m phi}``; ``c(-m) = conj(c(m))``."""
    phi = 0.7
    base = vs.harmonic_value(ODE, VALUES, 1.2, 0.2, m=3, order=5)
    shifted = vs.harmonic_value(ODE, VALUES, Forcing.sine(1.2, 0.2, phase=phi), m=3, order=5)
    np.testing.assert_allclose(shifted, base * np.exp(3j * phi), **TOL)
    one_tone = vs.harmonic_value(ODE, VALUES, Forcing.tones([1.2], [0.2], [phi]), m=(3,), order=5)
    np.testing.assert_allclose(one_tone, shifted, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(vs.harmonic_value(ODE, VALUES, 1.2, 0.2, m=-3, order=5), np.conj(base), **TOL)


def test_c0_of_an_about_model_includes_the_equilibrium_in_every_reference():
    static = vs.harmonic_value(WELL, {}, 0.6, 0.05, m=0, order=6)
    balance = vs.harmonic_balance(WELL, {}, 0.6, 0.05, H=6).coefficients[0]
    assert abs(static - 1.0) < 0.01
    np.testing.assert_allclose(balance, static, rtol=1e-6, atol=1e-8)
    sim = vs.simulate(WELL, {}, 0.6, 0.05, harmonics=2)
    np.testing.assert_allclose(sim.c[0], static, rtol=1e-5, atol=1e-7)


def test_harmonic_series_dispatches_on_the_model_and_forcing_kind():
    assert isinstance(vs.harmonic_series(ODE, 3), HarmonicSeries)
    assert isinstance(vs.harmonic_series(ODE, 3, Forcing.tones([1.0, 2.0], [0.1, 0.1])), MultitoneSeries)
    assert isinstance(vs.harmonic_series(SYSTEM, 3), SystemHarmonicSeries)


def test_output_frequencies_for_each_forcing_kind():
    assert vs.output_frequencies(ODE, Forcing.sine(1.0, 0.1), 3) == engine_lines([1], 3)
    assert vs.output_frequencies(ODE, Forcing.periodic(1.0, [0.1, 0.1]), 2) == engine_lines([1, 2], 2)
    assert vs.output_frequencies(ODE, Forcing.tones([1.0, 1.5], [0.1, 0.1]), 2) == engine_lines([(1, 0), (0, 1)], 2)
    odd = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)
    assert vs.output_frequencies(odd, Forcing.sine(1.0, 0.1), 2) == []


def test_old_call_orders_still_work_with_a_warning():
    with pytest.warns(DeprecationWarning, match=r"harmonic_value\(model, values, Forcing\.sine"):
        old = vs.harmonic_value(ODE, 1.2, 0.2, VALUES, m=1, order=5)
    np.testing.assert_allclose(old, vs.harmonic_value(ODE, VALUES, 1.2, 0.2, m=1, order=5), **TOL)
    with pytest.warns(DeprecationWarning, match=r"kernel_value\(model, values, s\)"):
        old = vs.kernel_value(ODE, 2, [1j, 2j], VALUES)
    assert old == pytest.approx(vs.kernel_value(ODE, VALUES, [1j, 2j]), rel=1e-12)
    with pytest.warns(DeprecationWarning, match=r"output_frequencies\(model, forcing, order\)"):
        assert vs.output_frequencies([1], 3) == engine_lines([1], 3)
    lines = {1: -0.1j}
    with pytest.warns(DeprecationWarning, match=r"nofrf\(model, values, Forcing\.lines"):
        old = vs.nofrf(ODE, 1.0, lines, VALUES, order=3)
    new = vs.nofrf(ODE, VALUES, Forcing.lines(1.0, lines), order=3)
    assert repr(old) == repr(new)


def test_forcing_is_an_immutable_value_with_a_short_repr():
    f = Forcing.sine(1.2, 0.1, phase=0.5)
    assert repr(f) == "Forcing.sine(Omega=1.2, Q0={0: 0.1}, phase=0.5)"
    assert f == Forcing.sine(1.2, 0.1, phase=0.5) and hash(f) == hash(Forcing.sine(1.2, 0.1, phase=0.5))
    with pytest.raises(AttributeError, match="immutable"):
        f.kind = "tones"
    assert Forcing.tones([1.0, 2.0], [0.1, 0.2]).tone_count == 2
    assert Forcing.periodic(1.0, [0.1, 0.2, 0.3]).harmonic_count == 3
    assert Forcing.sine(np.ones(4), 0.1).shape == (4,)


def test_unstable_points_are_nan_for_a_high_order_model_too():
    """``L(s) = (s + 1)^4 (s + c)``: degree 5, stable exactly when ``c > 0`` (the roots, not Hurwitz)."""
    s = sp.Symbol("s")
    L = sp.expand((s + 1) ** 4 * (s + c))
    lhs = sum(L.coeff(s, r) * (y.diff(t, r) if r else y) for r in range(6))
    model = PolynomialODE(lhs + a * y**3 - u, y, u)
    out = vs.harmonic_value(model, {"c": np.array([0.5, -0.5, 2.0]), "a": 0.1}, 0.7, 0.1, order=3)
    assert np.isfinite(out[0]) and np.isnan(out[1]) and np.isfinite(out[2])
