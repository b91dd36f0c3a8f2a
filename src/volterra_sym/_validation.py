"""Checks of user arguments shared by every part of the package.

Each check returns the normalised value or raises the caller's error class with a
message naming the argument in backticks. Integers are handled uniformly: Python and
numpy integers are accepted (and returned as ``int``); ``bool``, floats (even
integral ones such as ``3.0``) and strings are refused.
"""

from __future__ import annotations

import math
import numbers
from typing import Iterable, Mapping

import numpy as np

from .errors import ModelError, OrderError, VolterraError

__all__ = ["is_integer", "check_int", "check_positive_int", "check_int_tuple", "check_real", "real_array",
           "check_values", "MAX_ORDER"]

#: Highest truncation order of the numeric engine (the cost grows like a high power of the order);
#: the same cap as :class:`~volterra_sym.Derivation`.
MAX_ORDER = 25


def is_integer(value: object) -> bool:
    """Whether ``value`` is a Python or numpy integer (``bool`` is not)."""
    return isinstance(value, (numbers.Integral, np.integer)) and not isinstance(value, (bool, np.bool_))


def check_int(
    value: object,
    name: str,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
    error: type[VolterraError] = OrderError,
    what: str = "an integer",
) -> int:
    """``value`` as an ``int`` within ``[minimum, maximum]``, or ``error`` naming ``name``."""
    if not is_integer(value):
        raise error(f"`{name}` must be {what}; got {value!r} ({type(value).__name__})")
    out = int(value)
    if minimum is not None and out < minimum:
        raise error(f"`{name}` must be {what} >= {minimum}; got {out}")
    if maximum is not None and out > maximum:
        raise error(f"`{name}` = {out} exceeds the maximum {maximum}")
    return out


def check_positive_int(
    value: object,
    name: str,
    *,
    maximum: int | None = None,
    error: type[VolterraError] = OrderError,
    what: str = "a positive integer",
) -> int:
    """``value`` as an ``int >= 1`` (at most ``maximum``), or ``error`` naming ``name``."""
    return check_int(value, name, minimum=1, maximum=maximum, error=error, what=what)


def check_int_tuple(
    values: object,
    name: str,
    *,
    minimum: int | None = None,
    error: type[VolterraError] = OrderError,
    what: str = "integers",
) -> tuple[int, ...]:
    """A non-empty sequence of integers (each >= ``minimum``) as a tuple of ``int``.

    A bare integer or a string is refused (``harmonics=1`` must be ``harmonics=(1,)``).
    """
    if is_integer(values) or isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        raise error(f"`{name}` must be a sequence of {what}, e.g. (1, 3); got {values!r}")
    items = tuple(values)
    if not items:
        raise error(f"`{name}` must not be empty")
    return tuple(check_int(v, name, minimum=minimum, error=error, what=f"a sequence of {what}") for v in items)


def check_real(value: object, name: str, *, positive: bool = False,
               error: type[VolterraError] = VolterraError) -> float:
    """``value`` as a finite real ``float`` (``> 0`` with ``positive``), or ``error`` naming ``name``."""
    try:
        z = complex(value)
    except (TypeError, ValueError):
        raise error(f"`{name}` must be a real number; got {value!r}") from None
    if z.imag != 0 or not math.isfinite(z.real):
        raise error(f"`{name}` must be a finite real number; got {value!r}")
    if positive and not z.real > 0:
        raise error(f"`{name}` must be > 0; got {z.real!r}")
    return z.real


def real_array(value: object, name: str, what: str) -> np.ndarray:
    """``value`` as a float array, or a :class:`VolterraError` naming ``name``."""
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        kind = "complex" if arr.dtype.kind == "c" else type(value).__name__
        raise VolterraError(f"`{name}` must be real ({what}); got a {kind} value {value!r:.60}")
    return arr.astype(float)


def _real_value(value: object, name: str) -> float | np.ndarray:
    """One parameter value: a finite real number or array (numpy, Python or sympy numbers)."""
    if isinstance(value, (str, bytes, bool, np.bool_)) or value is None:
        raise VolterraError(f"`{name}` must be a finite real number; got {value!r:.60}")
    try:
        arr = np.asarray(value)
        if arr.dtype.kind == "O":
            arr = np.asarray(arr.tolist(), dtype=complex)
    except (TypeError, ValueError):
        raise VolterraError(f"`{name}` must be a finite real number (or array); got {value!r:.60}") from None
    if arr.dtype.kind == "c":
        if np.any(arr.imag != 0):
            raise VolterraError(f"`{name}` must be a finite real number; got the complex value {value!r:.60} "
                                f"(parameters are physical coefficients)")
        arr = arr.real
    if arr.dtype.kind not in "iuf" or arr.size == 0:
        raise VolterraError(f"`{name}` must be a finite real number (or array); got {value!r:.60}")
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise VolterraError(f"`{name}` must be a finite real number; got {value!r:.60} (not finite)")
    return float(arr) if arr.ndim == 0 else arr


def check_values(params: tuple, values: object, *, complete: bool = True) -> dict:
    """``values`` keyed by parameter symbol, each a finite real float or float array.

    The one check of parameter values of the public face: ``values`` is a mapping whose
    keys are parameter symbols or their names, each parameter given once (a symbol and
    its name for one parameter is refused), none unknown, and (``complete``) none missing.

    Raises
    ------
    ModelError
        Not a mapping, an unknown, doubled or missing parameter.
    VolterraError
        A value that is not a finite real number or array.
    """
    names = {p.name: p for p in params}
    if not isinstance(values, Mapping):
        raise ModelError(f"`values` must be a mapping parameter name -> number such as "
                         f"{ {n: 1.0 for n in list(names)[:2]} }; got {type(values).__name__} {values!r:.60}")
    out: dict = {}
    for key, val in values.items():
        sym = names.get(key) if isinstance(key, str) else (key if key in params else None)
        if sym is None:
            raise ModelError(f"`values` has an unknown parameter {key!r}; the parameters are {list(names)}")
        if sym in out:
            raise ModelError(f"`values` gives the parameter {sym.name!r} twice (as a symbol and as a name); "
                             f"give it once")
        out[sym] = _real_value(val, f"values[{sym.name!r}]")
    missing = [p.name for p in params if p not in out]
    if complete and missing:
        raise ModelError(f"`values` lacks the parameter(s) {', '.join(missing)}; give a number for each")
    try:
        np.broadcast_shapes(*(np.shape(v) for v in out.values()))
    except ValueError:
        shapes = {s.name: np.shape(v) for s, v in out.items()}
        raise VolterraError(f"the arrays of `values` do not broadcast together (shapes {shapes}); give "
                            f"scalars or arrays of one shape") from None
    return {p: out[p] for p in params if p in out}
