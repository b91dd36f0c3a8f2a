"""The convergence indicator: ``Q0 / R`` from every available order of every line of the series.

One radius for every line (issue 24)
------------------------------------
The radius of convergence is a property of the response ``y(t) = sum_n y_n(t)`` as a
power series in the scale of the forcing, not of one line: every line ``c(m)`` (every
harmonic, intermodulation product and output) is a coefficient of it and has the same
radius, short of an exact cancellation. A generated module's ``convergence`` (and
:func:`orders_convergence` for the engine's ``periodic_response`` and ``NOFRF``) is
therefore one number per point, :func:`series_convergence`: :func:`convergence_ratio`
of the norms ``s_n = sum_m |c_n(m)|``. A line's own reading sees only its own orders:
the line ``(3, -1)`` of a two-tone quadratic-cubic oscillator (orders 4 and 6 up to
order 7) read 0.37 where its order-7 value is 49 % off and the series diverges
(the norms read 1.5); lines first reached at order 2 or more read 10-2000 where the
series plainly converges, and an identically zero output read ``inf``.

What it estimates
-----------------
For ``u = Q0 sin(Omega t)`` each contribution scales as ``c_n(m) = a_n Q0**n`` (``a_n``
depends on ``Omega`` and the parameters only), so ``c(m) = sum_n a_n Q0**n`` is a power
series in ``Q0``. Its radius of convergence ``R`` is set by the nearest singularity of
the small-amplitude response in the complex ``Q0`` plane (on the real axis: the fold
that ends the small-amplitude branch). By Cauchy-Hadamard,
``Q0 / R = limsup_n |c_n(m)| ** (1/n)``, and for any fixed order ``i``

    ``r_ij = (|c_j(m)| / |c_i(m)|) ** (1 / (j - i))  ->  Q0 / R``   as ``j -> oo``.

:func:`convergence_ratio` returns a finite-order estimate of ``Q0 / R``: below 1 the
series converges (the truncation error falls like ``(Q0/R)**order``); at or above 1
it diverges and no truncation of it can be trusted.

The estimator: the largest ratio from the lowest order and the first of each parity
-----------------------------------------------------------------------------------
With ``n_0 < n_1 < ... < n_K`` the structurally nonzero orders ``<= N`` (``N`` the
rows of ``c``), the estimate is

    ``rho = max { r_ij : i in (n_0, e, o), j > i }``,

with ``e`` and ``o`` the first even and odd order after ``n_0`` nonzero *at the point*,
each compared with the later orders of its own parity only (``r_{n_0 j}`` with all).
For a series of one parity (a symmetric nonlinearity, ``c(1)`` of any single-tone
oscillator) that is ``i in (n_0, n_1)``, the indicator of issue 11. Odd and even
orders come from different monomials (in the quadratic+cubic case the even ones carry
a factor ``b``): an even anchor compared with odd orders reads ``~ 1 / b`` when ``b``
is small, and a vanishing order at the point (``b = 0``) passes the anchor on instead
of making the estimate ``inf``.

Why this one, and not the alternatives:

* Every available order enters, as a numerator; an *accidentally small* order ``j``
  (a near-cancellation inside ``c_j``: in the quadratic+cubic case of issue 11,
  ``|c_7(1)| = 1.5e-6`` at ``Q0 = 1`` is below ``|c_9(1)| = 2.7e-6``) lowers only its
  own candidate, which the maximum ignores. The two-order ratio ``r_{n_{K-1} n_K}`` (the previous indicator)
  is exactly such a candidate when ``n_K`` or ``n_{K-1}`` dips, and said 0.35 ("trust
  it") where the truncation at order 7 is 2.8x off (``Omega = 1.7, Q0 = 5.7``).
* The *denominators* are the two lowest orders only. The lowest is the linear
  response (a single product of ``H1`` values, never a cancellation); the next is the
  first nonlinear correction (a sum of a few products). Higher orders are sums of many
  products and do dip, and a dip in a denominator inflates a ratio without bound: the
  maximum over *all* pairs reads 1.34 at ``Q0 = 1`` of the same case, where the series
  converges to 1e-7 (so it is useless), and a least-squares root test (the slope of
  ``log|c_n|`` against ``n``) is dragged down by a late dip and by the large linear
  term (0.85 at order 7 for the case above, where the truth is about 2: the fold that
  ends the small-amplitude branch is near ``Q0 = 2.9``).
* Anchoring at ``n_1`` as well as ``n_0`` makes it conservative: the linear term is
  usually far *above* the asymptotic envelope ``|c_n| ~ K n**-alpha (Q0/R)**n`` (the
  linear response dominates), which biases ``r_{n_0 j}`` low (0.68x the truth in the
  quoted case); ``r_{n_1 j}`` is not biased that way (1.16x). An accidentally small
  ``c_{n_1}`` makes the estimate larger, never smaller: the safe side.
* Domb-Sykes (extrapolating consecutive ratios in ``1/n``) needs regular consecutive
  ratios; with complex-conjugate singularities and five or six nonzero orders they
  oscillate, and one dip breaks the extrapolation.

What is left is the algebraic prefactor ``n**-alpha`` (a fold is a square-root branch
point, ``alpha = 3/2`` in ``Q0**2``), which biases every finite-order estimate low by
``(n_1/j)**(alpha/(j - n_1))``; the advice "below 0.5: trust the truncation" carries
that margin. ``tests/test_indicator.py`` checks it on a battery of 97 simulated points
(folds, super-harmonic resonances, quadratic+cubic, softening, derivative
nonlinearities): wherever ``rho < 0.5`` the truncation at orders 7, 9 and 11 is within
10 % of a converged simulation (in fact within 0.14 %; every point off by more than
10 % reads ``rho >= 0.71``), and ``rho < 1`` wherever the series plainly converges;
the norms over the harmonics 0..5 (the modules' indicator) keep both promises there.
``tests/test_indicator_lines.py`` checks every line on 80 more points (two-tone
sweeps, the ``two_dof`` system, periodic inputs): wherever the modules' indicator
reads below 0.5, every line with two nonzero orders ``<= N`` (``N`` = 7 for the tones,
9 otherwise) is within 10 % of the simulation (in fact within 3 %; a line fainter than
1 % of the norm of its lowest order, within 10 % of that 1 %: its own orders rise towards
the common envelope). At ``N = 5`` two two-tone points (0.42, 0.50) are 10 % and 26 % off.

The series describes the small-amplitude branch (continued quasi-statically from
``Q0 = 0``). Where a large-amplitude branch coexists, the response *from rest* may
end on it before the fold: a hardening Duffing far above resonance does so from
``Q0 ~ 0.6 Q0_fold``, where ``rho ~ 0.45`` and the series is right about the small
branch. No indicator computed from the series can see the other branch; harmonic
balance (``volterra_sym.balance``) counts the branches.

Special values
--------------
* ``0.0`` where the series terminates and every nonzero order is included
  (``terminates=True``: a linear ODE, or a harmonic that is identically zero at every
  order): ``R = inf``, the truncation is the exact ``c(m)``. Also ``0.0`` where every
  used ``c_n`` is exactly zero (``Q0 = 0``) -- nothing grows.
* ``inf`` where it cannot be estimated: fewer than two nonzero orders up to ``N`` of a
  series that does not terminate (raise the order, also ``N = 0``), or a vanishing
  lowest order under a nonzero later one.
* ``nan`` where any used ``c_n`` is nan (NaN in, NaN out).

The function uses numpy only and no other name of this module, so that generated
modules include its source text verbatim (one implementation for the library and
every generated module); it works on any array type numpy dispatches to (dask stays
lazy) and loops over orders, never over points.
"""

