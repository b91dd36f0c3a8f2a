"""The controller study: ``run_study(out_dir)`` writes its figures, numbers and report section.

    PYTHONPATH=src:. python -m paper.controller.study --out build/paper/controller [--quick] [--serial]

Steps (every number reported is recomputed here):

1. the schedule over the paper's range ``Omega/2pi in [0.05, 3] Hz`` (:mod:`.schedule`);
2. the exact-torque quasi-static optimum on the study band and the check of the schedule
   against it, ``F_sched (1 +- delta)`` included (:mod:`.optimum`);
3. the AFO and zero-crossing estimators' settling at constant frequencies (:mod:`.estimators`);
4. closed-loop runs, chirp and random walk at several sweep rates, all controllers in each
   (:mod:`.closed_loop`), in parallel through ``volterra_sym._sweep.sweep``, scored
   against the quasi-static optimum (:func:`.optimum.score`);
5. figures (:mod:`.figures`), ``controller.json`` and ``controller.md`` (:func:`markdown`: the
   section "Beyond the paper: a tension controller" of the paper report).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from functools import partial
from pathlib import Path

import numpy as np

from volterra_sym import sweep
from volterra_sym.errors import SimulationError

from . import figures as FIG
from .closed_loop import CONTROLLERS, ESC_GAINS, Scenario, run_scenario
from .estimators import AFO_GAINS, AdaptiveFrequencyOscillator, ZeroCrossing, settling
from .figures import LABELS
from .optimum import ExactOptimum, amplitude_history, exact_optimum, power_bound, score
from .plant import Actuator
from .schedule import RHO_TRUST, build_schedule

__all__ = ["SETTINGS", "run_study", "markdown", "slow_limit", "main"]

#: Sizes of the full study and of ``quick=True``.
SETTINGS = {
    False: {"schedule_n": 60, "optimum_n": 9, "samples": 256, "rates": (0.01, 0.03, 0.1, 0.3), "warmup": 30.0,
            "fixed_n": 8, "afo_f": (1.2, 1.6, 2.0, 2.4, 2.8), "featured": ("chirp", 0.1)},
    True: {"schedule_n": 16, "optimum_n": 3, "samples": 128, "rates": (0.3,), "warmup": 20.0,
           "fixed_n": 3, "afo_f": (1.2, 2.8), "featured": ("chirp", 0.3)},
}
BAND = (1.2, 2.8)  #: the closed-loop band (Hz): interior maxima (below ~1 Hz the optimum is F -> 0)
PAPER_RANGE = (0.05, 3.0)  #: the schedule's range (Hz); the Table's is (0, 3]
_NAMES = CONTROLLERS + ("best fixed",)


def _job(point: tuple[Scenario, bool], schedule_f, schedule_F, fixed_F, optimum: ExactOptimum):
    """One scenario: run every controller, score it; keep the histories if asked."""
    scn, keep = point
    run = run_scenario(scn, schedule_f, schedule_F, fixed_F)
    return score(run, optimum), (run if keep else None)


def _estimator_settling(fs, dt: float) -> list[dict]:
    rows = []
    for f in fs:
        for label, w0 in (("band centre", math.pi * sum(BAND)), ("+10 %", 2 * math.pi * f * 1.1)):
            ta, ea = settling(AdaptiveFrequencyOscillator(w0, dt), f, 60.0)
            tz, ez = settling(ZeroCrossing(w0, dt), f, 60.0)
            rows.append({"f_hz": f, "start": label, "afo_settle_s": ta, "afo_error": ea, "zc_settle_s": tz,
                         "zc_error": ez})
    return rows


def _schedule_summary(sch, opt: ExactOptimum) -> dict:
    trust = {v: [float(sch.f_hz[sch.validity == v].min()), float(sch.f_hz[sch.validity == v].max())]
             for v in ("volterra", "hb", "neither") if np.any(sch.validity == v)}
    out = {"trusted_ranges_hz": trust, "interior_from_hz": float(sch.f_hz[~sch.at_bound].min()),
           "max_stable_roots": int(sch.n_stable.max()),
           "power_vs_amplitude_F_max_rel": float(np.nanmax(np.abs(sch.F_power / sch.F_amplitude - 1)[~sch.at_bound]))}
    for o in ("power", "amplitude"):
        out[o] = {"F_rel_error_max": float(np.max(np.abs(opt.F_exact[o] / opt.F_sched[o] - 1))),
                  "loss_at_schedule_max": float(np.max(1 - opt.at_sched[o] / opt.value[o])),
                  "minus_delta_less": bool(np.all(opt.at_minus[o] < opt.at_sched[o])),
                  "plus_delta_less": bool(np.all(opt.at_plus[o] < opt.at_sched[o]))}
    return out


def _best_fixed(sc: dict) -> str:
    fixed = [k for k in sc if k.startswith("fixed")]
    return max(fixed, key=lambda k: sc[k]["power_ratio"])


def _table_rows(scenarios, scores) -> list[dict]:
    rows = []
    for scn, sc in zip(scenarios, scores):
        best = _best_fixed(sc)
        row = {"kind": scn.kind, "rate": scn.rate, "duration_s": scn.duration, "best_fixed": best}
        for name in CONTROLLERS + ("best fixed",):
            s = sc[best if name == "best fixed" else name]
            row[name] = {"power_ratio": s["power_ratio"], "amplitude_ratio": s["amplitude_ratio"]}
        rows.append(row)
    return rows



def slow_limit(rows: list[dict], name: str, threshold: float = 0.95) -> dict[str, float | None]:
    """Per scenario kind, the slowest sweep rate (Hz/s) at which ``name``'s power ratio falls below ``threshold``."""
    out = {}
    for kind in sorted({r["kind"] for r in rows}):
        bad = [r["rate"] for r in rows if r["kind"] == kind and r[name]["power_ratio"] < threshold]
        out[kind] = min(bad) if bad else None
    return out


