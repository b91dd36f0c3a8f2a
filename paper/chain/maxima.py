"""The chain's line of maxima: at each ``Omega``, the tensions ``(F_1, F_2, ...)`` that maximise one joint's amplitude.

The paper's line of maxima is a curve ``F(Omega)`` for one joint; a chain has one tension per
joint, so each frequency needs a maximisation over a box of tensions. :func:`line_of_maxima`
does it for every ``Omega`` at once with a *zooming grid* in ``log F``: a ``grid**n`` seed over
the whole box, then rounds of a ``(2 w + 1)**n`` grid centred on the best point (clipped to the
box), whose spacing shrinks once the best point is inside it. Every round is one vectorised
call of the amplitude function for all frequencies, and the result is deterministic: the same
``Omega`` and settings give the same tensions bit for bit (the cached reference simulations at
them rely on it). Maxima on the box's boundary are flagged (``at_bound``): there the amplitude
keeps growing past the tension range, as for one joint below 1 Hz in the paper.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Callable

import numpy as np

from volterra_sym.errors import VolterraError

from paper.chain.model import check_positive_int

__all__ = ["LineOfMaxima", "line_of_maxima"]


@dataclass(frozen=True)
class LineOfMaxima:
    """Per frequency, the maximising tensions and the maximum.

    Attributes
    ----------
    Omega : numpy.ndarray
        Shape ``(k,)``, rad/s.
    F : numpy.ndarray
        Shape ``(k, n)``: the maximising tension of each joint (N).
    value : numpy.ndarray
        Shape ``(k,)``: the maximum of the objective.
    at_bound : numpy.ndarray
        Shape ``(k, n)``, bool: the tension sits on the box's boundary (relative ``1e-9``).
    bounds : tuple of float
        The tension box ``(F_min, F_max)``, the same for every joint.
    """

    Omega: np.ndarray
    F: np.ndarray
    value: np.ndarray
    at_bound: np.ndarray
    bounds: tuple[float, float]


def _offsets(n: int, w: int) -> np.ndarray:
    return np.array(list(itertools.product(range(-w, w + 1), repeat=n)), dtype=float)  # (P, n)


def _best(objective: Callable, logF: np.ndarray, Omega: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``logF`` of shape ``(k, P, n)``: the best of the ``P`` candidates per frequency, and its value."""
    vals = np.asarray(objective(*(np.exp(logF[..., j]) for j in range(logF.shape[-1])), Omega[:, None]), float)
    vals = np.where(np.isfinite(vals), vals, -np.inf)
    i = np.argmax(vals, axis=1)
    rows = np.arange(len(Omega))
    return logF[rows, i], vals[rows, i]


def line_of_maxima(objective: Callable, Omega, bounds: tuple[float, float], n: int = 2, *, grid: int = 24,
                   width: int = 2, shrink: float = 0.5, tol: float = 1e-7, max_rounds: int = 400) -> LineOfMaxima:
    """Maximise ``objective(F_1, ..., F_n, Omega)`` over ``bounds[0] <= F_j <= bounds[1]`` at each ``Omega``.

    Parameters
    ----------
    objective : callable
        ``(F_1, ..., F_n, Omega) -> value``, numpy broadcasting (arrays of shape ``(k, P)``);
        nan counts as ``-inf``.
    Omega : array_like
        Frequencies (rad/s), shape ``(k,)``.
    bounds : (float, float)
        ``0 < F_min < F_max`` (N).
    n : int
        Number of tensions.
    grid, width, shrink, tol, max_rounds
        Seed grid points per tension (log-spaced); half-width of the zoom grid in steps; the
        factor by which a frequency's step shrinks after a round whose best point is inside its
        zoom grid (a best point on the grid's edge moves the grid at the same step: the search
        walks along flat ridges); stop when every step is below ``tol`` (in ``log F``) or after
        ``max_rounds`` rounds.

    Returns
    -------
    LineOfMaxima
    """
    lo, hi = (float(b) for b in bounds)
    if not (0 < lo < hi and np.isfinite(hi)):
        raise VolterraError(f"`bounds` must be 0 < F_min < F_max (N); got {bounds!r}")
    n = check_positive_int(n, "n", what="a positive number of tensions")
    grid, width, max_rounds = (check_positive_int(v, name) for v, name in ((grid, "grid"), (width, "width"),
                                                                           (max_rounds, "max_rounds")))
    if grid < 2 or not 0 < shrink < 1 or not tol > 0:
        raise VolterraError(f"`grid` must be >= 2, `shrink` in (0, 1) and `tol` > 0; got grid={grid}, "
                            f"shrink={shrink}, tol={tol}")
    Om = np.atleast_1d(np.asarray(Omega, dtype=float))
    a, b = np.log(lo), np.log(hi)
    axis = np.linspace(a, b, grid)
    seed = np.array(list(itertools.product(axis, repeat=n)))  # (P, n)
    logF, value = _best(objective, np.broadcast_to(seed, (len(Om), *seed.shape)), Om)
    step, offsets = np.full(len(Om), (b - a) / (grid - 1) * shrink), _offsets(n, width)
    for _ in range(max_rounds):
        if np.all(step < tol):
            break
        cand = np.clip(logF[:, None, :] + step[:, None, None] * offsets[None], a, b)
        new, value = _best(objective, cand, Om)
        edge = np.any(np.isclose(np.abs(new - logF), width * step[:, None], rtol=1e-9, atol=0)
                      & (new > a) & (new < b), axis=1)
        step = np.where(edge, step, step * shrink)
        logF = new
    F = np.exp(logF)
    at_bound = np.isclose(F, lo, rtol=1e-9, atol=0) | np.isclose(F, hi, rtol=1e-9, atol=0)
    return LineOfMaxima(Om, F, value, at_bound, (lo, hi))
