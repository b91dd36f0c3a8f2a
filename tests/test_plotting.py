"""Plot helpers on the Agg backend: figures are produced, hold real data, and bad input is named."""

from __future__ import annotations

import sys

import numpy as np
import pytest
import sympy as sp

matplotlib = pytest.importorskip("matplotlib")
matplotlib.use("Agg", force=True)
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import QuadMesh  # noqa: E402

from volterra_sym import kernel_program, s_symbols  # noqa: E402
from volterra_sym import plotting as vp  # noqa: E402
from volterra_sym.balance import HarmonicBalance  # noqa: E402
from volterra_sym.codegen import compile_module  # noqa: E402
from volterra_sym.plotting import MissingDependencyError, PlottingError  # noqa: E402

from conftest import duffing, helmholtz  # noqa: E402

P = dict(k=1.0, zeta=0.1, a=0.5)


@pytest.fixture(scope="module")
def duff():
    return compile_module(duffing(), name="duffing_plot_test", orders=5, harmonics=(1, 3))


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def _data_lines(ax):
    return [ln for ln in ax.get_lines() if np.size(ln.get_xdata()) > 0]


def _finite(line) -> np.ndarray:
    y = np.asarray(line.get_ydata(), dtype=float)
    return y[np.isfinite(y)]


def _mesh(ax) -> QuadMesh:
    (mesh,) = [c for c in ax.collections if isinstance(c, QuadMesh)]
    return mesh


# ------------------------------------------------------ amplitude response
def test_amplitude_response_draws_every_branch_and_the_series(duff):
    hb = HarmonicBalance(duffing())
    W = np.linspace(0.5, 2.5, 300)
    levels = [0.05, 0.5]
    fig, ax = vp.amplitude_response(
        W, levels, balance=hb, params=P,
        volterra=lambda w, q: duff.amplitude(w, Q0=q, **P),
        convergence=lambda w, q: duff.convergence(w, Q0=q, **P),
        simulation={0.5: ([1.0, 2.0], [1.2, 0.3])},
    )
    assert fig is ax.figure and len(fig.axes) == 1
    lines = _data_lines(ax)
    styles = [ln.get_linestyle() for ln in lines]
    assert styles.count("--") >= 1  # the unstable middle branch of the bistable level
    assert styles.count("-") >= 3  # lower level + both stable branches of the upper one
    assert styles.count(":") == 2 * len(levels)  # trusted and faint part of each series
    assert all(np.all(np.isfinite(ln.get_xdata())) for ln in lines)
    solid = [ln for ln in lines if ln.get_linestyle() == "-"]
    assert all(_finite(ln).size > 10 and np.all(_finite(ln) > 0) for ln in solid)
    # the harmonic-balance peak of the upper level bends to the right (hardening, a > 0)
    peak_w = max((ln.get_xdata()[np.argmax(ln.get_ydata())], ln.get_ydata().max()) for ln in solid)[0]
    assert peak_w > 1.3
    # a diverging series does not set the scale
    top = ax.get_ylim()[1]
    hb_max = max(_finite(ln).max() for ln in solid)
    assert hb_max < top < 1.5 * hb_max
    markers = [ln for ln in lines if ln.get_marker() == "o"]
    assert len(markers) == 1 and list(markers[0].get_ydata()) == [1.2, 0.3]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "harmonic balance, unstable" in labels and "simulation" in labels


def test_amplitude_response_accepts_callables_and_series_alone(duff):
    W = np.linspace(0.2, 3.0, 50)
    roots = lambda w, q: HarmonicBalance(duffing()).roots(w, q, **P)
    fig, ax = vp.amplitude_response(W, [0.01], balance=roots, logy=True, level_label="F")
    assert ax.get_yscale() == "log" and len(_data_lines(ax)) == 1
    fig, ax = vp.amplitude_response(W, [0.01], volterra=lambda w, q: duff.amplitude(w, Q0=q, **P))
    (line,) = _data_lines(ax)
    np.testing.assert_allclose(line.get_ydata(), duff.amplitude(W, Q0=0.01, **P), rtol=0, atol=0)


