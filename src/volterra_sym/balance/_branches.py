"""Continuous branches of harmonic-balance roots along a frequency grid.

:meth:`HarmonicBalance.roots` gives, at each frequency, the roots of the amplitude
polynomial ascending and NaN-padded; their number changes at folds. To draw the
classic bent resonance curve (stable solid, unstable dashed) the roots must be
linked into branches: :func:`balance_branches` matches consecutive frequencies in
order (roots stay ordered between folds), decides which roots continue where the
count changes, joins the two branches that meet at a fold, and cuts each branch
into segments of constant stability that share their end points.
"""

from __future__ import annotations

import itertools

import numpy as np

from ..errors import PlottingError

__all__ = ["balance_branches"]

#: one point of a branch: (Omega, A, stable)
_Point = tuple[float, float, bool]


def balance_branches(Omega: np.ndarray, A: np.ndarray, stable: np.ndarray) -> list[tuple[np.ndarray, np.ndarray, bool]]:
    """Split harmonic-balance roots on a frequency grid into continuous branches.

    Parameters
    ----------
    Omega : numpy.ndarray, shape (n,)
        Increasing frequencies.
    A : numpy.ndarray, shape (n, k)
        Roots at each frequency (NaN-padded, any order), e.g.
        :meth:`volterra_sym.balance.HarmonicBalance.roots`.
    stable : numpy.ndarray of bool, shape (n, k)

    Returns
    -------
    list of (Omega, A, stable)
        Segments of constant stability along continuous branches. Roots of the
        amplitude polynomial stay ordered between folds, so consecutive frequencies
        are matched in order, choosing which roots continue (by the smallest change
        of ``log A``) where the number of roots changes; the two branches born or
        dying at a fold are joined there, and segments of different stability share
        their end point, so the drawn curve has no gaps.

    Raises
    ------
    PlottingError
        ``A`` and ``stable`` are not of shape ``(len(Omega), k)`` (the drawing helpers' input).
    """
    Omega = np.asarray(Omega, float)
    A = np.asarray(A, float)
    stable = np.asarray(stable, bool)
    if A.ndim != 2 or A.shape[0] != Omega.size or stable.shape != A.shape:
        raise PlottingError(
            f"harmonic-balance roots must have shape (len(Omega), k) = ({Omega.size}, k) with a matching "
            f"`stable`; got {A.shape} and {stable.shape}"
        )
    branches: list[list[_Point]] = []
    active: list[int] = []  # indices into branches, ordered by amplitude
    for i, w in enumerate(Omega):
        ok = np.isfinite(A[i]) & (A[i] > 0)
        order = np.argsort(A[i][ok])
        w_fold = 0.5 * (Omega[i - 1] + w) if i > 0 else w
        active = _step(branches, active, w, w_fold, i > 0, A[i][ok][order], stable[i][ok][order])
    return [seg for br in branches if len(br) >= 2 for seg in _segments(br)]


def _step(branches: list[list[_Point]], active: list[int], w: float, w_fold: float, has_previous: bool,
          roots: np.ndarray, stab: np.ndarray) -> list[int]:
    """Extend the ``active`` branches by the ``roots`` at frequency ``w``; the new active list.

    A fold lies between this frequency and the previous one when the count changes:
    the two branches that die (or are born) there are joined at their geometric mean,
    at ``w_fold`` half-way in frequency.
    """
    prev = [branches[b][-1][1] for b in active]
    if len(roots) == len(prev):
        cont = list(zip(range(len(prev)), range(len(roots))))
    else:
        cont = _match(np.log(prev) if prev else np.array([]), np.log(roots))
    matched_roots = {r for _, r in cont}
    matched_prev = {p for p, _ in cont}
    for p, r in cont:
        branches[active[p]].append((w, roots[r], bool(stab[r])))
    dying = [active[p] for p in range(len(prev)) if p not in matched_prev]
    if len(dying) == 2:
        a0, a1 = branches[dying[0]][-1][1], branches[dying[1]][-1][1]
        for d in dying:
            branches[d].append((w_fold, float(np.sqrt(a0 * a1)), branches[d][-1][2]))
    born = [r for r in range(len(roots)) if r not in matched_roots]
    start: dict[int, list[_Point]] = {}
    if len(born) == 2 and has_previous:
        a_fold = float(np.sqrt(roots[born[0]] * roots[born[1]]))
        for r in born:
            start[r] = [(w_fold, a_fold, bool(stab[r]))]
    new_active = []
    for r in range(len(roots)):
        if r in matched_roots:
            new_active.append(next(active[p] for p, rr in cont if rr == r))
        else:
            branches.append([*start.get(r, []), (w, roots[r], bool(stab[r]))])
            new_active.append(len(branches) - 1)
    return new_active


def _segments(br: list[_Point]) -> list[tuple[np.ndarray, np.ndarray, bool]]:
    """One branch cut into runs of constant stability, each sharing its end point with the next."""
    w = np.array([p[0] for p in br])
    a = np.array([p[1] for p in br])
    s = np.array([p[2] for p in br])
    out, lo = [], 0
    for j in range(1, len(br) + 1):
        if j == len(br) or s[j] != s[lo]:
            hi = min(j + 1, len(br))
            out.append((w[lo:hi], a[lo:hi], bool(s[lo])))
            lo = j
    return out


def _match(prev: np.ndarray, new: np.ndarray) -> list[tuple[int, int]]:
    """Order-preserving pairing of ``min(len)`` roots minimising the total change."""
    m = min(len(prev), len(new))
    if m == 0:
        return []
    best, best_cost = None, np.inf
    if len(prev) >= len(new):
        for keep in itertools.combinations(range(len(prev)), m):
            cost = float(np.sum(np.abs(prev[list(keep)] - new)))
            if cost < best_cost:
                best, best_cost = list(zip(keep, range(m))), cost
    else:
        for keep in itertools.combinations(range(len(new)), m):
            cost = float(np.sum(np.abs(prev - new[list(keep)])))
            if cost < best_cost:
                best, best_cost = list(zip(range(m), keep)), cost
    return best
