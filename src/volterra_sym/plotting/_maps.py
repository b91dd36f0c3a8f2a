"""Maps over two parameters: amplitude with cuts, kernel magnitude, convergence."""

from __future__ import annotations

from typing import Any, Callable, Mapping, Sequence

import numpy as np

from ._common import PlottingError, _figure_axes, _grid, _log_mesh, _vector, pyplot


def amplitude_map(
    x: Sequence[float],
    y: Sequence[float],
    Z: Any,
    *,
    cuts: Sequence[float] = (),
    overlays: Mapping[str, Any] | None = None,
    lines: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None = None,
    boundary: Any = None,
    boundary_level: float = 1.0,
    boundary_label: str = r"$\rho = 1$",
    xlabel: str = "x",
    ylabel: str = "y",
    zlabel: str = "amplitude",
    cut_label: Callable[[float], str] | None = None,
    log: bool = True,
    figsize: tuple[float, float] = (11.0, 4.5),
):
    """A 2-D amplitude map with 1-D cuts at chosen ``y`` values beside it.

    Parameters
    ----------
    x, y : sequence of float
        The axes (e.g. tension ``F`` and frequency ``Omega``).
    Z : array_like, shape (len(y), len(x))
        The amplitude on the grid (``Z[i, j]`` at ``(x[j], y[i])``).
    cuts : sequence of float
        ``y`` values of the cuts (nearest grid row); each is drawn as a dotted line
        on the map and as a curve against ``x`` in the right panel.
    overlays : mapping, optional
        ``{label: Z2}``: more grids of the same shape drawn on the cuts only (dashed),
        e.g. the Volterra series next to harmonic balance.
    lines : mapping, optional
        ``{label: (x_points, y_points)}`` drawn on the map (e.g. a line of maxima).
    boundary : array_like, optional
        A grid of the same shape (e.g. the convergence indicator) whose
        ``boundary_level`` contour is drawn on the map.
    cut_label : callable, optional
        ``y_value -> legend label`` of a cut (default ``"y = value"``).
    log : bool
        Logarithmic colour scale and cut axis (default).

    Returns
    -------
    fig, (ax_map, ax_cuts)

    Raises
    ------
    PlottingError
        Shapes that do not match, a cut outside ``y``, nothing finite to draw.
    """
    xs, ys = _vector("x", x), _vector("y", y)
    shape = (ys.size, xs.size)
    Zg = _grid("Z", Z, shape)
    over = {k: _grid(f"overlays[{k!r}]", v, shape) for k, v in _mapping("overlays", overlays).items()}
    lines = {k: _line(k, v) for k, v in _mapping("lines", lines).items()}
    try:
        cut_vals = np.atleast_1d(np.asarray(cuts, dtype=float))
    except (TypeError, ValueError):
        raise PlottingError(f"`cuts` must be a sequence of `y` values; got {cuts!r}") from None
    for c in cut_vals:
        if not ys.min() <= c <= ys.max():
            raise PlottingError(f"`cuts` value {c:g} is outside the `y` range [{ys.min():g}, {ys.max():g}]")
    plt = pyplot()
    fig, (ax_map, ax_cut) = plt.subplots(1, 2, figsize=figsize, layout="constrained",
                                         gridspec_kw={"width_ratios": [1.25, 1.0]})
    _draw_map(ax_map, xs, ys, Zg, log=log, zlabel=zlabel, lines=lines)
    if boundary is not None:
        B = _grid("boundary", boundary, shape)
        if np.nanmin(B) < boundary_level < np.nanmax(B):
            cs = ax_map.contour(xs, ys, B, levels=[boundary_level], colors="w", linewidths=1.5)
            ax_map.clabel(cs, fmt={boundary_level: boundary_label}, fontsize="small")
    colors = plt.get_cmap("tab10")
    for i, c in enumerate(cut_vals):
        row = int(np.argmin(np.abs(ys - c)))
        ax_map.axhline(ys[row], color=colors(i), ls=":", lw=1.5)
        lab = cut_label(ys[row]) if cut_label else f"{ylabel} = {ys[row]:.4g}"
        ax_cut.plot(xs, Zg[row], "-", color=colors(i), lw=1.8, label=lab)
        for j, (name, Zo) in enumerate(over.items()):
            ax_cut.plot(xs, Zo[row], ls=("--", "-.", ":")[j % 3], color=colors(i), lw=1.3,
                        label=f"{lab}, {name}")
    ax_map.set_xlabel(xlabel)
    ax_map.set_ylabel(ylabel)
    ax_cut.set_xlabel(xlabel)
    ax_cut.set_ylabel(zlabel)
    if log:
        ax_cut.set_yscale("log")
    if len(cut_vals):
        ax_cut.legend(fontsize="small")
    ax_cut.grid(True, which="both", alpha=0.3)
    return fig, (ax_map, ax_cut)