def test_balance_branches_follow_the_fold():
    hb = HarmonicBalance(duffing())
    W = np.linspace(0.5, 2.5, 400)
    A, stable = hb.roots(W, 0.5, **P)
    segs = vp.balance_branches(W, A, stable)
    assert [s[2] for s in segs].count(False) == 1
    (unstable,) = [s for s in segs if not s[2]]
    upper = max((s for s in segs if s[2]), key=lambda s: s[1].max())
    lower = [s for s in segs if s[2] and s is not upper]
    # the unstable branch runs between the two folds and meets both stable branches there
    assert upper[0][-1] == pytest.approx(unstable[0][-1]) and upper[1][-1] == pytest.approx(unstable[1][-1])
    assert any(lw[0][0] == pytest.approx(unstable[0][0]) and lw[1][0] == pytest.approx(unstable[1][0]) for lw in lower)
    for w, a, _ in segs:
        assert np.all(np.diff(w) > 0) and np.all(np.isfinite(a))
    # every root is on some branch
    n_roots = int(np.isfinite(A).sum())
    n_points = sum(len(w) for w, _, _ in segs)
    assert n_roots <= n_points <= n_roots + 4 + 2 * len(segs)


def test_balance_branches_single_root_is_one_segment():
    W = np.linspace(1.0, 2.0, 5)
    A = np.column_stack([np.linspace(1, 2, 5), np.full(5, np.nan)])
    st = np.column_stack([np.ones(5, bool), np.zeros(5, bool)])
    ((w, a, s),) = vp.balance_branches(W, A, st)
    assert s and list(w) == list(W) and list(a) == list(A[:, 0])
    with pytest.raises(PlottingError, match=r"harmonic-balance roots must have shape \(len\(Omega\), k\) = \(5, k\)"):
        vp.balance_branches(W, A[:3], st[:3])


def test_harmonics_response(duff):
    W = np.linspace(0.2, 2.0, 120)
    amps = {m: duff.amplitude(W, Q0=0.1, m=m, **P) for m in (1, 3)}
    fig, ax = vp.harmonics_response(W, amps, simulation={3: ([0.5, 1.0], [1e-4, 2e-3])})
    lines = _data_lines(ax)
    assert len(lines) == 3 and ax.get_yscale() == "log"
    assert all(_finite(ln).size >= 2 for ln in lines)
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels == ["harmonic 1", "harmonic 3", "simulation"]


# ------------------------------------------------------------------ maps
def test_amplitude_map_with_cuts_overlays_lines_and_boundary():
    x = np.linspace(0.1, 1.0, 30)
    y = np.linspace(0.5, 3.0, 26)
    Z = 1.0 / (1.0 + (y[:, None] - 2 * x[None, :]) ** 2)
    rho = x[None, :] * y[:, None]
    fig, (ax_map, ax_cut) = vp.amplitude_map(
        x, y, Z, cuts=(1.0, 2.0), overlays={"series": 1.1 * Z}, lines={"ridge": (x, 2 * x)},
        boundary=rho, xlabel="F (N)", ylabel="f (Hz)", zlabel="amplitude (rad)",
    )
    mesh = _mesh(ax_map)
    assert mesh.get_array().size == Z.size and np.all(np.isfinite(mesh.get_array()))
    assert len(ax_map.collections) >= 2  # the mesh and the rho = 1 contour
    cut_lines = _data_lines(ax_cut)
    assert len(cut_lines) == 4  # two cuts, each with its overlay
    row = int(np.argmin(np.abs(y - 2.0)))
    np.testing.assert_allclose(cut_lines[2].get_ydata(), Z[row], rtol=0, atol=0)
    assert ax_map.get_xlabel() == "F (N)" and ax_cut.get_ylabel() == "amplitude (rad)"
    fig, (ax_map, ax_cut) = vp.amplitude_map(x, y, Z, log=False)
    assert not _data_lines(ax_cut) and np.all(np.isfinite(_mesh(ax_map).get_array()))


def test_kernel_map_program_and_callable_agree():
    ode = helmholtz()
    values = {"k": 1.0, "zeta": 0.2, "b": 0.4}
    prog = kernel_program(ode, 2)
    w = np.linspace(-2, 2, 41)
    fig, ax, mesh = vp.kernel_map(prog, w, values=values)
    expr = prog.expressions()[2]
    s1, s2 = s_symbols(2)
    syms = {p.name: p for p in ode.params}
    f = sp.lambdify((s1, s2, *syms.values()), expr, "numpy")
    fig2, ax2, mesh2 = vp.kernel_map(f, w, args=[values[n] for n in syms])
    a1, a2 = np.asarray(mesh.get_array()), np.asarray(mesh2.get_array())
    assert a1.size == w.size**2 and np.all(np.isfinite(a1)) and np.all(a1 > 0)
    np.testing.assert_allclose(a1, a2, rtol=1e-12, atol=0)
    # the peak sits on a resonance ridge (|w| = sqrt(k) = 1 or |w1 + w2| = 1)
    W1, W2 = np.meshgrid(w, w)
    i = np.argmax(a1.reshape(W1.shape))
    near = np.min(np.abs([np.abs(W1.flat[i]) - 1, np.abs(W2.flat[i]) - 1, np.abs(W1.flat[i] + W2.flat[i]) - 1]))
    assert near <= 0.1