from __future__ import annotations

import inspect

import numpy as np

__all__ = ["convergence_ratio", "indicator_source", "orders_convergence", "series_convergence"]


def convergence_ratio(c, nonzero, terminates=False):
    """Estimate ``Q0 / R`` of the series ``c(m) = sum_n c_n(m)`` from all its orders.

    ``rho = max (|c_j| / |c_i|) ** (1 / (j - i))`` over the anchors ``i`` = the lowest
    order (with every later ``j``) and the first later order of each parity nonzero at
    the point (with the later ``j`` of its parity); the choice is justified,
    and the battery that validates it described, in ``volterra_sym._indicator``.

    Parameters
    ----------
    c : array_like, shape (N, ...)
        ``c_n(m)``, ``n = 1..N``, on the leading axis (complex, or their moduli): what
        a generated ``harmonic_orders(..., order=N)`` returns.
    nonzero : tuple of int
        The orders whose ``c_n(m)`` is not identically zero (``NONZERO_ORDERS[m]``);
        orders above ``N`` are ignored.
    terminates : bool, default False
        ``nonzero`` lists every nonzero order of the full series (a linear ODE, an
        identically zero harmonic): then ``rho = 0`` once ``N`` reaches them all.

    Returns
    -------
    numpy.ndarray or numpy.float64
        Shape ``c.shape[1:]``, float64: ``< 1`` converges, ``< 0.5`` trust the
        truncation, ``inf`` cannot be estimated, ``nan`` where ``c`` is nan.
    """
    size = np.abs(c)
    orders = [n for n in nonzero if n <= size.shape[0]]
    used = [size[n - 1] for n in orders]
    if used:
        nan = sum(used) * 0.0  # 0, or nan where c is nan
    else:  # no order to judge (N = 0 gives a scalar)
        nan = size[0] * 0.0 if size.shape[0] else np.zeros(size.shape[1:])
    if terminates and len(orders) == len(nonzero):
        return (nan + 0.0)[()]
    if len(orders) < 2:
        return (nan + np.inf)[()]
    # the second anchors: per parity of n, the first later order nonzero at the point, compared
    # with the later orders of its parity only (a faint parity must not anchor the other)
    rho, second, n2 = nan, [nan, nan], [nan, nan]
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for j, top in zip(orders[1:], used[1:]):
            rho = np.maximum(rho, np.where(top == 0.0, 0.0, top / used[0]) ** (1.0 / (j - orders[0])))
            p = j % 2
            has = second[p] > 0.0
            use = has & (top != 0.0)
            rho = np.maximum(rho, np.where(use, top / second[p], 0.0) ** (1.0 / np.where(use, j - n2[p], 2.0)))
            second[p], n2[p] = np.where(has | (top == 0.0), second[p], top), np.where(has | (top == 0.0), n2[p], j)
    return rho[()]