def _mapping(name: str, value: object) -> Mapping:
    if value is None:
        return {}
    if not isinstance(value, Mapping):
        raise PlottingError(f"`{name}` must be a mapping label -> data; got {type(value).__name__}")
    return value


def _line(label: object, value: object) -> tuple[np.ndarray, np.ndarray]:
    try:
        lx, ly = (np.asarray(v, dtype=float) for v in value)
    except (TypeError, ValueError):
        raise PlottingError(f"`lines`[{label!r}] must be a pair (x_points, y_points); got {value!r}") from None
    if lx.shape != ly.shape:
        raise PlottingError(f"`lines`[{label!r}]: x and y points differ in shape, {lx.shape} and {ly.shape}")
    return lx, ly


def _draw_map(ax: Any, xs: np.ndarray, ys: np.ndarray, Z: np.ndarray, *, log: bool, zlabel: str,
              lines: Mapping[str, tuple[Sequence[float], Sequence[float]]] | None) -> None:
    """The colour map of ``Z`` (log or linear scale) with its colour bar and the ``lines``."""
    if log:
        _log_mesh(ax, xs, ys, Z, "viridis", zlabel)
    else:
        if not np.any(np.isfinite(Z)):
            raise PlottingError("`Z`: no finite value to draw")
        mesh = ax.pcolormesh(xs, ys, np.ma.masked_invalid(Z), cmap="viridis", shading="auto")
        ax.figure.colorbar(mesh, ax=ax, label=zlabel)
    for label, (lx, ly) in lines.items():
        ax.plot(lx, ly, "r-", lw=1.5, label=label)
    if lines:
        ax.legend(fontsize="small", loc="best")


def _kernel_values(kernel: Any, S1: np.ndarray, S2: np.ndarray, args: Sequence, kwargs: Mapping | None,
                   values: Mapping | None) -> np.ndarray:
    from .._program import Program

    if isinstance(kernel, Program):
        if list(kernel.outputs) != [2]:
            raise PlottingError(
                f"`kernel` must be the program of a second-order kernel (kernel_program(ode, 2)); "
                f"got one with outputs {list(kernel.outputs)}"
            )
        s1, s2, *params = kernel.inputs
        vals = dict(values or {})
        env: dict = {s1: S1, s2: S2}
        for p in params:
            key = p.name if p.name in vals else p
            if key not in vals:
                raise PlottingError(f"`values` must give every parameter of the kernel; missing {p.name!r}")
            try:
                env[p] = complex(vals.pop(key))
            except (TypeError, ValueError):
                raise PlottingError(f"`values[{p.name!r}]` must be a number") from None
        if vals:
            raise PlottingError(f"`values` has unknown parameter(s) {sorted(map(str, vals))}; the parameters are {[p.name for p in params]}")
        out = kernel.evaluate(env)[2]
        return np.broadcast_to(np.asarray(out, dtype=complex), S1.shape)
    if callable(kernel):
        if values is not None:
            raise PlottingError("`values` is for a kernel Program; pass a callable's parameters as `args`/`kwargs`")
        return np.broadcast_to(np.asarray(kernel(S1, S2, *args, **dict(kwargs or {})), dtype=complex), S1.shape)
    raise PlottingError(
        f"`kernel` must be a callable H2(s1, s2, ...) or a Program from kernel_program(ode, 2); got {type(kernel).__name__}"
    )


