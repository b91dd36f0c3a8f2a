"""Generated balance modules of systems (issue 21): ``generated/balance/two_dof.py`` (and every one-input
system derivation) against the library's :class:`~volterra_sym._mhb._system.SystemBalance`.

The module copies the kernels of :mod:`volterra_sym._mhb._system_kernel`, which the library runs too;
what is generated is ``theta`` in the public arguments (and its gradient), so residual, Jacobian,
``dR/dtheta`` and the Hill matrices agree to rounding (rtol 1e-12); the argument derivatives equal
finite differences.
"""

from __future__ import annotations

import ast
import importlib
from pathlib import Path

import numpy as np
import pytest
from numpy.testing import assert_allclose

from volterra_sym._mhb._system import SystemBalance
from volterra_sym._system import PolynomialSystem
from volterra_sym.codegen._balance import has_balance_module, render_balance_module
from volterra_sym.codegen._derive import derivation_files, load_derivation
from volterra_sym.errors import CodegenError

ROOT = Path(__file__).resolve().parents[1]
SYSTEMS = sorted(f.stem for f in derivation_files([ROOT / "derivations"])
                 if isinstance((d := load_derivation(f)).ode, PolynomialSystem) and has_balance_module(d))


def test_the_one_input_system_derivations_have_balance_modules():
    assert "two_dof" in SYSTEMS and "two_dof_two_tone" not in SYSTEMS


@pytest.fixture(scope="module", params=SYSTEMS)
def case(request):
    der = load_derivation(ROOT / "derivations" / f"{request.param}.py")
    return der, importlib.import_module(f"volterra_sym.generated.balance.{der.name}")


def _point(der, rng):
    """Public arguments near 1 (positive: stable linear parts), Omega and Q0 moderate."""
    out = {n: float(rng.uniform(0.6, 1.4)) for n, _ in der.public}
    out.update({n: float(rng.uniform(0.05, 0.3)) for n in out if n.startswith("Q0") or n in ("a", "b")})
    return out


def _library(der, args, H):
    S = SystemBalance(der.ode, H)
    internal = {s.name: float(e.subs({der.symbol(n): v for n, v in args.items()})) for s, e in
                der.internal_values().items()}
    theta = S.theta(S.coefficients({p.name: internal[p.name] for p in der.ode.params}), internal["Omega"],
                    internal["Q0"])
    return S, theta


@pytest.mark.parametrize("H", [1, 3, 6])
def test_residual_jacobian_dtheta_and_hill_equal_the_library(case, H):
    der, mod = case
    rng = np.random.default_rng(H)
    for _ in range(3):
        args = _point(der, rng)
        S, theta = _library(der, args, H)
        assert_allclose(mod.balance_coefficients(**args), theta, rtol=1e-12, atol=1e-15)
        x = rng.normal(size=S.size) * 0.2
        R, J, D = S.evaluate(x, theta, H, S.structure, True, True)
        r, j, d = mod.evaluate_theta(x, mod.balance_coefficients(**args), H=H)
        for got, want in ((r, R), (j, J), (d, D)):
            assert got.shape == want.shape
            assert_allclose(got, want, rtol=1e-12, atol=1e-12 * np.abs(want).max())
        assert_allclose(mod.balance_residual(x, **args, H=H), R, rtol=1e-12, atol=1e-12 * np.abs(R).max())
        assert_allclose(mod.balance_jacobian(x, **args, H=H), J, rtol=1e-12, atol=1e-12 * np.abs(J).max())
        hill = mod.balance_hill(x, **args, H=H)
        want = S.hill(x, theta, H, S.structure)
        assert len(hill) == len(want) == mod.ORDER
        for A, B in zip(hill, want):
            assert_allclose(A, B, rtol=1e-12, atol=1e-12 * np.abs(B).max())


def test_argument_derivatives_equal_finite_differences(case):
    der, mod = case
    rng = np.random.default_rng(7)
    H = 3
    args = _point(der, rng)
    x = rng.normal(size=der.ode.p * (2 * H + 1)) * 0.2
    for name in mod.ARGUMENTS:
        step = 1e-6 * max(abs(args[name]), 1e-3)
        plus, minus = dict(args), dict(args)
        plus[name] += step
        minus[name] -= step
        fd = (mod.balance_residual(x, **plus, H=H) - mod.balance_residual(x, **minus, H=H)) / (2 * step)
        d = mod.balance_derivative(x, **args, H=H, wrt=name)
        assert_allclose(d, fd, rtol=1e-5, atol=1e-6 * (np.abs(fd).max() + np.abs(d).max()) + 1e-12), name


def test_checked_in_modules_are_current_and_numpy_only(case):
    der, mod = case
    target = ROOT / "generated" / "balance" / f"{der.name}.py"
    text = render_balance_module(der, root=ROOT, backend="numpy")
    assert text == target.read_text(encoding="utf-8"), f"{target} is stale: run `make derive`"
    tree = ast.parse(text)
    assert {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names} == {"numpy"}
    assert not any(isinstance(n, ast.ImportFrom) for n in ast.walk(tree))
    assert mod.STRUCTURE == SystemBalance(der.ode, 1).structure


def test_errors_name_their_argument(case):
    der, mod = case
    args = _point(der, np.random.default_rng(1))
    with pytest.raises(mod.ArgumentError, match=r"`x` must have shape \(" + str(der.ode.p * 7) + r",\)"):
        mod.balance_residual(np.zeros(7), **args, H=3)
    with pytest.raises(mod.ArgumentError, match=r"`H` must be an integer"):
        mod.balance_residual(np.zeros(der.ode.p * 7), **args, H=0)
    with pytest.raises(CodegenError, match=r"`backend` 'numba' has no system balance kernels"):
        render_balance_module(der, backend="numba")
