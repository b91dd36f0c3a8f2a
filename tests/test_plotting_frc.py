"""frequency_response_curve on the Agg backend: the drawn lines are the response's own data.

The hardening Duffing k=1, zeta=0.1, a=1, Q0=0.3 (issue 14) has two folds on [0.5, 3]: the
stable and unstable runs drawn must be the rows Hill's method classifies that way, the fold
markers the response's folds, the series the generated module's amplitude exactly where its
convergence indicator is < 1 and nowhere else.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402

import volterra_sym as vs  # noqa: E402
from volterra_sym import plotting as vp  # noqa: E402
from volterra_sym.generated import duffing as duffing_module  # noqa: E402
from volterra_sym.plotting import PlottingError  # noqa: E402

from conftest import duffing  # noqa: E402

P = dict(k=1.0, zeta=0.1, a=1.0)
Q0 = 0.3


@pytest.fixture(scope="module")
def response():
    return vs.frequency_response(duffing(), P, (0.5, 3.0), Q0, H=5)


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _expected_runs(stable: np.ndarray) -> list[tuple[np.ndarray, bool]]:
    """Row indices of each run of equal stability, plus the first row of the next run."""
    runs, start = [], 0
    for i in range(1, len(stable) + 1):
        if i == len(stable) or stable[i] != stable[start]:
            runs.append((np.arange(start, min(i + 1, len(stable))), bool(stable[start])))
            start = i
    return runs


def test_branches_follow_the_stability_array(response):
    assert len(response.folds) == 2 and not response.stable.all() and response.stable.any()
    fig, ax, art = vp.frequency_response_curve(response)
    drawn = iter(sorted(art["stable"] + art["unstable"], key=lambda ln: ax.get_lines().index(ln)))
    runs = _expected_runs(response.stable)
    assert len(art["stable"]) + len(art["unstable"]) == len(runs) == 3  # stable, unstable, stable
    for rows, stable in runs:
        line = next(drawn)
        assert (line in art["stable"]) is stable
        assert line.get_linestyle() == ("-" if stable else "--")
        assert_array_equal(line.get_xdata(), response.values[rows])
        assert_allclose(line.get_ydata(), response.amplitude[rows], rtol=1e-15, atol=0)
    # every row of the curve is drawn, the unstable run lies between the two folds
    unstable = art["unstable"][0].get_xdata()
    folds = sorted(f.value for f in response.folds)
    assert folds[0] - 1e-12 <= unstable.min() and unstable.max() <= folds[1] + 1e-12
    assert fig is ax.figure


def test_folds_are_marked_at_the_response_folds(response):
    _, _, art = vp.frequency_response_curve(response)
    assert_allclose(art["folds"].get_xdata(), [f.value for f in response.folds], rtol=1e-15)
    assert_allclose(art["folds"].get_ydata(), [f.amplitude for f in response.folds], rtol=1e-12)
    # the saddle-node values of this curve (cf. tests of the balance core): 1.3242 and 1.7797
    assert_allclose(sorted(art["folds"].get_xdata()), [1.324236, 1.779720], rtol=0, atol=5e-4)


def test_volterra_drawn_only_where_it_converges(response):
    volterra = lambda W: duffing_module.amplitude(W, Q0=Q0, **P)
    rho = lambda W: duffing_module.convergence(W, Q0=Q0, **P)
    _, _, art = vp.frequency_response_curve(response, volterra=volterra, convergence=rho, points=300)
    W = art["volterra"].get_xdata()
    assert_allclose(W, np.linspace(response.values.min(), response.values.max(), 300), rtol=1e-15)
    drawn = np.isfinite(art["volterra"].get_ydata())
    good = rho(W) < 1
    assert_array_equal(drawn, good)
    assert good.any() and not good.all()  # the series fails near resonance at this level
    assert_allclose(art["volterra"].get_ydata()[good], volterra(W[good]), rtol=1e-15)
    # where it converges fast (rho = 0.027 at Omega = 3, the curve's last row), series = balance
    assert response.values[-1] == W[-1] == 3.0
    assert_allclose(art["volterra"].get_ydata()[-1], art["stable"][-1].get_ydata()[-1], rtol=1e-10)


def test_harmonic_zero_and_three_and_simulation_points(response):
    sims = (np.array([0.6, 2.5, np.nan]), np.array([0.1, 0.05, 1.0]))
    _, ax, art = vp.frequency_response_curve(response, harmonic=3, simulation=sims, color="C3")
    in_order = sorted(art["stable"] + art["unstable"], key=lambda ln: ax.get_lines().index(ln))
    ys = np.concatenate([ln.get_ydata() for ln in in_order])
    rows = np.concatenate([rows for rows, _ in _expected_runs(response.stable)])
    assert_allclose(ys, 2 * np.abs(response.coefficients[rows, 3]), rtol=1e-15)
    assert_array_equal(art["simulation"].get_xdata(), [0.6, 2.5])  # the NaN point is skipped
    assert art["volterra"] is None and ax.get_ylabel() == "amplitude $2|c(3)|$"
    _, ax0, art0 = vp.frequency_response_curve(response, harmonic=0)
    assert_allclose(art0["stable"][0].get_ydata(), response.coefficients[:len(art0["stable"][0].get_xdata()), 0].real)


def test_two_curves_share_an_axes(response):
    small = vs.frequency_response(duffing(), P, (0.5, 3.0), 0.05, H=3)
    _, ax, _ = vp.frequency_response_curve(response)
    _, ax2, art = vp.frequency_response_curve(small, ax=ax, color="C1")
    assert ax2 is ax and art["folds"] is None and art["unstable"] == []  # Q0 = 0.05: no fold
    assert ax.get_ylim()[1] >= response.amplitude.max()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(harmonic=6), r"`harmonic` = 6 exceeds the maximum 5"),
        (dict(harmonic=-1), r"`harmonic` must be an integer harmonic 0..H = 5 >= 0"),
        (dict(harmonic=1.0), r"`harmonic` must be an integer harmonic"),
        (dict(volterra=3.0), r"`volterra` must be a callable or None"),
        (dict(convergence=lambda W: W), r"`convergence` masks the Volterra curve: give `volterra` too"),
        (dict(volterra=lambda W: W, points=1), r"`points` must be at least 2"),
        (dict(volterra=lambda W: W, points=2.5), r"`points` must be a positive integer"),
        (dict(volterra=lambda W: np.ones(3)), r"`volterra` must return real values broadcastable"),
        (dict(volterra=lambda W: W, convergence=lambda W: "x"), r"`convergence` must return real values"),
        (dict(simulation=([1, 2], [1])), r"`simulation` must be two 1-D arrays of the same length"),
        (dict(simulation=3), r"`simulation` must be a pair \(values, amplitudes\)"),
        (dict(ax="axes"), r"`ax` must be a matplotlib Axes or None"),
    ],
)
def test_bad_arguments_are_named(response, kwargs, match):
    with pytest.raises(PlottingError, match=match):
        vp.frequency_response_curve(response, **kwargs)


def test_response_must_be_a_frequency_response():
    with pytest.raises(PlottingError, match=r"`response` must be a FrequencyResponse"):
        vp.frequency_response_curve((np.ones(3), np.ones(3)))
