"""The section "Beyond the paper: the amplitude map by multi-harmonic balance" of ``make paper``.

:func:`run_study` computes, for the Table's forcing and for ten times it
(:data:`.simulations.FORCINGS`):

1. one multi-harmonic-balance curve (``H = 21``) per tension (:func:`.curves.trace_tension`,
   through :func:`volterra_sym.sweep`), put on an ``(Omega, F)`` grid (:func:`.curves.branch_map`):
   max-stable and min-stable amplitude, bistable zone, folds;
2. the validity of each method on an 8 x 8 grid: Volterra (``rho < 1``), single-harmonic
   balance (same stable solutions as the converged balance within :data:`SHB_TOL`),
   multi-harmonic balance (coefficients change by less than :data:`DH_TOL` from ``H`` to
   ``H + 2``), and the exact-torque simulation from rest (within :data:`SIM_TOL` of a stable
   balance solution);
3. the check points, from the cache of :mod:`.simulations`: every balance solution with the
   simulations started on it, for the exact torque and the Duffing model.
"""

from __future__ import annotations

import time
from functools import partial
from pathlib import Path

import numpy as np

from volterra_sym import sweep

from paper import duffing_model as dm

from . import figures as FIG
from .report import markdown
from .curves import branch_map, trace_tension
from .exact_fit import fit_curve
from .simulations import CHECK_POINTS, F_RANGE_HZ, FORCINGS, GRID_F, GRID_HZ, SWEEP, load_cache

__all__ = ["SETTINGS", "DH_TOL", "SHB_TOL", "SIM_TOL", "BRANCH_TOL", "forcing_map", "check_table", "run_study"]

#: Map sizes of the full run and of ``quick=True`` (tensions: a multiple of the validity grid's 8, less 1).
SETTINGS = {False: {"n_F": 22, "n_f": 200}, True: {"n_F": 8, "n_f": 60}}
DH_TOL = 1e-10  #: multi-harmonic balance converged in H: max |c_(H+2)(m) - c_H(m)| below this
SHB_TOL = 1e-2  #: single-harmonic balance valid: stable amplitudes within this (relative) of the converged balance
SIM_TOL = 1e-2  #: exact-torque simulation agrees: within this (relative) of a stable balance amplitude
BRANCH_TOL = 1e-6  #: a Duffing simulation started on a stable balance solution stays within this (relative)
F_BOUNDS = (2e-3, 0.3)
EXACT_FROM_HZ = 1.5  #: the fitted exact torque's curve starts here (Newton from the linear response converges)


def _stack(maps: list[dict], key: str) -> np.ndarray:
    return np.stack([m[key] for m in maps], axis=1)  # (n_f, n_F)


def _validity(name: str, curves: list, F: np.ndarray) -> dict:
    """The four methods' verdicts on the validity grid (GRID_F x GRID_HZ)."""
    p = FORCINGS[name]
    gc = [c for c in curves if c.probe_Omega.size]
    Fg, W = np.array([c.F for c in gc]), gc[0].probe_Omega
    amp = np.stack([c.probe_amplitude for c in gc])  # (nF, nf, 3)
    stable = np.stack([c.probe_stable for c in gc]) == 1
    dH = np.stack([c.probe_dH for c in gc])
    sA = np.where(stable, amp, np.nan)
    with np.errstate(invalid="ignore"):
        mhb_max, mhb_min = np.nanmax(np.where(stable, amp, -np.inf), -1), np.nanmin(np.where(stable, amp, np.inf), -1)
    sol = dm.hb_solution(Fg[:, None], W[None, :], p)
    shb_stable = np.where(sol.stable, sol.amplitude, np.nan)
    n_shb, n_mhb = sol.stable.sum(-1), stable.sum(-1)
    with np.errstate(invalid="ignore"):
        shb_max, shb_min = np.nanmax(np.where(sol.stable, sol.amplitude, -np.inf), -1), \
            np.nanmin(np.where(sol.stable, sol.amplitude, np.inf), -1)
        shb_err = np.maximum(np.abs(shb_max / mhb_max - 1), np.abs(shb_min / mhb_min - 1))
    shb_err = np.where(n_shb == n_mhb, shb_err, np.inf)
    rho = dm.convergence(Fg[:, None], W[None, :], p)
    interp = np.stack([branch_map(c, W)["max_stable"] for c in gc])  # the maps' interpolation at the probes
    return {"interp_err": float(np.nanmax(np.abs(interp / mhb_max - 1))), "F": Fg, "f_hz": W / (2 * np.pi), "dH": np.nanmax(np.where(np.isnan(dH), -np.inf, dH), -1),
            "shb_err": shb_err, "rho": rho, "mhb_stable_amp": sA, "mhb_max": mhb_max, "n_mhb": n_mhb,
            "n_shb": n_shb, "shb_stable_amp": shb_stable}


