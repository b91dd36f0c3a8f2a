"""Real roots of real polynomials at many points at once, and the choice of an observed branch.

Two solvers, both vectorised over any number of leading axes (no loop over points):

* :func:`cubic_real_roots` -- Blinn's homogeneous closed form for cubics (J. Blinn,
  "How to solve a cubic equation", IEEE CG&A 2006-2007), each root from its
  well-conditioned side, accurate when the leading coefficient vanishes; at a fold
  (double root) the count of real roots is decided to rounding.
* :func:`polynomial_real_roots` -- any degree, through ``numpy.linalg.eigvals`` on
  stacked companion matrices of the reversed polynomial (monic because the constant
  term is non-zero), a root being real when ``|Im| <= 1e-7 |root|``.

:func:`_companion_real_roots` (behind :func:`polynomial_real_roots`) and
:func:`_stable_branch` (behind :meth:`HarmonicBalance.amplitude`) are plain numpy
functions (``np`` their only global): generated modules include their source text
verbatim (:func:`volterra_sym.balance.balance_extra`), so a generated ``amplitude_hb``
runs the library's own solver and branch choice for every degree, while
:class:`~volterra_sym.balance.HarmonicBalance` prefers the closed form for a cubic.
NaN in gives NaN out.
"""

from __future__ import annotations

import numpy as np

__all__ = ["cubic_real_roots", "polynomial_real_roots", "BRANCHES"]

#: Branch choices of :func:`_stable_branch` (and of every ``amplitude`` built on it).
BRANCHES = ("max-stable", "min-stable", "unique-stable")


def _sort3(x0, x1, x2):
    """Ascending sort of three arrays with NaN last (a min/max network)."""
    a, b, c = (np.where(np.isfinite(v), v, np.inf) for v in (x0, x1, x2))
    a, b = np.minimum(a, b), np.maximum(a, b)
    b, c = np.minimum(b, c), np.maximum(b, c)
    a, b = np.minimum(a, b), np.maximum(a, b)
    out = np.stack([a, b, c], axis=-1)
    return np.where(np.isinf(out), np.nan, out)


def cubic_real_roots(c3, c2, c1, c0) -> np.ndarray:
    """Real roots of ``c3 x^3 + c2 x^2 + c1 x + c0``, vectorised (Blinn's homogeneous method).

    ``c3, c2, c1, c0`` (array_like, broadcast) are real; ``c3`` may vanish (the root at
    infinity is dropped). Returns shape ``(..., 3)``: the finite real roots ascending,
    NaN-padded; three when the discriminant is ``>= 0``, otherwise one.
    """
    cs = [np.asarray(v, dtype=float) for v in (c3, c2, c1, c0)]
    shape = np.broadcast_shapes(*(v.shape for v in cs))
    A, B, C, D = (np.broadcast_to(v, shape).reshape(-1) * f for v, f in zip(cs, (1.0, 1 / 3, 1 / 3, 1.0)))
    out = np.full((A.size, 3), np.nan)
    with np.errstate(all="ignore"):
        d1, d2, d3 = A * C - B * B, A * D - B * C, B * D - C * C
        disc = 4.0 * d1 * d3 - d2 * d2
        three = disc >= 0
        # each branch is evaluated on its own points only
        m = ~three
        A1, B1, C1, D1, e1, e2, e3, dc = A[m], B[m], C[m], D[m], d1[m], d2[m], d3[m], disc[m]
        # one real root: pick the better-conditioned side
        aside = B1 * B1 * B1 * D1 >= A1 * C1 * C1 * C1
        Cb = np.where(aside, e1, e3)
        Db = np.where(aside, -2.0 * B1 * e1 + A1 * e2, -D1 * e2 + 2.0 * C1 * e3)
        T0 = -np.copysign(np.abs(np.where(aside, A1, D1)) * np.sqrt(-dc), Db)
        T1 = -Db + T0
        p = np.cbrt(T1 / 2.0)
        q = np.where(T0 == T1, -p, -Cb / p)
        x1 = np.where(Cb <= 0, p + q, -Db / (p * p + q * q + Cb))
        out[m, 0] = np.where(aside, (x1 - B1) / A1, -D1 / (x1 + C1))
        # three real roots: largest from the A side, smallest from the D side, middle from both
        A3, B3, C3, D3, e1, e2, e3 = A[three], B[three], C[three], D[three], d1[three], d2[three], d3[three]
        sq = np.sqrt(disc[three])

        def side(lead, cbar, dbar):
            c = np.cos(np.abs(np.arctan2(lead * sq, -dbar)) / 3.0)  # angle in [0, pi/3]
            r = 2.0 * np.sqrt(np.maximum(-cbar, 0.0))
            return r * c, r * (-0.5 * c - 0.5 * np.sqrt(3.0 * np.maximum(1.0 - c * c, 0.0)))

        x1a, x3a = side(A3, e1, -2.0 * B3 * e1 + A3 * e2)
        xl, wl = np.where(x1a + x3a > 2.0 * B3, x1a, x3a) - B3, A3
        x1d, x3d = side(D3, e3, -D3 * e2 + 2.0 * C3 * e3)
        xs, ws = -D3, np.where(x1d + x3d < 2.0 * C3, x1d, x3d) + C3
        E, F, G = wl * ws, -xl * ws - wl * xs, xl * xs
        out[three] = _sort3(xl / wl, (C3 * F - B3 * G) / (-B3 * F + C3 * E), xs / ws)
        out[~np.isfinite(out)] = np.nan
    return out.reshape(*shape, 3)


