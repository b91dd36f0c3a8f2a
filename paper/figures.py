"""The figures of the compliant-joint paper, redrawn from volterra_sym's numbers (matplotlib, Agg).

Each ``fig_*`` function takes the data computed by :mod:`paper.reproduce` and writes
one PNG. Frequencies are shown as ``Omega / 2 pi`` in Hz, tensions in N, angles
and amplitudes in rad.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from matplotlib.colors import LogNorm

from paper import joint

__all__ = ["fig_error_angle", "fig_torque", "fig_amplitude_map", "fig_hb_vs_volterra", "fig_cuts", "fig_validity"]

DPI = 130


def _save(fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=DPI)
    plt.close(fig)
    return path


def fig_error_angle(path: Path, F: np.ndarray, theta_err: np.ndarray, f3: float, f3_std: float,
                    f3_printed: float = 0.590) -> Path:
    """Approximation-error angle vs tension (paper Fig. ErrorModel), with F_3."""
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    ax.plot(F, theta_err, "k-", lw=1.2, label=r"$\theta_{err}(F)$: $|\tau-\tau_3| = r\,\Delta F$")
    ax.axvspan(f3 - f3_std, f3 + f3_std, color="C0", alpha=0.2, label=rf"derived $F_3$ = {f3:.4f} $\pm$ {f3_std:.4f} N")
    ax.axvline(f3, color="C0", lw=1)
    ax.axvline(f3_printed, color="C3", ls="--", lw=1, label=f"printed $F_3$ = {f3_printed:.3f} N")
    ax.axhline(joint.taylor_radius(), color="0.5", ls=":", lw=1, label="Taylor radius of convergence")
    ax.set_xlabel("tension $F$ (N)")
    ax.set_ylabel(r"error angle $\theta_{err}$ (rad)")
    ax.set_title(r"Approximation error of the cubic Taylor torque ($\Delta F$ = 0.05 N)", fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return _save(fig, path)


def fig_torque(path: Path, theta: np.ndarray, curves: dict[str, np.ndarray], linear: np.ndarray) -> Path:
    """Torque vs angle for several tensions (paper Fig. JointTorque) with the linear reference."""
    fig, ax = plt.subplots(figsize=(5.5, 3.8))
    for (label, tau), ls in zip(curves.items(), ("-", "-", "--", "-")):
        ax.plot(theta, tau, ls, lw=1.3, label=label)
    ax.plot(theta, linear, "k:", lw=1.2, label=r"linear $\kappa(F_*)\,\theta$")
    ax.set_xlabel(r"deflection $\theta$ (rad)")
    ax.set_ylabel(r"torque $\tau$ (N m)")
    ax.axhline(0, color="0.8", lw=0.5)
    ax.axvline(0, color="0.8", lw=0.5)
    ax.legend(fontsize=7)
    ax.set_title("Exact torque (Eq. Torque)", fontsize=9)
    return _save(fig, path)


def fig_amplitude_map(path: Path, f_hz: np.ndarray, F: np.ndarray, A: np.ndarray, line_f_hz: np.ndarray,
                      line_F: np.ndarray, line_at_bound: np.ndarray, bistable: np.ndarray, rho: np.ndarray,
                      cuts_hz=(0.5, 1.5)) -> Path:
    """HB amplitude over (Omega, F) with the line of maxima and the cuts (paper Fig. ORF a)."""
    fig, ax = plt.subplots(figsize=(6.2, 4.4))
    m = ax.pcolormesh(f_hz, F, A.T, shading="auto", cmap="viridis", norm=LogNorm(vmin=np.nanmin(A), vmax=np.nanmax(A)))
    fig.colorbar(m, ax=ax, label="HB amplitude $A$ (rad)")
    inside = ~line_at_bound
    ax.plot(line_f_hz[inside], line_F[inside], "w--", lw=1.4, label="line of maxima (optimiser)")
    if np.any(line_at_bound):
        ax.plot(line_f_hz[line_at_bound], np.full(line_at_bound.sum(), F[0]), "wv", ms=4,
                label="maximum at the lowest tension")
    for c in cuts_hz:
        ax.axvline(c, color="w", ls=":", lw=1.2)
    if np.any(bistable):
        ax.contour(f_hz, F, bistable.T.astype(float), levels=[0.5], colors="orange", linewidths=1.0)
        ax.plot([], [], color="orange", label="bistable (2 stable roots)")
    if np.nanmax(rho) > 1:
        ax.contour(f_hz, F, rho.T, levels=[1.0], colors="r", linewidths=1.2)
        ax.plot([], [], "r-", label=r"Volterra convergence limit $\rho=1$")
    ax.set_xlabel(r"forcing frequency $\Omega/2\pi$ (Hz)")
    ax.set_ylabel("tension $F$ (N)")
    ax.set_ylim(0, F[-1])
    ax.legend(fontsize=7, loc="upper left", framealpha=0.8)
    ax.set_title("Harmonic balance (Eq. Amplitude, stable root)", fontsize=9)
    return _save(fig, path)


def fig_hb_vs_volterra(path: Path, f_hz: np.ndarray, F: np.ndarray, rel: np.ndarray, rho: np.ndarray) -> Path:
    """log10 relative difference between HB and the order-7 Volterra amplitude (paper Fig. ORF b)."""
    fig, ax = plt.subplots(figsize=(6.2, 4.4))
    with np.errstate(divide="ignore"):
        L = np.log10(rel)
    m = ax.pcolormesh(f_hz, F, L.T, shading="auto", cmap="magma", vmin=max(np.nanmin(L), -8), vmax=min(np.nanmax(L), 2))
    fig.colorbar(m, ax=ax, label=r"$\log_{10}|A_{HB} - A_{V7}| / A_{HB}$")
    if np.nanmax(rho) > 1:
        ax.contour(f_hz, F, rho.T, levels=[1.0], colors="c", linewidths=1.2)
        ax.plot([], [], "c-", label=r"Volterra convergence limit $\rho=1$")
        ax.legend(fontsize=7, loc="upper left")
    ax.set_xlabel(r"forcing frequency $\Omega/2\pi$ (Hz)")
    ax.set_ylabel("tension $F$ (N)")
    ax.set_title("Harmonic balance vs Volterra series (order 7)", fontsize=9)
    return _save(fig, path)


def fig_cuts(path: Path, cuts: dict[float, dict]) -> Path:
    """Amplitude vs tension at fixed frequencies (paper Fig. ORFcut)."""
    fig, axes = plt.subplots(1, len(cuts), figsize=(10, 3.9))
    for ax, (fhz, d) in zip(np.atleast_1d(axes), cuts.items()):
        ax.plot(d["F"], d["hb"], "k-", lw=1.3, label="harmonic balance (Eq. Amplitude)")
        if d.get("hb_low") is not None and np.any(np.isfinite(d["hb_low"]) & (d["hb_low"] < d["hb"])):
            ax.plot(d["F"], d["hb_low"], "k-", lw=0.6, alpha=0.6, label="HB, lower stable root")
        ax.plot(d["F"], d["v7"], "C0--", lw=1.3, label="Volterra order 7 (Eq. OutputFT)")
        ax.plot(d["Fs"], d["sim_paper"], "o", mfc="none", mec="C3", ms=5, label="exact torque, paper method (RK45 + Hilbert)")
        ax.plot(d["Fs"], d["sim_conv"], "+", color="C2", ms=6, label="exact torque, converged (DOP853 + projection)")
        if np.any(~d["sim_ok"]):
            bad = ~d["sim_ok"]
            ax.plot(d["Fs"][bad], np.full(bad.sum(), np.nanmin(d["hb"])), "rx", label="simulation failed")
        top = np.nanmax(np.r_[d["hb"], d["sim_conv"]]) * 1.3
        div = d["rho"] >= 1
        if np.any(div):
            ax.fill_between(d["F"], 0, top, where=div, color="C3", alpha=0.12, lw=0,
                            label=r"Volterra series diverges ($\rho \geq 1$)")
        ax.set_ylim(0, top)
        ax.set_xscale("log")
        ax.set_xlabel("tension $F$ (N)")
        ax.set_ylabel("amplitude (rad)")
        ax.set_title(rf"$\Omega/2\pi$ = {fhz} Hz", fontsize=9)
        ax.legend(fontsize=6.5)
    return _save(fig, path)


def fig_validity(path: Path, f_hz: np.ndarray, F: np.ndarray, rho: np.ndarray, taylor_err: np.ndarray,
                 sim_grid: dict) -> Path:
    """Where each method holds: Volterra convergence, and Duffing vs exact torque."""
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.3))
    ax = axes[0]
    m = ax.pcolormesh(f_hz, F, np.log10(rho).T, shading="auto", cmap="RdBu_r", vmin=-2, vmax=2)
    fig.colorbar(m, ax=ax, label=r"$\log_{10}\rho$ (series growth per order, orders 11-21)")
    ax.contour(f_hz, F, rho.T, levels=[1.0], colors="k", linewidths=1.4)
    ax.set_title(r"Volterra series convergence: diverges where $\rho > 1$ (black line: $\rho=1$)", fontsize=8.5)
    ax.set_xlabel(r"forcing frequency $\Omega/2\pi$ (Hz)")
    ax.set_ylabel("tension $F$ (N)")
    ax = axes[1]
    with np.errstate(divide="ignore"):
        m = ax.pcolormesh(sim_grid["f_hz"], sim_grid["F"], np.log10(sim_grid["rel"]).T, shading="nearest",
                          cmap="viridis", vmin=-6, vmax=0)
    fig.colorbar(m, ax=ax, label=r"$\log_{10}|A_{exact} - A_{Duffing}| / A_{exact}$ (simulation)")
    cs = ax.contour(f_hz, F, taylor_err.T, levels=[0.01, 0.1], colors=["w", "r"], linewidths=1.1)
    ax.clabel(cs, fmt={0.01: "1%", 0.1: "10%"}, fontsize=7)
    ax.set_title(r"Duffing vs exact torque; lines: $|\tau-\tau_3|/|\tau|$ at the HB amplitude", fontsize=8.5)
    ax.set_xlim(f_hz[0], f_hz[-1])
    ax.set_ylim(0, F[-1])
    ax.set_xlabel(r"forcing frequency $\Omega/2\pi$ (Hz)")
    ax.set_ylabel("tension $F$ (N)")
    return _save(fig, path)