def forcing_map(name: str, cfg: dict, executor=None) -> dict:
    """Curves, the branch map, single-harmonic balance and Volterra on one forcing's (Omega, F) grid."""
    p, fr = FORCINGS[name], F_RANGE_HZ[name]
    F = np.linspace(*F_BOUNDS, cfg["n_F"])
    on_grid = np.isclose(F[:, None], np.array(GRID_F)[None, :], rtol=1e-12, atol=0).any(1)
    pts = [(float(f), GRID_HZ[name] if g else ()) for f, g in zip(F, on_grid)]
    res = sweep(partial(trace_tension, params=p, f_range_hz=fr), pts, executor=executor, progress=False,
                chunksize=1, unpack=True, desc=f"balance curves ({name})")
    res.raise_failures()
    curves = res.results
    f_hz = np.linspace(*fr, cfg["n_f"])
    W = 2 * np.pi * f_hz
    maps = [branch_map(c, W) for c in curves]
    Om, Fg = W[:, None], F[None, :]
    with np.errstate(invalid="ignore", divide="ignore"):
        out = {k: _stack(maps, k) for k in maps[0]}
        out.update(name=name, Q0_I=p.Q0_I, F=F, f_hz=f_hz, curves=curves, elapsed=res.elapsed,
                   shb_max=dm.hb_amplitude(Fg, Om, p, branch="max-stable"),
                   shb_min=dm.hb_amplitude(Fg, Om, p, branch="min-stable"),
                   shb_bistable=dm.hb_solution(Fg, Om, p).bistable,
                   rho=dm.convergence(Fg, Om, p), v21=dm.volterra_amplitude(Fg, Om, 21, p))
    out["folds"] = np.array([(c.F, w / (2 * np.pi), a) for c in curves for w, a in c.folds]).reshape(-1, 3)
    out["validity"] = _validity(name, curves, F)
    return out


def _nearest_stable(amp: np.ndarray, stable_amps: np.ndarray) -> np.ndarray:
    """Relative distance of each simulated amplitude to the nearest stable balance amplitude."""
    with np.errstate(invalid="ignore"):
        return np.nanmin(np.abs(amp[..., None] / stable_amps - 1), axis=-1)


def grid_simulations(cache: dict, maps: dict) -> None:
    """Attach to each forcing's validity the exact and Duffing simulations from rest and their distance."""
    spec, num, out, labels = cache["spec"], cache["num"], cache["out"], cache["labels"]
    for name, mp in maps.items():
        v = mp["validity"]
        for model in ("exact", "duffing"):
            sel = (labels == "grid|rest") & (spec[:, 0] == name) & (spec[:, 1] == model)
            key = {(round(F, 12), round(f, 12)): a for (F, f), a in zip(num[sel][:, :2], out[sel][:, 0])}
            A = np.array([[key[(round(F, 12), round(f, 12))] for f in v["f_hz"]] for F in v["F"]])
            v[f"sim_{model}"] = A
            v[f"sim_{model}_err"] = _nearest_stable(A, v["mhb_stable_amp"])


