"""The chain's series against converged simulations of the exact-torque chain.

Three checks, each on a group of cached simulations (:mod:`paper.chain.references`):

* :func:`exact_checks` -- amplitude of every joint, series of order 7 (the maps) and 21, against
  the exact chain; the claim is ``|A_7 - A_exact| / A_exact < AGREE_TOL`` wherever the
  convergence indicator ``rho < AGREE_RHO``; the points with ``rho >= 1`` are reported too (the
  series there is no description of the chain);
* :func:`line_checks` -- at each check frequency, is the series' maximiser also a maximum of the
  exact chain's distal amplitude (its neighbours ``F_j (1 +- 10 %)`` lower)? A parabola in
  ``log F_2`` through the three exact values estimates where the exact maximum in ``F_2`` is;
* :func:`scaling_check` -- the degree-``N`` Taylor chain's series truncated at order ``N`` differs
  from the exact chain by ``O(Q0**(N + 2))``: the local slopes of ``log error`` vs ``log Q0``;
* :func:`inertia_check` -- what the model's small-angle inertia costs: the exact chain with the
  rods' full inertia against the small-angle one, at the same points.
"""

from __future__ import annotations

import numpy as np

from volterra_sym.errors import VolterraError

from paper.chain import series
from paper.chain.references import Group

__all__ = ["AGREE_RHO", "AGREE_TOL", "CHECKED", "SCALING_DEGREES", "exact_checks", "line_checks", "scaling_check",
           "inertia_check"]

#: The series is claimed to agree with the exact chain where ``rho < AGREE_RHO`` ...
AGREE_RHO = 0.75
#: ... to this relative tolerance on each joint's amplitude (order 7).
AGREE_TOL = 0.01
#: The groups of two-joint simulations :func:`exact_checks` compares (the three-joint one is the notebook's).
CHECKED = ("map", "equal", "line")
#: Taylor degrees ``N`` of the scaling check.
SCALING_DEGREES = (1, 3, 5)


def _series_at(g: Group) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    Fs = tuple(g.F[:, j] for j in range(g.F.shape[1]))
    a7, rho = series.amplitude_and_convergence(Fs, g.Omega, 7)
    a21 = series.amplitude(Fs, g.Omega, 21)
    return a7.T, a21.T, rho.T


def exact_checks(groups: dict[str, Group]) -> dict:
    """Per group of :data:`CHECKED` (any number of joints): series vs exact amplitudes, and the verdict."""
    out, trusted7, trusted21, diverged = {}, [], [], []
    for name in CHECKED:
        g = groups[name]
        a7, a21, rho = _series_at(g)
        rel7, rel21 = np.abs(a7 / g.amplitude - 1), np.abs(a21 / g.amplitude - 1)
        out[name] = {"F": g.F.tolist(), "f_hz": (g.Omega / (2 * np.pi)).tolist(), "exact": g.amplitude.tolist(),
                     "order7": a7.tolist(), "order21": a21.tolist(), "rho": rho.tolist(), "rel7": rel7.tolist(),
                     "rel21": rel21.tolist(), "all_ok": bool(g.ok.all())}
        ok = rho < AGREE_RHO
        trusted7 += rel7[ok].tolist()
        trusted21 += rel21[ok].tolist()
        diverged += [(float(r), float(e)) for r, e in zip(rho[rho >= 1], rel7[rho >= 1])]
    out["summary"] = {"n_trusted": len(trusted7), "max_rel7_trusted": max(trusted7), "max_rel21_trusted": max(trusted21),
                      "agrees": max(trusted7) < AGREE_TOL, "diverged": diverged}
    return out


def _parabola_peak(x: np.ndarray, y: np.ndarray) -> float:
    """Abscissa of the vertex of the parabola through three points."""
    a, b, _ = np.polyfit(x, y, 2)
    return float(-b / (2 * a)) if a < 0 else float("nan")


def _neighbour_name(centre: np.ndarray, other: np.ndarray) -> str:
    """``"F2 x 1.10"``: which tension differs, by what factor."""
    j = int(np.argmax(other != centre))
    return f"F{j + 1} x {other[j] / centre[j]:.2f}"


def line_checks(g: Group) -> dict:
    """Maxima of the exact chain at the check frequencies: centre (the series' maximiser) vs neighbours."""
    a7, _, rho = _series_at(g)
    rows = {"f_hz": [], "F": [], "sim": [], "series": [], "rho": [], "exact_is_max": [], "neighbour_rel": [],
            "F2_exact_over_series": []}
    for Om in dict.fromkeys(g.Omega.tolist()):
        idx = np.flatnonzero(g.Omega == Om)
        c, nb = idx[0], idx[1:]
        centre = g.amplitude[c, 1]
        rel = g.amplitude[nb, 1] / centre - 1
        rows["f_hz"].append(Om / (2 * np.pi))
        rows["F"].append(g.F[c])
        rows["sim"].append(g.amplitude[c])
        rows["series"].append(a7[c])
        rows["rho"].append(rho[c, 1])
        rows["exact_is_max"].append(bool(np.all(rel < 0)))
        rows["neighbour_rel"].append({_neighbour_name(g.F[c], g.F[i]): float(r) for i, r in zip(nb, rel)})
        f2 = [i for i in nb if g.F[i][1] != g.F[c][1]]
        if len(f2) == 2:
            x = np.log([g.F[f2[0]][1], g.F[c][1], g.F[f2[1]][1]])
            y = np.array([g.amplitude[f2[0], 1], centre, g.amplitude[f2[1], 1]])
            rows["F2_exact_over_series"].append(float(np.exp(_parabola_peak(x, y) - x[1])))
        else:
            rows["F2_exact_over_series"].append(float("nan"))
    return {k: (np.array(v) if k in ("f_hz", "F", "sim", "series", "rho") else v) for k, v in rows.items()}


def scaling_check(g: Group) -> dict:
    """Errors ``|c_N(1) - c_exact(1)|`` per joint for each degree ``N``, and their local slopes in ``Q0``."""
    F, Om = tuple(g.F[0]), float(g.Omega[0])
    exact = g.c[:, :, 1].T  # (n, k)
    errors, slopes = {}, {}
    for N in SCALING_DEGREES:
        c = series.taylor_orders(F, Om, N, g.Q0)
        err = np.abs(sum(c.values()) - exact)
        errors[N] = err
        slopes[N] = (np.log(err[:, 1:] / err[:, :-1]) / np.log(g.Q0[1:] / g.Q0[:-1])).tolist()
    return {"Q0": g.Q0, "errors": errors, "slopes": slopes}


def inertia_check(full: Group, small: list[Group]) -> dict:
    """Relative amplitude change per joint from the small-angle to the full inertia (``small`` in the order of ``full``)."""
    amp = np.concatenate([g.amplitude for g in small])
    F = np.concatenate([g.F for g in small])
    if amp.shape != full.amplitude.shape or not np.allclose(F, full.F, rtol=1e-12, atol=0):
        raise VolterraError("`full` must hold the points of the `small` groups, in their order; rebuild the cache "
                            "with `python -m paper.chain.references`")
    rel = np.abs(full.amplitude / amp - 1)
    return {"rel": rel.tolist(), "max": float(rel.max()), "median": float(np.median(rel)),
            "max_amplitude": float(full.amplitude.max())}
