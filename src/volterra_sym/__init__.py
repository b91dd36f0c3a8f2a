"""volterra_sym: exact frequency-domain descriptions of polynomial ODEs.

The public face is this package root, :mod:`volterra_sym.errors`,
:mod:`volterra_sym.codegen`, :mod:`volterra_sym.balance`, :mod:`volterra_sym.plotting`
and the generated modules :mod:`volterra_sym.generated`; modules whose names start
with ``_`` are internal. The path through the package:

* :class:`PolynomialODE` -- the ODE, parsed and validated once (``_model``);
* :func:`kernel_relation`, :func:`kernel` -- harmonic probing (``_probing``);
* :func:`harmonic_series`, :func:`harmonic_value` -- closed-form harmonic outputs
  ``c_n(m)`` for ``u = Q0 sin(Omega t)`` (``_harmonics``);
* :class:`PolynomialSystem`, :func:`system_kernel` -- systems of ``p`` coupled
  equations in ``q`` inputs (``_system``, ``_system_probing``);
* :func:`multitone_value`, :func:`periodic_response`, :func:`nofrf`,
  :func:`output_frequencies` -- multi-tone and periodic inputs, NOFRFs and the output
  frequency range (``_multitone``, ``_spectrum``, ``_nofrf``);
* :class:`Derivation` and :mod:`volterra_sym.codegen` -- ``generated/`` modules;
* :class:`HarmonicBalance`, :func:`simulate_ode`, :func:`sweep`,
  :func:`evaluate_chunked` -- references to check the series against and tools to
  evaluate it on large grids; :func:`set_progress` switches every progress bar.

Every input error is a :class:`VolterraError` (a ``ValueError``); the subclasses are in
:mod:`volterra_sym.errors`.

Conventions: ``u(t) = Q0 sin(Omega t)``; ``y(t) = sum_m c(m) exp(j m Omega t)``;
the amplitude of harmonic ``m >= 1`` is ``2 |c(m)|``.
"""

from .balance import HarmonicBalance, line_of_maxima
from ._chunked import evaluate_chunked
from ._derivation import Derivation
from ._equilibria import Equilibrium, about, equilibria, stability_condition
from ._progress import set_progress
from .errors import CodegenError, ModelError, NonPolynomialError, OrderError, VolterraError
from ._indicator import convergence_ratio
from ._harmonics import OMEGA, Q0, HarmonicSeries, brute_force_contribution, harmonic_program, harmonic_series, harmonic_value
from ._mhb import (
    BalancePoint,
    Bifurcation,
    FrequencyResponse,
    frequency_response,
    harmonic_balance,
    parameter_response,
    response_grid,
)
from ._model import Monomial, PolynomialODE, s_symbols
from ._probing import H, KernelRelation, kernel, kernel_program, kernel_relation, kernel_value, symmetrize
from ._multitone import MultitoneSeries, multitone_lines, multitone_program, multitone_series, multitone_value
from ._nofrf import NOFRF, band_lines, input_power_spectrum, nofrf
from ._simulate import SimulationResult, simulate_ode, simulate_second_order, simulate_system
from ._simulate_system import SystemSimulationResult
from ._spectrum import line_spectrum, output_frequencies, output_frequency_bands, periodic_response, sine_lines
from ._system import PolynomialSystem, SystemMonomial
from ._system_harmonics import (
    SystemHarmonicSeries,
    system_brute_force_value,
    system_harmonic_program,
    system_harmonic_series,
    system_harmonic_value,
)
from ._system_tones import system_multitone_lines, system_multitone_value, system_periodic_response
from ._system_probing import SystemKernelRelation, system_kernel, system_kernel_relation, system_kernel_value
from ._sweep import SweepResult, grid, sweep

__version__ = "0.1.0"

__all__ = [
    "H",
    "SweepResult",
    "convergence_ratio",
    "harmonic_balance",
    "frequency_response",
    "parameter_response",
    "response_grid",
    "FrequencyResponse",
    "BalancePoint",
    "Bifurcation",
    "PolynomialODE",
    "Derivation",
    "evaluate_chunked",
    "set_progress",
    "Monomial",
    "Equilibrium",
    "equilibria",
    "about",
    "stability_condition",
    "s_symbols",
    "KernelRelation",
    "kernel_relation",
    "kernel",
    "kernel_program",
    "kernel_value",
    "symmetrize",
    "HarmonicSeries",
    "harmonic_series",
    "harmonic_program",
    "harmonic_value",
    "brute_force_contribution",
    "HarmonicBalance",
    "line_of_maxima",
    "simulate_ode",
    "simulate_second_order",
    "simulate_system",
    "SimulationResult",
    "SystemSimulationResult",
    "PolynomialSystem",
    "SystemMonomial",
    "SystemKernelRelation",
    "system_kernel",
    "system_kernel_relation",
    "system_kernel_value",
    "SystemHarmonicSeries",
    "system_brute_force_value",
    "system_harmonic_program",
    "system_harmonic_series",
    "system_harmonic_value",
    "system_multitone_lines",
    "system_multitone_value",
    "system_periodic_response",
    "MultitoneSeries",
    "multitone_lines",
    "multitone_program",
    "multitone_series",
    "multitone_value",
    "periodic_response",
    "line_spectrum",
    "sine_lines",
    "output_frequencies",
    "output_frequency_bands",
    "NOFRF",
    "nofrf",
    "input_power_spectrum",
    "band_lines",
    "sweep",
    "grid",
    "OMEGA",
    "Q0",
    "VolterraError",
    "NonPolynomialError",
    "ModelError",
    "OrderError",
    "CodegenError",
]
