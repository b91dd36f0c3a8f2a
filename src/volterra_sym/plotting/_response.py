"""Amplitude-frequency responses: Volterra series, harmonic-balance branches, harmonics."""

from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ..balance import balance_branches
from ._common import PlottingError, _callable, _colors, _figure_axes, _vector, pyplot


def _balance_roots(balance: Any, Omega: np.ndarray, Q0: float, params: Mapping[str, Any] | None):
    if hasattr(balance, "roots") and hasattr(balance, "ode"):  # a HarmonicBalance
        return balance.roots(Omega, Q0, **dict(params or {}))
    if callable(balance):
        out = balance(Omega, Q0)
        if not (isinstance(out, tuple) and len(out) == 2):
            raise PlottingError(
                "`balance` must return (A, stable) arrays of shape (len(Omega), k), as "
                "HarmonicBalance.roots or a generated amplitude_hb_roots do"
            )
        return out
    raise PlottingError(
        f"`balance` must be a HarmonicBalance or a callable (Omega, Q0) -> (A, stable); got {type(balance).__name__}"
    )


# ------------------------------------------------------- amplitude response
def amplitude_response(
    Omega: Sequence[float],
    Q0_levels: Sequence[float],
    *,
    volterra: Callable[[np.ndarray, float], np.ndarray] | None = None,
    balance: Any = None,
    params: Mapping[str, float] | None = None,
    convergence: Callable[[np.ndarray, float], np.ndarray] | None = None,
    simulation: Mapping[float, tuple[Sequence[float], Sequence[float]]] | None = None,
    volterra_label: str = "Volterra series",
    xlabel: str = r"$\Omega$ (rad/s)",
    ylabel: str = "amplitude $2|c(1)|$",
    level_label: str = "$Q_0$",
    logy: bool = False,
    ax: Any = None,
):
    """Amplitude against frequency at several forcing levels.

    Parameters
    ----------
    Omega : sequence of float
        Frequency grid (> 0, increasing), at least 2 points.
    Q0_levels : sequence of float
        Forcing levels; one colour each.
    volterra : callable, optional
        ``volterra(Omega, Q0) -> amplitude`` (an array like ``Omega``), e.g.
        ``lambda W, Q: mod.amplitude(W, Q0=Q, **p)`` for a generated module. Dotted.
    balance : HarmonicBalance or callable, optional
        Every harmonic-balance root: a :class:`~volterra_sym.balance.HarmonicBalance`
        (with ``params``) or ``balance(Omega, Q0) -> (A, stable)``. Stable branches
        solid, unstable dashed (see :func:`balance_branches`).
    params : mapping, optional
        The ODE parameters by name, for a ``HarmonicBalance``.
    convergence : callable, optional
        ``convergence(Omega, Q0) -> rho``; the Volterra curve is drawn faint where
        ``rho >= 1`` (the truncated series is not to be trusted there) and the first
        such frequency of each level is marked with a cross.
    simulation : mapping, optional
        ``{Q0: (Omega_points, amplitude_points)}``: circles (failed points as NaN are
        skipped).
    logy : bool
        Logarithmic amplitude axis.
    ax : matplotlib Axes, optional
        Draw into it (default: a new figure).

    Returns
    -------
    fig, ax
        The figure and the axes.

    Raises
    ------
    PlottingError
        A bad argument (the message names it), or nothing to draw.
    """
    Om = _vector("Omega", Omega, positive=True)
    levels = _check_response(Q0_levels, volterra, balance, convergence, simulation)
    pyplot()  # a clear error first if matplotlib is missing
    from matplotlib.lines import Line2D

    fig, ax = _figure_axes(ax, (8.5, 4.5))
    handles = []
    trusted: list[np.ndarray] = []  # what sets the amplitude range (not a diverging series)
    for Q, col in zip(levels, _colors(len(levels))):
        handles.append(Line2D([], [], color=col, lw=2, label=f"{level_label} = {Q:g}"))
        if balance is not None:
            A, stable = _balance_roots(balance, Om, float(Q), params)
            for w, a, s in balance_branches(Om, np.asarray(A), np.asarray(stable)):
                ax.plot(w, a, "-" if s else "--", color=col, lw=1.8 if s else 1.2)
                trusted.append(a)
        if volterra is not None:
            trusted.append(_draw_volterra(ax, Om, float(Q), volterra, convergence, col))
        if simulation is not None and Q in simulation:
            try:
                ws, amps = (np.asarray(v, dtype=float) for v in simulation[Q])
            except (TypeError, ValueError):
                ws, amps = np.zeros(0), np.zeros(1)
            if ws.shape != amps.shape:
                raise PlottingError(f"`simulation`[{Q:g}] must be two arrays of the same length, (Omega_points, amplitudes); got {simulation[Q]!r}")
            ax.plot(ws, amps, "o", mfc="none", mec=col, ms=7, mew=1.5)
            trusted.append(amps)
    handles += _method_handles(balance, volterra, volterra_label, convergence, simulation)
    if logy:
        ax.set_yscale("log")
    vals = np.concatenate([np.ravel(v) for v in trusted]) if trusted else np.array([])
    vals = vals[np.isfinite(vals) & (vals > 0)]
    if vals.size:  # a diverging series must not set the scale
        ax.set_ylim(vals.min() / 2 if logy else 0.0, vals.max() * (2.0 if logy else 1.1))
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_xlim(Om.min(), Om.max())
    # outside the axes: the bend and the folds are where the data is densest
    ax.legend(handles=handles, fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(True, alpha=0.3)
    return fig, ax


def _check_response(Q0_levels: Any, volterra: Any, balance: Any, convergence: Any, simulation: Any) -> np.ndarray:
    """The forcing levels, once the arguments of :func:`amplitude_response` are checked."""
    try:
        levels = np.atleast_1d(np.asarray(Q0_levels, dtype=float))
    except (TypeError, ValueError):
        levels = np.array([[]])
    if levels.ndim != 1 or levels.size == 0 or not np.all(np.isfinite(levels)):
        raise PlottingError(f"`Q0_levels` must be a non-empty 1-D sequence of finite numbers; got {Q0_levels!r}")
    _callable("volterra", volterra)
    _callable("convergence", convergence)
    if volterra is None and balance is None and not simulation:
        raise PlottingError("nothing to draw: give at least one of `volterra`, `balance` or `simulation`")
    if convergence is not None and volterra is None:
        raise PlottingError("`convergence` marks the Volterra curve: give `volterra` too")
    if simulation is not None and not isinstance(simulation, Mapping):
        raise PlottingError(f"`simulation` must be a mapping Q0 -> (Omega_points, amplitudes); got {type(simulation).__name__}")
    return levels


def _draw_volterra(ax: Any, Om: np.ndarray, Q: float, volterra: Callable, convergence: Callable | None,
                   col: Any) -> np.ndarray:
    """The Volterra curve at one level (faint where ``rho >= 1``); returns its trusted values."""
    amp = np.broadcast_to(np.asarray(volterra(Om, Q), dtype=float), Om.shape)
    if convergence is None:
        ax.plot(Om, amp, ":", color=col, lw=2.2)
        return amp
    rho = np.broadcast_to(np.asarray(convergence(Om, Q), dtype=float), Om.shape)
    good = rho < 1
    ax.plot(Om, np.where(good, amp, np.nan), ":", color=col, lw=2.2)
    ax.plot(Om, np.where(good, np.nan, amp), ":", color=col, lw=1.0, alpha=0.35)
    # mark the last trusted point before each stretch where the series diverges
    starts = np.flatnonzero(good[:-1] & ~good[1:])
    ax.plot(Om[starts], amp[starts], "x", color=col, ms=8, mew=2, ls="")
    return amp[good]


def _method_handles(balance: Any, volterra: Any, volterra_label: str, convergence: Any, simulation: Any) -> list:
    """Legend entries (in black) for the methods drawn."""
    from matplotlib.lines import Line2D

    handles = []
    if balance is not None:
        handles += [Line2D([], [], color="k", ls="-", label="harmonic balance, stable"),
                    Line2D([], [], color="k", ls="--", label="harmonic balance, unstable")]
    if volterra is not None:
        handles.append(Line2D([], [], color="k", ls=":", lw=2.2, label=volterra_label))
        if convergence is not None:
            handles.append(Line2D([], [], color="k", ls="", marker="x", mew=2,
                                  label=r"$\rho$ reaches 1: series diverges"))
    if simulation:
        handles.append(Line2D([], [], color="k", ls="", marker="o", mfc="none", label="simulation"))
    return handles


def harmonics_response(
    Omega: Sequence[float],
    amplitudes: Mapping[int, Sequence[float]],
    *,
    simulation: Mapping[int, tuple[Sequence[float], Sequence[float]]] | None = None,
    xlabel: str = r"$\Omega$ (rad/s)",
    ylabel: str = r"amplitude $2|c(m)|$",
    logy: bool = True,
    ax: Any = None,
):
    """Amplitudes of several harmonics against frequency (lines), with simulation points.

    Parameters
    ----------
    Omega : sequence of float
        Frequency grid (> 0).
    amplitudes : mapping
        ``{m: 2|c(m)|}`` on ``Omega`` (``m = 0`` is drawn as the offset ``|c(0)|`` if
        given that way by the caller).
    simulation : mapping, optional
        ``{m: (Omega_points, amplitudes)}``: circles in the harmonic's colour.
    logy : bool
        Logarithmic amplitude axis (default: harmonics differ by decades).

    Returns
    -------
    fig, ax
    """
    Om = _vector("Omega", Omega, positive=True)
    if not isinstance(amplitudes, Mapping) or not amplitudes:
        raise PlottingError(f"`amplitudes` must be a non-empty mapping harmonic m -> values; got {type(amplitudes).__name__}")
    fig, ax = _figure_axes(ax, (7.0, 4.5))
    colors = pyplot().get_cmap("tab10")
    for i, (m, amp) in enumerate(sorted(amplitudes.items())):
        amp = np.asarray(amp, dtype=float)
        if amp.shape != Om.shape:
            raise PlottingError(f"`amplitudes`[{m}] must have the shape of `Omega` {Om.shape}; got {amp.shape}")
        label = "offset $|c(0)|$" if m == 0 else f"harmonic {m}"
        ax.plot(Om, amp, "-", color=colors(i), lw=1.8, label=label)
        if simulation is not None and m in simulation:
            ws, sa = (np.asarray(v, dtype=float) for v in simulation[m])
            if ws.shape != sa.shape:
                raise PlottingError(f"`simulation`[{m}] must be two arrays of the same length; got {ws.shape} and {sa.shape}")
            ax.plot(ws, sa, "o", mfc="none", mec=colors(i), ms=7, mew=1.5)
    handles, _ = ax.get_legend_handles_labels()
    if simulation:
        from matplotlib.lines import Line2D

        handles.append(Line2D([], [], ls="", marker="o", mfc="none", mec="k", label="simulation"))
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_xlim(Om.min(), Om.max())
    ax.legend(handles=handles, fontsize="small")
    ax.grid(True, which="both", alpha=0.3)
    return fig, ax
