"""The markdown of the balance-map section: every number computed by :mod:`.study` at run time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paper import joint

from .curves import H_MAP, MAP_STEP
from .simulations import FORCINGS, SWEEP

__all__ = ["markdown"]


def _rel(a: float, b: float) -> float:
    return abs(a / b - 1)


def _zone(mp: dict) -> str:
    """Where the balance is bistable on the map, with the folds."""
    bi = mp["n_stable"] >= 2
    if not bi.any():
        return (f"no curve has a fold ({len(mp['curves'])} tensions): the response is unique everywhere on the "
                f"map ({int(mp['shb_bistable'].sum())} bistable points by Eq. Amplitude as well)")
    fF, ff = mp["F"][bi.any(0)], mp["f_hz"][bi.any(1)]
    jump = np.nanmax(np.where(bi, mp["max_stable"] - mp["min_stable"], np.nan))
    shb = mp["shb_bistable"]
    both = int((bi & shb).sum())
    return (f"two stable solutions coexist for F up to {fF.max():.3f} N and Omega/2pi from "
            f"{ff.min():.2f} to {ff.max():.2f} Hz ({int(bi.sum())} of {bi.size} map points; "
            f"{len(mp['folds'])} folds on {len({f[0] for f in mp['folds']})} curves); the largest gap between "
            f"the two stable amplitudes is {jump:.3f} rad. Eq. Amplitude finds {int(shb.sum())} bistable points, "
            f"{both} of them where the balance does")


def _check_rows(rows: list[dict]) -> list[str]:
    lines = ["| forcing | F (N) | Omega/2pi (Hz) | rho | max dH | start (balance amplitude) | Duffing simulation | "
             "exact-torque simulation |", "|---|---|---|---|---|---|---|---|"]
    keyed: dict[tuple, dict] = {}
    for r in rows:
        k = (r["forcing"], r["F"], r["f_hz"], r["label"])
        keyed.setdefault(k, {})[r["model"]] = r
    for (forcing, F, fz, _), by in keyed.items():
        d, e = by["duffing"], by["exact"]
        what = "rest" if d["start"] == "rest" else f"{d['start']} {d['mhb_start']:.6f}"
        lines.append(f"| {forcing} | {F:g} | {fz:g} | {d['rho']:.2f} | {d['dH']:.0e} | {what} | "
                     f"{d['sim']:.6f} ({d['to_nearest_stable']:.0e}) | {e['sim']:.6f} ({e['to_nearest_stable']:.0e}) |")
    return lines


def _check_summary(rows: list[dict], tol: float) -> dict:
    """Largest distances of the Duffing simulations started on stable solutions; unstable ones left."""
    duff = [r for r in rows if r["model"] == "duffing"]
    on_stable = [_rel(r["sim"], r["mhb_start"]) for r in duff if r["start"] == "stable" and r["dH"] < 1e-10]
    unstable = [r for r in duff if r["start"] == "unstable"]
    left = all(_rel(r["sim"], r["mhb_start"]) > 1e-3 and r["to_nearest_stable"] < tol for r in unstable)
    conv = [r for r in duff if r["start"] == "rest" and r["rho"] < 0.5]
    exact_bi: dict[tuple, list[float]] = {}
    for r in rows:
        if r["model"] == "exact" and r["n_stable"] >= 2 and r["start"] != "unstable":
            exact_bi.setdefault((r["F"], r["f_hz"]), []).append(r["sim"])
    upper = [r["mhb_start"] for r in duff if r["n_stable"] >= 2 and r["start"] == "stable"]
    lower = [(r["rho"], _rel(r["v21"], r["mhb_start"])) for r in duff
             if r["n_stable"] >= 2 and r["label"] == "stable 0" and r["rho"] < 1]
    return {"series_lower": lower, "exact_bi": {k: (min(v), max(v)) for k, v in exact_bi.items()}, "upper": max(upper, default=float("nan")),
            "stable_max": max(on_stable) if on_stable else float("nan"), "n_stable": len(on_stable),
            "unstable_left": left, "n_unstable": len(unstable),
            "v21_max": max((_rel(r["v21"], r["sim"]) for r in conv), default=float("nan"))}


def _exact_text(s: dict) -> str:
    """What the exact torque does at the Duffing model's bistable check points."""
    parts = [f"{F:g} N, {fz:g} Hz: {lo:.6f}-{hi:.6f} rad" for (F, fz), (lo, hi) in s["exact_bi"].items()]
    one = all(hi - lo < 1e-6 * hi for lo, hi in s["exact_bi"].values())
    F0 = min(F for F, _ in s["exact_bi"])
    A = s["upper"]
    soft = 1 - float(joint.torque(A, F0) / joint.taylor_torque(A, F0, 3))
    verdict = ("ends at one amplitude: the joint is not bistable there" if one else
               "does not end at one amplitude: the joint is bistable there too")
    return (f"At the Duffing model's bistable check points every exact-torque simulation, from rest or from "
            f"either stable balance solution, {verdict} ({'; '.join(parts)}). At the resonant branch's "
            f"{A:.3f} rad (Taylor radius {joint.taylor_radius():.3f} rad) the exact torque is {soft:.1%} below "
            f"its cubic truncation at F = {F0:g} N: the exact joint is softer than the Duffing model there.")


