"""The convergence indicator (issue 11): ``convergence_ratio`` against a simulated battery.

The battery (``tests/data/make_indicator_battery.py``: 10 cases, 97 points) is simulated
once and cached in ``tests/data/indicator_battery.npz`` (the reference ``c1``: a
quasi-static sweep up in ``Q0``, which follows the small-amplitude branch to its fold;
``c1_rest``: from rest); the series side ``c_n(1)``,
``n = 1..11``, is recomputed here by the engine's numeric recursion
(:func:`volterra_sym._harmonics.harmonic_value`, ~0.1 s per case). The truncation error
at order ``N`` is ``|sum_{n <= N} c_n(1) - c_sim(1)| / |c_sim(1)|`` (inf where the
simulation has no periodic response). Tolerances: "trust" is ``rho < 0.5`` and means an
error of at most 10 %; "plainly converges" is an order-11 error below 1e-4 and must read
``rho < 1``.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose, assert_array_equal

from volterra_sym._harmonics import harmonic_value
from volterra_sym._indicator import convergence_ratio, indicator_source, series_convergence

DATA = Path(__file__).resolve().parent / "data"
TRUST, TRUST_ERROR = 0.5, 0.10
PLAIN_ERROR = 1e-4


def _load_battery_script():
    spec = importlib.util.spec_from_file_location("make_indicator_battery", DATA / "make_indicator_battery.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


BATTERY = _load_battery_script()


def two_order_ratio(c, nonzero):
    """The previous indicator: the two highest nonzero orders <= N (generated `convergence` before issue 11)."""
    n1, n2 = [n for n in nonzero if n <= c.shape[0]][-2:]
    return (np.abs(c[n2 - 1]) / np.abs(c[n1 - 1])) ** (1.0 / (n2 - n1))


@pytest.fixture(scope="module")
def battery():
    """Cached simulations with the series recomputed: dict of arrays over the points."""
    data = np.load(DATA / "indicator_battery.npz")
    points = list(BATTERY.points())
    c = np.zeros((BATTERY.MAX_ORDER, len(points)), dtype=complex)
    for case, (_label, name, values, *_) in enumerate(BATTERY.BATTERY):
        rows = [p for p, point in enumerate(points) if point[0] == case]
        Om = np.array([points[p][4] for p in rows])
        Q0 = np.array([points[p][5] for p in rows])
        per_order = harmonic_value(BATTERY.ode_of(name), Om, Q0, values, order=BATTERY.MAX_ORDER, per_order=True)
        for n, value in per_order.items():
            c[n - 1, rows] = value
    nonzero = tuple(n for n in range(1, BATTERY.MAX_ORDER + 1) if np.any(c[n - 1] != 0))
    error = {}
    for N in BATTERY.ORDERS:
        with np.errstate(invalid="ignore"):
            e = np.abs(c[:N].sum(axis=0) - data["c1"]) / np.abs(data["c1"])
        error[N] = np.where(data["ok"], e, np.inf)
    return {"data": data, "points": points, "c": c, "nonzero": nonzero, "error": error}


def test_cache_matches_the_battery(battery):
    data, points = battery["data"], battery["points"]
    assert_array_equal(data["case"], [p[0] for p in points])
    assert_array_equal(data["Omega"], [p[4] for p in points])
    assert_array_equal(data["Q0"], [p[5] for p in points])
    assert len(BATTERY.BATTERY) >= 6 and len(points) >= 60
    assert np.all(data["ok"])
    # from rest, the softening Duffing at Omega = 0.8, Q0 = 0.6 escapes (no periodic response)
    failed = [(points[p][1], points[p][4], points[p][5]) for p in np.flatnonzero(~data["ok_rest"])]
    assert failed == [("softening Duffing", 0.8, 0.6)]
    assert battery["nonzero"] == (1, 3, 5, 7, 9, 11)  # c_n(1) vanishes at even n (parity of the +-1 tuples)


def test_simulation_agrees_with_the_series_where_the_series_has_settled(battery):
    """The reference is independent of the series: where orders 9 and 11 agree to 1e-6, it agrees to 1e-6."""
    c = battery["c"]
    c9, c11 = c[:9].sum(axis=0), c.sum(axis=0)
    settled = np.abs(c11 - c9) < 1e-6 * np.abs(c9)
    assert settled.sum() >= 10
    assert np.all(battery["error"][11][settled] < 1e-6), battery["error"][11][settled].max()


@pytest.mark.parametrize("N", BATTERY.ORDERS)
def test_below_half_the_truncation_is_within_ten_percent(battery, N):
    """(a) Wherever rho < 0.5 the order-N truncation is within 10 % of the simulation."""
    rho = convergence_ratio(battery["c"][:N], battery["nonzero"])
    error = battery["error"][N]
    trusted = rho < TRUST
    wrong = [(battery["points"][p][1:2] + battery["points"][p][4:], rho[p], error[p])
             for p in np.flatnonzero(trusted & (error > TRUST_ERROR))]
    assert wrong == []
    # with margin: every point off by more than 10 % reads at least 0.7
    assert rho[error > TRUST_ERROR].min() > 0.7
    # the test has teeth: many points are trusted, many are wrong by more than 10 %
    assert trusted.sum() >= 25 and (error > TRUST_ERROR).sum() >= 25


def test_below_one_where_the_series_plainly_converges(battery):
    """(b) rho < 1 wherever the order-11 truncation is within 1e-4 of the simulation."""
    rho = convergence_ratio(battery["c"], battery["nonzero"])
    plain = battery["error"][11] < PLAIN_ERROR
    assert plain.sum() >= 25
    assert np.all(rho[plain] < 1.0), rho[plain].max()


def test_flags_the_issue_case(battery):
    """(c) Quadratic+cubic, Omega = 1.7, Q0 = 5.7: the old ratio said 0.35 where order 7 is 2.8x off."""
    p = next(p for p, point in enumerate(battery["points"]) if point[0] == 0 and point[5] == 5.7)
    c = battery["c"][:, p]
    assert_allclose(battery["error"][7][p], 2.79, rtol=0.01)
    assert_allclose(two_order_ratio(c[:7], battery["nonzero"]), 0.350, rtol=0.01)
    for N in BATTERY.ORDERS:
        assert convergence_ratio(c[:N], battery["nonzero"]) >= TRUST
    # about the truth: the fold that ends the small-amplitude branch is near Q0 = 2.9
    assert_allclose(convergence_ratio(c[:7], battery["nonzero"]), 2.326, rtol=1e-3)


@pytest.mark.parametrize("N", (7, 11))
def test_the_two_order_ratio_fails_the_battery(battery, N):
    """(d) The previous indicator says "trust it" at points off by more than 10 % (3 at order 7, 2 at 11).

    At order 9 it happens not to: its denominator c_7 is the accidentally small order, which
    inflates the ratio (and makes it read > 1 where the series plainly converges).
    """
    old = two_order_ratio(battery["c"][:N], battery["nonzero"])
    assert np.any((old < TRUST) & (battery["error"][N] > TRUST_ERROR))


def test_from_rest_may_end_on_a_branch_the_series_cannot_see(battery):
    """Bistable points: the sweep stays on the small branch (the series' branch), rest jumps.

    Recorded, not judged: there the series converges to the small branch (within 5 % at
    order 11) while the response from rest is on the large-amplitude branch (> 100 % off),
    at indicator values down to 0.46 (hardening Duffing far above resonance, from
    ``Q0 ~ 0.6 Q0_fold``). No indicator computed from the series can see that branch.
    """
    data, points, c = battery["data"], battery["points"], battery["c"]
    differs = ~np.isclose(data["c1"], data["c1_rest"], rtol=1e-3, atol=0)
    where = [(points[p][1], points[p][5]) for p in np.flatnonzero(differs)]
    far = [(q, "hardening Duffing, far above resonance") for q in (4.5, 4.9, 5.3, 5.7, 6.1, 6.4, 7.2)]
    assert where == ([("quadratic+cubic, issue 11", 2.5), ("quadratic+cubic, issue 11", 2.8),
                      ("hardening Duffing, fold", 0.5)] + [(label, q) for q, label in far]
                     + [("softening Duffing", 0.6)])
    jumped = np.flatnonzero(differs & data["ok_rest"])
    rest_error = np.abs(c[:, jumped].sum(axis=0) - data["c1_rest"][jumped]) / np.abs(data["c1_rest"][jumped])
    assert np.all(battery["error"][11][jumped] < 0.05) and np.all(rest_error > 1.0)
    assert_allclose(convergence_ratio(c[:, jumped], battery["nonzero"]).min(), 0.46, atol=0.01)


@pytest.fixture(scope="module")
def harmonics(battery):
    """``c_n(m)``, ``m = 0..3`` (the harmonics of most generated modules), per point: (m, n, point)."""
    points = battery["points"]
    c = np.zeros((4,) + battery["c"].shape, dtype=complex)
    c[1] = battery["c"]
    for case, (_label, name, values, *_) in enumerate(BATTERY.BATTERY):
        rows = [p for p, point in enumerate(points) if point[0] == case]
        Om = np.array([points[p][4] for p in rows])
        Q0 = np.array([points[p][5] for p in rows])
        for m in (0, 2, 3):
            per_order = harmonic_value(BATTERY.ode_of(name), Om, Q0, values, m=m, order=BATTERY.MAX_ORDER, per_order=True)
            for n, value in per_order.items():
                c[m, n - 1, rows] = value
    cases = np.array([p[0] for p in points])
    return c, cases


@pytest.mark.parametrize("N", BATTERY.ORDERS)
def test_the_modules_indicator_keeps_both_promises(battery, harmonics, N):
    """Issue 24: one reading from the norms over the harmonics 0..3 keeps (a) and (b) on the battery."""
    c, cases = harmonics
    rho = np.zeros(len(cases))
    for case in np.unique(cases):
        at = cases == case
        nonzero = [tuple(n for n in range(1, N + 1) if np.any(c[m, n - 1, at] != 0)) for m in range(4)]
        rho[at] = series_convergence([c[m, :N][:, at] for m in range(4) if nonzero[m]],
                                     [z for z in nonzero if z], [False] * sum(map(bool, nonzero)))
    error = battery["error"][N]
    assert not np.any((rho < TRUST) & (error > TRUST_ERROR))
    assert rho[error > TRUST_ERROR].min() > 0.7 and (rho < TRUST).sum() >= 25
    if N == 11:
        assert np.all(rho[error < PLAIN_ERROR] < 1.0), rho[error < PLAIN_ERROR].max()


# --------------------------------------------------------------- edge cases (e)
ODD = (1, 3, 5, 7)


def test_geometric_series_gives_its_ratio_exactly():
    q = np.array([0.1, 0.7, 1.3])
    c = np.stack([q**n * (1 if n % 2 else 0) for n in range(1, 8)])
    assert_allclose(convergence_ratio(c, ODD), q, rtol=1e-14)


def test_homogeneous_in_the_forcing():
    """c_n scales as Q0**n, so rho scales as Q0 (it estimates Q0 / R)."""
    rng = np.random.default_rng(3)
    a = rng.normal(size=(7, 5)) + 1j * rng.normal(size=(7, 5))
    Q0 = 2.5
    scaled = a * Q0 ** np.arange(1, 8)[:, None]
    assert_allclose(convergence_ratio(scaled, tuple(range(1, 8))), Q0 * convergence_ratio(a, tuple(range(1, 8))), rtol=1e-12)


def test_a_small_late_order_does_not_lower_it():
    c = np.array([1.0, 0, 0.5**2, 0, 0.5**4, 0, 1e-9])
    assert_allclose(convergence_ratio(c, ODD), 0.5, rtol=1e-14)
    assert two_order_ratio(c, ODD) < 0.01  # the old ratio reads the dip


def test_orders_above_the_rows_are_ignored_and_complex_equals_modulus():
    c = np.array([0.3 - 0.4j, 0, 0.02j, 0, -0.004, 0, 0.0001 + 0.0002j])
    assert_allclose(convergence_ratio(c, ODD + (9, 11)), convergence_ratio(np.abs(c), ODD), rtol=1e-15)
    assert_allclose(convergence_ratio(c[:5], ODD), max((0.004 / 0.5) ** 0.25, (0.004 / 0.02) ** 0.5, (0.02 / 0.5) ** 0.5))


def test_terminating_series_is_zero():
    """A linear ODE (c(1) = c_1(1) exactly) or an identically zero harmonic: R = inf, rho = 0."""
    c = np.array([[0.5, np.nan, 2.0], [0, np.nan, 0], [0, np.nan, 0]])
    assert_array_equal(convergence_ratio(c, (1,), terminates=True), [0.0, np.nan, 0.0])
    assert_array_equal(convergence_ratio(np.zeros((3, 2)), (), terminates=True), [0.0, 0.0])
    # not known to terminate: one order cannot be judged
    assert_array_equal(convergence_ratio(c, (1,)), [np.inf, np.nan, np.inf])
    assert_array_equal(convergence_ratio(np.zeros((3, 2)), ()), [np.inf, np.inf])
    # the series has orders beyond the rows: not exact
    assert_array_equal(convergence_ratio(c[:1], (1, 3), terminates=True), [np.inf, np.nan, np.inf])


def test_zero_forcing_is_zero_and_a_vanishing_lowest_order_is_inf():
    zero = np.zeros((7, 2))
    assert_array_equal(convergence_ratio(zero, ODD), [0.0, 0.0])
    assert convergence_ratio(np.array([0.0, 0, 0.1, 0, 0.01, 0, 0.001]), ODD) == np.inf


def test_a_vanishing_second_order_passes_the_anchor_on():
    """Issue 24: ``b = 0`` removes the even orders of a structurally mixed series: the next order anchors."""
    vanishing = np.array([1.0, 0, 0.0, 0, 0.1, 0, 0.01])
    assert_allclose(convergence_ratio(vanishing, ODD), max(0.1 ** 0.25, 0.01 ** (1 / 6), 0.1 ** 0.5), rtol=1e-14)
    mixed = np.array([1.0, 0.0, 0.25, 0.0, 0.25**2, 0.0, 0.25**3])  # geometric in Q0**2, even orders zero here
    assert_allclose(convergence_ratio(mixed, tuple(range(1, 8))), 0.5, rtol=1e-14)


def test_no_order_at_all():
    """Issue 24 item 5: ``convergence_ratio([], [])`` raised IndexError; nothing to judge is inf (0 if exact)."""
    assert convergence_ratio([], []) == np.inf and type(convergence_ratio([], [])) is np.float64
    assert convergence_ratio([], [], terminates=True) == 0.0
    assert convergence_ratio(np.zeros((0, 3)), (1, 3)).tolist() == [np.inf] * 3


def test_each_parity_anchors_its_own_orders():
    """Issue 24: a faint parity (a small quadratic term: s_2, s_4, ... tiny) must not anchor the other."""
    b = 1e-4
    s = np.array([1.0, b * 0.1, 0.01, b * 0.001, 1e-4, b * 1e-5, 1e-6])
    rho = convergence_ratio(s, tuple(range(1, 8)))
    assert_allclose(rho, 0.1, rtol=1e-12)
    assert (s[2] / s[1]) > 1  # what an even anchor would make of the odd orders


def test_series_convergence_sums_the_lines():
    """One estimate from every line: a line first reached at order 4 that dips cannot lower it."""
    q = 0.4
    fundamental = np.array([q**n if n % 2 else 0.0 for n in range(1, 8)])
    late = np.array([0, 0, 0, 1e-3 * q**4, 0, 1e-9, 0])  # orders 4 and 6 of a faint line
    rho = series_convergence([fundamental, late, np.zeros(7)], [ODD, (4, 6), ()], [False, False, True])
    assert_allclose(rho, q, rtol=1e-3)
    assert convergence_ratio(late, (4, 6)) < 0.01  # its own reading
    assert series_convergence([fundamental], [(1,)], [True]) == 0.0  # every line terminates: exact
    assert series_convergence([fundamental[:1]], [ODD], [False]) == np.inf  # one order: cannot judge


def test_nan_in_nan_out_pointwise():
    c = np.ones((7, 4))
    c[4, 1] = np.nan
    c[0, 2] = np.nan
    rho = convergence_ratio(c, ODD)
    assert_array_equal(np.isnan(rho), [False, True, True, False])
    assert_allclose(rho[[0, 3]], 1.0)


def test_broadcast_shapes_and_dtype():
    rng = np.random.default_rng(7)
    c = rng.normal(size=(9, 2, 3, 4))
    rho = convergence_ratio(c, (1, 3, 5, 7, 9))
    assert rho.shape == (2, 3, 4) and rho.dtype == np.float64
    assert_allclose(rho[1, 2, 3], convergence_ratio(c[:, 1, 2, 3], (1, 3, 5, 7, 9)), rtol=0)
    scalar = convergence_ratio(c[:, 0, 0, 0], (1, 3, 5, 7, 9))
    assert type(scalar) is np.float64
    assert type(convergence_ratio(c[:, 0, 0, 0], (1,), terminates=True)) is np.float64


def test_inputs_are_not_modified():
    c = np.array([0.3 - 0.4j, 0, 0.02j, 0, -0.004, 0, 0.0001 + 0.0002j])
    before = c.copy()
    convergence_ratio(c, ODD)
    assert_array_equal(c, before)


def test_source_is_self_contained():
    """Generated modules include the source verbatim: it must run with numpy as its only name."""
    namespace = {"np": np}
    exec(indicator_source(), namespace)
    c = np.array([[0.3, 1.0], [0, 0], [0.02, 0.5], [0, 0], [0.004, 0.2]])
    assert_array_equal(namespace["convergence_ratio"](c, ODD), convergence_ratio(c, ODD))
    assert_array_equal(namespace["series_convergence"]([c, c], [ODD, ODD], [False, False]), convergence_ratio(c, ODD))


def test_dask_stays_lazy():
    da = pytest.importorskip("dask.array")
    c = np.random.default_rng(1).normal(size=(7, 40))
    lazy = convergence_ratio(da.from_array(c, chunks=(7, 10)), ODD)
    assert isinstance(lazy, da.Array)
    assert_allclose(lazy.compute(), convergence_ratio(c, ODD), rtol=1e-15)


def test_convergence_template_renders_a_working_function():
    """``codegen/templates/convergence.py.jinja`` renders valid code: one indicator from every harmonic."""
    from types import SimpleNamespace

    from volterra_sym.codegen import template_environment

    context = dict(
        signature="Omega, a, Q0", max_order=7, public=[SimpleNamespace(name=n) for n in ("Omega", "a", "Q0")],
        arg_docs="    Omega, a, Q0 : array_like of float\n        Arguments.\n",
        indicator_source=indicator_source(), series_terminates={1: False, 2: True, 3: False})
    template = template_environment().get_template("convergence.py.jinja")
    text = template.render(overridden=[], **context)
    overridden = template.render(overridden=["convergence"], **context)
    assert "def convergence_ratio(" in overridden and "def convergence(" not in overridden
    rows = np.array([[0.5, 2.0], [0, 0], [0.02, 0.3], [0, 0], [0.004, 0.2], [0, 0], [1e-5, 0.1]])
    third = np.array([[0, 0], [0, 0], [0.01, 0.1], [0, 0], [0.003, 0.2], [0, 0], [1e-4, 0.1]])

    class ArgumentError(ValueError):
        pass

    namespace = {
        "np": np, "ArgumentError": ArgumentError, "MAX_ORDER": 7, "ARGUMENTS": ("Omega", "a", "Q0"),
        "HARMONICS": (1, 2, 3), "NONZERO_ORDERS": {1: ODD, 2: (), 3: (3, 5, 7)},
        "_HARMONIC_ORDERS": {1: "c1", 2: "c2", 3: "c3"},
        "_where_stable": lambda r, values, fill=np.nan: r,  # the module's stability mask: all stable here
        "_check_order": lambda order: order, "_real": lambda name, x: x,
        "_run": lambda body, names, values, extra, rows, post: post(
            rows_of[body][:rows] * (1.0 + 0.0 * values[0])),
    }
    rows_of = {"c1": rows, "c2": np.zeros((7, 2)), "c3": third}
    exec(compile(text, "convergence.py", "exec"), namespace)
    convergence = namespace["convergence"]
    assert_allclose(convergence(1.0, 0.1, 0.3, order=7), convergence_ratio(rows + third, ODD), rtol=1e-15)
    with pytest.raises(ArgumentError, match=r"`order` = 1 leaves 1 nonzero order\(s\) of the series.*raise `order`"):
        convergence(1.0, 0.1, 0.3, order=1)
    assert namespace["SERIES_TERMINATES"] == {1: False, 2: True, 3: False}
