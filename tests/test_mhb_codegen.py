"""Generated multi-harmonic balance modules (``generated/balance/<name>.py`` and ``generated/numba/balance/``).

Independent references: :class:`volterra_sym._mhb._fourier.BalanceSystem` (its own convolution
code, in the ODE's parameters, computed from the derivation's substitutions by sympy); central
finite differences of the residual (Jacobian, derivative in a public argument); the numpy back
end for the numba one; a fresh rendering (also under other ``PYTHONHASHSEED`` values) for the
checked-in files.
"""

from __future__ import annotations

import ast
import functools
import importlib
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from numpy.testing import assert_allclose

from volterra_sym._harmonics import OMEGA, Q0
from volterra_sym._model import PolynomialODE
from volterra_sym._mhb import balance_system
from volterra_sym._mhb._stability import hill_matrices
from volterra_sym.codegen._balance import compile_balance_module, has_balance_module, render_balance_module
from volterra_sym.codegen._derive import derivation_files, derive, load_derivation
from volterra_sym.codegen._numba_backend import numba_available
from volterra_sym.errors import CodegenError

ROOT = Path(__file__).resolve().parents[1]
#: The single-equation derivations with balance modules (one ODE, one tone; the one-input systems' modules,
#: numpy only: tests/test_mhb_system_codegen.py; several tones have none).
DERIVATIONS = sorted(f for f in derivation_files([ROOT / "derivations"])
                     if has_balance_module(d := load_derivation(f)) and isinstance(d.ode, PolynomialODE))
NAMES = [f.stem for f in DERIVATIONS]
needs_numba = pytest.mark.skipif(not numba_available(), reason="numba is an optional extra: pip install 'volterra-sym[numba]'")

#: A physical point of each derivation's arguments without a default (the others take their default).
BASE = {
    "compliant_joint": dict(F=4.0, Omega=60.0),
    "double_well": dict(Omega=1.1, k=-1.0, zeta=0.2, a=1.0, Q0=0.3),
    "duffing": dict(Omega=1.2, k=1.0, zeta=0.1, a=1.0, Q0=0.3),
    "helmholtz_duffing": dict(Omega=0.8, k=1.0, zeta=0.2, b=0.5, a=1.0, Q0=0.4),
    "nonlinear_damping": dict(Omega=1.3, k=1.0, zeta=0.2, c=0.5, Q0=0.6),
}


@functools.lru_cache(maxsize=None)
def _modules(name: str):
    """(derivation, numpy module, numba module or None) of one derivation file."""
    der = load_derivation(ROOT / "derivations" / f"{name}.py")
    mod = importlib.import_module(f"volterra_sym.generated.balance.{name}")
    nb = importlib.import_module(f"volterra_sym.generated.numba.balance.{name}") if numba_available() else None
    return der, mod, nb


@pytest.fixture(params=NAMES)
def case(request):
    return _modules(request.param)


def _point(der, rng):
    """Public arguments near BASE (defaults scaled by 1 +- 5 %)."""
    args = {n: (BASE[der.name][n] if d is None else d) * rng.uniform(0.95, 1.05) for n, d in der.public}
    return args


def _reference(der, args, H):
    """BalanceSystem of the ODE and its numeric (values, Omega, Q0) at the public ``args``."""
    subs = {der.symbol(n): v for n, v in args.items()}
    internal = {s: float(sp.sympify(e).xreplace(subs)) for s, e in der.internal_values().items()}
    values = {p.name: internal[p] for p in der.ode.params}
    return balance_system(der.ode, H), values, internal[OMEGA], internal[Q0]


def _unknowns(H, rng, scale=0.3):
    return scale * rng.normal(size=2 * H + 1) / (1 + np.arange(2 * H + 1)) ** 0.5


@pytest.mark.parametrize("H", [1, 4, 9])
def test_residual_jacobian_and_hill_equal_the_library(case, H):
    der, mod, _ = case
    rng = np.random.default_rng(H)
    for _ in range(3):
        args = _point(der, rng)
        S, values, Om, q = _reference(der, args, H)
        x = _unknowns(H, rng)
        coeffs = S.coefficients(values)
        ref = S.evaluate(x, Om, q, coeffs)
        assert_allclose(mod.balance_residual(x, **args, H=H), ref.residual, rtol=1e-12, atol=1e-12 * np.abs(ref.residual).max())
        assert_allclose(mod.balance_jacobian(x, **args, H=H), ref.jacobian, rtol=1e-12, atol=1e-12 * np.abs(ref.jacobian).max())
        assert_allclose(mod.balance_coefficients(**args), S.theta(coeffs, Om, q), rtol=1e-12)
        for A, B in zip(mod.balance_hill(x, **args, H=H), hill_matrices(S, x, Om, q, coeffs)):
            assert_allclose(A, B, rtol=1e-12, atol=1e-12 * np.abs(B).max())