def test_kernel_map_errors(duff):
    w = np.linspace(-2, 2, 11)
    with pytest.raises(PlottingError, match=r"`kernel` is zero \(or not finite\) everywhere on the grid"):
        vp.kernel_map(duff.H2, w, kwargs=dict(k=1.0, zeta=0.1, a=0.5))
    with pytest.raises(PlottingError, match=r"`kernel` must be the program of a second-order kernel"):
        vp.kernel_map(kernel_program(duffing(), 3), w, values=P)
    with pytest.raises(PlottingError, match=r"`values` must give every parameter of the kernel; missing 'b'"):
        vp.kernel_map(kernel_program(helmholtz(), 2), w, values={"k": 1.0, "zeta": 0.2})
    with pytest.raises(PlottingError, match=r"`values` has unknown parameter\(s\) \['q'\]"):
        vp.kernel_map(kernel_program(helmholtz(), 2), w, values={"k": 1.0, "zeta": 0.2, "b": 1.0, "q": 2})
    with pytest.raises(PlottingError, match=r"`values` is for a kernel Program"):
        vp.kernel_map(duff.H2, w, values=P)
    with pytest.raises(PlottingError, match=r"`kernel` must be a callable H2\(s1, s2, ...\) or a Program"):
        vp.kernel_map("H2", w)


def test_convergence_map(duff):
    W = np.linspace(0.3, 2.0, 60)
    Q = np.linspace(0.01, 0.5, 40)
    rho = duff.convergence(W[None, :], Q0=Q[:, None], **P)
    fig, ax, mesh = vp.convergence_map(W, Q, rho, xlabel="Omega", ylabel="Q0", title="rho")
    arr = np.ma.filled(mesh.get_array(), np.nan)
    assert arr.size == rho.size and np.nanmin(arr) < 1 < np.nanmax(arr)
    assert len(ax.collections) == 2  # the mesh and the rho = 1 contour
    assert mesh.norm.vmin == pytest.approx(1e-2) and mesh.norm.vmax == pytest.approx(1e2)


def test_helpers_draw_into_a_given_axes(duff):
    fig, axes = plt.subplots(1, 2)
    W = np.linspace(0.5, 2.0, 20)
    f1, a1 = vp.amplitude_response(W, [0.1], volterra=lambda w, q: duff.amplitude(w, Q0=q, **P), ax=axes[0])
    f2, a2, _ = vp.convergence_map(W, W, np.outer(W, W), ax=axes[1])
    assert f1 is fig and f2 is fig and a1 is axes[0] and a2 is axes[1]
    with pytest.raises(PlottingError, match=r"`ax` must be a matplotlib Axes or None; got str"):
        vp.amplitude_response(W, [0.1], volterra=lambda w, q: w, ax="left")


# ---------------------------------------------------------------- errors
def test_argument_errors(duff):
    W = np.linspace(0.5, 2.0, 10)
    vol = lambda w, q: duff.amplitude(w, Q0=q, **P)
    with pytest.raises(PlottingError, match=r"`Omega` must be a 1-D array of at least 2 values; got shape \(\)"):
        vp.amplitude_response(1.0, [0.1], volterra=vol)
    with pytest.raises(PlottingError, match=r"`Omega` must be a 1-D array of real numbers; got dict"):
        vp.amplitude_response({}, [0.1], volterra=vol)
    with pytest.raises(PlottingError, match=r"`Omega` must be finite; got non-finite values"):
        vp.amplitude_response([1.0, np.nan], [0.1], volterra=vol)
    with pytest.raises(PlottingError, match=r"`Omega` must be > 0; got a minimum of -1.0"):
        vp.amplitude_response([-1.0, 1.0], [0.1], volterra=vol)
    with pytest.raises(PlottingError, match=r"`Q0_levels` must be a non-empty 1-D sequence of finite numbers"):
        vp.amplitude_response(W, [], volterra=vol)
    with pytest.raises(PlottingError, match=r"nothing to draw: give at least one of `volterra`, `balance` or `simulation`"):
        vp.amplitude_response(W, [0.1])
    with pytest.raises(PlottingError, match=r"`convergence` marks the Volterra curve: give `volterra` too"):
        vp.amplitude_response(W, [0.1], balance=HarmonicBalance(duffing()), params=P, convergence=vol)
    with pytest.raises(PlottingError, match=r"`volterra` must be a callable or None; got float"):
        vp.amplitude_response(W, [0.1], volterra=1.0)
    with pytest.raises(PlottingError, match=r"`simulation` must be a mapping Q0 -> \(Omega_points, amplitudes\); got list"):
        vp.amplitude_response(W, [0.1], simulation=[(W, W)])
    with pytest.raises(PlottingError, match=r"`simulation`\[0.1\] must be two arrays of the same length"):
        vp.amplitude_response(W, [0.1], simulation={0.1: ([1.0, 2.0], [1.0])})
    with pytest.raises(PlottingError, match=r"`balance` must return \(A, stable\) arrays"):
        vp.amplitude_response(W, [0.1], balance=lambda w, q: w)
    with pytest.raises(PlottingError, match=r"`balance` must be a HarmonicBalance or a callable"):
        vp.amplitude_response(W, [0.1], balance="hb")
    with pytest.raises(PlottingError, match=r"`amplitudes` must be a non-empty mapping harmonic m -> values; got list"):
        vp.harmonics_response(W, [W])
    with pytest.raises(PlottingError, match=r"`amplitudes`\[3\] must have the shape of `Omega` \(10,\); got \(3,\)"):
        vp.harmonics_response(W, {3: [1.0, 2.0, 3.0]})
    with pytest.raises(PlottingError, match=r"`simulation`\[1\] must be two arrays of the same length"):
        vp.harmonics_response(W, {1: W}, simulation={1: ([1.0], [1.0, 2.0])})


