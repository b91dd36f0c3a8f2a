"""The line of maxima: for each forcing frequency, the control value that maximises the amplitude.

Keeping a forced oscillator at its largest response while the forcing frequency drifts
(tuning a stiffness, a tension, a bias) needs, at each ``Omega``, the argmax over a
control of an amplitude function. :func:`line_of_maxima` seeds every frequency from one vectorised grid
evaluation and refines it with a bounded scalar optimiser; it works with any
``amplitude_fn(control, Omega)``, e.g. :meth:`HarmonicBalance.controlled` or a
generated module's ``amplitude_hb``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from scipy.optimize import minimize_scalar

from .._validation import is_integer
from ..errors import VolterraError

__all__ = ["LineOfMaxima", "line_of_maxima"]


@dataclass(frozen=True)
class LineOfMaxima:
    """The control value maximising the amplitude at each frequency."""

    Omega: np.ndarray  #: the frequencies
    control: np.ndarray  #: optimiser's maximiser (NaN where the amplitude is NaN on the whole grid)
    amplitude: np.ndarray  #: amplitude at ``control``
    grid_control: np.ndarray  #: the grid argmax that seeded the optimiser
    grid_amplitude: np.ndarray  #: amplitude at ``grid_control``
    at_bound: np.ndarray  #: True where the maximiser sits on a bound (the maximum may lie outside)


def _checked(Omega_values, bounds, grid) -> tuple[np.ndarray, float, float]:
    """The frequencies as a 1-D float array and the bounds as floats; errors name the argument."""
    Om = np.asarray(Omega_values, dtype=float)
    if Om.ndim != 1 or Om.size == 0 or not np.all(np.isfinite(Om)):
        raise VolterraError("`Omega_values` must be a non-empty 1-D array of finite frequencies")
    try:
        lo, hi = (float(b) for b in bounds)
    except (TypeError, ValueError):
        raise VolterraError(f"`bounds` must be a pair (lo, hi) of numbers; got {bounds!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and lo < hi):
        raise VolterraError(f"`bounds` must satisfy lo < hi, both finite; got {bounds!r}")
    if not is_integer(grid) or grid < 3:
        raise VolterraError(f"`grid` must be an integer >= 3; got {grid!r}")
    return Om, lo, hi


def _refine(amplitude_fn, om: float, a: float, b: float, seed: tuple[float, float], xtol: float):
    """Bounded Brent search for the maximum in ``[a, b]``; the grid ``seed`` if that is not higher."""

    def neg(F):
        v = float(np.asarray(amplitude_fn(np.asarray(F), np.asarray(om))))
        return -v if np.isfinite(v) else np.inf

    res = minimize_scalar(neg, bounds=(a, b), method="bounded", options={"xatol": xtol})
    if np.isfinite(res.fun) and -res.fun >= seed[1]:
        return res.x, -res.fun
    return seed


def line_of_maxima(amplitude_fn: Callable[[np.ndarray, np.ndarray], np.ndarray], Omega_values,
                   bounds: tuple[float, float], *, grid: int = 64, xtol: float | None = None) -> LineOfMaxima:
    """For each ``Omega``, the control (e.g. tension) maximising ``amplitude_fn(control, Omega)``.

    A vectorised grid evaluation over ``(Omega, control)`` gives each frequency's
    grid argmax; ``scipy.optimize.minimize_scalar(method="bounded")`` then refines it
    inside the two neighbouring grid cells. The refined point is kept only if it is
    at least as high as the grid point. A peak narrower than one grid cell and away
    from the grid argmax can be missed: raise ``grid``. NaN amplitudes count as
    ``-inf``. With ``branch="max-stable"`` the amplitude of a hardening oscillator
    jumps down at the end of the resonant branch; the maximiser then converges to
    that edge (to ``xtol``).

    Parameters
    ----------
    amplitude_fn : callable
        ``(control, Omega) -> amplitude``, broadcasting (e.g. :meth:`HarmonicBalance.controlled`).
    Omega_values : array_like
        1-D frequencies; ``bounds = (lo, hi)`` the control's search interval.
    grid, xtol : int, float
        Seeding grid size (>= 3); absolute tolerance on the control (default ``1e-9 (hi - lo)``).

    Returns
    -------
    LineOfMaxima
        The maximiser and its amplitude per frequency, the grid seed, and where the
        maximiser sits on a bound.

    Raises
    ------
    VolterraError
        Bad ``Omega_values``, ``bounds`` or ``grid``, or an ``amplitude_fn`` that does not broadcast.
    """
    Om, lo, hi = _checked(Omega_values, bounds, grid)
    xtol = 1e-9 * (hi - lo) if xtol is None else float(xtol)
    Fg = np.linspace(lo, hi, grid)
    vals = np.asarray(amplitude_fn(Fg[None, :], Om[:, None]), dtype=float)
    if vals.shape != (Om.size, grid):
        raise VolterraError(f"`amplitude_fn` must broadcast (control, Omega) to shape {(Om.size, grid)}; got {vals.shape}")
    vals = np.where(np.isfinite(vals), vals, -np.inf)
    idx = np.argmax(vals, axis=1)
    gbest = vals[np.arange(Om.size), idx]
    ctrl, amp = np.full(Om.size, np.nan), np.full(Om.size, np.nan)
    for i, om in enumerate(Om):  # one 1-D optimisation per frequency
        if np.isfinite(gbest[i]):
            a, b = Fg[max(idx[i] - 1, 0)], Fg[min(idx[i] + 1, grid - 1)]
            ctrl[i], amp[i] = _refine(amplitude_fn, om, a, b, (Fg[idx[i]], gbest[i]), xtol)
    with np.errstate(invalid="ignore"):
        at_bound = (np.abs(ctrl - lo) <= 10 * xtol) | (np.abs(ctrl - hi) <= 10 * xtol)
    return LineOfMaxima(Om, ctrl, amp, np.where(np.isfinite(gbest), Fg[idx], np.nan),
                        np.where(np.isfinite(gbest), gbest, np.nan), at_bound)
