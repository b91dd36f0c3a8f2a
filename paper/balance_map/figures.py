"""Figures of the balance-map section (matplotlib, Agg): maps, the bistable sweep, validity side by side.

Frequencies are shown as ``Omega / 2 pi`` in Hz, tensions in N, amplitudes in rad, as in
:mod:`paper.figures`.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

from paper import duffing_model as dm

from .simulations import FORCINGS, SWEEP

__all__ = ["fig_branch_maps", "fig_sweep", "fig_validity"]

DPI = 110
_TITLES = {"table": "Table's forcing ($Q_0 I$ = 1e-4 N m)", "strong": "10 x the Table's forcing ($Q_0 I$ = 1e-3 N m)"}


def _save(fig, path: Path) -> Path:
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def _axes_labels(ax) -> None:
    ax.set_xlabel(r"forcing frequency $\Omega/2\pi$ (Hz)")
    ax.set_ylabel("tension $F$ (N)")


def _zones(ax, mp: dict) -> None:
    """Bistable zone (orange), its folds (white dots) and the Volterra limit rho = 1 (red)."""
    f, F = mp["f_hz"], mp["F"]
    if np.any(mp["n_stable"] >= 2):
        ax.contourf(f, F, (mp["n_stable"] >= 2).T.astype(float), levels=[0.5, 1.5], colors="orange", alpha=0.45)
        ax.plot([], [], "s", color="orange", alpha=0.6, label="bistable (balance, H = 21)")
    if len(mp["folds"]):
        ax.plot(mp["folds"][:, 1], mp["folds"][:, 0], "w.", ms=4, label="folds")
    if np.nanmax(mp["rho"]) > 1:
        ax.contour(f, F, mp["rho"].T, levels=[1.0], colors="r", linewidths=1.2)
        ax.plot([], [], "r-", label=r"Volterra limit $\rho = 1$")


def fig_branch_maps(path: Path, maps: dict) -> Path:
    """Per forcing: the largest stable balance amplitude, and single-harmonic balance's error on it."""
    fig, axes = plt.subplots(len(maps), 2, figsize=(11.5, 4.1 * len(maps)), squeeze=False,
                             layout="constrained")
    for row, (name, mp) in zip(axes, maps.items()):
        A = mp["max_stable"]
        m = row[0].pcolormesh(mp["f_hz"], mp["F"], A.T, shading="auto", cmap="viridis",
                              norm=LogNorm(vmin=np.nanmin(A), vmax=np.nanmax(A)))
        fig.colorbar(m, ax=row[0], label="largest stable amplitude (rad)")
        _zones(row[0], mp)
        row[0].set_title(f"Multi-harmonic balance, {_TITLES[name]}", fontsize=8.5)
        row[0].legend(fontsize=7, loc="upper left", framealpha=0.8)
        with np.errstate(divide="ignore", invalid="ignore"):
            L = np.log10(np.abs(mp["shb_max"] / A - 1))
        floor = np.floor(np.log10(mp["validity"]["interp_err"]))  # below it: the maps' interpolation, not physics
        m = row[1].pcolormesh(mp["f_hz"], mp["F"], np.maximum(L, floor).T, shading="auto", cmap="magma",
                              vmin=floor, vmax=0)
        fig.colorbar(m, ax=row[1], label=r"$\log_{10}|A_{HB} - A_{MHB}| / A_{MHB}$ (largest stable)")
        if np.any(mp["shb_bistable"]):
            row[1].contour(mp["f_hz"], mp["F"], mp["shb_bistable"].T.astype(float), levels=[0.5], colors="c",
                           linewidths=1.0)
            row[1].plot([], [], "c-", label="bistable by Eq. Amplitude")
        if np.any(mp["n_stable"] >= 2):
            row[1].contour(mp["f_hz"], mp["F"], (mp["n_stable"] >= 2).T.astype(float), levels=[0.5],
                           colors="orange", linewidths=1.0, linestyles="--")
            row[1].plot([], [], "--", color="orange", label="bistable by the balance, H = 21")
            row[1].legend(fontsize=7, loc="upper left", framealpha=0.8)
        row[1].set_title(f"Eq. Amplitude vs multi-harmonic balance (floor 1e{floor:.0f}: interpolation)", fontsize=8.5)
        for ax in row:
            _axes_labels(ax)
            ax.set_ylim(mp["F"][0], mp["F"][-1])
    return _save(fig, path)


def _branches(ax, f: np.ndarray, amp: np.ndarray, stable: np.ndarray, color: str, what: str) -> None:
    for mask, ls, kind in ((stable, "-", "stable"), (~stable, "--", "unstable")):
        ax.plot(np.where(mask, f, np.nan), np.where(mask, amp, np.nan), ls, color=color, lw=1.3,
                label=f"{what}, {kind}")