def test_map_errors():
    x, y = np.linspace(0, 1, 5), np.linspace(0, 1, 4)
    Z = np.ones((4, 5))
    with pytest.raises(PlottingError, match=r"`Z` must have shape \(len\(y\), len\(x\)\) = \(4, 5\); got \(5, 4\)"):
        vp.amplitude_map(x, y, Z.T)
    with pytest.raises(PlottingError, match=r"`Z` must be a real 2-D array; got dict"):
        vp.amplitude_map(x, y, {})
    with pytest.raises(PlottingError, match=r"`overlays\['v'\]` must have shape"):
        vp.amplitude_map(x, y, Z, overlays={"v": Z[:2]})
    with pytest.raises(PlottingError, match=r"`cuts` value 2 is outside the `y` range \[0, 1\]"):
        vp.amplitude_map(x, y, Z, cuts=(2.0,))
    with pytest.raises(PlottingError, match=r"amplitude: no finite positive value to draw"):
        vp.amplitude_map(x, y, np.zeros((4, 5)))
    with pytest.raises(PlottingError, match=r"`Z`: no finite value to draw"):
        vp.amplitude_map(x, y, np.full((4, 5), np.nan), log=False)
    with pytest.raises(PlottingError, match=r"`decades` must be a positive number; got 0"):
        vp.convergence_map(x, y, Z, decades=0)
    with pytest.raises(PlottingError, match=r"`rho`: no finite positive value to draw"):
        vp.convergence_map(x, y, np.full((4, 5), np.nan))


def test_missing_matplotlib_is_a_clear_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "matplotlib.pyplot", None)  # makes the import fail
    with pytest.raises(MissingDependencyError, match=r"the plot helpers need matplotlib .*pip install 'volterra-sym\[plot\]'"):
        vp.pyplot()
    with pytest.raises(ImportError):  # also catchable as an ImportError
        vp.convergence_map([1, 2], [1, 2], np.ones((2, 2)))


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: vp.amplitude_response([1, 2], [1], simulation={1.0: 5}), r"`simulation`\[1\] must be two arrays"),
        (lambda: vp.amplitude_map([1, 2], [1, 2], np.ones((2, 2)), cuts="x"), r"`cuts` must be a sequence of `y` values"),
        (lambda: vp.amplitude_map([1, 2], [1, 2], np.ones((2, 2)), lines={"a": 5}), r"`lines`\['a'\] must be a pair"),
        (lambda: vp.amplitude_map([1, 2], [1, 2], np.ones((2, 2)), lines={"a": ([1, 2], [1])}), r"differ in shape"),
        (lambda: vp.amplitude_map([1, 2], [1, 2], np.ones((2, 2)), overlays=5), r"`overlays` must be a mapping"),
        (lambda: vp.convergence_map([1, 2], [1, 2], np.ones((2, 2)), decades=True), r"`decades` must be a positive number"),
    ],
)
def test_malformed_arguments_are_plotting_errors(call, match):
    with pytest.raises(PlottingError, match=match):
        call()


def test_plotting_modules_are_private():
    import volterra_sym.plotting as pkg

    assert not hasattr(pkg, "maps") and not hasattr(pkg, "response")
    assert pkg.amplitude_map.__module__ == "volterra_sym.plotting._maps"
    assert pkg.amplitude_response.__module__ == "volterra_sym.plotting._response"
