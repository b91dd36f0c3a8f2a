"""The chain study: ``run_study(out_dir)`` writes its figures, numbers and report section.

    PYTHONPATH=src:. python -m paper.chain.study --out build/paper/chain [--quick]

Steps (every number reported is recomputed here, the simulations read from the cache of
:mod:`paper.chain.references`):

1. the amplitudes of both joints over ``(F_1, F_2)`` at :data:`~paper.chain.references.MAP_HZ`
   and over ``(F, Omega)`` with equal tensions, order-7 series with the convergence indicator
   (:mod:`paper.chain.series`);
2. the line of maxima of the distal joint over the tension box (:mod:`paper.chain.maxima`);
3. the checks against converged simulations of the exact-torque chain at the points of
   :func:`paper.chain.references.groups`, with the truncation-error scaling in ``Q0``;
4. figures (:mod:`paper.chain.figures`), ``chain.json`` and ``chain.md`` (:func:`markdown`: the
   section "Beyond the paper: a chain of compliant joints" of the paper report).
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from paper import joint
from paper.chain import figures as FIG
from paper.chain import model, references, series
from paper.chain.checks import AGREE_RHO, AGREE_TOL, CHECKED, exact_checks, inertia_check, line_checks, scaling_check
from paper.chain.maxima import line_of_maxima

__all__ = ["SETTINGS", "FREQ_RANGE", "run_study", "markdown", "main"]

#: Grid sizes of the full study and of ``quick=True``.
SETTINGS = {False: {"map": 120, "line": 40}, True: {"map": 24, "line": 8}}
#: ``Omega / 2 pi`` of the equal-tension map and of the line of maxima (Hz): the paper's range.
FREQ_RANGE = (0.05, 3.0)
LINE_RANGE = (0.2, 3.0)


def _maps(n_grid: int) -> dict:
    F = np.geomspace(*references.BOUNDS, n_grid)
    amp, rho = series.amplitude_and_convergence((F[:, None], F[None, :]), 2 * np.pi * references.MAP_HZ)
    f_hz = np.linspace(*FREQ_RANGE, n_grid)
    amp_e, rho_e = series.amplitude_and_convergence((F[None, :], F[None, :]), 2 * np.pi * f_hz[:, None])
    return {"F": F, "f_hz": f_hz, "fixed": (amp, rho), "equal": (amp_e, rho_e)}


def _free_proximal_tension(Omega: np.ndarray) -> np.ndarray:
    """``F_2`` of the linear resonance of the chain with ``F_1 = 0``: ``Omega^2 = k_2 (M~^-1)_22``."""
    Minv22 = float(model.mass_matrix(2).inv()[1, 1])
    p = joint.TABLE
    return Omega**2 * p.eps * p.I / (p.rd * Minv22)


def _line(n_line: int) -> dict:
    Om = 2 * np.pi * np.linspace(*LINE_RANGE, n_line)
    line = line_of_maxima(references.distal_objective, Om, references.BOUNDS)
    amp, rho = series.amplitude_and_convergence((line.F[:, 0], line.F[:, 1]), line.Omega)
    F1_max = np.full_like(line.F[:, 0], references.BOUNDS[1])
    flat = series.amplitude((F1_max, line.F[:, 1]), line.Omega)[1] / line.value
    good = rho[1] < 1
    inside = good & ~line.at_bound[:, 1]
    return {"line": line, "amp": amp, "rho": rho, "converged_from_hz": float(Om[good].min() / (2 * np.pi)) if good.any() else None,
            "F1_at_bound_where_converged": bool(np.all(line.at_bound[good, 0])),
            "F2_over_linear": (line.F[inside, 1] / _free_proximal_tension(line.Omega[inside])).tolist(),
            "F1_max_over_optimum": flat.tolist(), "good": good}


def _order21_shift(f_hz: np.ndarray, F: np.ndarray) -> list[float]:
    """``F_2*`` of the order-21 series' line of maxima over the order-7 one's, at the check frequencies."""
    line = line_of_maxima(lambda F1, F2, W: series.amplitude((F1, F2), W, 21)[1], 2 * np.pi * np.asarray(f_hz),
                          references.BOUNDS)
    return (line.F[:, 1] / np.asarray(F)[:, 1]).tolist()


def run_study(out_dir, *, quick: bool = False, executor=None) -> dict:
    """Run the chain study; write figures, ``chain.json`` and ``chain.md``.

    Parameters
    ----------
    out_dir : path
        Output folder (created).
    quick : bool
        Small grids (the tests); the checks use the same cached simulations.
    executor : as in :func:`volterra_sym.sweep`
        Where simulations run if the cache is stale (default: a local process pool).

    Returns
    -------
    dict
        The numbers of ``chain.json`` plus ``"markdown"`` (the report section), ``"figures"``
        (paths) and ``"elapsed_s"``.
    """
    start = time.perf_counter()
    cfg = SETTINGS[bool(quick)]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    maps = _maps(cfg["map"])
    ln = _line(cfg["line"])
    groups = {name: references.load(name, executor) for name in ("map", "equal", "line", "scaling", "inertia")}
    checks = exact_checks(groups)
    lc = line_checks(groups["line"])
    lc["F2_order21_over_series"] = _order21_shift(lc["f_hz"], lc["F"])
    sc = scaling_check(groups["scaling"])
    inertia = inertia_check(groups["inertia"], [groups["map"], groups["equal"]])
    F, f_hz = maps["F"], maps["f_hz"]
    gm, ge = groups["map"], groups["equal"]
    figs = {
        "fixed": FIG.fig_map(out / "chain_map_tensions.png", F, F, *maps["fixed"], xlabel="$F_2$ (N)",
                             ylabel="$F_1$ (N)", ylog=True, points=(gm.F[:, 1], gm.F[:, 0]),
                             suptitle=f"two-joint chain at {references.MAP_HZ:g} Hz"),
        "equal": FIG.fig_map(out / "chain_map_equal.png", F, f_hz, *maps["equal"], xlabel="$F_1 = F_2 = F$ (N)",
                             ylabel="$\\Omega/2\\pi$ (Hz)", ylog=False, points=(ge.F[:, 0], ge.Omega / (2 * np.pi)),
                             suptitle="two-joint chain, equal tensions"),
        "line": FIG.fig_line(out / "chain_line_of_maxima.png", ln["line"], ln["rho"], ln["amp"],
                             {"f_hz": lc["f_hz"], "F": lc["F"], "sim": lc["sim"]}),
        "scaling": FIG.fig_scaling(out / "chain_truncation.png", sc["Q0"], sc["errors"]),
    }
    numbers = {
        "map_hz": references.MAP_HZ, "bounds_N": references.BOUNDS, "grid": cfg,
        "fixed_map": _map_numbers(*maps["fixed"]), "equal_map": _map_numbers(*maps["equal"]),
        "line": {"f_hz": (ln["line"].Omega / (2 * np.pi)).tolist(), "F": ln["line"].F.tolist(),
                 "distal_amplitude": ln["line"].value.tolist(), "rho": ln["rho"].tolist(),
                 "at_bound": ln["line"].at_bound.tolist(), "converged_from_hz": ln["converged_from_hz"],
                 "F1_at_bound_where_converged": ln["F1_at_bound_where_converged"],
                 "F2_over_linear": ln["F2_over_linear"], "F1_max_over_optimum": ln["F1_max_over_optimum"]},
        "checks": checks, "line_checks": {k: v.tolist() if isinstance(v, np.ndarray) else v for k, v in lc.items()},
        "scaling": {"Q0": sc["Q0"].tolist(), "slopes": sc["slopes"], "errors": {str(N): e.tolist() for N, e in sc["errors"].items()}},
        "inertia": inertia, "cached": {name: g.cached for name, g in groups.items()},
    }
    numbers["elapsed_s"] = time.perf_counter() - start
    md = markdown(numbers, figs)
    (out / "chain.json").write_text(json.dumps(numbers, indent=1, default=float), encoding="utf-8")
    (out / "chain.md").write_text(md, encoding="utf-8")
    return {**numbers, "markdown": md, "figures": {k: str(v) for k, v in figs.items()}}


def _map_numbers(amp: np.ndarray, rho: np.ndarray) -> dict:
    return {"max_amplitude": [float(np.nanmax(np.where(r < 1, a, np.nan))) for a, r in zip(amp, rho)],
            "diverged_fraction": [float(np.mean(r >= 1)) for r in rho]}


def _fmt_F(F) -> str:
    return "(" + ", ".join(f"{f:.4g}" for f in F) + ") N"


def _check_rows(checks: dict) -> list[str]:
    lines = ["| group | tensions | Omega/2pi (Hz) | rho (distal) | exact amplitudes (rad) | order 7 rel. diff. | order 21 rel. diff. |",
             "|---|---|---|---|---|---|---|"]
    for name in CHECKED:
        c = checks[name]
        for F, f, rho, ex, r7, r21 in zip(c["F"], c["f_hz"], c["rho"], c["exact"], c["rel7"], c["rel21"]):
            cells = (name, _fmt_F(F), f"{f:.2f}", f"{rho[-1]:.2f}", ", ".join(f"{a:.4g}" for a in ex),
                     ", ".join(f"{r:.1e}" for r in r7), ", ".join(f"{r:.1e}" for r in r21))
            lines.append("| " + " | ".join(cells) + " |")
    return lines


def _line_text(numbers: dict) -> list[str]:
    ln, lc = numbers["line"], numbers["line_checks"]
    f0 = ln["converged_from_hz"]
    ratio = np.array(ln["F2_over_linear"])
    flat = np.array(ln["F1_max_over_optimum"])[np.array(ln["rho"])[1] < 1]
    out = [
        "**Line of maxima.** At each of "
        f"{len(ln['f_hz'])} frequencies in [{LINE_RANGE[0]}, {LINE_RANGE[1]}] Hz, the tensions "
        f"`(F_1, F_2)` in the box [{references.BOUNDS[0]}, {references.BOUNDS[1]}] N that maximise the distal "
        "joint's order-7 amplitude (zooming grid in `log F`, `paper/chain/maxima.py`). "
        + (f"The series converges at the maximiser (`rho < 1`) from {f0:.2f} Hz up; below, the maximum of the "
           "truncated series lies in its divergence region (hollow markers) and is no prediction of the chain. "
           if f0 is not None else "The series diverges at every maximiser. ")
        + ("Where it converges the best proximal tension is the lowest of the box, `F_1* = F_min`: the distal joint "
           "swings most on the softest possible proximal joint, and its own best tension follows the linear resonance "
           "of the chain with a free proximal joint, `Omega^2 = k_2 (M^-1)_22`, bent by the hardening "
           f"(`F_2* / F_2,lin` from {ratio.min():.3f} to {ratio.max():.3f} where `F_2*` is inside the box). The optimum "
           "is flat in `F_1` near `F_min` (see the neighbours below) but a stiff proximal joint costs: at "
           f"`F_1 = F_max` the distal amplitude is {flat.min():.0%} to {flat.max():.0%} of the maximum."
           if ln["F1_at_bound_where_converged"] and ratio.size else "The maximiser is interior in places; see chain.json."),
        "",
        "Checks of the maximum on the exact chain (converged simulations at the maximiser and at its neighbours "
        f"`F_j (1 +- {references.LINE_STEP:.0%})` inside the box):",
        "",
        "| Omega/2pi (Hz) | (F_1*, F_2*) | rho | exact distal amplitude (rad) | order-7 series | exact maximum? | neighbours (relative to the maximiser) | exact F_2 optimum / F_2* |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for f, F, rho, sim, ser, is_max, nb, r in zip(lc["f_hz"], lc["F"], lc["rho"], lc["sim"], lc["series"],
                                                   lc["exact_is_max"], lc["neighbour_rel"], lc["F2_exact_over_series"]):
        nbs = "; ".join(f"{k}: {v:+.1e}" for k, v in nb.items())
        out.append(f"| {f:.2f} | {_fmt_F(F)} | {rho:.2f} | {sim[1]:.5f} | {ser[1]:.5f} | {'yes' if is_max else 'no'} | "
                   f"{nbs} | {r:.3f} |")
    for f, rho, is_max, nb, r, r21 in zip(lc["f_hz"], lc["rho"], lc["exact_is_max"], lc["neighbour_rel"],
                                          lc["F2_exact_over_series"], lc["F2_order21_over_series"]):
        if rho < 1 and not is_max:
            spread = max(abs(v) for v in nb.values())
            out += ["", f"At {f:.2f} Hz (`rho = {rho:.2f}`) the exact chain's maximum is not at the series' maximiser: "
                    f"a parabola in `log F_2` through the three exact amplitudes puts it at {r:.3f} `F_2*`. The maximum "
                    f"is flat (the exact amplitude changes by at most {spread:.1e} over the neighbours), so the "
                    "order-7 truncation error, a few 1e-4 there (table below), is enough to move it: the order-21 "
                    f"series, converged there, puts its maximum at {r21:.3f} `F_2*`."]
    return out + [""]


def _model_text() -> str:
    """The paragraph stating the chain's model."""
    M = model.mass_matrix(2).tolist()
    return (
        "*Not in the paper.* Its conclusion names the next step, \"a chain of joints, as in the robotic fish\". "
        "Two of the paper's joints in series (`paper/chain/`, issue 12): link 1 hinged to a fixed base by joint 1, "
        "link 2 to link 1 by joint 2, each joint the paper's spring (same `r, d, K`) with its own tension `F_i`; "
        "the links are uniform rods with the paper's inertia `I` about their proximal joint; fluid damping "
        "`zeta I` on each link's absolute rotation; the forcing torque `I Q0 sin(Omega t)` (the Table's `Q0`) on "
        f"the distal link. Per unit inertia, in the joint angles: `M theta'' + zeta C theta' + tau(theta_i, F_i)/I = "
        f"(1, 1) Gamma` with `M = {M}` and `C = [[2, 1], [1, 1]]`. The inertia is the small-angle one: neglected "
        "are the `cos theta_2` variation of the coupling inertia and the centripetal/Coriolis torques "
        "`m l c sin(theta_2) (...)'^2`, cubic like the spring's nonlinearity. The Duffing-like model is the "
        "library's Taylor expansion of the exact torque to degree 3 (`PolynomialSystem(..., taylor=3)`): "
        "`tau/I -> k(F_i) theta_i + a(F_i) theta_i^3`, the paper's coefficients per joint; its Volterra series is "
        "the library's system recursion (`L(j m Omega)^-1` by adjugate and determinant)."
    )


