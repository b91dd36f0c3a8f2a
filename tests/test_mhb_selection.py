"""Choosing the Floquet exponents from a Hill spectrum (volterra_sym._mhb._selection), issue 24 items 1 and 4.

Independent references: Liouville's formula (the product of the multipliers of
``y'' + zeta y' + ...`` is ``exp(-zeta T)``, whatever the solution); the multipliers of the monodromy
matrix integrated by ``solve_ivp`` (:func:`floquet_multipliers`); the count of solutions on either
side of a fold.
"""

from __future__ import annotations

import numpy as np
import pytest
from numpy.testing import assert_allclose

from conftest import duffing
from volterra_sym._mhb import balance_system, floquet_multipliers, frequency_response, harmonic_balance
from volterra_sym._mhb._selection import (
    LIOUVILLE_TOL,
    MARGINAL_TOL,
    STABILITIES,
    Selection,
    liouville_error,
    resolve,
    select_exponents,
    verdict,
)
from volterra_sym.errors import SimulationError

DUFF = dict(zeta=0.1, k=1.0, a=1.0)
OMEGA = 0.845
T = 2 * np.pi / OMEGA
SIGMA = (np.log(1.3602) / T, -0.1 - np.log(1.3602) / T)  # a saddle: real multipliers 1.360 and 0.350


def _edge_spectrum(sigmas, edge, skew, delta):
    """A truncated Hill spectrum whose central copies of two real families sit at ``|Im| = edge (1 + skew)``.

    ``delta`` moves the second family's copies by a relative ``delta`` in ``Im``: the rounding that
    decides which family comes first by ``|Im|``. Farther copies at ``3 edge``, ``5 edge``.
    """
    out = []
    for i, s in enumerate(sigmas):
        for k in (1, 3, 5):
            im = k * edge * (1 + skew * k) * (1 + (delta if i else 0.0))
            out += [s + 1j * im, s - 1j * im]
    return np.array(out)


@pytest.mark.parametrize("delta", [-1e-13, 0.0, 1e-13])
def test_saddle_whose_copies_meet_at_the_edge_is_unstable_whatever_the_rounding(delta):
    """Issue 24: the odd block of an odd solution holds a saddle's two real families as ``sigma +- j Omega (1 + eps)``.

    Ranked by ``|Im|`` the first two are one family's two copies: ``0.3495 +- 0.0001j`` (stable) or
    ``1.3601 +- 0.0005j`` (unstable), as rounding orders them. Liouville's product ``exp(-zeta T) = 0.476``
    tells: the two families, each once.
    """
    spectrum = _edge_spectrum(SIGMA, OMEGA, 6.4e-5, delta)
    sel = select_exponents(spectrum, 2, OMEGA, -0.1 * T)
    mu = np.exp(sel.exponents * T)
    assert not sel.ambiguous and verdict(sel.exponents, OMEGA, sel.error) == "unstable"
    assert_allclose(np.abs(mu), [1.3602, np.exp(-0.1 * T) / 1.3602], rtol=1e-12)
    assert_allclose(np.prod(mu), np.exp(-0.1 * T), rtol=1e-12)
    # the old rule's two candidates, one family twice, both miss Liouville by far more than the tolerance
    for s in SIGMA:
        assert liouville_error(np.array([s + 1j * OMEGA, s - 1j * OMEGA]), -0.1 * T, OMEGA) > 100 * LIOUVILLE_TOL


@pytest.mark.parametrize("delta", [-1e-13, 0.0, 1e-13])
def test_two_negative_real_multipliers_at_the_half_frequency_edge(delta):
    """Two real negative multipliers: copies at ``Im = +- Omega/2`` of two families; each is taken once."""
    s1, s2 = np.log(0.68) / T, -0.1 - np.log(0.68) / T
    spectrum = _edge_spectrum((s1, s2), OMEGA / 2, 1e-6, delta)
    sel = select_exponents(spectrum, 2, OMEGA, -0.1 * T)
    mu = np.exp(sel.exponents * T)
    assert not sel.ambiguous and verdict(sel.exponents, OMEGA, sel.error) == "stable"
    assert_allclose(np.sort(np.abs(mu)), np.sort([0.68, np.exp(-0.1 * T) / 0.68]), rtol=1e-9)
    assert_allclose(mu.real, -np.abs(mu), rtol=1e-5)


def test_no_consistent_choice_is_ambiguous():
    spectrum = np.array([-0.2 + 0.1j, -0.2 - 0.1j, -0.3 + 0.7j, -0.3 - 0.7j])
    sel = select_exponents(spectrum, 2, OMEGA, -0.1 * T)  # no pair sums to -0.1
    assert sel.ambiguous and sel.error > LIOUVILLE_TOL


def test_consistent_choices_with_different_verdicts_are_ambiguous():
    """The two most central fail Liouville; a saddle (a family as its copy ``+ j Omega``) and a complex pair fit."""
    spectrum = np.array([0.05, -0.05 + 0.3j, -0.05 - 0.3j, -0.15 + 1j * OMEGA])
    sel = select_exponents(spectrum, 2, OMEGA, -0.1 * T)
    assert sel.ambiguous and sel.error <= LIOUVILLE_TOL
    assert liouville_error(spectrum[[0, 3]], -0.1 * T, OMEGA) < 1e-12  # unstable
    assert liouville_error(spectrum[[1, 2]], -0.1 * T, OMEGA) < 1e-12  # stable