def _hysteresis(f: np.ndarray, up: np.ndarray, down: np.ndarray) -> str:
    """Where the sweeps up and down differ (bistable), or that they never do."""
    h = f[np.abs(up - down) > 1e-3]
    return f"{h.min():.2f}-{h.max():.2f} Hz" if h.size else "nowhere"


def _sweep_text(sweeps: dict, curve) -> str:
    f = np.array(SWEEP["f_hz"])
    step = float(np.min(np.diff(f)))
    folds = sorted(w / (2 * np.pi) for w, _ in curve.folds)
    eu = sweeps["exact|up"]
    p = FORCINGS[SWEEP["forcing"]]
    return (f"the Duffing model's sweeps differ (bistable) at {_hysteresis(f, sweeps['duffing|up'], sweeps['duffing|down'])}"
            f", its balance folds are at {', '.join(f'{x:.3f}' for x in folds)} Hz (agreement within the "
            f"{step:g} Hz step), and its largest amplitude is {np.nanmax(curve.amplitude):.4f} rad. The exact torque's "
            f"sweeps differ at {_hysteresis(f, eu, sweeps['exact|down'])}: the joint is bistable too, but in a narrower "
            f"zone at lower frequency, with a larger resonant amplitude ({eu.max():.4f} rad at {f[np.argmax(eu)]:.2f} Hz): "
            "beyond the cubic term the torque softens, so the backbone bends less and the peak, limited by the damping "
            f"to about Q0/(zeta Omega) = {p.Q0 / (p.zeta * 2 * np.pi * f[np.argmax(eu)]):.4f} rad there, is reached "
            "at a lower Omega.")


def _exact_fit_text(exact, sweeps: dict) -> str:
    """The fitted exact torque's balance curve against the exact-torque sweeps."""
    curve, fit, peak = exact
    f = np.array(SWEEP["f_hz"])
    eu, ed = sweeps["exact|up"], sweeps["exact|down"]
    h = f[np.abs(eu - ed) > 1e-3]
    folds = sorted(b.value / (2 * np.pi) for b in curve.folds)
    fold_txt = ", ".join(f"{x:.4f}" for x in folds) if folds else "none"
    inside = (curve.values >= 2 * np.pi * f.min()) & (curve.values <= 2 * np.pi * f.max())
    return (f"**The exact torque by balance.** Eq. Torque fitted by an odd polynomial of degree {len(fit.coefficients) * 2 - 1} "
            f"(least squares on Chebyshev nodes of |theta| <= {fit.theta_max:g} rad: largest error {fit.max_rel_error:.1e} "
            f"of the torque's range; `paper.balance_map.exact_fit`) and solved by the balance with H = {curve.H}: folds at "
            f"{fold_txt} Hz, where the exact-torque sweeps are bistable at "
            f"{f'{h.min():.2f}-{h.max():.2f} Hz' if h.size else 'no frequency'} (0.01 Hz steps); largest amplitude "
            f"{np.max(curve.amplitude[inside]):.5f} rad (sweeps: {max(eu.max(), ed.max()):.5f} rad); the response stays "
            f"within |theta(t)| <= {peak:.3f} rad, inside the fitted range. So the joint itself is bistable, at this "
            "tension, only in this narrow band; the Duffing model's zone is an artefact of its cubic truncation.")


def _validity_lines(maps: dict, tol: dict) -> list[str]:
    lines = ["| forcing | Volterra (rho < 1) | Eq. Amplitude | balance H = 21 converged | exact torque agrees |",
             "|---|---|---|---|---|"]
    for name, mp in maps.items():
        v = mp["validity"]
        n = v["rho"].size
        cells = [int((v["rho"] < 1).sum()), int((v["shb_err"] < tol["shb"]).sum()), int((v["dH"] < tol["dH"]).sum()),
                 int((v["sim_exact_err"] < tol["sim"]).sum())]
        lines.append(f"| {name} | " + " | ".join(f"{c}/{n}" for c in cells) + " |")
    return lines


