"""Figures of the chain study: amplitude maps per joint, the line of maxima, the truncation-error scaling."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.colors import LogNorm
from matplotlib.figure import Figure  # no pyplot: no global backend switch, works headless and in notebooks

from paper.chain.maxima import LineOfMaxima

__all__ = ["JOINT_NAMES", "fig_map", "fig_line", "fig_scaling"]

#: Panel titles of the joints of a two-joint chain.
JOINT_NAMES = ("joint 1 (proximal)", "joint 2 (distal)")


def _save(fig: Figure, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    return path


def _panel(fig, ax, x, y, amp, rho, title: str):
    mesh = ax.pcolormesh(x, y, amp, shading="auto", norm=LogNorm(vmin=np.nanmin(amp), vmax=min(np.nanmax(amp), 1.0)),
                         cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="amplitude $2|c(1)|$ (rad), order 7")
    if np.nanmin(rho) < 1 < np.nanmax(rho):
        ax.contour(x, y, rho, [1.0], colors="r", linewidths=1.5)
        ax.contourf(x, y, rho, [1.0, np.inf], colors="none", hatches=["//"])
    ax.set_title(title, fontsize=9)


def fig_map(path: Path, x: np.ndarray, y: np.ndarray, amp: np.ndarray, rho: np.ndarray, *, xlabel: str,
            ylabel: str, ylog: bool, suptitle: str, points: tuple[np.ndarray, np.ndarray] | None = None) -> Path:
    """One panel per joint: the order-7 amplitude (log colours), ``rho = 1`` in red, ``rho > 1`` hatched.

    ``amp`` and ``rho`` have shape ``(2, len(y), len(x))``; ``points = (x, y)`` marks the
    exact-torque simulations that check the map.
    """
    fig = Figure(figsize=(10.5, 4.2))
    axes = fig.subplots(1, 2)
    for j, ax in enumerate(axes):
        _panel(fig, ax, x, y, amp[j], rho[j], JOINT_NAMES[j])
        ax.set_xscale("log")
        if ylog:
            ax.set_yscale("log")
        if points is not None:
            ax.plot(*points, "w+", ms=9, mew=2)
        ax.set(xlabel=xlabel, ylabel=ylabel)
    fig.suptitle(suptitle, fontsize=10)
    return _save(fig, path)


def fig_line(path: Path, line: LineOfMaxima, rho: np.ndarray, amp_both: np.ndarray, checks: dict) -> Path:
    """Left: the maximising tensions vs frequency; right: both joints' amplitudes on the line, with checks.

    ``rho`` and ``amp_both`` are ``(2, k)`` on the line; ``checks`` has ``f_hz``, ``F`` ``(c, 2)`` and
    ``sim`` ``(c, 2)`` (exact-torque amplitudes at the check points on the line).
    """
    f = line.Omega / (2 * np.pi)
    good = rho[1] < 1
    fig = Figure(figsize=(10.5, 4.0))
    ax, bx = fig.subplots(1, 2)
    for j, (marker, color) in enumerate((("s", "C0"), ("o", "C1"))):
        ax.plot(f, line.F[:, j], "-", color=color, lw=1, label=f"$F_{j + 1}^*$")
        ax.plot(f[good], line.F[good, j], marker, color=color, ms=4)
        ax.plot(f[~good], line.F[~good, j], marker, color=color, ms=4, mfc="none")
        bx.plot(f[good], amp_both[j, good], marker, color=color, ms=4, label=JOINT_NAMES[j])
        bx.plot(f[~good], amp_both[j, ~good], marker, color=color, ms=4, mfc="none")
        bx.plot(checks["f_hz"], checks["sim"][:, j], "k+", ms=10, mew=2)
        ax.plot(checks["f_hz"], checks["F"][:, j], "k+", ms=10, mew=2)
    ax.axhline(line.bounds[0], color="0.6", ls=":", lw=1)
    ax.set(yscale="log", xlabel="$\\Omega/2\\pi$ (Hz)", ylabel="tension (N)",
           title="tensions maximising the distal amplitude (hollow: $\\rho \\geq 1$)")
    top = max(1.0, 2 * float(np.nanmax(checks["sim"])))
    bx.set(yscale="log", ylim=(0.5 * float(np.nanmin(amp_both[:, good] if good.any() else amp_both)), top),
           xlabel="$\\Omega/2\\pi$ (Hz)", ylabel="amplitude on the line (rad)",
           title=f"order-7 series (clipped at {top:g} rad); +: exact-torque simulation")
    ax.legend(fontsize=8)
    bx.legend(fontsize=8)
    for a in (ax, bx):
        a.title.set_fontsize(9)
    return _save(fig, path)


def fig_scaling(path: Path, Q0: np.ndarray, errors: dict[int, np.ndarray]) -> Path:
    """Truncation error of the degree-``N`` series vs the exact chain, against ``Q0`` (log-log), with ``Q0**(N+2)``."""
    fig = Figure(figsize=(5.6, 4.2))
    ax = fig.subplots()
    for i, (N, err) in enumerate(sorted(errors.items())):
        for j, ls in enumerate(("--", "-")):
            ax.loglog(Q0, err[j], "o" + ls, color=f"C{i}", ms=4, label=f"N = {N}, {JOINT_NAMES[j]}")
        ref = err[1, 0] * (Q0 / Q0[0]) ** (N + 2)  # through the smallest forcing: the asymptotic regime
        ax.loglog(Q0, ref, ":", color="0.4", lw=1)
    ax.set(xlabel="$Q_0$ (rad/s$^2$)", ylabel="$|c_N(1) - c_{exact}(1)|$ (rad)",
           title="degree-N Taylor chain, series to order N (dotted: $Q_0^{N+2}$)")
    ax.title.set_fontsize(9)
    ax.legend(fontsize=7)
    return _save(fig, path)