def test_verdict_bands():
    assert verdict(np.array([-0.01, -0.09]), OMEGA) == "stable"
    assert verdict(np.array([0.01, -0.11]), OMEGA) == "unstable"
    assert verdict(np.array([0.1 * MARGINAL_TOL / T, -0.1]), OMEGA) == "marginal"
    assert verdict(np.array([-0.1 * MARGINAL_TOL / T + 0.5j, -0.1 * MARGINAL_TOL / T - 0.5j]), OMEGA) == "marginal"
    assert verdict(np.array([1e-4 / T, -0.1]), OMEGA, error=1e-3) == "undetermined"
    assert verdict(np.array([1e-2 / T, -0.1]), OMEGA, error=1e-3) == "unstable"
    assert set(STABILITIES) == {"stable", "unstable", "marginal", "undetermined"}


def test_an_ambiguous_choice_is_settled_by_the_monodromy_matrix_or_left_undetermined():
    hill = Selection(np.array([-0.05 + 0.3j, -0.05 - 0.3j]), 0.0, True)
    saddle = np.exp(np.array(SIGMA) * T)
    ex, stability, method = resolve(hill, lambda: saddle, OMEGA, -0.1 * T)
    assert (stability, method) == ("unstable", "monodromy")
    assert_allclose(np.exp(ex * T), saddle, rtol=1e-12)
    ex, stability, method = resolve(hill, lambda: saddle * 1.01, OMEGA, -0.1 * T)  # misses Liouville
    assert (stability, method) == ("undetermined", "none") and ex is hill.exponents

    def fails():
        raise SimulationError("the variational equation could not be integrated")

    assert resolve(hill, fails, OMEGA, -0.1 * T)[1:] == ("undetermined", "none")
    sure = Selection(hill.exponents, 0.0, False)
    assert resolve(sure, fails, OMEGA, -0.1 * T)[1:] == ("stable", "hill")  # not called when unambiguous


# ------------------------------------------------------------------ on curves
@pytest.fixture(scope="module")
def curve():
    return frequency_response(duffing(), DUFF, (0.5, 1.0), 2.0, H=7, evaluator="numpy")


def test_liouville_holds_at_every_point_and_the_saddle_between_the_folds_is_unstable(curve):
    """The point of issue 24: between the symmetry-breaking points (``0.80 < Omega < 0.89``) the odd solution
    is a saddle (an even-harmonic perturbation grows); it was reported ``0.3495 +- 0.0001j``, stable."""
    assert_allclose(np.prod(curve.multipliers, axis=1), np.exp(-0.1 * 2 * np.pi / curve.values), rtol=0, atol=1e-9)
    lo, hi = (b.value for b in curve.branch_points if b.kind == "symmetry-breaking")
    assert lo + 0.03 < OMEGA < hi - 0.03
    (sol,) = curve.solutions_at(OMEGA)
    assert sol.stability == "unstable" and not sol.stable
    saddle = sol.multipliers
    assert_allclose(saddle.imag, 0, atol=1e-12)
    S = balance_system(duffing(), 7)
    mu = floquet_multipliers(S, S.to_real(sol.coefficients), OMEGA, 2.0, DUFF)
    assert_allclose(np.sort(saddle.real), np.sort(mu.real), rtol=0, atol=1e-3)  # H = 7: 5e-4 (truncation)
    assert_allclose(np.sort(saddle.real), [0.349, 1.360], rtol=0, atol=2e-3)
    assert [curve.stability[f.index] for f in curve.folds] == ["marginal", "marginal"]
    assert set(curve.stability) <= {"stable", "unstable", "marginal"}
    assert np.array_equal(curve.stable, curve.stability == "stable")


@pytest.mark.parametrize("Omega", [0.6, OMEGA, 0.95])
def test_multipliers_equal_the_monodromy_matrix_on_every_branch_including_the_saddle(curve, Omega):
    H = 25  # Q0 = 2 at Omega = 0.6: H = 15 leaves 3e-5 (truncation)
    S = balance_system(duffing(), H)
    for p7 in curve.solutions_at(Omega):
        p = harmonic_balance(duffing(), DUFF, Omega, 2.0, H=H, start=p7.coefficients)
        mu = floquet_multipliers(S, S.to_real(p.coefficients), Omega, 2.0, DUFF)
        assert_allclose(np.sort_complex(p.multipliers), np.sort_complex(mu), rtol=0, atol=1e-6)
        assert p.stability == p7.stability == ("unstable" if np.max(np.abs(mu)) > 1 else "stable")


