"""Nonlinear output frequency response functions (NOFRFs) for a line input spectrum.

Lang & Billings (2005) write the order-``n`` output spectrum of a Volterra system as

.. math::

    Y_n(j\\omega) = G_n(j\\omega)\\, U_n(j\\omega), \\qquad
    U_n(j\\omega) = \\sum_{\\omega_1 + \\dots + \\omega_n = \\omega} \\prod_i U(j\\omega_i),

with ``U_n`` the spectrum of ``u(t)^n`` (the ``n``-fold convolution of the input
spectrum) and ``G_n`` the NOFRF: a one-dimensional function of frequency that
describes order ``n`` for the given input, ``G_n = Y_n/U_n`` where ``U_n != 0``;
the output is ``Y(j\\omega) = sum_n G_n(j\\omega) U_n(j\\omega)`` (Peng, Lang & Billings
2007 use them to see the whole frequency response of a nonlinear system).

Here the input is a finite **line** spectrum, ``u(t) = sum_l U(l) e^{j w(l) t}``, with
the conventions of :mod:`volterra_sym._spectrum`: a harmonic ``l`` is an integer (the
line at ``l Omega`` of a periodic input; a band-limited continuous spectrum sampled
on a grid of spacing ``Omega`` is of this kind) or a multi-index (incommensurate
tones). ``Y_n`` comes from the one recursion (:func:`~volterra_sym._spectrum.line_spectrum`),
``U_n`` from repeated convolution of the lines. Both are exact for the line input;
for a continuous spectrum sampled on a grid the lines are those of the periodic
signal of period ``2 pi/Omega`` whose spectrum the samples are (the discretisation
is the input's, not the method's).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import sympy as sp

from ._convolution import Harmonic, add_harmonics
from ._indicator import orders_convergence
from ._model import PolynomialODE
from ._probing import check_ode, check_order
from ._validation import MAX_ORDER
from ._spectrum import _closed_lines, line_spectrum
from .errors import VolterraError

__all__ = ["NOFRF", "band_lines", "input_power_spectrum", "nofrf"]

#: ``U_n(m)`` counts as zero (no NOFRF there) below this fraction of ``max_m |U_n(m)|``.
ZERO_FRACTION = 1e-13


def input_power_spectrum(lines: Mapping[Harmonic, complex], n: int) -> dict[Harmonic, complex]:
    """``U_n``: the line spectrum of ``u(t)^n``, ``m -> sum_{l_1+..+l_n = m} prod_i U(l_i)``.

    ``lines`` maps the input harmonics to their amplitudes (the negative lines default
    to the conjugates: a real input); computed by ``n - 1`` convolutions of the lines.
    """
    n = check_order(n, "n")
    U = _closed_lines(lines, "lines")
    power = dict(U)
    for _ in range(n - 1):
        nxt: dict[Harmonic, complex] = {}
        for a, va in power.items():
            for b, vb in U.items():
                key = add_harmonics(a, b)
                nxt[key] = nxt.get(key, 0j) + va * vb
        power = nxt
    return power


def band_lines(density, band: tuple[float, float], spacing: float) -> dict[int, complex]:
    """Lines sampling a band-limited continuous input spectrum on a grid: ``r -> U(j r dw) dw/(2 pi)``.

    ``u(t) = (1/2 pi) int U(jw) e^{jwt} dw`` with ``U`` supported on ``a <= |w| <= b``
    (``density(w)`` gives ``U(jw)`` for ``w > 0``; ``U(-jw) = conj U(jw)``) is replaced by
    the periodic input of period ``2 pi/dw`` whose lines are those samples (a Riemann
    sum of the inversion integral). ``a`` and ``b`` must lie on the grid. The NOFRFs of
    the lines are ratios of the same Riemann sums of ``Y_n`` and ``U_n``, so they tend to
    the continuous ``G_n(jw)`` as ``dw -> 0`` (at ``w`` on the grid); for a density that
    vanishes with its first derivative at the band edges the error falls like ``dw^4``
    (Euler-Maclaurin; measured in ``tests/test_nofrf.py``).
    """
    try:
        lo, hi, dw = float(band[0]), float(band[1]), float(spacing)
    except (TypeError, ValueError, IndexError):
        raise VolterraError(f"`band` must be a pair (a, b), 0 < a < b, and `spacing` a positive number; "
                            f"got {band!r}, {spacing!r}") from None
    if not (0 < lo < hi and dw > 0):
        raise VolterraError(f"`band` must be a pair (a, b), 0 < a < b, and `spacing` a positive number; "
                            f"got {band!r}, {spacing!r}")
    r0, r1 = lo / dw, hi / dw
    if abs(r0 - round(r0)) > 1e-9 * r1 or abs(r1 - round(r1)) > 1e-9 * r1:
        raise VolterraError(f"the band edges {band!r} must be multiples of `spacing` = {dw!r}")
    rs = np.arange(round(r0), round(r1) + 1)
    values = np.asarray(density(rs * dw), dtype=complex) * dw / (2 * np.pi)
    return {int(r): complex(v) for r, v in zip(rs, values)}


class NOFRF:
    """The NOFRFs ``G_n`` of a model for one line input spectrum, orders ``1..order``.

    Create with :func:`nofrf`. Dictionaries are keyed by harmonic ``m`` (frequency
    ``w(m)``: ``m Omega`` or ``m.Omega``).

    Attributes
    ----------
    U : dict
        ``n -> {m: U_n(m)}``, the spectrum of ``u^n`` (:func:`input_power_spectrum`).
    Y : dict
        ``n -> {m: Y_n(m)}``, the order-``n`` output spectrum (the recursion); the lines
        of order ``n`` that are structurally zero are absent.
    G : dict
        ``n -> {m: G_n(m) = Y_n(m)/U_n(m)}`` wherever ``|U_n(m)|`` exceeds
        ``ZERO_FRACTION * max |U_n|``.
    """

    def __init__(self, U: dict, Y: dict, Omega, order: int) -> None:
        self.U, self.Y, self.Omega, self.order = U, Y, Omega, order
        self.G: dict[int, dict[Harmonic, complex]] = {}
        for n in range(1, order + 1):
            top = max((abs(v) for v in U[n].values()), default=0.0)
            self.G[n] = {m: Y[n].get(m, 0j) / u for m, u in U[n].items() if abs(u) > ZERO_FRACTION * top}

    def __repr__(self) -> str:
        lines = sum(len(g) for g in self.G.values())
        return f"NOFRF(order={self.order}, {lines} (n, m) values of G_n, Omega={self.Omega!r})"

    def frequency(self, m: Harmonic) -> float:
        """``w(m)``: ``m Omega`` (integer harmonics) or ``m.Omega`` (tones)."""
        return float(np.dot(m, self.Omega)) if isinstance(m, tuple) else m * float(self.Omega)

    def output(self, m: Harmonic, order: int | None = None) -> complex:
        """``Y(m) = sum_{n <= order} G_n(m) U_n(m)`` (default: every order)."""
        order = self.order if order is None else check_order(order, "order", self.order)
        return sum((self.G[n][m] * self.U[n][m] for n in range(1, order + 1) if m in self.G[n]), 0j)

    def convergence(self) -> float:
        """Estimated ``1 / R`` of the series in the input's scale, from every line and order of ``Y``.

        The lines share one radius of convergence; the estimate is
        :func:`~volterra_sym._indicator.orders_convergence` of ``Y`` (below 0.5 trust the
        truncation at ``order``, at or above 1 the series diverges).
        """
        return orders_convergence(self.Y)

    def unresolved(self) -> dict[int, dict[Harmonic, complex]]:
        """``n -> {m: Y_n(m)}`` where ``Y_n != 0`` but ``U_n`` vanishes (no NOFRF describes it)."""
        return {n: {m: y for m, y in self.Y[n].items() if m not in self.G[n] and y != 0} for n in self.Y}

    def table(self, n: int, harmonics) -> np.ndarray:
        """``G_n`` on the given harmonics as a complex array (nan where undefined)."""
        n = check_order(n, "n", self.order)
        return np.array([self.G[n].get(m, np.nan + 0j) for m in harmonics], dtype=complex)


def nofrf(
    ode: PolynomialODE,
    Omega,
    lines: Mapping[Harmonic, complex],
    values: Mapping[sp.Symbol | str, float],
    *,
    order: int,
) -> NOFRF:
    """NOFRFs ``G_n = Y_n/U_n``, ``n <= order``, of ``ode`` for the line input ``lines``.

    Parameters
    ----------
    ode : PolynomialODE
    Omega : float or sequence of float
        The grid spacing (integer harmonics) or one frequency per tone (multi-indices).
    lines : mapping
        Harmonic -> complex amplitude ``U(l)`` of ``e^{j w(l) t}`` (negative lines default
        to the conjugates), e.g. :func:`~volterra_sym._spectrum.sine_lines`.
    values : mapping
        Real parameter values.
    order : int
        Highest order.
    """
    ode = check_ode(ode)
    order = check_order(order, "order", maximum=MAX_ORDER)
    c = line_spectrum(ode, Omega, lines, values, order=order)
    Y = {n: {} for n in range(1, order + 1)}
    for (n, m), v in c.items():
        Y[n][m] = v
    U = {n: input_power_spectrum(lines, n) for n in range(1, order + 1)}
    return NOFRF(U, Y, Omega, order)