def test_jacobian_and_argument_derivatives_equal_finite_differences(case):
    der, mod, _ = case
    rng = np.random.default_rng(7)
    H = 5
    args, x = _point(der, rng), _unknowns(H, rng)
    J = mod.balance_jacobian(x, **args, H=H)
    h = 1e-6
    fd = np.column_stack([(mod.balance_residual(x + h * e, **args, H=H) - mod.balance_residual(x - h * e, **args, H=H))
                          / (2 * h) for e in np.eye(2 * H + 1)])
    assert_allclose(J, fd, rtol=1e-6, atol=1e-7 * np.abs(J).max())
    for name in mod.ARGUMENTS:
        step = 1e-6 * max(abs(args[name]), 1e-3)
        plus, minus = dict(args), dict(args)
        plus[name] += step
        minus[name] -= step
        fd = (mod.balance_residual(x, **plus, H=H) - mod.balance_residual(x, **minus, H=H)) / (2 * step)
        d = mod.balance_derivative(x, **args, H=H, wrt=name)
        assert_allclose(d, fd, rtol=1e-5, atol=1e-6 * (np.abs(fd).max() + np.abs(d).max()) + 1e-12), name


@needs_numba
@pytest.mark.parametrize("name", [n if n == "duffing" else pytest.param(n, marks=pytest.mark.slow) for n in NAMES])
def test_numba_equals_numpy(name):
    """Each numba module compiles its kernels on first use (~15 s): duffing always, the others (the same
    kernels with other constants) with ``-m slow``."""
    der, mod, nb = _modules(name)
    for H in (1, 6):
        _numba_equals_numpy(der, mod, nb, H)


def _numba_equals_numpy(der, mod, nb, H):
    rng = np.random.default_rng(11 + H)
    args, x = _point(der, rng), _unknowns(H, rng)
    theta = mod.balance_coefficients(**args)
    for a, b in zip(nb.evaluate_theta(x, theta, H=H), mod.evaluate_theta(x, theta, H=H)):
        assert_allclose(a, b, rtol=1e-12, atol=1e-13 * (np.abs(b).max() if b.size else 1))
    assert_allclose(nb.balance_hill(x, **args, H=H), mod.balance_hill(x, **args, H=H), rtol=1e-12, atol=1e-12)
    assert_allclose(nb.balance_residual(x, **args, H=H), mod.balance_residual(x, **args, H=H), rtol=1e-12, atol=1e-14)


def test_checked_in_modules_are_current_and_standalone(case):
    der, mod, _ = case
    for backend, folder, allowed in (("numpy", "balance", {"numpy"}), ("numba", "numba/balance", {"numpy", "numba"})):
        target = ROOT / "generated" / folder / f"{der.name}.py"
        text = render_balance_module(der, root=ROOT, backend=backend)
        assert text == target.read_text(encoding="utf-8"), f"{target} is stale: run `make derive`"
        lines = text.splitlines()
        assert lines[0] == f"# Generated by volterra_sym from derivations/{der.name}.py -- DO NOT EDIT."
        assert "make derive" in lines[1]
        tree = ast.parse(text)
        imported = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        assert imported == allowed and not any(isinstance(n, ast.ImportFrom) for n in ast.walk(tree))
        assert "# theta in the public arguments. Total ops: " in text


_RENDER_ALL = """
import hashlib, sys
from pathlib import Path
from volterra_sym._model import PolynomialODE
from volterra_sym.codegen._balance import has_balance_module, render_balance_module
from volterra_sym.codegen._derive import derivation_files, load_derivation
for f in derivation_files(["derivations"]):
    der = load_derivation(f)
    if not has_balance_module(der) or not isinstance(der.ode, PolynomialODE):
        continue
    for backend in ("numpy", "numba"):
        text = render_balance_module(der, root=Path.cwd(), backend=backend)
        print(f.stem, backend, hashlib.sha256(text.encode()).hexdigest())
"""


def test_byte_identical_across_hash_seeds():
    """Other PYTHONHASHSEED values render the same bytes as the checked-in files, for every derivation."""
    import hashlib

    expected = []
    for f in DERIVATIONS:
        der = load_derivation(f)
        for backend, folder in (("numpy", "balance"), ("numba", "numba/balance")):
            data = (ROOT / "generated" / folder / f"{der.name}.py").read_bytes()
            expected.append(f"{f.stem} {backend} {hashlib.sha256(data).hexdigest()}")
    for seed in ("0", "12345"):
        env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": os.pathsep.join([str(ROOT / "src"), str(ROOT)])}
        r = subprocess.run([sys.executable, "-c", _RENDER_ALL], cwd=ROOT, env=env, check=True, capture_output=True,
                           text=True)
        assert r.stdout.split("\n")[:-1] == expected, seed


