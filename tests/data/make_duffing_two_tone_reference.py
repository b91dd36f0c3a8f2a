"""Converged simulations of the two-tone quadratic-cubic Duffing oscillator (issue 13, item 5).

``y'' + zeta y' + k y + b y**2 + a y**3 = Q1 sin(Omega1 t + phi1) + Q2 sin(Omega2 t + phi2)``
with commensurate tones ``Omega1 = p Omega0``, ``Omega2 = q Omega0`` (``p/q = 7/11``): the
steady response has period ``2 pi / Omega0`` and the line ``m = (m1, m2)`` is the Fourier
coefficient of harmonic ``p m1 + q m2`` of ``Omega0`` (no two lines with ``|m1| + |m2| <= 7``
share one). The tone amplitudes are scaled by ``SCALINGS`` (for the truncation-error
powers). Writes ``duffing_two_tone_reference.npz`` next to this file; run it from the
project root with ``PYTHONPATH=src python tests/data/make_duffing_two_tone_reference.py``
(about a minute). ``tests/test_generated_duffing_two_tone.py`` reads the cache.
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np

from volterra_sym._simulate import simulate_system

OUT = Path(__file__).with_name("duffing_two_tone_reference.npz")

#: the tones: Omega_k = P[k] * OMEGA0
OMEGA0, P = 0.1, (7, 11)
PARAMS = {"k": 1.0, "zeta": 0.3, "a": 0.5, "b": 0.3}
AMPLITUDES = (0.12, 0.10)
PHASES = (0.4, -0.9)
SCALINGS = (1.0, 0.7, 0.5, 0.35, 0.2)
#: harmonics of OMEGA0 kept (every line of order <= 7 sits at most at 7 * 11 = 77)
HARMONICS = 80
SAMPLES = 512


def rhs(t: float, x, k: float, zeta: float, a: float, b: float, q1: float, q2: float) -> tuple[float, float]:
    """The oscillator as a first-order system, forced by the two tones."""
    y, v = x
    u = q1 * math.sin(P[0] * OMEGA0 * t + PHASES[0]) + q2 * math.sin(P[1] * OMEGA0 * t + PHASES[1])
    return v, u - zeta * v - k * y - b * y * y - a * y * y * y


def simulate(scale: float) -> np.ndarray:
    """Fourier coefficients ``c_h``, ``h = 0..HARMONICS``, of the converged response at ``scale``."""
    p = PARAMS
    args = (p["k"], p["zeta"], p["a"], p["b"], scale * AMPLITUDES[0], scale * AMPLITUDES[1])
    res = simulate_system(rhs, 2, OMEGA0, decay_rate=p["zeta"] / 2, args=args, harmonics=HARMONICS,
                          samples_per_period=SAMPLES, fourier_periods=2)
    if not res.ok:
        raise RuntimeError(f"simulation at scale {scale} failed: {res.reason}")
    return np.asarray(res.c)


def main() -> None:
    t0 = time.perf_counter()
    c = np.array([simulate(s) for s in SCALINGS])
    np.savez(OUT, c=c, omega0=OMEGA0, p=np.array(P), amplitudes=np.array(AMPLITUDES), phases=np.array(PHASES),
             scalings=np.array(SCALINGS), params_names=np.array(list(PARAMS)), params=np.array(list(PARAMS.values())))
    print(f"wrote {OUT} ({len(SCALINGS)} simulations, {time.perf_counter() - t0:.1f} s)")


if __name__ == "__main__":
    main()