def check_table(cache: dict) -> list[dict]:
    """One row per cached check simulation: the balance solution it started on and where it went."""
    spec, num, out, labels = cache["spec"], cache["num"], cache["out"], cache["labels"]
    rows = []
    for forcing, F, fz in CHECK_POINTS:
        p = FORCINGS[forcing]
        c = trace_tension(F, (fz,), params=p, f_range_hz=F_RANGE_HZ[forcing])
        ok = np.isfinite(c.probe_amplitude[0])
        stable_amps = c.probe_amplitude[0][ok & (c.probe_stable[0] == 1)]
        W = 2 * np.pi * fz
        rho = float(dm.convergence(F, W, p))
        for model in ("exact", "duffing"):
            sel = np.flatnonzero((spec[:, 0] == forcing) & (spec[:, 1] == model) & np.isclose(num[:, 0], F)
                                 & np.isclose(num[:, 1], fz) & np.char.startswith(labels, "check|"))
            for i in sel:
                start = str(labels[i]).split("|")[1]
                j = None if start == "rest" else int(start.split()[1])
                rows.append({
                    "forcing": forcing, "F": F, "f_hz": fz, "model": model, "start": start.split()[0], "label": start,
                    "mhb_start": float(c.probe_amplitude[0, j]) if j is not None else float("nan"),
                    "sim": float(out[i, 0]), "periods": int(out[i, 5]),
                    "to_nearest_stable": float(_nearest_stable(np.array(out[i, 0]), stable_amps)),
                    "dH": float(np.nanmax(c.probe_dH[0])), "rho": rho,
                    "v21": float(dm.volterra_amplitude(F, W, 21, p)),
                    "shb": float(dm.hb_amplitude(F, W, p, branch="max-stable")),
                    "n_stable": len(stable_amps)})
    return rows


def compile_kernels_here(executor=None) -> None:
    """Trace one short curve in this process before the sweeps start their workers.

    The balance's compiled kernels (numba, ``evaluator="auto"``) are compiled on first use and
    cached on disk; on a fresh clone each worker of a process pool would compile them at once
    (about 15 s of CPU each). Compiled here, the forked workers inherit them.
    """
    if executor is None or executor == "processes":
        first = next(iter(FORCINGS))
        trace_tension(F_BOUNDS[1], params=FORCINGS[first], f_range_hz=(2.9, 3.0))


def run_study(out_dir, *, quick: bool = False, executor=None) -> dict:
    """Compute the section; write its figures and ``balance_map.md``.

    Parameters
    ----------
    out_dir : path
        Output folder (created).
    quick : bool
        Coarse maps (the tests); the validity grid and the check points are the same.
    executor : as in :func:`volterra_sym.sweep`
        Where the balance curves are traced (default: local processes).

    Returns
    -------
    dict
        ``"markdown"`` (the report section), ``"figures"`` (paths), ``"maps"``, ``"checks"``,
        ``"elapsed_s"``.
    """
    start = time.perf_counter()
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    cfg = SETTINGS[bool(quick)]
    cache = load_cache()
    compile_kernels_here(executor)
    maps = {name: forcing_map(name, cfg, executor) for name in FORCINGS}
    grid_simulations(cache, maps)
    rows = check_table(cache)
    sweeps = {str(k): a for k, a in zip(cache["sweep_keys"], cache["sweep_amp"])}
    sweep_curve = next(c for c in maps[SWEEP["forcing"]]["curves"] if np.isclose(c.F, SWEEP["F"], rtol=1e-12))
    exact = fit_curve(SWEEP["F"], FORCINGS[SWEEP["forcing"]], (EXACT_FROM_HZ, max(SWEEP["f_hz"])))
    figs = {
        "maps": FIG.fig_branch_maps(out / "balance_map.png", maps),
        "sweep": FIG.fig_sweep(out / "balance_sweep.png", sweep_curve, np.array(cache["sweep_f_hz"]), sweeps, exact[0]),
        "validity": FIG.fig_validity(out / "balance_validity.png", maps,
                                     {"dH": DH_TOL, "shb": SHB_TOL, "sim": SIM_TOL}),
    }
    elapsed = time.perf_counter() - start
    md = markdown(maps, rows, sweeps, sweep_curve, exact, figs, elapsed, float(cache["elapsed"]),
                  {"dH": DH_TOL, "shb": SHB_TOL, "sim": SIM_TOL, "branch": BRANCH_TOL})
    (out / "balance_map.md").write_text(md, encoding="utf-8")
    return {"markdown": md, "figures": {k: str(v) for k, v in figs.items()}, "maps": maps, "checks": rows,
            "sweeps": sweeps, "exact_fit": exact, "elapsed_s": elapsed}
