"""One convergence indicator for every line and output (issue 24): tones, a system, periodic inputs.

The battery (``tests/data/make_indicator_lines_battery.py``: 4 two-tone sweeps of the
``duffing_two_tone`` oscillator, the ``two_dof`` system at 4 frequencies, 2 periodic
inputs; 80 simulated points, 75 with a periodic response) is cached in
``tests/data/indicator_lines_battery.npz``; the series side is recomputed here (the
generated ``duffing_two_tone`` and ``two_dof`` modules, the engine's
``periodic_response``).

The promise judged (``TRUST = 0.5``, ``LINE_ERROR = 0.10``): wherever the indicator of a
point reads below 0.5, **every line** (and output) with at least two nonzero orders
``<= N`` has its order-``N`` truncation within 10 % (relative) of the simulation, at
the module's default order (``N = 7`` for the tones, 9 for the system and the periodic
inputs); a line fainter than ``FAINT = 1 %`` of the norm ``s_n0 = sum_m |c_n0(m)|`` of its
lowest order ``n0`` (a high harmonic of a periodic input, the line ``(3, 0)`` of a cubic
two-tone response) within 10 % of 1 % of that norm instead: such a line's own orders rise
towards the common envelope, and its relative error can exceed 10 % where the series
converges. Lines that vanish at the point (``b = 0`` removes the even lines) are checked
to vanish in the simulation instead.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

import generated.duffing_two_tone as tones
import generated.two_dof as two_dof
from volterra_sym import PolynomialODE
from volterra_sym._indicator import convergence_ratio, orders_convergence, series_convergence
from volterra_sym._multitone import multitone_lines
from volterra_sym._nofrf import nofrf
from volterra_sym._spectrum import periodic_response, sine_lines

DATA = Path(__file__).resolve().parent / "data"
TRUST, LINE_ERROR = 0.5, 0.10
#: a line fainter than this fraction of the norm of its lowest order is judged against that
FAINT = 0.01

spec = importlib.util.spec_from_file_location("make_indicator_lines_battery", DATA / "make_indicator_lines_battery.py")
BATTERY = importlib.util.module_from_spec(spec)
spec.loader.exec_module(BATTERY)
CACHE = np.load(DATA / "indicator_lines_battery.npz")
SCALES = np.array(BATTERY.SCALES)


def _quadratic_cubic() -> PolynomialODE:
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    zeta, k, a, b = sp.symbols("zeta k a b")
    return PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + b * y**2 + a * y**3 - u, y, u)


def _judge(rho, lines, norms):
    """``lines``: per line (series per order, simulated value) over the points -> worst errors.

    The error of a line is relative to its simulated value, or to ``FAINT`` times the
    norm ``s_n0`` of its lowest order ``n0`` (``norms``: ``s_n`` over every line) if that
    is larger: a line much fainter than the rest of its order is judged against its order.
    """
    worst = np.zeros(len(rho))
    for per_order, simulated in lines:
        series = per_order.sum(axis=0)
        vanishes = series == 0
        assert np.all(np.abs(simulated[vanishes]) < 1e-8 * norms[0][vanishes])  # zero by symmetry in both
        n0 = np.argmax(per_order != 0, axis=0)
        floor = FAINT * np.take_along_axis(norms, n0[None], axis=0)[0]
        with np.errstate(invalid="ignore", divide="ignore"):
            error = np.abs(series - simulated) / np.maximum(np.abs(simulated), floor)
        error = np.where(vanishes, 0.0, error)
        worst = np.maximum(worst, np.where(np.isnan(simulated), np.inf, error))
    return worst


def _norms(rows):
    return sum(np.abs(r) for r in rows)


def _tone_battery(N):
    rho, worst, where = [], [], []
    lines = list(tones.NONZERO_ORDERS)
    for g, (label, P, p, Q) in enumerate(BATTERY.TONES):
        w = np.array(P) * BATTERY.OMEGA0
        args = (w[0], w[1], p["k"], p["zeta"], p["a"], p["b"], SCALES * Q[0], SCALES * Q[1])
        judged, rows = [], []
        for m in lines:
            rows.append(np.array(tones.harmonic_orders(*args, m=m, order=N)))
            if sum(n <= N for n in tones.NONZERO_ORDERS[m]) < 2:
                continue
            h = int(np.dot(P, m))
            sim = np.where(CACHE["tone_ok"][g], CACHE["tone_c"][g, :, abs(h)], np.nan)
            judged.append((rows[-1], sim if h >= 0 else np.conj(sim)))
        rho.append(tones.convergence(*args, order=N))
        worst.append(_judge(rho[-1], judged, _norms(rows)))
        where += [(label, s) for s in SCALES]
    return np.concatenate(rho), np.concatenate(worst), where


def _system_battery(N=9):
    P = BATTERY.SYSTEM_PARAMS
    Om, Q0 = np.meshgrid(CACHE["system_omegas"], CACHE["system_q0s"], indexing="ij")
    args = (Om.ravel(), P["k1"], P["k2"], P["c1"], P["c2"], P["a"], P["b"], Q0.ravel())
    ok = CACHE["system_ok"].ravel()
    judged, every = [], []
    for m in two_dof.HARMONICS:
        rows = np.array(two_dof.harmonic_orders(*args, m=m, order=N))  # (output, order, point)
        for i in range(2):
            every.append(rows[i])
            if sum(n <= N for n in two_dof.OUTPUT_ORDERS[m][i]) >= 2:
                judged.append((rows[i], np.where(ok, CACHE["system_c"][:, :, i, m].ravel(), np.nan)))
    rho = two_dof.convergence(*args, order=N)
    return rho, _judge(rho, judged, _norms(every)), [("two_dof", o, q) for o, q in zip(Om.ravel(), Q0.ravel())]


def _periodic_battery(N=9):
    ode = _quadratic_cubic()
    rho, worst, where = [], [], []
    H = BATTERY.PERIODIC_HARMONICS
    for g, (label, Omega, p, A, phases) in enumerate(BATTERY.PERIODIC):
        per_point, rhos = [], []
        for s in SCALES:
            per = periodic_response(ode, Omega, [s * a for a in A], phases, p, order=N, harmonics=3 * N, per_order=True)
            rhos.append(orders_convergence(per))
            per_point.append(np.array([per[n] for n in range(1, N + 1)]))  # (order, M)
        c = np.stack(per_point, axis=-1)  # (order, M, point)
        judged = [(c[:, M], np.where(CACHE["periodic_ok"][g], CACHE["periodic_c"][g, :, M], np.nan))
                  for M in range(H + 1) if np.count_nonzero(np.any(c[:, M] != 0, axis=-1)) >= 2]
        rho.append(np.array(rhos))
        worst.append(_judge(rho[-1], judged, _norms(c[:, M] for M in range(c.shape[1]))))
        where += [(label, s) for s in SCALES]
    return np.concatenate(rho), np.concatenate(worst), where


@pytest.fixture(scope="module")
def battery():
    kinds = {"tones": _tone_battery(7), "system": _system_battery(), "periodic": _periodic_battery()}
    return kinds


def test_cache_holds_the_points():
    assert CACHE["tone_c"].shape[:2] == (len(BATTERY.TONES), len(SCALES))
    n = CACHE["tone_ok"].size + CACHE["system_ok"].size + CACHE["periodic_ok"].size
    assert n >= 60 and n == 80
    # the softening tones blow up from s = 0.7 on
    assert CACHE["tone_ok"].sum() == 36 and np.all(CACHE["periodic_ok"])
    # the system from rest at Omega = 0.5, Q0 = 0.45 does not settle
    assert np.argwhere(~CACHE["system_ok"]).tolist() == [[0, 4]]


@pytest.mark.parametrize("kind", ("tones", "system", "periodic"))
def test_below_half_every_line_is_within_ten_percent(battery, kind):
    rho, worst, where = battery[kind]
    trusted = rho < TRUST
    wrong = [(where[p], rho[p], worst[p]) for p in np.flatnonzero(trusted & (worst > LINE_ERROR))]
    assert wrong == []
    assert trusted.sum() >= 4 and (~trusted).sum() >= 3  # the test has teeth: points on both sides


def test_the_battery_has_teeth(battery):
    rho = np.concatenate([battery[k][0] for k in battery])
    worst = np.concatenate([battery[k][1] for k in battery])
    assert (rho < TRUST).sum() >= 30 and (worst > LINE_ERROR).sum() >= 20
    assert rho[worst > LINE_ERROR].min() > 0.5


def test_issue_case_reads_divergent_for_every_line():
    """Omega = (0.8, 1.3), a = .2, b = .4, Q = (.4, .35): line (3, -1)'s own ratio read 0.37.

    Its order-7 value (orders 4 and 6) is 49 % off the simulation (and 75 % at order 7
    over the module's lines); the common indicator reads > 1 (the series diverges).
    """
    args = (0.8, 1.3, 1.0, 0.3, 0.2, 0.4, 0.4, 0.35)
    lines = multitone_lines(_quadratic_cubic(), [0.8, 1.3], [0.4, 0.35], {"k": 1.0, "zeta": 0.3, "a": 0.2, "b": 0.4},
                            order=7)
    own = np.array([abs(lines.get((n, (3, -1)), 0)) for n in range(1, 8)])
    assert_allclose(convergence_ratio(own, (4, 6)), 0.373, atol=2e-3)  # the old per-line reading
    g = 0
    sim = CACHE["tone_c"][g, -1, abs(8 * 3 - 13)]
    assert_allclose(abs(sum(v for (n, m), v in lines.items() if m == (3, -1)) - sim) / abs(sim), 0.49, atol=0.01)
    every = [np.array([abs(lines.get((n, m), 0)) for n in range(1, 8)]) for m in sorted({m for _, m in lines})]
    nonzero = [tuple(n for n in range(1, 8) if c[n - 1]) for c in every]
    assert series_convergence(every, nonzero, [False] * len(every)) > 1.0
    assert tones.convergence(*args) > 1.0


def test_order_five_is_not_covered(battery):
    """Recorded: at order 5 (below the modules' default 7) two tone points read < 0.5 and miss.

    The hardening sweep at s = 0.3 reads 0.496 where line (3, 0) is 26 % off, the cubic one at
    s = 0.2 reads 0.417 at 10.1 %: with three orders the estimate is biased low (next to a
    fold it reads well below the true ratio), so the promise is stated at N >= 7.
    """
    rho, worst, where = _tone_battery(5)
    wrong = [(where[p][0], where[p][1]) for p in np.flatnonzero((rho < TRUST) & (worst > LINE_ERROR))]
    assert wrong == [("hardening, Omega = (0.7, 1.1)", 0.3), ("cubic only, Omega = (0.9, 1.3)", 0.2)]
    assert worst[np.isfinite(worst) & (rho < TRUST)].max() < 0.3


def test_worst_trusted_errors_are_recorded(battery):
    """The measured margins at the promise's orders (7 tones, 9 otherwise): 3.0 %, 0.43 %, 0.69 %."""
    for kind, measured in (("tones", 0.0302), ("system", 0.00428), ("periodic", 0.00686)):
        rho, worst, _ = battery[kind]
        assert_allclose(worst[rho < TRUST].max(), measured, rtol=0.01)


def test_nofrf_and_periodic_response_share_the_indicator():
    ode = _quadratic_cubic()
    values = {"k": 1.0, "zeta": 0.25, "a": 0.3, "b": 0.3}
    A, phases = (0.25, 0.15, 0.1), (0.0, 0.7, -1.1)
    per = periodic_response(ode, 0.45, A, phases, values, order=7, harmonics=21, per_order=True)
    model = nofrf(ode, 0.45, sine_lines(A, phases), values, order=7)
    rho = model.convergence()
    assert 0.05 < rho < 1.0
    assert_allclose(rho, orders_convergence(per), rtol=0.35)  # Y holds both signs of the lines
    half = periodic_response(ode, 0.45, [0.5 * a for a in A], phases, values, order=7, harmonics=21, per_order=True)
    assert_allclose(orders_convergence(half), 0.5 * orders_convergence(per), rtol=1e-12)


def test_an_identically_zero_output_harmonic_does_not_make_it_inf():
    """Issue 24 item 4: ``y1`` linear, ``y2`` cubic driven by it: ``c_1(3)`` is identically zero.

    Per output that read ``inf`` for ``y1`` at ``m = 3`` (so "the maximum over outputs" was inf
    everywhere); the one reading is finite and is the norms' estimate over the nonzero lines.
    """
    from volterra_sym._derivation import Derivation
    from volterra_sym._system import PolynomialSystem
    from volterra_sym.codegen import compile_module

    t = sp.Symbol("t")
    y1, y2, u = (sp.Function(n)(t) for n in ("y1", "y2", "u"))
    k, c, a = sp.symbols("k c a")
    system = PolynomialSystem([y1.diff(t, 2) + c * y1.diff(t) + k * y1 - u,
                               y2.diff(t, 2) + c * y2.diff(t) + k * y2 + a * y2**3 - y1], [y1, y2], [u])
    mod = compile_module(Derivation(name="driven_cubic", ode=system, orders=5, harmonics=(1, 3)))
    assert mod.OUTPUT_ORDERS[3][0] == () and mod.OUTPUT_ORDERS[3][1] == (3, 5)
    Om = np.linspace(0.5, 1.5, 5)
    rho = mod.convergence(Om, 0.2, 1.0, 0.5, 0.4)
    assert np.all(np.isfinite(rho)) and np.all(rho > 0)
    lines = [np.abs(mod.harmonic_orders(Om, 0.2, 1.0, 0.5, 0.4, m=m)[i]) for m, i in ((1, 0), (1, 1), (3, 1))]
    nonzero = [mod.OUTPUT_ORDERS[1][0], mod.OUTPUT_ORDERS[1][1], mod.OUTPUT_ORDERS[3][1]]
    assert_allclose(rho, series_convergence(lines, nonzero, [True, False, False]), rtol=1e-14)
