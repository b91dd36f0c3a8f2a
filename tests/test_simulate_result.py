"""One simulation result class: the single equation is its p = q = 1 case (issue 21)."""

from __future__ import annotations

import math
import pickle

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_array_equal

import volterra_sym as vs
from volterra_sym import SimulationResult, SystemSimulationResult, simulate_ode
from volterra_sym.errors import SimulationError

T = sp.Symbol("t")
Y, U = sp.Function("y")(T), sp.Function("u")(T)
ODE = vs.PolynomialODE(Y.diff(T, 2) + 0.2 * Y.diff(T) + Y + Y**3 - U, Y, U)


@pytest.fixture(scope="module")
def single():
    return simulate_ode(ODE, {}, 1.2, 0.3, harmonics=3)


def test_the_single_result_is_the_system_class(single):
    assert SimulationResult is SystemSimulationResult and type(single) is SimulationResult
    assert single.single and single.output_names == ("y",) and single.input_names == ("u",)


def test_the_single_form_drops_the_output_axis(single):
    """``amplitude``, ``Q0``, ``ripple`` numbers, ``c`` one row, ``harmonic`` one value: the rows of the general form."""
    assert single.ok and single.Q0 == 0.3 and isinstance(single.amplitude, float)
    assert single.amplitude == single.output_amplitudes[0] and single.input_amplitudes == (0.3,)
    assert single.c.shape == (4,) and single.coefficients.shape == (1, 4)
    assert_array_equal(single.c, single.coefficients[0])
    assert math.isnan(single.ripple) and single.ripples.shape == (1,)
    assert single.amplitude == 2 * abs(single.c[1])
    assert single.harmonic(1) == complex(single.c[1]) and single.harmonic(-2) == complex(np.conj(single.c[2]))
    assert single.harmonic(1, output="y") == single.harmonic(1, output=0) == single.harmonic(1)


def test_the_single_result_reads_and_pickles_as_before(single):
    assert repr(single).startswith("SimulationResult(converged, Omega=1.2, amplitude=0.92607")
    back = pickle.loads(pickle.dumps(single))
    assert back.single and back.amplitude == single.amplitude and back.harmonic(3) == single.harmonic(3)


def test_the_paper_method_has_no_coefficients_in_either_form():
    paper = simulate_ode(ODE, {}, 1.2, 0.3, method="paper")
    assert paper.c is None and paper.coefficients is None and isinstance(paper.ripple, float)
    with pytest.raises(SimulationError, match="method='converged'"):
        paper.harmonic(1)


def test_a_bad_harmonic_is_refused(single):
    with pytest.raises(SimulationError, match=r"`m` must be an integer with \|m\| <= 3"):
        single.harmonic(4)
    with pytest.raises(SimulationError, match="`output` must be an index in 0..0"):
        single.harmonic(1, output="z")
