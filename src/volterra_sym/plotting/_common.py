"""Shared pieces of the plot helpers: errors, the lazy pyplot import, argument checks."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import MissingDependencyError, PlottingError


def pyplot():
    """``matplotlib.pyplot``, imported on first use.

    Raises
    ------
    MissingDependencyError
        matplotlib is not installed.
    """
    try:
        import matplotlib.pyplot as plt
    except ImportError as exc:
        raise MissingDependencyError(
            f"the plot helpers need matplotlib ({exc}); install it with "
            f"pip install 'volterra-sym[plot]' (or pip install matplotlib)"
        ) from None
    return plt


# ------------------------------------------------------------------ checks
def _vector(name: str, x: object, *, positive: bool = False) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        raise PlottingError(f"`{name}` must be a 1-D array of real numbers; got {type(x).__name__}") from None
    if arr.ndim != 1 or arr.size < 2:
        raise PlottingError(f"`{name}` must be a 1-D array of at least 2 values; got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise PlottingError(f"`{name}` must be finite; got non-finite values")
    if positive and np.any(arr <= 0):
        raise PlottingError(f"`{name}` must be > 0; got a minimum of {float(arr.min())!r}")
    return arr


def _grid(name: str, Z: object, shape: tuple[int, int]) -> np.ndarray:
    try:
        arr = np.asarray(Z, dtype=float)
    except (TypeError, ValueError):
        raise PlottingError(f"`{name}` must be a real 2-D array; got {type(Z).__name__}") from None
    if arr.shape != shape:
        raise PlottingError(
            f"`{name}` must have shape (len(y), len(x)) = {shape}; got {arr.shape} "
            f"(evaluate on np.meshgrid(x, y) or broadcast x[None, :] with y[:, None])"
        )
    return arr


def _figure_axes(ax: Any, figsize: tuple[float, float]):
    if ax is None:
        fig, ax = pyplot().subplots(figsize=figsize, layout="constrained")
        return fig, ax
    if not hasattr(ax, "plot") or not hasattr(ax, "figure"):
        raise PlottingError(f"`ax` must be a matplotlib Axes or None; got {type(ax).__name__}")
    return ax.figure, ax


def _colors(n: int) -> list:
    cmap = pyplot().get_cmap("viridis")
    return [cmap(v) for v in np.linspace(0.0, 0.85, max(n, 1))]


def _callable(name: str, fn: object) -> None:
    if fn is not None and not callable(fn):
        raise PlottingError(f"`{name}` must be a callable or None; got {type(fn).__name__}")


def _log_mesh(ax, x, y, Z, cmap, label, norm=None):
    pyplot()  # a clear error first if matplotlib is missing
    from matplotlib.colors import LogNorm

    finite = Z[np.isfinite(Z) & (Z > 0)]
    if finite.size == 0:
        raise PlottingError(f"{label}: no finite positive value to draw")
    if norm is None:
        norm = LogNorm(vmin=finite.min(), vmax=finite.max())
    mesh = ax.pcolormesh(x, y, np.ma.masked_invalid(np.where(Z > 0, Z, np.nan)), norm=norm,
                         cmap=cmap, shading="auto")
    ax.figure.colorbar(mesh, ax=ax, label=label)
    return mesh