def _table(rows: list[dict]) -> list[str]:
    head = "| scenario | " + " | ".join(LABELS[n].replace("$", "") for n in _NAMES) + " |"
    lines = [head, "|" + "---|" * (len(_NAMES) + 1)]
    for r in rows:
        cells = [f"{r[n]['power_ratio']:.3f} / {r[n]['amplitude_ratio']:.3f}" for n in _NAMES]
        lines.append(f"| {r['kind']} {r['rate']:g} Hz/s ({r['duration_s']:.0f} s) | " + " | ".join(cells) + " |")
    return lines


def _estimators(rows: list[dict]) -> list[str]:
    lines = ["| f (Hz) | start | AFO settles (s) | AFO final error | zero-crossing settles (s) | zero-crossing error |",
             "|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['f_hz']:g} | {r['start']} | {r['afo_settle_s']:.2f} | {r['afo_error']:.1e} | "
                     f"{r['zc_settle_s']:.2f} | {r['zc_error']:.1e} |")
    return lines


def _fmt_limit(lim: dict) -> str:
    return ", ".join(f"{k}: {'none up to the fastest rate' if v is None else f'{v:g} Hz/s'}" for k, v in lim.items())


def _schedule_text(numbers: dict) -> list[str]:
    """The paragraphs on the schedule and its check against the exact torque."""
    s = numbers["schedule"]
    trust = "; ".join(f"{k}: {lo:.2f}-{hi:.2f} Hz" for k, (lo, hi) in s["trusted_ranges_hz"].items())
    lo, hi = numbers["band_hz"]
    return [
        "**Schedule.** For each `Omega` the tension maximising the mean transferred power "
        "`P = -I Q0 Omega Re c(1)` (and, separately, the amplitude `2|c(1)|`) from the generated evaluators: "
        f"the Volterra series (order 21) where `rho < {numbers['rho_trust']:g}`, else harmonic balance where the "
        f"cubic torque is within `r Delta F` of the exact one at that amplitude. Validity by frequency: {trust}. "
        f"Below {s['interior_from_hz']:.2f} Hz the optimum is at the lowest tension (no interior maximum: "
        "the heavily damped joint's amplitude grows as `F -> 0`), so the closed loop uses "
        f"{lo:g}-{hi:g} Hz. Largest number of stable harmonic-balance amplitudes on the tension grid: "
        f"{s['max_stable_roots']} ("
        + ("no bistable point; the schedule targets the `max-stable` branch, here the unique one"
           if s["max_stable_roots"] <= 1 else "bistable somewhere: the schedule targets the `max-stable` (resonant) branch")
        + "). The power and amplitude schedules differ by at most "
        f"{s['power_vs_amplitude_F_max_rel']:.1e} (relative) in `F`, and on the line the power equals the bound "
        f"`(I Q0)^2/(2 zeta I)` = {numbers['power_bound_W']:.4e} W (resonance: velocity in phase with the forcing).",
        "",
        "**Check against the exact torque** (steady RK4 simulations of Eq. Torque, scan of `F_sched (1 +- 30 %)`): "
        f"exact maximiser within {s['power']['F_rel_error_max']:.2%} of the scheduled tension (power) and "
        f"{s['amplitude']['F_rel_error_max']:.2%} (amplitude); loss at the scheduled tension at most "
        f"{s['power']['loss_at_schedule_max']:.1e} (power), {s['amplitude']['loss_at_schedule_max']:.1e} (amplitude); "
        f"`F_sched (1 - 5 %)` gives less: {s['power']['minus_delta_less'] and s['amplitude']['minus_delta_less']}, "
        f"`F_sched (1 + 5 %)` gives less: {s['power']['plus_delta_less'] and s['amplitude']['plus_delta_less']}.",
        "",
    ]


