"""Parameter grids of frequency-response curves, through the sweep executors.

:func:`response_grid` traces one :func:`~._response.frequency_response` curve per point of a
parameter grid (``Q0`` and any parameter of the ODE, e.g. ``Q0 x zeta``) with
:func:`volterra_sym.sweep`, so the curves run serially, on local processes or on a
``dask.distributed`` cluster with no change to the call.

A curve carries its balance problem (compiled residual and Hill functions), which does not
pickle. The worker (:class:`CurveJob`, a picklable callable) returns the curve without it and
:func:`response_grid` attaches a problem built in the calling process from the same
arguments, so every result is a complete :class:`~._response.FrequencyResponse`
(``solutions_at`` works) equal to the one a serial loop of ``frequency_response`` returns.
"""

from __future__ import annotations

import dataclasses
from typing import Any, Mapping, Sequence

import sympy as sp

from ..errors import ModelError, SweepError, VolterraError
from .._model import PolynomialODE
from .._system import PolynomialSystem
from .._sweep import SweepResult, grid, sweep
from ._response import FrequencyResponse, _problem, frequency_response

__all__ = ["CurveJob", "response_grid"]

#: Options of :func:`~._response.frequency_response` a grid passes through to every curve.
CURVE_OPTIONS = ("step", "max_step", "min_step", "max_points", "odd")


def _name(key: object) -> str:
    return key.name if isinstance(key, sp.Symbol) else str(key)


@dataclasses.dataclass(frozen=True)
class CurveJob:
    """``job(point) -> FrequencyResponse`` without its balance problem (it pickles).

    ``point`` maps names to values: ``"Q0"`` (optional, else :attr:`Q0`) and ODE parameters,
    merged over :attr:`values`.
    """

    ode: PolynomialODE | PolynomialSystem
    Omega_range: tuple[float, float]
    Q0: float | None
    values: Mapping[str, float]
    H: int
    options: Mapping[str, Any]

    def merged(self, point: Mapping) -> tuple[dict[str, float], float]:
        """The ODE's values and the forcing amplitude at ``point``."""
        pt = {_name(k): v for k, v in point.items()}
        Q0 = pt.pop("Q0", self.Q0)
        return {**self.values, **pt}, Q0

    def __call__(self, point: Mapping) -> FrequencyResponse:
        values, Q0 = self.merged(point)
        curve = frequency_response(self.ode, values, self.Omega_range, Q0, H=self.H, **self.options)
        return dataclasses.replace(curve, _problem=None)

    def attach(self, curve: FrequencyResponse, point: Mapping) -> FrequencyResponse:
        """``curve`` with the balance problem of ``point`` built here (``solutions_at`` works)."""
        values, Q0 = self.merged(point)
        problem = _problem(self.ode, values, self.Omega_range[0], Q0, self.H, parameter="Omega",
                           odd=self.options.get("odd"))
        return dataclasses.replace(curve, _problem=problem)


def _points(values_grid: object) -> list[dict]:
    """A list of point mappings from a list of mappings or a mapping ``name -> axis``."""
    if isinstance(values_grid, Mapping):
        try:
            return grid(**{_name(k): v for k, v in values_grid.items()})
        except SweepError as exc:
            raise VolterraError(f"`values_grid`: {exc}") from None
    if isinstance(values_grid, (str, bytes)) or not isinstance(values_grid, Sequence) or not values_grid:
        raise VolterraError("`values_grid` must be a non-empty list of mappings name -> value "
                            "(e.g. volterra_sym.grid(Q0=[0.3, 0.5], zeta=[0.05, 0.1])) or a mapping "
                            f"name -> sequence of values; got {values_grid!r}")
    bad = [i for i, p in enumerate(values_grid) if not isinstance(p, Mapping)]
    if bad:
        raise VolterraError(f"`values_grid` entry {bad[0]} is not a mapping name -> value: {values_grid[bad[0]]!r}")
    for i, p in enumerate(values_grid):
        names = [_name(key) for key in p]
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            raise ModelError(f"`values_grid` entry {i} gives the parameter {twice[0]!r} twice (as a symbol and as a "
                             f"name); give it once")
    return [dict(p) for p in values_grid]


def response_grid(ode: PolynomialODE | PolynomialSystem, values_grid: Sequence[Mapping] | Mapping[str, Sequence],
                  Omega_range: tuple[float, float], Q0: float | None = None, *, values: Mapping | None = None,
                  H: int = 9, executor: Any = None, progress: bool | None = False, chunksize: int = 1,
                  max_workers: int | None = None, **options) -> SweepResult:
    """One frequency-response curve per grid point, through :func:`volterra_sym.sweep`.

    Parameters
    ----------
    ode : PolynomialODE or PolynomialSystem
        Any single polynomial ODE of the engine, or a system with one input (as
        :func:`volterra_sym.frequency_response` takes it).
    values_grid : list of mappings, or mapping name -> sequence
        The grid: points ``{"Q0": 0.3, "zeta": 0.1}`` (e.g. from :func:`volterra_sym.grid`), or
        axes ``{"Q0": [0.3, 0.5], "zeta": [0.05, 0.1]}`` whose Cartesian product (C order, the
        first axis slowest) is the grid. Keys: ``"Q0"`` and parameter names (or symbols).
    Omega_range : (float, float)
        Frequency range of every curve, ``0 < lo < hi``.
    Q0 : float, optional
        Forcing amplitude where a point does not give ``"Q0"``.
    values : mapping, optional
        Parameter values shared by every point (a point's own values take precedence).
    H : int
        Highest harmonic (default 9).
    executor, progress, chunksize, max_workers
        As in :func:`volterra_sym.sweep` (default executor: local processes; ``"serial"``; a
        ``concurrent.futures`` executor; a ``dask.distributed.Client``).
    **options
        ``step``, ``max_step``, ``min_step``, ``max_points``, ``odd`` of
        :func:`volterra_sym.frequency_response`.

    Returns
    -------
    SweepResult
        ``points`` the grid points, ``results`` the :class:`FrequencyResponse` curves in grid
        order (None where ``frequency_response`` raised; the error is in ``errors``).

    Raises
    ------
    VolterraError
        Bad ``values_grid``, ``values`` or an unknown option (the message names it); errors
        of a single curve are recorded per point, not raised.
    """
    bad = sorted(set(options) - set(CURVE_OPTIONS))
    if bad:
        raise VolterraError(f"unknown option(s) {', '.join(f'`{b}`' for b in bad)}; "
                            f"response_grid passes {', '.join(CURVE_OPTIONS)} to frequency_response")
    if values is not None and not isinstance(values, Mapping):
        raise VolterraError(f"`values` must be a mapping parameter name -> number; got {type(values).__name__}")
    if not isinstance(ode, (PolynomialODE, PolynomialSystem)):
        raise VolterraError(f"`ode` must be a PolynomialODE or a PolynomialSystem (one input); got {type(ode).__name__}")
    points = _points(values_grid)
    lacking = [i for i, p in enumerate(points) if Q0 is None and "Q0" not in {_name(key) for key in p}]
    if lacking:
        raise VolterraError(f"`Q0` is neither given nor a key of the grid point {points[lacking[0]]!r}; "
                            "give `Q0=` or put 'Q0' in `values_grid`")
    job = CurveJob(ode, Omega_range, Q0, {_name(k): v for k, v in (values or {}).items()}, H, dict(options))
    res = sweep(job, points, executor=executor, progress=progress, chunksize=chunksize, max_workers=max_workers,
                desc="response curves")
    res.results = [job.attach(r, p) if ok else r for r, p, ok in zip(res.results, points, res.ok)]
    return res