def markdown(maps: dict, rows: list[dict], sweeps: dict, sweep_curve, exact, figs: dict, elapsed: float,
             sim_elapsed: float, tol: dict) -> str:
    """The section, with the figures linked by file name (they sit next to the report)."""
    s = _check_summary(rows, tol["sim"])
    tb, st = maps["table"], maps["strong"]
    vt, vs = tb["validity"], st["validity"]
    worst = np.unravel_index(np.argmax(vt["dH"]), vt["dH"].shape)
    div = tb["rho"] >= 1
    with np.errstate(invalid="ignore"):
        shb_div = np.nanmax(np.abs(tb["shb_max"] / tb["max_stable"] - 1)[div]) if div.any() else float("nan")
    md = [
        "## Beyond the paper: the amplitude map by multi-harmonic balance",
        "",
        "*Not in the paper* (issue 14). The paper's map (Fig. ORF a) is the single-harmonic balance of Eq. "
        "Amplitude, and its Volterra series (Eq. OutputFT) diverges at low frequency and low tension. Here the "
        "Duffing model `theta'' + zeta theta' + k(F) theta + a(F) theta^3 = Q0 sin(Omega t)` (`paper.duffing_model`) "
        f"is solved by multi-harmonic balance with harmonics up to H = {H_MAP} (odd ones: the model is odd), one "
        "pseudo-arclength continuation in Omega per tension through every fold, every point classified by Hill's "
        "method (`volterra_sym.frequency_response`), for the Table's forcing and for ten times it "
        f"(`Q0 I` = {FORCINGS['strong'].Q0_I:g} N m), where a bistable zone appears. The simulations are cached in "
        f"`paper/data/balance_map_sims.npz` (`python -m paper.balance_map.simulations`, {sim_elapsed:.0f} s of "
        "simulation; converged method: DOP853 at rtol 1e-10 until the residual transient is below 1e-10).",
        "",
        f"**The Table's forcing.** {_zone(tb)[0].upper() + _zone(tb)[1:]}. Where the series diverges "
        f"(rho >= 1, {div.mean():.0%} of the map) the balance gives the response; Eq. Amplitude is off there by up "
        f"to {shb_div:.1%}. The balance itself converges slowly in H at low frequency and low tension: the change "
        f"from H = 21 to 23 reaches {vt['dH'][worst]:.1e} at F = {vt['F'][worst[0]]:.3f} N, "
        f"{vt['f_hz'][worst[1]]:.2f} Hz, in the corner where the series diverges.",
        "",
        f"**Ten times the forcing.** {_zone(st)[0].upper() + _zone(st)[1:]}.",
        "",
        f"![balance maps]({Path(figs['maps']).name})",
        "",
        "**Check points** (balance solutions at the point, each simulation started on one of them, i.e. at its "
        "state `y(0) = sum_m c(m)`, `y'(0) = sum_m j m Omega c(m)`; in brackets the relative distance to the "
        "nearest stable balance amplitude; max dH: the change from H = 21 to 23):",
        "",
        *_check_rows(rows),
        "",
        f"Duffing simulations started on the {s['n_stable']} stable solutions with converged coefficients stay on "
        f"them to {s['stable_max']:.1e} (tolerance {tol['branch']:.0e}); the {s['n_unstable']} started on unstable "
        f"ones {'leave them for a stable one' if s['unstable_left'] else 'do NOT all leave them'}. Where the series "
        f"converges well (rho < 0.5) its order-21 amplitude equals the Duffing simulation to {s['v21_max']:.1e}. "
        + "".join(f"At a bistable check point with rho = {rho:.2f} < 1 the series tends to the small-amplitude "
                  f"solution only (order 21 within {d:.1e} of it; truncation about rho^22 = {rho**22:.0e}): rho < 1 "
                  "does not mean the solution is unique. " for rho, d in s["series_lower"])
        + _exact_text(s),
        "",
        f"**Sweeps** at F = {SWEEP['F']} N, ten times the forcing, each simulation started from the last state "
        "(up from rest at the lowest frequency, down from rest at the highest): " + _sweep_text(sweeps, sweep_curve),
        "",
        _exact_fit_text(exact, sweeps),
        "",
        f"![sweeps]({Path(figs['sweep']).name})",
        "",
        "**Validity of each method side by side** on an 8 x 8 grid per forcing (points valid / points): Volterra "
        f"where rho < 1; Eq. Amplitude where it has the balance's number of stable solutions and their amplitudes "
        f"within {tol['shb']:.0%}; the balance where the coefficients change by less than {tol['dH']:.0e} from H = 21 "
        f"to 23; the exact-torque simulation from rest where it is within {tol['sim']:.0%} of a stable balance "
        "amplitude (orange circles: bistable points).",
        "",
        *_validity_lines(maps, tol),
        "",
        f"![validity]({Path(figs['validity']).name})",
        "",
        f"The maps interpolate between continuation points (cubic splines in chord length; largest step {MAP_STEP} "
        "in `(c, Omega)`): at the "
        f"probes they are within {max(vt['interp_err'], vs['interp_err']):.1e} (relative) of the Newton-polished "
        "solutions.",
        "",
        f"Section run time: {elapsed:.1f} s (balance curves: {tb['elapsed'] + st['elapsed']:.1f} s for "
        f"{len(tb['curves']) + len(st['curves'])} curves).",
        "",
    ]
    return "\n".join(md)
