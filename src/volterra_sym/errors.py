"""The one error family of volterra_sym.

Every error a user can trigger with bad input is a :class:`VolterraError`, a
``ValueError`` subclass, whose message names the offending term or argument (in
backticks) and says what would work. Each part of the package raises its own
subclass, all defined here. (Generated modules carry their own ``ArgumentError``,
also a ``ValueError``: they import numpy only.)

* :class:`NonPolynomialError`: a term that is not polynomial in the output and input;
* :class:`ModelError`: a polynomial ODE with no Volterra series as written;
* :class:`OrderError`: an order, harmonic or integer argument out of range;
* :class:`CodegenError`: a derivation or expression that cannot become code;
* :class:`SimulationError`: simulation arguments that cannot work;
* :class:`SweepError`: sweep arguments that cannot work;
* :class:`ChunkError`: bad arguments of ``evaluate_chunked``;
* :class:`ProgressError`: a progress setting that is not accepted;
* :class:`PlottingError`: a bad argument of a plot helper;
* :class:`MissingDependencyError`: an optional dependency that is not installed.
"""

from __future__ import annotations

__all__ = [
    "VolterraError",
    "NonPolynomialError",
    "ModelError",
    "OrderError",
    "CodegenError",
    "SimulationError",
    "SweepError",
    "ChunkError",
    "ProgressError",
    "PlottingError",
    "MissingDependencyError",
]


class VolterraError(ValueError):
    """Base class of every input error raised by volterra_sym."""


class NonPolynomialError(VolterraError):
    """A term of the ODE is not polynomial in the output, the input and their derivatives."""


class ModelError(VolterraError):
    """The ODE is polynomial but has no Volterra series about its equilibrium as written."""


class OrderError(VolterraError):
    """An order, harmonic or other integer argument is out of range."""


class CodegenError(VolterraError):
    """An expression or derivation cannot be turned into code."""


class SimulationError(VolterraError):
    """A simulation was asked for with arguments that cannot work."""


class SweepError(VolterraError):
    """A sweep was asked for with arguments that cannot work."""


class ChunkError(VolterraError):
    """Bad arguments of :func:`~volterra_sym.evaluate_chunked`; the message names the argument."""


class ProgressError(VolterraError):
    """A progress setting is not one of the accepted values."""


class PlottingError(VolterraError):
    """An argument of a plot helper is invalid; the message names it."""


class MissingDependencyError(VolterraError, ImportError):
    """An optional dependency (matplotlib, tqdm, numba, dask) is not installed."""