def polynomial_real_roots(coeffs) -> np.ndarray:
    """Real roots of ``sum_i coeffs[..., i] x^i`` with ``coeffs[..., 0] != 0``, vectorised.

    Parameters
    ----------
    coeffs : array_like
        Real coefficients, constant term first, on the last axis (``n + 1`` of them).

    Returns
    -------
    numpy.ndarray
        Shape ``(..., n)``: finite non-zero real roots ascending, NaN-padded. Rows
        with ``coeffs[..., 0] == 0`` or a non-finite coefficient are all NaN.

    Notes
    -----
    Uses ``numpy.linalg.eigvals`` on stacked companion matrices of the reversed
    polynomial in ``1/x`` (see :func:`_companion_real_roots`), so a vanishing leading
    coefficient is harmless.
    """
    return _companion_real_roots(np.asarray(coeffs, dtype=float))


def _companion_real_roots(coeffs, real_tol=1e-7):
    """Real roots of ``sum_i coeffs[..., i] x^i``, from stacked companion matrices (numpy only).

    The reversed polynomial in ``y = 1/x`` is monic when the constant term is non-zero;
    its companion matrices, one per point, go to ``numpy.linalg.eigvals`` at once. A
    root is real when ``|Im y| <= real_tol |y|``. Rows with a zero constant term or a
    non-finite coefficient (NaN in) give all NaN (NaN out).

    Parameters
    ----------
    coeffs : numpy.ndarray
        Float coefficients, constant term first, on the last axis.
    real_tol : float, default 1e-7
        Relative tolerance on the imaginary part of a real root.

    Returns
    -------
    numpy.ndarray
        Shape ``(..., n)``: the finite non-zero real roots ascending, NaN-padded.
    """
    n = coeffs.shape[-1] - 1
    shape = coeffs.shape[:-1]
    flat = coeffs.reshape(-1, n + 1)
    bad = ~np.all(np.isfinite(flat), axis=-1) | (flat[:, 0] == 0)
    lead = np.where(bad, 1.0, flat[:, 0])
    comp = np.zeros((flat.shape[0], n, n))
    comp[:, 0, :] = -np.where(bad[:, None], 0.0, flat[:, 1:]) / lead[:, None]
    comp[:, np.arange(1, n), np.arange(n - 1)] = 1.0
    ev = np.linalg.eigvals(comp)  # roots of the reversed polynomial, y = 1/x
    with np.errstate(all="ignore"):
        real = (np.abs(ev.imag) <= real_tol * np.abs(ev)) & (ev.real != 0) & ~bad[:, None]
        x = np.where(real, 1.0 / ev.real, np.nan)
    return np.sort(x, axis=-1).reshape(*shape, n)


def _stable_branch(A, stable, branch):
    """The observed amplitude among roots ``A`` (last axis) under a stated branch choice (numpy only).

    Parameters
    ----------
    A : array_like
        Amplitudes, NaN-padded, roots on the last axis.
    stable : array_like of bool
        Same shape: True where the root is a stable periodic solution.
    branch : {"max-stable", "min-stable", "unique-stable"}
        Where several roots are stable, ``"max-stable"`` takes the largest,
        ``"min-stable"`` the smallest and ``"unique-stable"`` gives NaN. The caller
        checks ``branch`` (any other value is taken as ``"unique-stable"``).

    Returns
    -------
    numpy.ndarray
        The shape of ``A`` without its last axis; NaN where no root is stable.
    """
    n = stable.sum(axis=-1)
    if branch == "min-stable":
        return np.where(n > 0, np.min(np.where(stable, A, np.inf), axis=-1), np.nan)
    hi = np.where(n > 0, np.max(np.where(stable, A, -np.inf), axis=-1), np.nan)
    return hi if branch == "max-stable" else np.where(n == 1, hi, np.nan)
