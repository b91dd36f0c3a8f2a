"""The checks every public entry point runs first: the model, the values, the order, stability.

The public face (:mod:`._face`, :mod:`._face_response`) accepts a
:class:`~volterra_sym._model.PolynomialODE` or a :class:`~volterra_sym._system.PolynomialSystem`
and dispatches on :func:`model_kind` in one place; the parameter values go through
:func:`~volterra_sym._validation.check_values` (finite, real, known, each once), the
truncation order through :func:`check_series_order` (the cap of
:class:`~volterra_sym.Derivation`, :data:`MAX_ORDER`), and the numeric results are nan
where the linearisation is not asymptotically stable (:func:`stable_mask`), as in the
generated modules.
"""

from __future__ import annotations

import warnings
from collections.abc import Mapping
from functools import lru_cache

import numpy as np
import sympy as sp

from ._model import S, PolynomialODE
from ._stability import hurwitz_conditions
from ._system import PolynomialSystem
from ._validation import MAX_ORDER, check_int, check_values
from .errors import ModelError, OrderError

__all__ = ["MAX_ORDER", "model_kind", "check_model", "input_names", "model_values", "check_series_order",
           "check_harmonic", "stable_mask", "mask_unstable", "equilibrium_value", "deprecated_call"]


def model_kind(model: object, name: str = "model") -> str:
    """``"ode"`` for a PolynomialODE, ``"system"`` for a PolynomialSystem, else a :class:`ModelError`."""
    if isinstance(model, PolynomialODE):
        return "ode"
    if isinstance(model, PolynomialSystem):
        return "system"
    raise ModelError(f"`{name}` must be a PolynomialODE or a PolynomialSystem, e.g. "
                     f"PolynomialODE(y.diff(t, 2) + k*y + a*y**3 - u, y, u); got {type(model).__name__} "
                     f"{model!r:.60}")


def check_model(model: object, name: str = "model") -> PolynomialODE | PolynomialSystem:
    """``model`` itself after :func:`model_kind`."""
    model_kind(model, name)
    return model


def input_names(model: PolynomialODE | PolynomialSystem) -> tuple[str, ...]:
    """The names of the model's inputs (one for an equation)."""
    if isinstance(model, PolynomialSystem):
        return tuple(model.input_names)
    return (str(model.u.func),)


def model_values(model: PolynomialODE | PolynomialSystem, values: object) -> dict:
    """Every parameter's finite real value (float or array), keyed by symbol: the one value check."""
    return check_values(tuple(model.params), values)


def check_series_order(order: object, name: str = "order") -> int:
    """A truncation order ``1..MAX_ORDER`` (the numeric engine's cost grows like a power of it)."""
    n = check_int(order, name, minimum=1, what="a positive integer order")
    if n > MAX_ORDER:
        raise OrderError(f"`{name}` = {n} exceeds the maximum {MAX_ORDER} (the cost of the recursion grows like "
                         f"a high power of the order, and Derivation stops at {MAX_ORDER} too); use order <= "
                         f"{MAX_ORDER}")
    return n


def check_harmonic(m: object, name: str = "m") -> int:
    """An integer harmonic (any sign)."""
    return check_int(m, name, what="an integer harmonic")


#: Up to this degree of ``L(s)`` (``det L(s)``) the Routh-Hurwitz conditions are built symbolically and
#: evaluated on arrays; above it the roots are computed per distinct parameter point.
_HURWITZ_DEGREE = 4


@lru_cache(maxsize=64)
def _characteristic(model: PolynomialODE | PolynomialSystem):
    """``(params, kind, function)``: vectorised Hurwitz conditions, or the coefficients of ``L(s)``."""
    L = model.determinant if isinstance(model, PolynomialSystem) else model.L
    params = tuple(model.params)
    poly = sp.Poly(sp.expand(L), S)
    if poly.degree() <= _HURWITZ_DEGREE:
        conds = [sp.sympify(c) for c in hurwitz_conditions(L, S)]
        return params, "hurwitz", [sp.lambdify(params, c, "numpy") for c in conds]
    return params, "roots", sp.lambdify(params, poly.all_coeffs(), "numpy")


def stable_mask(model: PolynomialODE | PolynomialSystem, env: Mapping) -> bool | np.ndarray:
    """Where every root of ``L(s)`` (``det L(s)``) lies in the open left half-plane, for the values ``env``.

    A bool for scalar values, else a bool array of the values' broadcast shape.
    """
    params, kind, funcs = _characteristic(model)
    args = [np.asarray(env[p], dtype=float) for p in params]
    shape = np.broadcast_shapes(*(a.shape for a in args)) if args else ()
    if kind == "hurwitz":
        ok = np.ones(shape, bool)
        with np.errstate(all="ignore"):
            for f in funcs:
                ok &= np.asarray(f(*args), dtype=float) > 0
    else:
        rows = np.stack([np.broadcast_to(a, shape).ravel() for a in args], axis=-1) if args else np.zeros((1, 0))
        distinct, where = np.unique(rows, axis=0, return_inverse=True)
        flags = np.array([bool(np.all(np.roots(np.asarray(funcs(*row), dtype=float)).real < 0)) for row in distinct])
        ok = flags[np.ravel(where)].reshape(shape)
    return bool(ok) if ok.ndim == 0 else ok


def mask_unstable(result: object, ok: bool | np.ndarray) -> object:
    """``result`` (an array, or a dict of arrays) with nan where ``ok`` is False."""
    if isinstance(ok, bool) and ok:
        return result
    if isinstance(result, dict):
        return {k: mask_unstable(v, ok) for k, v in result.items()}
    out = np.where(ok, result, np.nan + 0j)
    return out[()] if out.ndim == 0 else out


def equilibrium_value(model: PolynomialODE | PolynomialSystem, env: Mapping) -> float | np.ndarray:
    """The equilibrium the model is written about (``model.equilibrium``; 0 for a system or none), numeric."""
    y0 = sp.sympify(getattr(model, "equilibrium", 0))
    if y0 == 0:
        return 0.0
    params = tuple(model.params)
    return sp.lambdify(params, y0, "numpy")(*(env[p] for p in params))


def deprecated_call(old: str, new: str) -> None:
    """Warn that ``old`` is deprecated in favour of ``new`` (a :class:`DeprecationWarning` at the caller's caller)."""
    warnings.warn(f"{old} is deprecated; use {new}", DeprecationWarning, stacklevel=3)
