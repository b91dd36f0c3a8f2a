"""The exact torque by multi-harmonic balance: an odd polynomial fitted to Eq. Torque.

The exact torque is not a polynomial, so the balance cannot take it as it is; its Taylor
series converges only for ``|theta| < 0.313`` rad (:func:`paper.joint.taylor_radius`) and
converges slowly near there. A least-squares odd polynomial on Chebyshev nodes of
``[-theta_max, theta_max]`` converges geometrically instead (the torque is analytic on the
interval), so with degree 13 it matches the exact torque to about 1e-5 (relative) on
``|theta| <= 0.4`` rad, and the balance of

``theta'' + zeta theta' + sum_(n odd) g_n theta^n = Q0 sin(Omega t)``

(:func:`fit_ode`) is the exact joint's response to that accuracy wherever the response stays
inside the fitted range (:func:`fit_curve` reports the largest ``|theta(t)|``).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import sympy as sp

from volterra_sym import FrequencyResponse, PolynomialODE, frequency_response
from volterra_sym.errors import VolterraError

from paper import joint

__all__ = ["DEGREE", "THETA_MAX", "TorqueFit", "fit_ode", "torque_fit", "fit_curve", "peak_deflection"]

DEGREE = 13  #: odd degree of the fitted torque
THETA_MAX = 0.4  #: fitted range ``|theta| <= THETA_MAX`` (rad)


@functools.lru_cache(maxsize=4)
def fit_ode(degree: int = DEGREE) -> PolynomialODE:
    """``theta'' + zeta theta' + sum_(n odd <= degree) g_n theta^n = u`` (parameters ``zeta, g1, g3, ...``)."""
    if not isinstance(degree, int) or degree < 3 or degree % 2 == 0:
        raise VolterraError(f"`degree` must be an odd integer >= 3; got {degree!r}")
    t = sp.Symbol("t")
    y, u = sp.Function("y")(t), sp.Function("u")(t)
    g = {n: sp.Symbol(f"g{n}") for n in range(1, degree + 1, 2)}
    return PolynomialODE(y.diff(t, 2) + sp.Symbol("zeta") * y.diff(t) + sum(c * y**n for n, c in g.items()) - u, y, u)


@dataclass(frozen=True)
class TorqueFit:
    """The fitted ``tau(theta, F)/I = sum g_n theta^n`` and its largest relative error on the range."""

    F: float
    coefficients: dict[str, float]  #: ``"g1", "g3", ...`` (1/s^2 per rad^n)
    max_rel_error: float  #: ``max |fit - tau/I| / max |tau/I|`` over ``|theta| <= theta_max``
    theta_max: float


def torque_fit(F: float, params: joint.JointParameters = joint.TABLE, *, degree: int = DEGREE,
               theta_max: float = THETA_MAX) -> TorqueFit:
    """Least-squares odd polynomial of ``tau(theta, F)/I`` on 400 Chebyshev nodes of ``[-theta_max, theta_max]``."""
    if not (0 < theta_max < np.pi):
        raise VolterraError(f"`theta_max` must lie in (0, pi) rad; got {theta_max!r}")
    fit_ode(degree)  # validates `degree`
    powers = np.arange(1, degree + 1, 2)
    nodes = theta_max * np.cos(np.pi * (np.arange(400) + 0.5) / 400)
    coef, *_ = np.linalg.lstsq(nodes[:, None] ** powers, joint.torque(nodes, F, params) / params.I, rcond=None)
    th = np.linspace(-theta_max, theta_max, 4001)
    exact = joint.torque(th, F, params) / params.I
    err = float(np.max(np.abs((th[:, None] ** powers) @ coef - exact)) / np.max(np.abs(exact)))
    return TorqueFit(float(F), {f"g{n}": float(c) for n, c in zip(powers, coef)}, err, float(theta_max))


def peak_deflection(curve: FrequencyResponse, samples: int = 64) -> float:
    """Largest ``|theta(t)|`` over one period, over every point of ``curve``."""
    m = np.arange(curve.coefficients.shape[1])
    phase = np.exp(1j * np.outer(m, 2 * np.pi * np.arange(samples) / samples))  # (H + 1, samples)
    c = curve.coefficients
    y = c[:, :1].real + 2 * (c[:, 1:] @ phase[1:]).real
    return float(np.max(np.abs(y)))


def fit_curve(F: float, params: joint.JointParameters, f_range_hz: tuple[float, float], *, H: int = 15,
              degree: int = DEGREE) -> tuple[FrequencyResponse, TorqueFit, float]:
    """The balance curve of the fitted exact torque over ``f_range_hz``; the fit; the largest ``|theta(t)|``.

    The range should start where the response is small enough for Newton from the linear response.
    """
    fit = torque_fit(F, params, degree=degree)
    curve = frequency_response(fit_ode(degree), {"zeta": params.zeta, **fit.coefficients},
                               tuple(2 * np.pi * np.asarray(f_range_hz, dtype=float)), params.Q0, H=H)
    return curve, fit, peak_deflection(curve)