def kernel_map(
    kernel: Any,
    w1: Sequence[float],
    w2: Sequence[float] | None = None,
    *,
    args: Sequence[Any] = (),
    kwargs: Mapping[str, Any] | None = None,
    values: Mapping[str, float] | None = None,
    symmetric: bool = True,
    title: str | None = None,
    ax: Any = None,
):
    """``|H2(j w1, j w2)|`` on a grid of real frequencies, log colour scale.

    Parameters
    ----------
    kernel : callable or Program
        A generated (or :func:`~volterra_sym.codegen.compile_module`) module's ``H2``,
        called as ``kernel(s1, s2, *args, **kwargs)``; or
        ``volterra_sym._probing.kernel_program(ode, 2)`` with the parameter ``values``.
    w1, w2 : sequence of float
        Frequencies (rad/s; any sign); ``w2`` defaults to ``w1``.
    values : mapping, optional
        Parameter values by name, for a Program.
    symmetric : bool
        Average ``H2(s1, s2)`` and ``H2(s2, s1)``: the symmetric kernel (generated
        kernels are block kernels; both define the same operator).

    Returns
    -------
    fig, ax, mesh

    Raises
    ------
    PlottingError
        A bad argument, or a kernel that is zero everywhere on the grid (e.g. ``H2``
        of an odd system).
    """
    a = _vector("w1", w1)
    b = a if w2 is None else _vector("w2", w2)
    W1, W2 = np.meshgrid(a, b)
    S1, S2 = 1j * W1, 1j * W2
    H = _kernel_values(kernel, S1, S2, args, kwargs, values)
    if symmetric:
        H = 0.5 * (H + _kernel_values(kernel, S2, S1, args, kwargs, values))
    mag = np.abs(H)
    if not np.any(np.isfinite(mag) & (mag > 0)):
        raise PlottingError(
            "`kernel` is zero (or not finite) everywhere on the grid: nothing to draw (an even-order "
            "kernel of an odd system vanishes identically)"
        )
    fig, ax = _figure_axes(ax, (5.8, 4.8))
    mesh = _log_mesh(ax, a, b, mag, "magma", r"$|H_2(j\omega_1, j\omega_2)|$")
    ax.set_xlabel(r"$\omega_1$ (rad/s)")
    ax.set_ylabel(r"$\omega_2$ (rad/s)")
    ax.set_aspect("equal" if w2 is None else "auto")
    if title:
        ax.set_title(title)
    return fig, ax, mesh


def convergence_map(
    x: Sequence[float],
    y: Sequence[float],
    rho: Any,
    *,
    xlabel: str = "x",
    ylabel: str = "y",
    decades: float = 2.0,
    title: str | None = None,
    ax: Any = None,
):
    """The convergence indicator ``rho`` on a grid: below 1 the series converges.

    A diverging colour map centred on ``rho = 1`` (log scale, ``decades`` either
    side), the ``rho = 1`` contour in black, NaN points blank.

    Parameters
    ----------
    x, y : sequence of float
        The axes.
    rho : array_like, shape (len(y), len(x))
        E.g. a generated module's ``convergence(...)`` on the grid.
    decades : float
        Colour range ``10**-decades .. 10**decades`` (> 0).

    Returns
    -------
    fig, ax, mesh
    """
    xs, ys = _vector("x", x), _vector("y", y)
    R = _grid("rho", rho, (ys.size, xs.size))
    if isinstance(decades, bool) or not (isinstance(decades, (int, float, np.integer, np.floating)) and decades > 0):
        raise PlottingError(f"`decades` must be a positive number; got {decades!r}")
    if not np.any(np.isfinite(R) & (R > 0)):
        raise PlottingError("`rho`: no finite positive value to draw")
    pyplot()  # a clear error first if matplotlib is missing
    from matplotlib.colors import LogNorm

    fig, ax = _figure_axes(ax, (6.4, 4.6))
    norm = LogNorm(vmin=10.0 ** -decades, vmax=10.0**decades)
    mesh = ax.pcolormesh(xs, ys, np.ma.masked_invalid(np.where(R > 0, R, np.nan)), norm=norm,
                         cmap="RdBu_r", shading="auto")
    fig.colorbar(mesh, ax=ax, label=r"$\rho$ (< 1: the series converges)", extend="both")
    if np.nanmin(R) < 1 < np.nanmax(R):
        ax.contour(xs, ys, R, levels=[1.0], colors="k", linewidths=1.5)
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    return fig, ax, mesh