def markdown(numbers: dict, figs: dict, featured: Scenario) -> str:
    """The section, with the figures linked by file name (they sit next to ``controller.md``)."""
    act, afo, esc = numbers["actuator"], numbers["afo_gains"], numbers["esc_gains"]
    rows = numbers["table"]
    settle_max = max(r["afo_settle_s"] for r in numbers["estimators"])
    err_max = max(r["afo_error"] for r in numbers["estimators"])
    md = [
        "## Beyond the paper: a tension controller",
        "",
        "*Not in the paper.* Its conclusion proposes a controller that keeps the joint on the line of maxima "
        "for a slowly varying forcing frequency, by direct calculation or with adaptive frequency oscillators "
        "(AFO). This section builds and tests one (`paper/controller/`, issue 15).",
        "",
        *_schedule_text(numbers),
        f"![schedule]({Path(figs['schedule']).name})",
        "",
        f"**Estimators** (driven by the measured forcing). AFO (Righetti, Buchli & Ijspeert 2006): `K = {afo['K']:g} /s`, "
        f"`eta = {afo['eta']:g} /s^2` (critically damped averaged loop, time constant `4/K = {4 / afo['K']:g} s`; "
        f"locking range `K/2 = {afo['K'] / 2:g} rad/s`; ramp lag `(K/eta + tau_out) rate`; lock lost above "
        f"`eta/2 = {afo['eta'] / 2:g} rad/s^2 = {afo['eta'] / 2 / 6.283185307179586:.2f} Hz/s`), output low-pass "
        f"{afo['tau_out']:g} s. At constant frequency it settles to 1 % within {settle_max:.1f} s, final error "
        f"<= {err_max:.1e}:",
        "",
        *_estimators(numbers["estimators"]),
        "",
        f"**Closed loop.** Exact-torque joint, RK4 at {featured.dt * 1e3:g} ms, tension actuator first order with "
        f"bandwidth {act['bandwidth_hz']:.1f} Hz, saturated to `0 <= F <= {act['F_max_N']:g} N`; every run starts at rest "
        f"with `F = 0.05 N` and is scored after a {featured.warmup:g} s warm-up at the initial frequency. Extremum "
        f"seeking: dither `a = {esc['a']:g}` in `ln F` at {esc['f_dither']:g} Hz, gain {esc['k']:g} /s (tuned on these "
        "scenarios, half the gain at which it goes unstable), on the measured power only. Fixed tensions: "
        + ", ".join(f"{F:.3g}" for F in numbers["fixed_F_N"]) + " N (best in hindsight per scenario). "
        "Cells: mean power / mean amplitude, relative to the exact quasi-static optimum at the instantaneous "
        "frequency. Ratios can exceed 1 under fast sweeps: the quasi-static optimum bounds steady states only "
        "(the actuator can do work on the joint, and the response lags the falling optimal amplitude).",
        "",
        *_table(rows),
        "",
        "Where \"slowly varying\" ends (power ratio below 0.95): "
        + "; ".join(f"{LABELS[n].replace('$', '')}: {_fmt_limit(slow_limit(rows, n))}" for n in CONTROLLERS) + ".",
        "",
        f"![time histories]({Path(figs['histories']).name})",
        "",
        f"![performance vs sweep rate]({Path(figs['performance']).name})",
        "",
        f"Study run time: {numbers['elapsed_s']:.1f} s (closed-loop sweep {numbers['closed_loop_elapsed_s']:.1f} s).",
        "",
    ]
    return "\n".join(md)


