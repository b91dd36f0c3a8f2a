"""The controller study: ``run_study(out_dir)`` writes its figures, numbers and report section.

    PYTHONPATH=src:. python -m paper.controller.study --out build/paper/controller [--quick] [--serial]

Steps (every number reported is recomputed here):

1. the schedule over the paper's range ``Omega/2pi in [0.05, 3] Hz`` (:mod:`.schedule`);
2. the exact-torque quasi-static optimum on the study band and the check of the schedule
   against it, ``F_sched (1 +- delta)`` included (:mod:`.optimum`);
3. the AFO and zero-crossing estimators' settling at constant frequencies (:mod:`.estimators`);
4. closed-loop runs, chirp and random walk at several sweep rates, all controllers in each
   (:mod:`.closed_loop`), in parallel through ``volterra_sym._sweep.sweep``, scored
   against the quasi-static optimum (:mod:`.metrics`);
5. figures (:mod:`.figures`), ``controller.json`` and ``controller.md``.
"""

from __future__ import annotations

import argparse
import json
import math
import time
from functools import partial
from pathlib import Path

import numpy as np

from volterra_sym._sweep import sweep
from volterra_sym.errors import SimulationError

from . import figures as FIG
from .report import markdown
from .closed_loop import CONTROLLERS, ESC_GAINS, Scenario, run_scenario
from .estimators import AFO_GAINS, AdaptiveFrequencyOscillator, ZeroCrossing, settling
from .metrics import amplitude_history, score
from .optimum import ExactOptimum, exact_optimum, power_bound
from .plant import Actuator
from .schedule import RHO_TRUST, build_schedule

__all__ = ["SETTINGS", "run_study", "main"]

#: Sizes of the full study and of ``quick=True``.
SETTINGS = {
    False: {"schedule_n": 60, "optimum_n": 9, "samples": 256, "rates": (0.01, 0.03, 0.1, 0.3), "warmup": 30.0,
            "fixed_n": 8, "afo_f": (1.2, 1.6, 2.0, 2.4, 2.8), "featured": ("chirp", 0.1)},
    True: {"schedule_n": 16, "optimum_n": 3, "samples": 128, "rates": (0.3,), "warmup": 20.0,
           "fixed_n": 3, "afo_f": (1.2, 2.8), "featured": ("chirp", 0.3)},
}
BAND = (1.2, 2.8)  #: the closed-loop band (Hz): interior maxima (below ~1 Hz the optimum is F -> 0)
PAPER_RANGE = (0.05, 3.0)  #: the schedule's range (Hz); the Table's is (0, 3]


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
