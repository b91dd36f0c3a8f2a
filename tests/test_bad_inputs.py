"""A sweep of bad inputs over the public face (issue 24, items 4-6; issue 21).

Every case must raise a :class:`~volterra_sym.errors.VolterraError` whose message
names what is wrong -- no raw exception, no silent wrong number, no long computation
(every case is refused before the engine runs: the sweep takes seconds).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import volterra_sym as vs
from volterra_sym import Forcing, ModelError, OrderError, PolynomialODE, PolynomialSystem, VolterraError

t = sp.Symbol("t")
y, u, y1, y2, u1, u2 = (sp.Function(n)(t) for n in ("y", "u", "y1", "y2", "u1", "u2"))
k, zeta, a, b, c = sp.symbols("k zeta a b c")

ODE = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)
ODE_VALUES = {"k": 1.0, "zeta": 0.1, "a": 0.2}
SYSTEM = PolynomialSystem([y1.diff(t) + c * y1 + a * y1**3 - u1, y2.diff(t) + y2 - y1 + b * y1 * y2 - u2],
                          [y1, y2], [u1, u2])
SYSTEM_VALUES = {"c": 1.0, "a": 0.2, "b": 0.3}
ONE_INPUT = PolynomialSystem([y1.diff(t) + c * y1 + a * y1**3 - u1, y2.diff(t) + y2 - y1 + b * y1 * y2],
                             [y1, y2], [u1])

SINE = Forcing.sine(1.2, 0.1)
SYSTEM_SINE = Forcing.sine(1.2, {"u1": 0.1, "u2": 0.05})
TONES = Forcing.tones([1.0, 1.7], [0.1, 0.05])
SYSTEM_TONES = Forcing.tones([1.0, 1.7], [0.1, 0.05], inputs=["u1", "u2"])
PERIODIC = Forcing.periodic(1.0, [0.1, 0.05])
SYSTEM_PERIODIC = Forcing.periodic(1.0, {"u1": [0.1, 0.05]})
LINES = Forcing.lines(1.0, {1: -0.05j, 2: 0.02})


# ---------------------------------------------------------------- entry points taking values
def _values_entry_points():
    """``name -> (model, call(values))``: every public entry point that takes parameter values."""
    return {
        "harmonic_value ode sine": (ODE, lambda v: vs.harmonic_value(ODE, v, SINE, order=3)),
        "harmonic_value ode shorthand": (ODE, lambda v: vs.harmonic_value(ODE, v, 1.2, 0.1, order=3)),
        "harmonic_value ode tones": (ODE, lambda v: vs.harmonic_value(ODE, v, TONES, m=(1, 0), order=3)),
        "harmonic_value ode periodic": (ODE, lambda v: vs.harmonic_value(ODE, v, PERIODIC, m=1, order=3)),
        "harmonic_value ode lines": (ODE, lambda v: vs.harmonic_value(ODE, v, LINES, m=1, order=3)),
        "harmonic_value system sine": (SYSTEM, lambda v: vs.harmonic_value(SYSTEM, v, SYSTEM_SINE, order=3)),
        "harmonic_value system tones": (SYSTEM, lambda v: vs.harmonic_value(SYSTEM, v, SYSTEM_TONES, m=(1, 0),
                                                                              order=3)),
        "harmonic_value system periodic": (SYSTEM, lambda v: vs.harmonic_value(SYSTEM, v, SYSTEM_PERIODIC,
                                                                                 order=3)),
        "kernel_value ode": (ODE, lambda v: vs.kernel_value(ODE, v, [1j, 2j])),
        "kernel_value system": (SYSTEM, lambda v: vs.kernel_value(SYSTEM, v, [1j], inputs=[0])),
        "nofrf": (ODE, lambda v: vs.nofrf(ODE, v, LINES, order=3)),
        "simulate ode": (ODE, lambda v: vs.simulate(ODE, v, SINE)),
        "simulate system": (SYSTEM, lambda v: vs.simulate(SYSTEM, v, SYSTEM_SINE)),
        "harmonic_balance ode": (ODE, lambda v: vs.harmonic_balance(ODE, v, SINE, H=3)),
        "harmonic_balance system": (ONE_INPUT, lambda v: vs.harmonic_balance(ONE_INPUT, v, 1.2, 0.1, H=3)),
        "frequency_response": (ODE, lambda v: vs.frequency_response(ODE, v, (0.5, 1.5), 0.1, H=3)),
        "parameter_response": (ODE, lambda v: vs.parameter_response(ODE, v, "a", (0.1, 0.3), Omega=1.0, Q0=0.1,
                                                                     H=3)),
    }


def _good(model) -> dict:
    return dict(ODE_VALUES if model is ODE else SYSTEM_VALUES)


def _with(model, name, value) -> dict:
    return {**_good(model), name: value}


BAD_VALUES = {
    "complex": (lambda m, p: _with(m, p, 1.0 + 0.5j), VolterraError,
                r"`values\['a'\]` must be a finite real number; got the complex"),
    "complex array": (lambda m, p: _with(m, p, np.array([1.0, 1.0 + 1j])), VolterraError, r"got the complex"),
    "nan": (lambda m, p: _with(m, p, float("nan")), VolterraError, r"must be a finite real number; got nan"),
    "inf": (lambda m, p: _with(m, p, -np.inf), VolterraError, r"must be a finite real number; got -inf"),
    "string": (lambda m, p: _with(m, p, "1.0"), VolterraError, r"must be a finite real number"),
    "None": (lambda m, p: _with(m, p, None), VolterraError, r"must be a finite real number"),
    "bool": (lambda m, p: _with(m, p, True), VolterraError, r"must be a finite real number"),
    "sympy symbol": (lambda m, p: _with(m, p, sp.Symbol("q")), VolterraError, r"must be a finite real number"),
    "unknown": (lambda m, p: {**_good(m), "nope": 1.0}, ModelError, r"`values` has an unknown parameter 'nope'; the parameters are \["),
    "doubled": (lambda m, p: {**_good(m), sp.Symbol(p): 0.5}, ModelError, r"gives the parameter '\w+' twice"),
    "missing": (lambda m, p: {q: v for q, v in _good(m).items() if q != p}, ModelError, r"lacks the parameter"),
    "not a mapping": (lambda m, p: list(_good(m).values()), ModelError, r"`values` must be a mapping"),
}


@pytest.mark.parametrize("case", list(BAD_VALUES))
@pytest.mark.parametrize("entry", list(_values_entry_points()))
def test_every_entry_point_refuses_bad_parameter_values_the_same_way(entry, case):
    model, call = _values_entry_points()[entry]
    make, error, match = BAD_VALUES[case]
    with pytest.raises(error, match=match):
        call(make(model, "a"))


@pytest.mark.parametrize("entry", ["harmonic_value ode sine", "harmonic_value system sine",
                                   "harmonic_value ode tones", "harmonic_value system periodic"])
def test_parameter_arrays_that_do_not_broadcast_are_refused(entry):
    model, call = _values_entry_points()[entry]
    values = {**_good(model), "a": np.ones(2), ("k" if model is ODE else "c"): np.ones(3)}
    with pytest.raises(VolterraError, match=r"`values` do not broadcast together"):
        call(values)


@pytest.mark.parametrize("entry", ["harmonic_value ode sine", "harmonic_value system sine",
                                   "harmonic_value system tones", "harmonic_value system periodic"])
def test_values_and_forcing_arrays_that_do_not_broadcast_are_refused(entry):
    model, _ = _values_entry_points()[entry]
    forcing = {"harmonic_value ode sine": Forcing.sine(np.linspace(0.5, 1.5, 3), 0.1),
               "harmonic_value system sine": Forcing.sine(np.linspace(0.5, 1.5, 3), {"u1": 0.1}),
               "harmonic_value system tones": Forcing.tones([np.linspace(0.5, 1.5, 3), 1.7], [0.1, 0.05]),
               "harmonic_value system periodic": Forcing.periodic(np.linspace(0.5, 1.5, 3), {"u1": [0.1]})}[entry]
    m = (1, 0) if "tones" in entry else 1
    with pytest.raises(VolterraError, match=r"the forcing's arrays \(shape \(3,\)\) and those of `values`"):
        vs.harmonic_value(model, {**_good(model), "a": np.ones(2)}, forcing, m=m, order=3)


# ---------------------------------------------------------------- forcing
def _forcing_entry_points():
    """``name -> call(Omega, Q0)`` through the shorthand ``Omega, Q0``."""
    return {
        "harmonic_value ode": lambda w, q: vs.harmonic_value(ODE, ODE_VALUES, w, q, order=3),
        "harmonic_value system": lambda w, q: vs.harmonic_value(ONE_INPUT, SYSTEM_VALUES, w, q, order=3),
        "simulate ode": lambda w, q: vs.simulate(ODE, ODE_VALUES, w, q),
        "simulate system": lambda w, q: vs.simulate(ONE_INPUT, SYSTEM_VALUES, w, q),
        "harmonic_balance ode": lambda w, q: vs.harmonic_balance(ODE, ODE_VALUES, w, q, H=3),
        "harmonic_balance system": lambda w, q: vs.harmonic_balance(ONE_INPUT, SYSTEM_VALUES, w, q, H=3),
        "Forcing.sine": lambda w, q: Forcing.sine(w, q),
    }


BAD_OMEGAS = {
    "zero": (0.0, r"`Omega` must be > 0"),
    "negative": (-1.0, r"`Omega` must be > 0"),
    "negative in array": (np.array([1.0, -1.0]), r"`Omega` must be > 0"),
    "nan": (float("nan"), r"`Omega` must be a finite real number"),
    "inf": (np.inf, r"`Omega` must be a finite real number"),
    "complex": (1.0 + 1j, r"`Omega` must be real"),
    "string": ("1.0", r"`Omega` must be a forcing frequency"),
    "None": (None, r"`Omega` must be a forcing frequency"),
    "empty": (np.array([]), r"`Omega` must not be empty"),
    "list of strings": (["a"], r"`Omega` must be a forcing frequency"),
}
BAD_AMPLITUDES = {
    "nan": (float("nan"), r"`Q0` must be a finite real number"),
    "inf": (np.inf, r"`Q0` must be a finite real number"),
    "complex": (0.1j, r"`Q0` must be real"),
    "string": ("big", r"`Q0` must be a forcing amplitude"),
    "bool": (True, r"`Q0` must be a forcing amplitude"),
}


@pytest.mark.parametrize("case", list(BAD_OMEGAS))
@pytest.mark.parametrize("entry", list(_forcing_entry_points()))
def test_every_forcing_refuses_a_bad_frequency(entry, case):
    Omega, match = BAD_OMEGAS[case]
    with pytest.raises(VolterraError, match=match):
        _forcing_entry_points()[entry](Omega, 0.1)


@pytest.mark.parametrize("case", list(BAD_AMPLITUDES))
@pytest.mark.parametrize("entry", list(_forcing_entry_points()))
def test_every_forcing_refuses_a_bad_amplitude(entry, case):
    Q0, match = BAD_AMPLITUDES[case]
    with pytest.raises(VolterraError, match=match):
        _forcing_entry_points()[entry](1.2, Q0)


BAD_FORCINGS = {
    "sine phase nan": (lambda: Forcing.sine(1.0, 0.1, phase=np.nan), r"`phase` must be a finite real number"),
    "sine phase complex": (lambda: Forcing.sine(1.0, 0.1, phase=1j), r"`phase` must be real"),
    "sine input negative": (lambda: Forcing.sine(1.0, 0.1, input=-1), r"`input` must be an input index"),
    "sine input float": (lambda: Forcing.sine(1.0, 0.1, input=1.5), r"`input` must be an input index"),
    "sine empty mapping": (lambda: Forcing.sine(1.0, {}), r"`Q0` must not be an empty mapping"),
    "sine empty list": (lambda: Forcing.sine(1.0, []), r"`Q0` must not be an empty list"),
    "ode list amplitudes": (lambda: vs.harmonic_value(ODE, ODE_VALUES, 1.0, [0.1, 0.2], order=3),
                            r"the model has 1 input.*a grid of amplitudes is a numpy array"),
    "sine no broadcast": (lambda: Forcing.sine(np.ones(2), np.ones(3)), r"do not broadcast together"),
    "tones zero frequency": (lambda: Forcing.tones([1.0, 0.0], [0.1, 0.1]), r"`Omegas\[1\]` must be > 0"),
    "tones nan frequency": (lambda: Forcing.tones([1.0, np.nan], [0.1, 0.1]), r"`Omegas\[1\]` must be a finite real"),
    "tones complex amplitude": (lambda: Forcing.tones([1.0, 2.0], [0.1, 1j]), r"`amplitudes\[1\]` must be real"),
    "tones string frequency": (lambda: Forcing.tones([1.0, "2"], [0.1, 0.1]), r"`Omegas\[1\]` must be a tone"),
    "tones length mismatch": (lambda: Forcing.tones([1.0, 2.0], [0.1]), r"`amplitudes` must hold one entry per"),
    "tones phases mismatch": (lambda: Forcing.tones([1.0, 2.0], [0.1, 0.1], [0.0]), r"`phases` must hold one"),
    "tones inputs mismatch": (lambda: Forcing.tones([1.0, 2.0], [0.1, 0.1], inputs=[0]), r"`inputs` must hold"),
    "tones empty": (lambda: Forcing.tones([], []), r"`Omegas` must be a non-empty sequence"),
    "tones not a sequence": (lambda: Forcing.tones(1.0, 0.1), r"`Omegas` must be a non-empty sequence"),
    "tones too many": (lambda: Forcing.tones([1.0 + i for i in range(7)], [0.1] * 7), r"at most 6"),
    "tones bad phase": (lambda: Forcing.tones([1.0, 2.0], [0.1, 0.1], [0.0, np.inf]), r"`phases\[1\]` must be"),
    "periodic zero": (lambda: Forcing.periodic(0.0, [0.1]), r"`Omega` must be > 0"),
    "periodic negative": (lambda: Forcing.periodic(-2.0, [0.1]), r"`Omega` must be > 0"),
    "periodic nan": (lambda: Forcing.periodic(np.nan, [0.1]), r"`Omega` must be a finite real number"),
    "periodic empty": (lambda: Forcing.periodic(1.0, []), r"`amplitudes` must be a non-empty sequence"),
    "periodic string": (lambda: Forcing.periodic(1.0, ["a"]), r"`amplitudes\[0\]` must be a harmonic"),
    "periodic complex": (lambda: Forcing.periodic(1.0, [0.1, 1j]), r"`amplitudes\[1\]` must be real"),
    "periodic phases": (lambda: Forcing.periodic(1.0, [0.1, 0.1], [0.0]), r"one phase per amplitude"),
    "periodic mapping phases": (lambda: Forcing.periodic(1.0, {0: [0.1]}, [0.0]), r"`phases` must be a mapping"),
    "periodic empty mapping": (lambda: Forcing.periodic(1.0, {}), r"must not be an empty mapping"),
    "periodic scalar amplitudes": (lambda: Forcing.periodic(1.0, 0.1), r"`amplitudes` must be a non-empty"),
    "lines nan": (lambda: Forcing.lines(1.0, {1: complex("nan")}), r"`lines\[1\]` must be finite"),
    "lines zero harmonic": (lambda: Forcing.lines(1.0, {0: 0.1}), r"nonzero integer harmonics"),
    "lines float harmonic": (lambda: Forcing.lines(1.0, {1.5: 0.1}), r"nonzero integer harmonics"),
    "lines empty": (lambda: Forcing.lines(1.0, {}), r"`lines` must be a non-empty mapping"),
    "lines array Omega": (lambda: Forcing.lines(np.ones(2), {1: 0.1}), r"must be one number"),
    "lines string": (lambda: Forcing.lines(1.0, {1: "x"}), r"`lines\[1\]` must be a complex number"),
    "forcing not a Forcing": (lambda: vs.harmonic_value(ODE, ODE_VALUES, "sine", order=3), r"`forcing` must be a"),
    "forcing and Q0": (lambda: vs.harmonic_value(ODE, ODE_VALUES, SINE, 0.1, order=3), r"not both"),
    "ode input 1": (lambda: vs.harmonic_value(ODE, ODE_VALUES, Forcing.sine(1.0, 0.1, input=1), order=3),
                    r"the model has 1 input"),
    "system unknown input": (lambda: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, Forcing.sine(1.0, {"zz": 0.1}),
                                                       order=3), r"drives the input 'zz'"),
    "system input twice": (lambda: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, Forcing.sine(1.0, {0: 0.1, "u1": 0.1}),
                                                     order=3), r"names one input twice"),
    "periodic arrays for an ode": (lambda: vs.harmonic_value(ODE, ODE_VALUES, Forcing.periodic(np.ones(2), [0.1]),
                                                             order=3), r"takes scalar numbers"),
    "simulate tones": (lambda: vs.simulate(ODE, ODE_VALUES, TONES), r"simulate takes one sine"),
    "simulate array": (lambda: vs.simulate(ODE, ODE_VALUES, np.array([1.0, 2.0]), 0.1), r"one forcing point"),
    "balance periodic": (lambda: vs.harmonic_balance(ODE, ODE_VALUES, PERIODIC), r"takes one sine"),
    "series periodic": (lambda: vs.harmonic_series(SYSTEM, 3, SYSTEM_PERIODIC), r"closed-form series exist"),
    "series not a forcing": (lambda: vs.harmonic_series(ODE, 3, 1.0), r"`forcing` must be a Forcing"),
    "nofrf system": (lambda: vs.nofrf(SYSTEM, SYSTEM_VALUES, SYSTEM_PERIODIC, order=3), r"equations"),
    "nofrf not a forcing": (lambda: vs.nofrf(ODE, ODE_VALUES, {1: 0.1}, order=3), r"`forcing` must be a Forcing"),
    "output_frequencies not a forcing": (lambda: vs.output_frequencies(ODE, 1.0, 3), r"`forcing` must be a"),
}


@pytest.mark.parametrize("case", list(BAD_FORCINGS))
def test_bad_forcings_are_refused(case):
    call, match = BAD_FORCINGS[case]
    with pytest.raises(VolterraError, match=match):
        call()


# ---------------------------------------------------------------- orders and harmonics
def _order_entry_points():
    return {
        "harmonic_value ode": lambda n: vs.harmonic_value(ODE, ODE_VALUES, SINE, order=n),
        "harmonic_value tones": lambda n: vs.harmonic_value(ODE, ODE_VALUES, TONES, m=(1, 0), order=n),
        "harmonic_value periodic": lambda n: vs.harmonic_value(ODE, ODE_VALUES, PERIODIC, order=n),
        "harmonic_value system": lambda n: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, SYSTEM_SINE, order=n),
        "harmonic_value system tones": lambda n: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, SYSTEM_TONES,
                                                                    m=(1, 0), order=n),
        "harmonic_series ode": lambda n: vs.harmonic_series(ODE, n),
        "harmonic_series system": lambda n: vs.harmonic_series(SYSTEM, n),
        "kernel ode": lambda n: vs.kernel(ODE, n),
        "kernel system": lambda n: vs.kernel(SYSTEM, n),
        "kernel_relation ode": lambda n: vs.kernel_relation(ODE, n),
        "kernel_relation system": lambda n: vs.kernel_relation(SYSTEM, n),
        "nofrf": lambda n: vs.nofrf(ODE, ODE_VALUES, LINES, order=n),
        "output_frequencies": lambda n: vs.output_frequencies(ODE, TONES, n),
    }


BAD_ORDERS = {
    "zero": (0, r">= 1; got 0"),
    "negative": (-3, r">= 1; got -3"),
    "float": (2.5, r"got 2\.5"),
    "integral float": (3.0, r"got 3\.0"),
    "string": ("3", r"got '3'"),
    "bool": (True, r"got True"),
    "None": (None, r"got None"),
    "above the cap": (26, r"exceeds the maximum 25"),
    "huge": (60, r"exceeds the maximum 25"),
    "enormous": (10**6, r"exceeds the maximum 25"),
}


@pytest.mark.parametrize("case", list(BAD_ORDERS))
@pytest.mark.parametrize("entry", list(_order_entry_points()))
def test_every_order_is_checked_and_capped(entry, case):
    n, match = BAD_ORDERS[case]
    with pytest.raises(OrderError, match=match):
        _order_entry_points()[entry](n)


BAD_HARMONICS = {
    "sine float": (lambda: vs.harmonic_value(ODE, ODE_VALUES, SINE, m=1.5, order=3), r"`m` must be an integer"),
    "sine string": (lambda: vs.harmonic_value(ODE, ODE_VALUES, SINE, m="1", order=3), r"`m` must be an integer"),
    "sine None": (lambda: vs.harmonic_value(ODE, ODE_VALUES, SINE, m=None, order=3), r"`m` must be an integer"),
    "sine tuple": (lambda: vs.harmonic_value(ODE, ODE_VALUES, SINE, m=(1, 0), order=3), r"`m` must be an integer"),
    "periodic float": (lambda: vs.harmonic_value(ODE, ODE_VALUES, PERIODIC, m=2.0, order=3), r"`m` must be an"),
    "system float": (lambda: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, SYSTEM_SINE, m=0.5, order=3), r"`m` must be"),
    "tones short": (lambda: vs.harmonic_value(ODE, ODE_VALUES, TONES, m=(1,), order=3), r"`m`"),
    "tones long": (lambda: vs.harmonic_value(ODE, ODE_VALUES, TONES, m=(1, 0, 0), order=3), r"`m`"),
    "tones float": (lambda: vs.harmonic_value(ODE, ODE_VALUES, TONES, m=(1.5, 0), order=3), r"`m`"),
    "system tones short": (lambda: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, SYSTEM_TONES, m=(1,), order=3), r"`m`"),
    "system output": (lambda: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, SYSTEM_SINE, order=3, output=5), r"`output`"),
    "system output name": (lambda: vs.harmonic_value(SYSTEM, SYSTEM_VALUES, SYSTEM_SINE, order=3, output="zz"),
                           r"`output`"),
    "ode output": (lambda: vs.harmonic_value(ODE, ODE_VALUES, SINE, order=3, output=1), r"`output` of an equation"),
    "kernel ode inputs": (lambda: vs.kernel(ODE, 2, inputs=[0, 0]), r"leave `output` and `inputs` unset"),
    "kernel system h1": (lambda: vs.kernel(SYSTEM, 2, h1=True), r"`h1=True` is for equations"),
}


@pytest.mark.parametrize("case", list(BAD_HARMONICS))
def test_bad_harmonics_and_outputs_are_refused(case):
    call, match = BAD_HARMONICS[case]
    with pytest.raises(VolterraError, match=match):
        call()


# ---------------------------------------------------------------- kernels at bad frequencies
UNDAMPED = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)
UNDAMPED_SYSTEM = PolynomialSystem([y1.diff(t, 2) + c * y1.diff(t) + y1 + a * y1**3 - u1], [y1], [u1])

BAD_FREQUENCIES = {
    "ode pole": (lambda: vs.kernel_value(UNDAMPED, {"k": 1.0, "zeta": 0.0, "a": 0.2}, [1j]), r"is a pole of H_1"),
    "ode pole H3": (lambda: vs.kernel_value(UNDAMPED, {"k": 1.0, "zeta": 0.0, "a": 0.2}, [1j, 1j, -1j]),
                    r"is a pole of H_3"),
    "system pole": (lambda: vs.kernel_value(UNDAMPED_SYSTEM, {"c": 0.0, "a": 0.2}, [1j]), r"is a pole of H_1"),
    "system pole H3": (lambda: vs.kernel_value(UNDAMPED_SYSTEM, {"c": 0.0, "a": 0.2}, [1j, 1j, -1j]),
                       r"is a pole of H_3"),
    "string": (lambda: vs.kernel_value(ODE, ODE_VALUES, ["1j"]), r"`s\[0\]` must be a complex number"),
    "system string": (lambda: vs.kernel_value(SYSTEM, SYSTEM_VALUES, ["1j"], inputs=[0]), r"`s\[0\]` must be a"),
    "nan": (lambda: vs.kernel_value(ODE, ODE_VALUES, [complex("nan")]), r"`s\[0\]` must be finite"),
    "empty": (lambda: vs.kernel_value(ODE, ODE_VALUES, []), r"`s` must be a non-empty sequence"),
    "scalar": (lambda: vs.kernel_value(ODE, ODE_VALUES, 1j), r"`s` must be a non-empty sequence"),
    "too long": (lambda: vs.kernel_value(ODE, ODE_VALUES, [1j] * 26), r"exceeds the maximum 25"),
    "legacy order mismatch": (lambda: vs.kernel_value(ODE, 3, [1j, 2j], ODE_VALUES), r"must hold 3 frequencies"),
}


@pytest.mark.parametrize("case", list(BAD_FREQUENCIES))
def test_kernel_values_refuse_bad_frequencies_and_poles(case):
    call, match = BAD_FREQUENCIES[case]
    with pytest.warns(DeprecationWarning) if case.startswith("legacy") else _nothing():
        with pytest.raises(VolterraError, match=match):
            call()


class _nothing:
    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False


# ---------------------------------------------------------------- models and equilibria
BAD_MODELS = ["y", None, [1, 2], sp.Symbol("y"), 3.0]
MODEL_CALLS = {
    "harmonic_value": lambda mdl: vs.harmonic_value(mdl, {}, SINE, order=3),
    "harmonic_series": lambda mdl: vs.harmonic_series(mdl, 3),
    "kernel": lambda mdl: vs.kernel(mdl, 2),
    "kernel_relation": lambda mdl: vs.kernel_relation(mdl, 2),
    "kernel_value": lambda mdl: vs.kernel_value(mdl, {}, [1j]),
    "nofrf": lambda mdl: vs.nofrf(mdl, {}, LINES, order=3),
    "output_frequencies": lambda mdl: vs.output_frequencies(mdl, SINE, 3),
    "simulate": lambda mdl: vs.simulate(mdl, {}, SINE),
    "harmonic_balance": lambda mdl: vs.harmonic_balance(mdl, {}, SINE),
    "frequency_response": lambda mdl: vs.frequency_response(mdl, {}, (0.5, 1.0), 0.1),
}


# an iterable first argument of output_frequencies is the deprecated `lines` of output_frequencies(lines, n)
MODEL_CASES = [(entry, bad) for entry in MODEL_CALLS for bad in range(len(BAD_MODELS))
               if not (entry == "output_frequencies" and isinstance(BAD_MODELS[bad], (str, list)))]


@pytest.mark.parametrize(("entry", "bad"), MODEL_CASES)
def test_every_entry_point_refuses_what_is_not_a_model(entry, bad):
    model = BAD_MODELS[bad]
    with pytest.raises(ModelError, match=r"`model` must be a PolynomialODE or a PolynomialSystem"):
        MODEL_CALLS[entry](model)


WELL = y.diff(t, 2) + 0.2 * y.diff(t) - y + y**3 - u
BAD_ABOUT = {
    "list": ([1], r"`y0` must be a number or a sympy expression"),
    "string": ("1", r"`y0` must be a number or a sympy expression"),
    "complex": (1j, r"`y0` must be a number or a sympy expression"),
    "nan": (float("nan"), r"must be a finite real number"),
    "inf": (np.inf, r"must be a finite real number"),
    "huge": (1e200, r"is not an equilibrium"),
    "large": (1e10, r"is not an equilibrium"),
    "not an equilibrium": (0.5, r"is not an equilibrium"),
    "dict": ({"y": 1}, r"`y0` must be a number or a sympy expression"),
    "array": (np.array([1.0]), r"`y0` must be a number or a sympy expression"),
}


@pytest.mark.parametrize("case", list(BAD_ABOUT))
def test_about_refuses_what_is_not_an_equilibrium(case):
    y0, match = BAD_ABOUT[case]
    with pytest.raises(ModelError, match=match):
        PolynomialODE(WELL, y, u, about=y0)


# ---------------------------------------------------------------- silent wrong numbers
def test_unstable_values_give_nan_as_the_generated_modules_do():
    negative_damping = {"k": 1.0, "zeta": -0.1, "a": 0.2}
    assert np.isnan(vs.harmonic_value(ODE, negative_damping, SINE, order=3))
    grid = vs.harmonic_value(ODE, {"k": 1.0, "zeta": np.array([0.1, -0.1]), "a": 0.2}, SINE, order=3)
    assert np.isfinite(grid[0]) and np.isnan(grid[1])
    assert np.all(np.isnan(vs.harmonic_value(SYSTEM, {"c": -1.0, "a": 0.2, "b": 0.3}, SYSTEM_SINE, order=3)))
    with pytest.raises(VolterraError, match=r"no Volterra series, so no NOFRFs"):
        vs.nofrf(ODE, negative_damping, LINES, order=3)


def test_the_equilibrium_is_in_c0_for_every_forcing_of_an_about_model():
    well = PolynomialODE(WELL, y, u, about=1)
    sine = vs.harmonic_value(well, {}, 1.0, 0.1, m=0, order=4)
    tones = vs.harmonic_value(well, {}, Forcing.tones([1.0, 1.7], [0.1, 0.0]), m=(0, 0), order=4)
    periodic = vs.harmonic_value(well, {}, Forcing.periodic(1.0, [0.1]), m=0, order=4)
    for value in (sine, tones, periodic):
        np.testing.assert_allclose(value, sine, rtol=1e-12, atol=1e-14)
    assert abs(sine - 1.0) < 0.05


# ---------------------------------------------------------------- the deprecated names are bounded too
DEPRECATED_HUGE_ORDERS = {
    "system_harmonic_value": lambda f: f(SYSTEM, 1.0, [0.1, 0.1], SYSTEM_VALUES, order=60),
    "system_multitone_value": lambda f: f(SYSTEM, [(0, 1.0, 0.1)], SYSTEM_VALUES, m=1, order=60),
    "system_periodic_response": lambda f: f(SYSTEM, 1.0, {0: [0.1]}, None, SYSTEM_VALUES, order=60, harmonics=2),
    "multitone_value": lambda f: f(ODE, [1.0, 1.7], [0.1, 0.1], ODE_VALUES, m=(1, 0), order=60),
    "periodic_response": lambda f: f(ODE, 1.0, [0.1], None, ODE_VALUES, order=60, harmonics=2),
}


@pytest.mark.parametrize("name", list(DEPRECATED_HUGE_ORDERS))
def test_the_deprecated_numeric_names_cap_the_order_as_the_face_does(name):
    with pytest.warns(DeprecationWarning, match=rf"volterra_sym\.{name} is deprecated"):
        old = getattr(vs, name)
    with pytest.raises(OrderError, match=r"`order` = 60 exceeds the maximum 25"):
        DEPRECATED_HUGE_ORDERS[name](old)


def test_response_grid_refuses_a_parameter_given_twice():
    with pytest.raises(ModelError, match=r"`values_grid` entry 0 gives the parameter 'a' twice"):
        vs.response_grid(ODE, [{**ODE_VALUES, a: 0.3}], (0.5, 1.5), 0.1, H=3)
