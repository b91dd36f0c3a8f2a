"""Checks of user arguments shared by every part of the package.

Each check returns the normalised value or raises the caller's error class with a
message naming the argument in backticks. Integers are handled uniformly: Python and
numpy integers are accepted (and returned as ``int``); ``bool``, floats (even
integral ones such as ``3.0``) and strings are refused.
"""

from __future__ import annotations

import math
import numbers
from typing import Iterable

import numpy as np

from .errors import OrderError, VolterraError

__all__ = ["is_integer", "check_int", "check_positive_int", "check_int_tuple", "check_real", "real_array"]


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