def _checks_text(numbers: dict, figs: dict) -> list[str]:
    """The paragraphs of the checks against the exact chain: agreement, truncation scaling, inertia."""
    s, sc, inertia = numbers["checks"]["summary"], numbers["scaling"], numbers["inertia"]
    slopes = "; ".join(f"N = {N}: {min(min(r[:2]) for r in sl):.2f} to {max(max(r[:2]) for r in sl):.2f} "
                       f"(expected {int(N) + 2})" for N, sl in sc["slopes"].items())
    cache = "all simulations read from `paper/data/chain_reference.npz`" if all(numbers["cached"].values()) else (
        "STALE CACHE: groups " + ", ".join(k for k, v in numbers["cached"].items() if not v)
        + " were simulated now; rebuild it with `python -m paper.chain.references`")
    return [
        f"**Against the exact-torque chain** ({cache}; converged steady states, DOP853 at `rtol = 1e-10`). "
        f"Claim: the order-7 amplitudes agree with the exact chain within {AGREE_TOL:.0%} wherever `rho < {AGREE_RHO}`: "
        f"{'holds' if s['agrees'] else 'FAILS'} -- largest relative difference {s['max_rel7_trusted']:.1e} over "
        f"{s['n_trusted']} joint amplitudes (order 21: {s['max_rel21_trusted']:.1e}, the cubic torque's own error). "
        + ("Where `rho >= 1` the series is no description: relative errors "
           + ", ".join(f"{e:.2g} (rho {r:.2f})" for r, e in s["diverged"]) + "." if s["diverged"] else ""),
        "",
        *_check_rows(numbers["checks"]),
        "",
        "**Truncation error.** The degree-`N` Taylor chain (`taylor=N`) has the exact chain's kernels up to order "
        "`N`, so its series truncated at `N` must differ from the exact chain by `O(Q0^(N+2))`. At "
        f"`F = {references.SCALING_POINT[0]}` N, {references.SCALING_POINT[1] / (2 * np.pi):g} Hz and `Q0` = "
        + ", ".join(f"{q:.3g}" for q in sc["Q0"]) + " rad/s^2 (simulations at `rtol = 1e-12`), the local slopes of "
        f"`log error` vs `log Q0` at the two smallest steps, both joints: {slopes}.",
        "",
        f"![truncation error]({Path(figs['scaling']).name})",
        "",
        "**The small-angle inertia.** The same exact-torque chain with the rods' whole kinetic energy "
        "(`M_ik = A_ik cos(phi_i - phi_k)` and the centripetal torques, `paper/chain/exact.py`, `inertia=\"full\"`) "
        f"at the {len(inertia['rel'])} map points: the amplitudes change by at most {inertia['max']:.1e} "
        f"(median {inertia['median']:.1e}; amplitudes up to {inertia['max_amplitude']:.3f} rad), "
        f"{'below' if inertia['max'] < s['max_rel21_trusted'] else 'of the order of'} the cubic torque's own error "
        f"({s['max_rel21_trusted']:.1e}, above): at the Table's forcing the small-angle chain is as good a model as "
        "its Taylor expansion.",
        "",
    ]


