"""The schedule: the tension on the line of maxima as a fast interpolant of the forcing frequency.

For each forcing frequency ``Omega`` of the paper's range the schedule holds the tension
that maximises

* the first-harmonic amplitude ``2|c(1)|`` of the joint, and, separately,
* the mean power transferred by the forcing, ``P = <I Q0 sin(Omega t) thetadot>
  = -I Q0 Omega Re c(1)`` (only the first harmonic of ``theta`` carries power for a
  sinusoidal forcing),

computed from the generated evaluators of ``volterra_sym.generated.compliant_joint``
(the Duffing model of the paper): the Volterra series (``amplitude``, ``harmonic`` at
order 21) where its convergence indicator ``rho`` is well below 1 (``rho < RHO_TRUST``),
and the single-harmonic balance (``amplitude_hb``) where the amplitude stays inside the
range where the cubic Taylor torque is within the paper's reference error ``r Delta F``
of the exact one (``A < theta_error(F)``, paper Fig. ErrorModel). In harmonic balance the
response is one sinusoid, so ``P = zeta I Omega^2 A^2 / 2`` and both objectives share
their maximiser. Each grid frequency carries its validity: ``"volterra"`` (series
converged; harmonic balance agrees too), ``"hb"`` (harmonic balance only) or
``"neither"``; and ``at_bound`` where the maximiser sits on the lowest tension (below
about 1 Hz the Table's heavily damped joint has no interior maximum: the amplitude keeps
growing as ``F -> 0``).

Branch: where the harmonic balance has several stable amplitudes (bistable), the
schedule targets the largest stable one (``branch="max-stable"``, the resonant branch);
``n_stable`` counts the stable roots over the tension search grid, and with the Table's
values it never exceeds 1 on the paper's range (no bistable point), so the target branch
is the unique one.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from volterra_sym.balance import line_of_maxima
from volterra_sym.errors import VolterraError
from volterra_sym.generated import compliant_joint as CJ

from .plant import F_MAX, TABLE, J

__all__ = ["RHO_TRUST", "F_MIN", "Schedule", "build_schedule"]

#: The Volterra series is trusted where its convergence indicator is below this.
RHO_TRUST = 0.5
#: Lowest tension searched (N): the evaluators need ``F > 0``.
F_MIN = 1e-4
_ORDER = 21


@dataclass(frozen=True)
class Schedule:
    """Line of maxima on a uniform frequency grid, with validity, as an interpolant.

    Attributes
    ----------
    f_hz : numpy.ndarray
        Uniform grid of ``Omega / 2 pi`` (Hz).
    F_amplitude, amplitude : numpy.ndarray
        Tension (N) maximising ``2|c(1)|`` and that amplitude (rad).
    F_power, power : numpy.ndarray
        Tension (N) maximising the mean transferred power and that power (W).
    F_hb : numpy.ndarray
        The harmonic-balance maximiser (N), for comparison.
    rho : numpy.ndarray
        Volterra convergence indicator at ``F_amplitude``.
    validity : numpy.ndarray of str
        ``"volterra"``, ``"hb"`` or ``"neither"`` per grid frequency.
    at_bound : numpy.ndarray of bool
        The maximiser sits on the lowest tension ``F_MIN`` (no interior maximum).
    n_stable : numpy.ndarray of int
        Largest number of stable harmonic-balance amplitudes over the tension grid.
    """

    f_hz: np.ndarray
    F_amplitude: np.ndarray
    amplitude: np.ndarray
    F_power: np.ndarray
    power: np.ndarray
    F_hb: np.ndarray
    rho: np.ndarray
    validity: np.ndarray
    at_bound: np.ndarray
    n_stable: np.ndarray

    def tension(self, f_hz, objective: str = "power") -> np.ndarray:
        """Scheduled tension (N) at ``f_hz`` (Hz) by linear interpolation, clamped to the grid."""
        table = self._table(objective, "F")
        return np.interp(f_hz, self.f_hz, table)

    def optimum(self, f_hz, objective: str = "power") -> np.ndarray:
        """Predicted optimal amplitude (rad) or power (W) at ``f_hz`` (Hz), interpolated."""
        return np.interp(f_hz, self.f_hz, self._table(objective, "value"))

    def validity_at(self, f_hz) -> np.ndarray:
        """Validity label of the nearest grid frequency."""
        idx = np.clip(np.rint((np.asarray(f_hz) - self.f_hz[0]) / (self.f_hz[1] - self.f_hz[0])), 0,
                      self.f_hz.size - 1).astype(int)
        return self.validity[idx]

    def _table(self, objective: str, what: str) -> np.ndarray:
        if objective == "power":
            return self.F_power if what == "F" else self.power
        if objective == "amplitude":
            return self.F_amplitude if what == "F" else self.amplitude
        raise VolterraError(f"`objective` must be 'power' or 'amplitude'; got {objective!r}")


def _volterra(F, Omega, what: str):
    """Volterra amplitude or power where the series is trusted (``rho < RHO_TRUST``), else nan."""
    with np.errstate(all="ignore"):
        rho = CJ.convergence(F, Omega)
        c1 = CJ.harmonic(F, Omega, order=_ORDER)
        value = 2 * np.abs(c1) if what == "amplitude" else -TABLE.I * TABLE.Q0 * Omega * c1.real
        return np.where(rho < RHO_TRUST, value, np.nan)


def _hb_amplitude(F, Omega):
    return CJ.amplitude_hb(F, Omega, branch="max-stable")


def build_schedule(f_range: tuple[float, float] = (0.05, 3.0), n: int = 60, *,
                   F_bounds: tuple[float, float] = (F_MIN, F_MAX), grid: int = 96) -> Schedule:
    """The line of maxima over ``f_range`` (Hz) on ``n`` uniform frequencies.

    Each maximiser is found by :func:`volterra_sym.balance.line_of_maxima` (a ``grid``-point
    tension scan refined by a bounded Brent search) on ``F_bounds`` (N).
    """
    lo, hi = (float(x) for x in f_range)
    if not (0 < lo < hi):
        raise VolterraError(f"`f_range` must be (lo, hi) with 0 < lo < hi (Hz); got {f_range!r}")
    if not (isinstance(n, int) and n >= 2):
        raise VolterraError(f"`n` must be an integer >= 2; got {n!r}")
    f = np.linspace(lo, hi, n)
    Om = 2 * np.pi * f
    with warnings.catch_warnings():  # Brent's parabolic steps meet the nan (untrusted) region as inf
        warnings.simplefilter("ignore", RuntimeWarning)
        hb = line_of_maxima(_hb_amplitude, Om, F_bounds, grid=grid)
        va = line_of_maxima(lambda F, W: _volterra(F, W, "amplitude"), Om, F_bounds, grid=grid)
        vp = line_of_maxima(lambda F, W: _volterra(F, W, "power"), Om, F_bounds, grid=grid)
    p_hb = TABLE.zeta * TABLE.I * Om**2 * hb.amplitude**2 / 2
    with np.errstate(invalid="ignore"):
        taylor_ok = hb.amplitude < J.theta_error(hb.control, TABLE)
    # the series' maximiser counts only if it is interior to the trusted region and agrees with HB
    volterra_ok = np.isfinite(va.control) & ~va.at_bound & (np.abs(va.control - hb.control) <= 0.02 * hb.control)
    validity = np.where(volterra_ok & taylor_ok, "volterra", np.where(taylor_ok, "hb", "neither"))
    use_v = validity == "volterra"
    rho = CJ.convergence(hb.control, Om)
    Fg = np.linspace(*F_bounds, grid)
    _, stable = CJ.amplitude_hb_roots(Fg[None, :], Om[:, None])
    return Schedule(
        f_hz=f,
        F_amplitude=np.where(use_v, va.control, hb.control),
        amplitude=np.where(use_v, va.amplitude, hb.amplitude),
        F_power=np.where(use_v & np.isfinite(vp.control), vp.control, hb.control),
        power=np.where(use_v & np.isfinite(vp.amplitude), vp.amplitude, p_hb),
        F_hb=hb.control,
        rho=rho,
        validity=validity,
        at_bound=hb.at_bound,
        n_stable=stable.sum(axis=-1).max(axis=-1),
    )