def test_derive_writes_checks_and_removes_the_companion_modules(tmp_path, capsys):
    out = tmp_path / "generated"
    f = tmp_path / "derivations" / "oscillator.py"
    f.parent.mkdir()
    f.write_text((ROOT / "derivations" / "nonlinear_damping.py").read_text().replace("orders=9", "orders=3"))
    assert derive([f.parent], out) == 0
    written = sorted(p.relative_to(out).as_posix() for p in out.rglob("*.py"))
    assert written == ["balance/nonlinear_damping.py", "nonlinear_damping.py", "numba/balance/nonlinear_damping.py",
                       "numba/nonlinear_damping.py"]
    assert derive([f.parent], out, check=True) == 0
    (out / "balance" / "nonlinear_damping.py").write_text("# Generated by volterra_sym from derivations/oscillator.py -- x\n")
    assert derive([f.parent], out, check=True) == 1
    assert "balance/nonlinear_damping.py (regenerated)" in capsys.readouterr().out
    f.unlink()  # the derivation is gone: all four of its modules are stale
    assert derive([f.parent], out) == 0
    assert not list(out.rglob("*.py"))
    assert capsys.readouterr().out.count("no derivation generates it") == 4


def test_in_memory_module_for_an_ode_matches_the_library():
    from conftest import input_nonlinearity

    ode = input_nonlinearity()
    mod = compile_balance_module(ode)
    args = dict(Omega=1.1, k=1.0, zeta=0.2, b=0.3, g=0.4, c=0.5, Q0=0.7)
    assert mod.ARGUMENTS == ("Omega", *(p.name for p in ode.params), "Q0")
    S = balance_system(ode, 3)
    x = _unknowns(3, np.random.default_rng(3))
    values = {n: v for n, v in args.items() if n not in ("Omega", "Q0")}
    assert_allclose(mod.balance_residual(x, **args, H=3), S.evaluate(x, 1.1, 0.7, S.coefficients(values)).residual,
                    rtol=1e-12, atol=1e-15)
    with pytest.raises(CodegenError, match="`backend` must be 'numpy' or 'numba'"):
        compile_balance_module(ode, backend="fortran")
    with pytest.raises(CodegenError, match="`obj` must be a Derivation or a PolynomialODE"):
        compile_balance_module("duffing")


@pytest.mark.parametrize("call, match", [
    (lambda m, x: m.balance_residual(x, 1.2, 1.0, 0.1, 1.0, 0.3, H=0), r"`H` must be an integer from 1 to 200"),
    (lambda m, x: m.balance_residual(x, 1.2, 1.0, 0.1, 1.0, 0.3, H=2.0), r"`H` must be an integer"),
    (lambda m, x: m.balance_residual(x[:-1], 1.2, 1.0, 0.1, 1.0, 0.3, H=3), r"`x` must have shape \(7,\)"),
    (lambda m, x: m.balance_residual(x + 0j, 1.2, 1.0, 0.1, 1.0, 0.3, H=3), r"`x` must be real"),
    (lambda m, x: m.balance_residual(x * np.nan, 1.2, 1.0, 0.1, 1.0, 0.3, H=3), r"`x` must be finite"),
    (lambda m, x: m.balance_residual(x, [1.2, 1.3], 1.0, 0.1, 1.0, 0.3, H=3), r"`Omega` must be a real number"),
    (lambda m, x: m.balance_residual(x, 1.2, 1j, 0.1, 1.0, 0.3, H=3), r"`k` must be a real number"),
    (lambda m, x: m.balance_jacobian(x, 1.2, 1.0, np.inf, 1.0, 0.3, H=3), r"`zeta` must be finite"),
    (lambda m, x: m.balance_derivative(x, 1.2, 1.0, 0.1, 1.0, 0.3, H=3, wrt="b"), r"`wrt` must be one of"),
    (lambda m, x: m.evaluate_theta(x, [1.0, 2.0], H=3), r"`theta` must have shape \(7,\)"),
    (lambda m, x: m.balance_derivative(x, 0.0, 1.0, 0.1, 1.0, 0.3, H=3, wrt="k"), r"Omega = theta\[-2\] must be > 0"),
    (lambda m, x: m.balance_coefficients(1.2, 1.0, 0.1, True, 0.3), r"`a` must be a real number"),
])
def test_bad_arguments_name_the_argument(call, match):
    mod = importlib.import_module("volterra_sym.generated.balance.duffing")
    with pytest.raises(mod.ArgumentError, match=match):
        call(mod, np.zeros(7))
    assert issubclass(mod.ArgumentError, ValueError)


def test_hill_is_refused_for_a_derivative_of_the_top_order():
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    from volterra_sym import PolynomialODE

    mod = compile_balance_module(PolynomialODE(y.diff(t, 2) + y.diff(t) + y + y * y.diff(t, 2) - u, y, u))
    x = np.zeros(5)
    assert mod.balance_residual(x, 1.0, 0.5, H=2).shape == (5,)
    with pytest.raises(mod.ArgumentError, match="Hill's method does not apply"):
        mod.balance_hill(x, 1.0, 0.5, H=2)
