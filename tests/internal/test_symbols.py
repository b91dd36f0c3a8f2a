"""Internal symbols carry their meaning; ``volterra_sym._symbols`` holds no table (issue 21)."""

from __future__ import annotations

import pickle
import types

import pytest
import sympy as sp

from volterra_sym import _symbols
from volterra_sym._symbols import (
    InternalSymbol,
    Meaning,
    internal_symbol,
    inverse_index,
    inverse_symbol,
    meaning,
    renamed,
)
from volterra_sym.errors import VolterraError


def test_a_plain_symbol_of_the_same_name_means_nothing():
    """The meaning is the symbol's, not its name's: a plain ``G_1`` (complex) is an ordinary symbol."""
    assert meaning(inverse_symbol(1)) == Meaning("inverse", 1)
    plain = sp.Symbol("G_1", complex=True)
    assert meaning(plain) is None and inverse_index(plain) is None
    assert plain != inverse_symbol(1) and inverse_symbol(1) != plain
    assert inverse_symbol(1) == inverse_symbol(1) and inverse_symbol(1) != inverse_symbol(2)


def test_same_name_and_assumptions_but_another_meaning_is_another_symbol():
    a = internal_symbol("_X", "inverse", 1)
    b = internal_symbol("_X", "modulus", 1)
    assert a != b and meaning(a).kind == "inverse" and meaning(b).kind == "modulus"
    assert len({a, b, internal_symbol("_X", "inverse", 1)}) == 2


def test_renamed_keeps_the_meaning_and_drops_the_assumptions():
    g = inverse_symbol((1, -2))
    assert g.name == "Gt_1_m2" and meaning(g) == Meaning("tone inverse", (1, -2))
    r = renamed(g, "_Gt_1_m2")
    assert r.name == "_Gt_1_m2" and meaning(r) == meaning(g) and r.is_complex is None
    x = renamed(sp.Symbol("x", real=True), "_x")
    assert type(x) is sp.Symbol and x == sp.Symbol("_x")


def test_internal_symbols_order_and_print_as_plain_symbols():
    """Expressions with internal symbols sort, print and cse exactly as with the plain symbols."""
    internal = [inverse_symbol(m) for m in (-2, -1, 1, 3)] + [internal_symbol("_R_1", "modulus", 1, real=True)]
    plain = [sp.Symbol(s.name, **s._assumptions_orig) for s in internal]
    x, y = sp.symbols("x y")

    def build(g):
        return [g[0] * x + g[1] ** 2 * y + g[2] / (1 + g[3]) + g[4] * g[0] * x, (g[2] + g[4]) * (x + g[3]) ** 2]

    a, b = build(internal), build(plain)
    assert [str(e) for e in a] == [str(e) for e in b]
    assert [sp.srepr(e) for e in a] == [sp.srepr(e) for e in b]
    assert [[str(t) for t in e.args] for e in a] == [[str(t) for t in e.args] for e in b]
    assert str(sp.cse(a, order="none")) == str(sp.cse(b, order="none"))
    assert [str(s) for s in sorted([*internal, x, y], key=sp.default_sort_key)] == [
        str(s) for s in sorted([*plain, x, y], key=sp.default_sort_key)]
    assert [s.compare(t) for s in internal for t in internal] == [s.compare(t) for s in plain for t in plain]


def test_internal_symbols_pickle_with_their_meaning():
    g = internal_symbol("_R_m2", "modulus", -2, real=True)
    back = pickle.loads(pickle.dumps(g))
    assert type(back) is InternalSymbol and back == g and meaning(back) == Meaning("modulus", -2) and back.is_real


def test_a_meaning_is_required():
    with pytest.raises(VolterraError, match="`meaning` must be a Meaning"):
        InternalSymbol("G_1", ("inverse", 1))


def test_the_module_holds_no_mutable_state():
    """Every module-level value of ``_symbols`` is immutable: no registry, cache or counter."""
    mutable = {name: type(value).__name__ for name, value in vars(_symbols).items()
               if not name.startswith("__") and isinstance(value, (dict, list, set, bytearray))}
    assert mutable == {}
    assert not any(isinstance(v, types.FunctionType) and hasattr(v, "cache_info") for v in vars(_symbols).values())


def test_kernel_functions_carry_their_order():
    """``H(n)`` is ``H_n`` with the attribute ``kernel_order``; a plain ``H_3`` has none (no table in _probing)."""
    from volterra_sym import _probing

    assert _probing.H(3).kernel_order == 3 and str(_probing.H(3)) == "H_3"
    assert getattr(sp.Function("H_3"), "kernel_order", None) is None
    assert not any(isinstance(v, dict) and not n.startswith("__") for n, v in vars(_probing).items())
