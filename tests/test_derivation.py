"""The Derivation spec refuses every field that cannot become a module, naming the field."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from volterra_sym import PolynomialODE
from volterra_sym._derivation import Derivation
from volterra_sym.codegen import _derive as derive_module
from volterra_sym.codegen import compile_module
from volterra_sym.codegen._emit import render_module
from volterra_sym.errors import CodegenError

t = sp.Symbol("t")
y, u = sp.Function("y")(t), sp.Function("u")(t)
k, zeta, a = sp.symbols("k zeta a")
DUFFING = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + k * y + a * y**3 - u, y, u)
ARGS = ("Omega", "k", "zeta", "a", "Q0")


def make(**kwargs) -> Derivation:
    return Derivation(**{"name": "duff", "ode": DUFFING, "orders": 3, **kwargs})


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"harmonics": 1}, r"`harmonics` must be non-negative integers, e.g. \(1, 3\); got 1; "
                           r"for one harmonic write `harmonics=\(1,\)`"),
        ({"harmonics": np.int64(1)}, r"for one harmonic write `harmonics=\(1,\)`"),
        ({"harmonics": "1"}, r"`harmonics` must be non-negative integers"),
        ({"harmonics": (1.0,)}, r"`harmonics` must be non-negative integers"),
        ({"harmonics": (True,)}, r"`harmonics` must be non-negative integers"),
        ({"harmonics": ()}, r"`harmonics` must be non-negative integers"),
        ({"orders": True}, r"`orders` must be an integer from 1 to 25; got True"),
        ({"orders": 3.0}, r"`orders` must be an integer from 1 to 25; got 3.0"),
        ({"orders": np.int64(26)}, r"`orders` must be an integer from 1 to 25; got np.int64\(26\): code generation grows like N\*\*5.7"),
        ({"orders": 40}, r"orders above 25 would take well over ten minutes"),
        ({"orders": "3"}, r"`orders` must be an integer from 1 to 25"),
        ({"params": 3}, r"`params` must be a sequence of parameter names"),
        ({"params": "kza"}, r"`params` must be a sequence of parameter names"),
        ({"params": ("k", "zeta", 3)}, r"`params` must be a sequence of parameter names"),
        ({"substitutions": 3}, r"`substitutions` must map names to expressions"),
        ({"substitutions": {1: "k"}}, r"`substitutions` must map names to expressions"),
        ({"source": 3}, r"`source` must be a string; got int"),
        ({"description": None}, r"`description` must be a string; got NoneType"),
        ({"path": 3}, r"`path` must be a string or None"),
        ({"argument_docs": 3}, r"`argument_docs` must map argument names to strings"),
        ({"argument_docs": {"kk": "typo"}}, r"`argument_docs` documents kk, which are not public `arguments`"),
        ({"extras": "x.jinja"}, r"`extras` must be a sequence of \(template_name, context dict\)"),
        ({"arguments": "Omega"}, r"`arguments` must be a sequence of names"),
    ],
)
def test_field_types_are_refused_by_name(kwargs, match):
    with pytest.raises(CodegenError, match=match):
        make(**kwargs)


def test_numpy_integers_are_accepted_and_normalised():
    der = make(orders=np.int64(3), harmonics=(np.int32(3), np.uint8(1)))
    assert der.orders == 3 and type(der.orders) is int
    assert der.harmonics == (1, 3) and all(type(m) is int for m in der.harmonics)
    assert "MAX_ORDER = 3\n" in render_module(der)


@pytest.mark.parametrize(
    "default, match",
    [
        ("abc", r"the default of argument `a` must be a real number \(e.g. 1.5\); got 'abc' \(str\)"),
        (True, r"the default of argument `a` must be a real number .*got True \(bool\)"),
        (np.bool_(False), r"the default of argument `a` must be a real number"),
        (1j, r"the default of argument `a` must be a real number .*got 1j \(complex\)"),
        (None, r"the default of argument `a` must be a real number .*got None"),
        (float("inf"), r"the default of argument `a` is inf: generated signatures need a finite default"),
        (-np.inf, r"the default of argument `a` is -inf"),
        (float("nan"), r"the default of argument `a` is nan"),
        (sp.oo, r"the default of argument `a` must be a real number"),
        (sp.I, r"the default of argument `a` must be a real number"),
    ],
)
def test_argument_defaults_must_be_finite_reals(default, match):
    with pytest.raises(CodegenError, match=match):
        make(arguments=("Omega", "k", "zeta", "Q0", ("a", default)))


def test_numeric_defaults_become_python_floats():
    der = make(arguments=("Omega", "k", "zeta", ("Q0", np.float32(0.5)), ("a", sp.Rational(1, 4))))
    assert der.public[-2:] == (("Q0", 0.5), ("a", 0.25))
    assert all(type(d) is float for _, d in der.public[-2:])
    assert "Q0=0.5, a=0.25" in render_module(der)


@pytest.mark.parametrize(
    "value, match",
    [
        ("1+", r"`substitutions`\['k'\] = '1\+' does not parse as a sympy expression \(SyntaxError\)"),
        ("(", r"`substitutions`\['k'\] = '\(' does not parse as a sympy expression"),
        (object(), r"`substitutions`\['k'\] = <object .*> does not parse as a sympy expression \(SympifyError\)"),
        ("E > 1", r"`substitutions`\['k'\] = 'E > 1' is a StrictGreaterThan, not an expression"),
        ((1, 2), r"`substitutions`\['k'\] = \(1, 2\) is a Tuple, not an expression"),
    ],
)
def test_substitutions_that_do_not_parse(value, match):
    with pytest.raises(CodegenError, match=match):
        make(arguments=("Omega", "E", "zeta", "a", "Q0"), substitutions={"k": value})


def test_string_substitution_names_are_plain_symbols():
    """In a string, an argument named E, S or beta is that argument, not sympy's E, S or beta."""
    der = make(arguments=("Omega", "E", "S", "beta", "a", "Q0"), substitutions={"k": "E*S/2", "zeta": "beta"})
    E, S, beta = sp.symbols("E S beta")
    assert der.substitution_map == {"k": E * S / 2, "zeta": beta}
    assert der.kernel_arguments == (("E", None), ("S", None), ("beta", None), ("a", None))