def series_convergence(lines, nonzero, terminates):
    """Estimate ``1 / R`` of the whole response from the orders of every line and output.

    The lines ``c(m)`` (and the outputs ``c_i(m)`` of a system) are one power series
    in the scale of the forcing, ``y(t) = sum_n y_n(t)`` with ``y_n`` homogeneous of
    degree ``n`` in the amplitudes, and share its radius of convergence ``R``. The
    estimate is :func:`convergence_ratio` of the norms ``s_n = sum_l |c_n(l)|`` (the
    coefficients' ``l1`` norm of ``y_n``), whose nonzero orders are the union of the
    lines': a line first reached at a high order, a line whose lowest orders happen to
    be small, or an identically zero line cannot lower (or inflate) it.

    Parameters
    ----------
    lines : sequence of array_like, each of shape (N, ...)
        ``c_n(l)``, ``n = 1..N``, of every line and output ``l`` (complex, or moduli).
    nonzero : sequence of tuple of int
        For each line, the orders whose ``c_n(l)`` is not identically zero.
    terminates : sequence of bool
        For each line, whether its ``nonzero`` lists every nonzero order of its full
        series: the response terminates (``0.0``) only where every line does.

    Returns
    -------
    numpy.ndarray or numpy.float64
        As :func:`convergence_ratio`, shape ``c.shape[1:]``.
    """
    rows = [np.abs(c) for c in lines]
    norms = sum(rows) if rows else np.zeros(0)
    union = tuple(sorted(set(n for orders in nonzero for n in orders)))
    return convergence_ratio(norms, union, all(terminates))


def indicator_source() -> str:
    """The source of :func:`convergence_ratio` and :func:`series_convergence`, rendered into generated modules."""
    return "\n\n".join(inspect.getsource(f) for f in (convergence_ratio, series_convergence))


def orders_convergence(per_order) -> float:
    """The indicator of an engine result: ``per_order`` maps ``n -> c_n`` of every line.

    ``c_n`` is an array over the lines (:func:`~volterra_sym._spectrum.periodic_response`
    with ``per_order=True``) or a mapping ``line -> c_n(line)`` (``NOFRF.Y``). The
    orders are ``1..max(per_order)``; an order whose lines are all zero counts as
    vanishing at this point (see :func:`convergence_ratio`).
    """
    top = max(per_order, default=0)
    norms = np.zeros(top)
    for n, row in per_order.items():
        values = list(row.values()) if isinstance(row, dict) else row
        norms[n - 1] = float(np.sum(np.abs(np.asarray(values, dtype=complex))))
    return float(convergence_ratio(norms, tuple(range(1, top + 1))))
