"""The nested (Horner-like) closed forms behind the generated ``harmonic``: identities and in-place safety."""

from __future__ import annotations

import importlib

import numpy as np
import pytest
import sympy as sp

from volterra_sym.codegen._nested import horner, moduli_in_sums, nest_terms, push_numbers, use_moduli
from volterra_sym.codegen._explicit import explicit_contributions
from volterra_sym.codegen._printer import StrictNumPyPrinter
from volterra_sym.codegen._straight import Line, _nested_assign, block_size, live_arrays
from conftest import ALL

MODULES = ("duffing", "helmholtz_duffing", "nonlinear_damping", "compliant_joint")


def _forms(name: str, m: int) -> dict:
    ode = ALL[name]()
    return explicit_contributions(ode, 9, [m]).get(m, {})


@pytest.mark.parametrize("name, m", [("duffing", 1), ("duffing", 3), ("helmholtz", 0), ("helmholtz", 2)])
def test_nesting_is_an_identity(name, m):
    forms = _forms(name, m)
    assert len(forms) >= 2
    orders = sorted(forms)
    for N in orders:
        terms = [forms[n] for n in orders if n <= N]
        nested = nest_terms(terms)
        assert sp.expand(nested - sum(terms)) == 0
        rewritten = horner(push_numbers(nested, sp.S.One))
        assert sp.expand(rewritten - sum(terms)) == 0


def test_numbers_move_to_the_innermost_sum_and_i_stays_outside():
    x, g = sp.symbols("x g")
    e = 3 * sp.I * x * (16 + x * g * (2 + x))
    out = push_numbers(e, sp.S.One)
    assert sp.expand(out - e) == 0
    inner = [f for f in sp.Mul.make_args(out) if isinstance(f, sp.Add)]
    assert sp.I in sp.Mul.make_args(out) and 48 in inner[0].args


def test_greedy_horner_factors_the_most_shared_variable():
    a, b, c = sp.symbols("a b c")
    e = 45 * a**2 + 15 * a * b + 6 * b**2 + 6 * b * c + 18 * c**2 + 3 * c
    h = horner(e)
    assert sp.expand(h - e) == 0
    assert sp.count_ops(h) < sp.count_ops(e)


def test_moduli_round_trip():
    g = sp.Symbol("g")
    r = sp.Symbol("r", real=True)
    e = 3 * g**2 * sp.conjugate(g) + 5 * g * sp.conjugate(g)
    m = use_moduli(e, {g: r})
    assert m == 3 * r * g + 5 * r
    back = moduli_in_sums(m, {r: g})  # the lone real term joins the complex sum as g*conj(g)
    assert back == 3 * r * g + 5 * g * sp.conjugate(g)
    assert sp.expand(back.xreplace({r: g * sp.conjugate(g)}) - e) == 0


def test_block_size_from_live_arrays():
    lines = [Line("_a = x*y", target="_a"), Line("_b = _a + 1", target="_b"), Line("del _a", names=["_a"], is_del=True),
             Line("_c = _b*2", target="_c"), Line("_d = _c*_b", target="_d")]
    assert live_arrays(lines) == 3
    assert block_size(lines) == 8192  # (3 + 2) * 16 B * 8192 = 640 KiB
    many = [Line(f"_t{i} = x*{i}", target=f"_t{i}") for i in range(100)]
    assert block_size(many) == 2048  # never below the minimum
    assert block_size(lines, rows=15) == 4096


def _run(lines, env):
    exec("\n".join(lines), env)
    return env["_c"]


def test_in_place_chain_never_touches_inputs_and_handles_real_leaves():
    x, y = sp.symbols("x y", real=True)
    z, w = sp.symbols("z w")
    printer = StrictNumPyPrinter(real=["x", "y"])
    rng = np.random.default_rng(3)
    vals = {"x": rng.uniform(1, 2, 9), "y": rng.uniform(1, 2, 9),
            "z": rng.normal(size=9) + 1j * rng.normal(size=9), "w": rng.normal(size=9) + 1j * rng.normal(size=9)}
    cases = [
        z * (1 + w * (2 + x * z)),  # complex leaf
        z * (3 + w * (x + y)),  # real innermost sum, complex later
        w * (1 + x * (2 + y)),  # real until the last product
        x * (y + z * (x + w)),  # a bare input could be the leaf of a product
        x * (2 + y * (3 + x)),  # real throughout: never in place
    ]
    for expr in cases:
        lines = _nested_assign(printer, "_c", expr)
        assert lines is not None, expr
        env = {"np": np, **{k: v.copy() for k, v in vals.items()}}
        got = _run(lines, env)
        ref = sp.lambdify([x, y, z, w], expr, "numpy")(vals["x"], vals["y"], vals["z"], vals["w"])
        np.testing.assert_allclose(got, ref, rtol=1e-14, atol=0)
        for k, v in vals.items():
            np.testing.assert_array_equal(env[k], v, err_msg=f"{k} modified by {lines}")
    assert _nested_assign(printer, "_c", z * w + x) is None  # nothing nested: the plain path
    assert _nested_assign(printer, "_c", z * (2 + w * x)) is None  # one level: the plain path