@pytest.mark.parametrize("name", ["Omega", "Q0"])
def test_forcing_names_as_ode_parameters(name):
    p = sp.Symbol(name)
    ode = PolynomialODE(y.diff(t, 2) + zeta * y.diff(t) + p * y + a * y**3 - u, y, u)
    match = (rf"the ODE has a parameter named `{name}`, but `Omega` and `Q0` are reserved for the forcing "
             rf"u = Q0 sin\(Omega t\); rename the parameter")
    with pytest.raises(CodegenError, match=match):
        Derivation(name="x", ode=ode, orders=3)
    with pytest.raises(CodegenError, match=match):
        compile_module(ode, orders=3)


@pytest.mark.parametrize(
    "name, match",
    [
        ("numba", r"derivation `name` 'numba' is the sub-folder of the numba back end \(generated/numba/\)"),
        ("sys", r"derivation `name` 'sys' would shadow the module 'sys'"),
        ("math", r"derivation `name` 'math' would shadow the module 'math'"),
        ("numpy", r"derivation `name` 'numpy' clashes with a name generated code uses"),
        ("scipy", r"derivation `name` 'scipy' would shadow the module 'scipy'"),
        ("volterra_sym", r"derivation `name` 'volterra_sym' would shadow"),
        ("class", r"derivation `name` 'class' is not a valid Python identifier"),
        ("__init__", r"derivation `name` '__init__' starts with '_'"),
    ],
)
def test_module_names_that_shadow_are_refused(name, match):
    with pytest.raises(CodegenError, match=match):
        make(name=name)


def test_every_backend_folder_is_a_refused_name():
    folders = [sub for sub, _ in derive_module._BACKENDS if sub]
    assert folders == ["numba"]
    for sub in folders:
        with pytest.raises(CodegenError, match=rf"'{sub}' is the sub-folder of the {sub} back end"):
            make(name=sub)
