"""Figures of the controller study: the schedule, the time histories of one run, performance vs sweep rate."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure  # no pyplot: no global backend switch, works headless and in notebooks

from .closed_loop import CONTROLLERS, ScenarioRun
from .optimum import ExactOptimum
from .schedule import Schedule

__all__ = ["fig_schedule", "fig_histories", "fig_performance", "LABELS"]

#: Legend names of the controllers.
LABELS = {"true": "schedule, true $\\Omega$", "afo": "schedule, AFO $\\hat\\Omega$",
          "zero-crossing": "schedule, zero-crossing $\\hat\\Omega$", "esc": "extremum seeking (model-free)",
          "best fixed": "best fixed $F$ (hindsight)"}
_VALIDITY = {"volterra": ("C0", "Volterra series trusted"), "hb": ("C1", "harmonic balance only"),
             "neither": ("C3", "neither trusted")}


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def fig_schedule(path: Path, sch: Schedule, opt: ExactOptimum) -> Path:
    """Scheduled tension vs frequency, coloured by validity, with the exact-torque optimum."""
    fig = Figure(figsize=(10, 3.8))
    ax, bx = fig.subplots(1, 2)
    for v, (color, label) in _VALIDITY.items():
        m = sch.validity == v
        if np.any(m):
            ax.plot(sch.f_hz[m], sch.F_power[m], "o", ms=3, color=color, label=label)
            bx.plot(sch.f_hz[m], sch.amplitude[m], "o", ms=3, color=color)
    ax.plot(opt.f_hz, opt.F_exact["power"], "k+", ms=9, label="exact torque, simulated optimum")
    bx.plot(opt.f_hz, opt.value["amplitude"], "k+", ms=9)
    if np.any(sch.at_bound):
        ax.axvspan(sch.f_hz[0], sch.f_hz[sch.at_bound].max(), color="0.9", label="no interior maximum ($F \\to 0$)")
    ax.set(xlabel="$\\Omega/2\\pi$ (Hz)", ylabel="scheduled tension $F$ (N)", title="line of maxima (power)")
    bx.set(xlabel="$\\Omega/2\\pi$ (Hz)", ylabel="amplitude on the line (rad)", title="optimal amplitude")
    ax.legend(fontsize=7)
    return _save(fig, path)


def fig_histories(path: Path, run: ScenarioRun, amp: np.ndarray, opt: ExactOptimum) -> Path:
    """Omega and its estimates, tensions, and amplitudes vs time for one scenario."""
    fig = Figure(figsize=(9, 8))
    axes = fig.subplots(3, 1, sharex=True)
    a, b, c = axes
    a.plot(run.t, run.f, "k", lw=1.5, label="true $\\Omega/2\\pi$")
    a.plot(run.t, run.f_afo, "C1", lw=1, label="AFO")
    a.plot(run.t, run.f_zc, "C2", lw=1, ls="--", label="zero crossings")
    a.set(ylabel="frequency (Hz)", title=f"{run.scenario.label()} (scored after the {run.scenario.warmup:g} s warm-up)")
    best = int(np.argmax([run.work[i, -1] for i in range(4, len(run.names))])) + 4
    for i, name in enumerate(run.names):
        if i < 4 or i == best:
            key = name if i < 4 else "best fixed"
            b.plot(run.t, run.F[i], lw=1, label=LABELS[key] + ("" if i < 4 else f" = {run.F[i, -1]:.3g} N"))
            c.plot(run.t, amp[i], lw=1)
    c.plot(run.t, opt.optimum(run.f, "amplitude"), "k:", lw=1.5, label="quasi-static optimum (exact torque)")
    for ax in axes:
        ax.axvline(run.scenario.warmup, color="0.6", lw=0.8)
    b.set(ylabel="tension $F$ (N)")
    c.set(xlabel="time (s)", ylabel="amplitude $2|c_1|$ (rad)")
    a.legend(fontsize=7)
    b.legend(fontsize=7)
    c.legend(fontsize=7)
    return _save(fig, path)


def fig_performance(path: Path, rows: list[dict]) -> Path:
    """Power and amplitude ratios to the quasi-static optimum vs sweep rate, per controller."""
    fig = Figure(figsize=(10, 3.8))
    axes = fig.subplots(1, 2, sharey=True)
    for ax, what in zip(axes, ("power_ratio", "amplitude_ratio")):
        for i, name in enumerate(CONTROLLERS + ("best fixed",)):
            for kind, ls in (("chirp", "-"), ("walk", "--")):
                rs = [r for r in rows if r["kind"] == kind]
                ax.plot([r["rate"] for r in rs], [r[name][what] for r in rs], ls, marker="o", ms=3, color=f"C{i}",
                        label=f"{LABELS[name]} ({kind})")
        ax.set(xscale="log", xlabel="sweep rate (Hz/s)", title=what.replace("_", " ") + " to the quasi-static optimum")
        ax.axhline(1.0, color="0.5", lw=0.8)
    axes[0].legend(fontsize=6, ncol=2)
    return _save(fig, path)