def markdown(numbers: dict, figs: dict) -> str:
    """The section, with the figures linked by file name (they sit next to ``chain.md``)."""
    fm, em = numbers["fixed_map"], numbers["equal_map"]
    md = [
        "## Beyond the paper: a chain of compliant joints",
        "",
        _model_text(),
        "",
        f"**Maps.** Order-7 amplitudes of both joints (log colours; red: `rho = 1`, hatched: the series diverges). "
        f"At {numbers['map_hz']:g} Hz over `(F_1, F_2)` the series diverges on "
        f"{fm['diverged_fraction'][1]:.0%} of the box (low tensions); where it converges the largest amplitudes are "
        f"{fm['max_amplitude'][0]:.3f} rad (proximal) and {fm['max_amplitude'][1]:.3f} rad (distal). Two ridges: the "
        "chain's low mode (both joints swing together, high `F_1`) and its high mode (the distal joint against the "
        "heavy proximal link, low `F_2`).",
        "",
        f"![map over tensions]({Path(figs['fixed']).name})",
        "",
        f"With equal tensions over `(F, Omega)` the series diverges on {em['diverged_fraction'][1]:.0%} of the map, "
        "the low-frequency, low-tension corner as for one joint in the paper's Fig. ORF but larger: the "
        "proximal link carries the distal one, so its joint is forced harder.",
        "",
        f"![map over tension and frequency]({Path(figs['equal']).name})",
        "",
        *_line_text(numbers),
        f"![line of maxima]({Path(figs['line']).name})",
        "",
        *_checks_text(numbers, figs),
        f"Study run time: {numbers['elapsed_s']:.1f} s.",
        "",
    ]
    return "\n".join(md)


def main(argv=None) -> int:
    """Command line: ``--out DIR [--quick] [--serial]``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="build/paper/chain")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--serial", action="store_true")
    args = ap.parse_args(argv)
    res = run_study(args.out, quick=args.quick, executor="serial" if args.serial else None)
    print(f"chain study: {res['elapsed_s']:.1f} s -> {args.out}/chain.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