def fig_sweep(path: Path, curve, f_hz: np.ndarray, sweeps: dict, exact) -> Path:
    """The bistable cut: the balance curves (Duffing model; fitted exact torque), Eq. Amplitude, sweeps."""
    p = FORCINGS[SWEEP["forcing"]]
    fig, ax = plt.subplots(figsize=(7.2, 4.6), layout="constrained")
    _branches(ax, curve.Omega / (2 * np.pi), curve.amplitude, curve.stable.astype(bool), "k", "Duffing balance H = 21")
    _branches(ax, exact.values / (2 * np.pi), exact.amplitude, exact.stable, "C3",
              "exact torque (fit) balance H = 15")
    folds = [(w / (2 * np.pi), a) for w, a in curve.folds] + [(b.value / (2 * np.pi), b.amplitude) for b in exact.folds]
    if folds:
        ax.plot(*np.array(folds).T, "ks", mfc="none", ms=7, label="folds")
    W = 2 * np.pi * np.linspace(f_hz.min(), f_hz.max(), 600)
    sol = dm.hb_solution(SWEEP["F"], W, p)
    for j in range(sol.amplitude.shape[-1]):
        ax.plot(W / (2 * np.pi), sol.amplitude[:, j], ".", color="C7", ms=1.5,
                label="Eq. Amplitude (every root)" if j == 0 else None)
    marks = {"duffing|up": ("C0", "^", "Duffing model, sweep up"), "duffing|down": ("C0", "v", "Duffing model, sweep down"),
             "exact|up": ("C3", "^", "exact torque, sweep up"), "exact|down": ("C3", "v", "exact torque, sweep down")}
    for key, (col, mk, label) in marks.items():
        ax.plot(f_hz, sweeps[key], mk, color=col, mfc="none" if "down" in key else col, ms=5, alpha=0.85, label=label)
    ax.set_xlim(f_hz.min(), f_hz.max())
    ax.set_xlabel(r"forcing frequency $\Omega/2\pi$ (Hz)")
    ax.set_ylabel("first-harmonic amplitude (rad)")
    ax.set_title(f"F = {SWEEP['F']} N, {_TITLES[SWEEP['forcing']]}: simulations from the last state", fontsize=8.5)
    ax.legend(fontsize=6.5, loc="lower left")
    return _save(fig, path)


def _panel(fig, ax, v: dict, value: np.ndarray, tol: float, title: str, label: str, span: float = 6) -> None:
    with np.errstate(divide="ignore", invalid="ignore"):
        L = np.log10(np.where(value == 0, 1e-300, value))
    c = np.log10(tol)
    m = ax.pcolormesh(v["f_hz"], v["F"], np.clip(L, c - span, c + span), shading="nearest", cmap="RdBu_r",
                      vmin=c - span, vmax=c + span)
    fig.colorbar(m, ax=ax, label=label)
    bad = ~(value < tol)
    ff, FF = np.meshgrid(v["f_hz"], v["F"])
    ax.plot(ff[bad], FF[bad], "kx", ms=5)
    bi = v["n_mhb"] >= 2
    ax.plot(ff[bi], FF[bi], "o", mfc="none", mec="orange", ms=9)
    ax.set_title(f"{title}: {int((~bad).sum())}/{bad.size} valid", fontsize=8)
    _axes_labels(ax)


def fig_validity(path: Path, maps: dict, tol: dict) -> Path:
    """Each method's validity on the 8 x 8 grid, side by side (blue: valid, red with x: not)."""
    fig, axes = plt.subplots(len(maps), 4, figsize=(19, 3.9 * len(maps)), squeeze=False,
                             layout="constrained")
    for row, (name, mp) in zip(axes, maps.items()):
        v = mp["validity"]
        _panel(fig, row[0], v, v["rho"], 1.0, "Volterra series: rho < 1", r"$\log_{10}\rho$", span=2)
        _panel(fig, row[1], v, v["shb_err"], tol["shb"], f"Eq. Amplitude within {tol['shb']:.0%}",
               r"$\log_{10}$ rel. error of the stable amplitudes")
        _panel(fig, row[2], v, v["dH"], tol["dH"], f"balance H = 21 converged ({tol['dH']:.0e})",
               r"$\log_{10}\max|c_{23}(m) - c_{21}(m)|$")
        _panel(fig, row[3], v, v["sim_exact_err"], tol["sim"], f"exact torque within {tol['sim']:.0%}",
               r"$\log_{10}$ rel. distance to a stable balance amplitude")
        row[0].text(0.02, 0.97, _TITLES[name], transform=row[0].transAxes, fontsize=7, va="top",
                    bbox={"fc": "w", "alpha": 0.7, "lw": 0})
    return _save(fig, path)
