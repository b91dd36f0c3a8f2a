"""The conventions, stated once (``volterra_sym._harmonics`` docstring, README) and tested here.

* ``u(t) = Q0 sin(Omega t) = sum_{k=+-1} U_k e^{j k Omega t}``, ``U_{+-1} = -+ j Q0/2``.
* ``y(t) = sum_m c(m) e^{j m Omega t}``, ``c(-m) = conj c(m)`` for real parameters.
* The amplitude of harmonic ``m >= 1`` is ``2 |c(m)|``; ``c(0)`` is the static offset.
* The paper's ``Y(Omega)`` (coefficient of ``delta(omega - Omega)``) is ``(-1)^n 2 pi c_n(1)`` per
  order (``tests/test_paper_equations.py``).
"""

from __future__ import annotations

import numpy as np

from conftest import helmholtz
from volterra_sym import Q0, harmonic_value, simulate
from volterra_sym._harmonics import _input_coeff


def test_input_coefficients_are_the_fourier_coefficients_of_sine():
    n = 64
    t = np.arange(n) * 2 * np.pi / n
    fft = np.fft.fft(0.3 * np.sin(t)) / n  # x(t) = sum_k X_k e^{j k t}
    np.testing.assert_allclose(fft[1], complex(_input_coeff(1).subs(Q0, 0.3)), rtol=1e-13, atol=1e-15)
    np.testing.assert_allclose(fft[-1], complex(_input_coeff(-1).subs(Q0, 0.3)), rtol=1e-13, atol=1e-15)


def test_output_is_sum_of_c_m_exponentials_and_amplitude_is_twice_modulus():
    """Reconstruct y(t) from c(-3..3) and compare with a converged simulation of the waveform."""
    ode = helmholtz()
    vals = {"k": 1.0, "zeta": 0.3, "b": 0.5}
    Om, q = 0.8, 0.05
    c = {m: harmonic_value(ode, vals, Om, q, m=m, order=10) for m in range(0, 4)}
    np.testing.assert_allclose(
        harmonic_value(ode, vals, Om, q, m=-1, order=10), np.conj(c[1]), rtol=1e-14, atol=0
    )
    sim = simulate(ode, vals, Om, q, method="converged", harmonics=3)
    assert sim.ok, sim.reason
    for m in range(0, 4):
        np.testing.assert_allclose(sim.harmonic(m), c[m], rtol=1e-6, atol=1e-11 * abs(c[1]))
    t = np.linspace(0, 2 * np.pi / Om, 9)
    y_series = sum((c[m] * np.exp(1j * m * Om * t) + (np.conj(c[m]) * np.exp(-1j * m * Om * t) if m else 0)) for m in c)
    y_sim = sum((sim.harmonic(m) * np.exp(1j * m * Om * t) + (np.conj(sim.harmonic(m)) * np.exp(-1j * m * Om * t) if m else 0)) for m in c)
    np.testing.assert_allclose(y_series.imag, 0, atol=1e-15)
    np.testing.assert_allclose(y_series.real, y_sim.real, rtol=0, atol=1e-6 * abs(c[1]))
    np.testing.assert_allclose(sim.amplitude, 2 * abs(c[1]), rtol=1e-6, atol=0)