def test_undamped_solutions_are_marginal_never_stable():
    """``zeta = 0``: conservative, the multipliers of an elliptic solution lie on the unit circle."""
    fr = frequency_response(duffing(), dict(zeta=0.0, k=1.0, a=1.0), (0.3, 0.8), 0.1, H=7, evaluator="numpy")
    assert_allclose(np.abs(fr.multipliers), 1, rtol=0, atol=1e-9)
    assert set(fr.stability) == {"marginal"} and not fr.stable.any()
    assert "unstable points" in repr(fr) and f"{len(fr)} marginal" in repr(fr)


def test_solutions_at_a_fold_value_give_its_double_root_once():
    fr = frequency_response(duffing(), DUFF, (0.5, 3.0), 0.3, H=5)
    upper, lower = sorted(fr.folds, key=lambda f: -f.value)
    for fold, inside in ((upper, -1e-7), (lower, 1e-7)):
        at = fr.solutions_at(fold.value)
        assert len(fr.solutions_at(fold.value + inside)) == 3 and len(fr.solutions_at(fold.value - inside)) == 1
        assert len(at) == 2
        (double,) = [p for p in at if p.stability == "marginal"]
        assert_allclose(double.amplitude, fold.amplitude, rtol=1e-6)
        assert double.residual < 1e-10


# ------------------------------------------------------------ Liouville's value and the fallback, wired
def test_liouville_value_with_a_nonlinear_damping_is_the_monodromy_determinant():
    """``y'' + zeta y' + c y^2 y' + ...``: the trace ``-(zeta + c y^2)`` varies along the orbit; its mean is exact."""
    import sympy as sp

    from conftest import D, a, k, u, y, zeta
    from volterra_sym import PolynomialODE
    from volterra_sym._mhb._selection import liouville_log
    from volterra_sym._mhb._stability import hill_matrices

    c = sp.Symbol("c")
    ode = PolynomialODE(D(y, 2) + zeta * D(y) + c * y**2 * D(y) + k * y + a * y**3 - u, y, u)
    vals = dict(zeta=0.05, c=0.2, k=1.0, a=1.0)
    H, Omega, Q0 = 25, 1.1, 1.5
    p = harmonic_balance(ode, vals, Omega, Q0, H=H)
    S = balance_system(ode, H)
    x, coeffs = S.to_real(p.coefficients), S.coefficients(vals)
    log_det = liouville_log(hill_matrices(S, x, Omega, Q0, coeffs), (2,), np.array([[1.0]]), H, Omega)
    Y = S.spectrum(x)
    mean_y2 = np.sum(np.abs(Y) ** 2)  # Parseval: the mean of y^2
    assert_allclose(log_det, -(0.05 + 0.2 * mean_y2) * 2 * np.pi / Omega, rtol=1e-12)
    mu = floquet_multipliers(S, x, Omega, Q0, vals)
    assert_allclose(np.log(np.prod(mu)).real, log_det, rtol=0, atol=1e-8)
    assert_allclose(np.log(np.prod(p.multipliers)).real, log_det, rtol=0, atol=1e-8)


def test_system_liouville_value_is_the_damping_trace():
    """Two-mass chain, unit masses: ``tr J = -(c1 + c2) - c2`` whatever the solution."""
    from test_mhb_system import SYSTEM, VALUES

    from volterra_sym._mhb._system import SystemBalanceProblem

    pb = SystemBalanceProblem(SYSTEM, VALUES, 0.55, 0.12, 7)
    x = pb.full(pb.solve(0.55)[0])
    theta = pb.theta(0.55)
    log_det = pb.system.liouville_log(pb.system.hill(x, theta, 7, None), theta)
    assert_allclose(log_det, -(0.1 + 2 * 0.05) * 2 * np.pi / 0.55, rtol=1e-13)


def test_without_a_consistent_hill_choice_the_monodromy_matrix_decides(curve, monkeypatch):
    """Every Hill choice refused (tolerance below zero): the verdicts come from the monodromy matrix, the same."""
    from test_mhb_system import SYSTEM, VALUES

    from volterra_sym._mhb import _selection
    from volterra_sym._mhb._system import SystemBalanceProblem

    (saddle,) = curve.solutions_at(OMEGA)
    single = curve._problem
    system = SystemBalanceProblem(SYSTEM, VALUES, 0.55, 0.12, 7)
    xs = system.solve(0.55)
    assert xs[2]
    cases = [(single, single.system.to_real(saddle.coefficients)[single.idx], OMEGA), (system, xs[0], 0.55)]
    hill = [pb.analyse(x, lam) for pb, x, lam in cases]
    assert [(an.method, an.stability) for an in hill] == [("hill", "unstable"), ("hill", "stable")]
    monkeypatch.setattr(_selection, "LIOUVILLE_TOL", -1.0)
    for (pb, x, lam), h in zip(cases, hill):
        an = pb.analyse(x, lam)
        assert an.method == "monodromy" and an.stability == h.stability
        assert_allclose(np.sort(np.abs(an.multipliers)), np.sort(np.abs(h.multipliers)), rtol=2e-3)  # H = 7
    monkeypatch.setattr(_selection, "MONODROMY_TOL", -1.0)
    an = single.analyse(*cases[0][1:])
    assert (an.method, an.stability, an.stable) == ("none", "undetermined", False)
