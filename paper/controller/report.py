"""The report section of the controller study, "Beyond the paper: a tension controller" (markdown)."""

from __future__ import annotations

from pathlib import Path

from .closed_loop import CONTROLLERS, Scenario
from .figures import LABELS

__all__ = ["markdown", "slow_limit"]

_NAMES = CONTROLLERS + ("best fixed",)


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


def markdown(numbers: dict, figs: dict, featured: Scenario) -> str:
    """The section, with the figures linked by file name (they sit next to ``controller.md``)."""
    s, act, afo, esc = numbers["schedule"], numbers["actuator"], numbers["afo_gains"], numbers["esc_gains"]
    trust = "; ".join(f"{k}: {lo:.2f}-{hi:.2f} Hz" for k, (lo, hi) in s["trusted_ranges_hz"].items())
    lo, hi = numbers["band_hz"]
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
        "**Schedule.** For each `Omega` the tension maximising the mean transferred power "
        "`P = -I Q0 Omega Re c(1)` (and, separately, the amplitude `2|c(1)|`) from the generated evaluators: "
        f"the Volterra series (order 21) where `rho < {numbers['rho_trust']:g}`, else harmonic balance where the "
        f"cubic torque is within `r Delta F` of the exact one at that amplitude. Validity by frequency: {trust}. "
        f"Below {s['interior_from_hz']:.2f} Hz the optimum is at the lowest tension (no interior maximum: "
        "the heavily damped joint's amplitude grows as `F -> 0`), so the closed loop uses "
        f"{lo:g}-{hi:g} Hz. Largest number of stable harmonic-balance amplitudes on the tension grid: "
        f"{s['max_stable_roots']} (no bistable point; the schedule targets the `max-stable` branch, here the "
        "unique one). The power and amplitude schedules differ by at most "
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
        f"seeking: dither `a = {esc['a']:g}` in `ln F` at {esc['f_dither']:g} Hz, gain {esc['k']:g} /s, on the "
        "measured power only. Fixed tensions: "
        + ", ".join(f"{F:.3g}" for F in numbers["fixed_F_N"]) + " N (best in hindsight per scenario). "
        "Cells: mean power / mean amplitude, relative to the exact quasi-static optimum at the instantaneous "
        "frequency (ratios slightly above 1 under fast sweeps: the actuator does work on the joint and the "
        "response lags the falling optimal amplitude; the quasi-static optimum bounds steady states only).",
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