def run_study(out_dir, *, quick: bool = False, executor=None) -> dict:
    """Run the whole controller study; write figures, ``controller.json`` and ``controller.md``.

    Parameters
    ----------
    out_dir : path
        Output folder (created).
    quick : bool
        Small grids and one sweep rate (the tests).
    executor : as in :func:`volterra_sym._sweep.sweep`
        Where the closed-loop scenarios run (default: a local process pool).

    Returns
    -------
    dict
        The numbers of ``controller.json`` plus ``"markdown"`` (the report section),
        ``"figures"`` (paths) and ``"elapsed_s"``.
    """
    start = time.perf_counter()
    cfg = SETTINGS[bool(quick)]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    sch = build_schedule(PAPER_RANGE, cfg["schedule_n"])
    opt = exact_optimum(np.linspace(*BAND, cfg["optimum_n"]), sch, samples=cfg["samples"])
    fixed_F = tuple(np.geomspace(*sch.tension(np.array(BAND)), cfg["fixed_n"]))
    scenarios = [Scenario(kind, rate, BAND, cfg["warmup"]) for kind in ("chirp", "walk") for rate in cfg["rates"]]
    featured = [(s.kind, s.rate) == cfg["featured"] for s in scenarios]
    job = partial(_job, schedule_f=sch.f_hz, schedule_F=sch.F_power, fixed_F=fixed_F, optimum=opt)
    res = sweep(job, list(zip(scenarios, featured)), executor=executor, progress=False, chunksize=1,
                desc="controller")
    failed = [str(e) for e in res.errors if e is not None]
    if failed:
        raise SimulationError(f"closed-loop runs failed: {failed}")
    scores = [r[0] for r in res.results]
    run = next(r[1] for r in res.results if r[1] is not None)
    rows = _table_rows(scenarios, scores)
    figs = {
        "schedule": FIG.fig_schedule(out / "controller_schedule.png", sch, opt),
        "histories": FIG.fig_histories(out / "controller_histories.png", run, amplitude_history(run), opt),
        "performance": FIG.fig_performance(out / "controller_performance.png", rows),
    }
    numbers = {
        "band_hz": BAND, "power_bound_W": power_bound(), "rho_trust": RHO_TRUST,
        "actuator": {"time_constant_s": Actuator().time_constant, "bandwidth_hz": Actuator().bandwidth_hz,
                     "F_max_N": Actuator().F_max},
        "afo_gains": AFO_GAINS, "esc_gains": ESC_GAINS, "fixed_F_N": list(fixed_F),
        "schedule": _schedule_summary(sch, opt), "estimators": _estimator_settling(cfg["afo_f"], scenarios[0].dt),
        "table": rows, "closed_loop_elapsed_s": res.elapsed,
    }
    numbers["elapsed_s"] = time.perf_counter() - start
    md = markdown(numbers, figs, run.scenario)
    (out / "controller.json").write_text(json.dumps(numbers, indent=1, default=float), encoding="utf-8")
    (out / "controller.md").write_text(md, encoding="utf-8")
    return {**numbers, "markdown": md, "figures": {k: str(v) for k, v in figs.items()}}


def main(argv=None) -> int:
    """Command line: ``--out DIR [--quick] [--serial]``."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default="build/paper/controller")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--serial", action="store_true")
    args = ap.parse_args(argv)
    res = run_study(args.out, quick=args.quick, executor="serial" if args.serial else None)
    print(f"controller study: {res['elapsed_s']:.1f} s -> {args.out}/controller.md")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