#: argument ranges where a module's arguments must be physical (joint: d > r) or its series exists (double well: k < 0)
SPECIAL_RANGES = {"double_well": {"k": (-1.2, -0.3)}, "compliant_joint": {"r": (0.3, 0.6), "d": (0.7, 1.2)}}


@pytest.mark.parametrize("name", MODULES)
def test_truncated_bodies_equal_the_per_order_sum(name):
    """``harmonic`` (nested bodies / recursion) against ``harmonic_orders`` (one form per order), every m and order."""
    mod = importlib.import_module(f"volterra_sym.generated.{name}")
    rng = np.random.default_rng(11)
    n = 64
    args = []
    for arg in mod.ARGUMENTS:
        ranges = {"Omega": (0.2, 3.0), "Q0": (0.01, 0.2), **SPECIAL_RANGES.get(name, {})}
        lo, hi = ranges.get(arg, (0.3, 1.2))
        args.append(rng.uniform(lo, hi, n))
    for m in mod.HARMONICS:
        for order in range(1, mod.MAX_ORDER + 1):
            got = mod.harmonic(*args, m=m, order=order)
            ref = mod.harmonic_orders(*args, m=m, order=order).sum(axis=0)
            assert got.dtype == np.complex128 and got.shape == (n,)
            # nan exactly where L is not stable (e.g. the joint's random d < r); the same nan pattern
            assert np.isfinite(ref).sum() >= n // 4, f"{name}: too few stable points"
            np.testing.assert_allclose(got, ref, rtol=1e-11, atol=1e-15 * np.nanmax(np.abs(ref), initial=1.0),
                                       equal_nan=True, err_msg=f"{name} m={m} order={order}")


@pytest.mark.parametrize("name", MODULES)
def test_evaluators_never_modify_their_inputs(name):
    """In-place updates touch fresh arrays only: inputs of every shape come back unchanged."""
    mod = importlib.import_module(f"volterra_sym.generated.{name}")
    rng = np.random.default_rng(5)
    layouts = [
        [(100,)],  # one shape, unblocked: the inputs themselves reach the bodies
        [(200,), (200, 1), (1, 200), ()],  # broadcast, blocked, 0-d
    ]
    for shapes in layouts:
        args = []
        for i, arg in enumerate(mod.ARGUMENTS):
            lo, hi = {"Omega": (0.2, 3.0), "Q0": (0.01, 0.2), **SPECIAL_RANGES.get(name, {})}.get(arg, (0.3, 1.2))
            shape = shapes[i % len(shapes)]
            args.append(rng.uniform(lo, hi, shape) if shape else np.float64(rng.uniform(lo, hi)))
        copies = [np.copy(x) for x in args]
        for m in mod.HARMONICS:
            for order in sorted({1, 2, 3, 7, 9, mod.MAX_ORDER}):
                mod.harmonic(*args, m=m, order=order)
                for arg, x, c in zip(mod.ARGUMENTS, args, copies):
                    np.testing.assert_array_equal(x, c, err_msg=f"{name}: `{arg}` changed by m={m}, order={order}")


def test_explicit_forms_are_the_factored_expansion_and_absent_for_rational_coefficients():
    """The per-order forms equal the brute-force tuple sum; a coefficient a/(1 + k) leaves the recursion alone."""
    from conftest import D, a, k, u, y, zeta
    from volterra_sym import PolynomialODE, brute_force_contribution

    ode = ALL["helmholtz"]()
    forms = explicit_contributions(ode, 9, [0, 1])
    for m, by_order in forms.items():
        for n, expr in by_order.items():
            if n <= 5:
                assert sp.expand(expr - brute_force_contribution(ode, n, m)) == 0, (m, n)
    rational = PolynomialODE(D(y, 2) + zeta * D(y) + k * y + a / (1 + k) * y**3 - u, y, u)
    assert explicit_contributions(rational, 7, [1]) == {}
