"""The convergence indicator: ``Q0 / R`` from every available order of the series.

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

The estimator: the largest ratio from the two lowest orders
------------------------------------------------------------
With ``n_0 < n_1 < ... < n_K`` the structurally nonzero orders ``<= N`` (``N`` the
rows of ``c``), the estimate is

    ``rho = max { r_ij : i in (n_0, n_1), j > i, j in (n_1, ..., n_K) }``.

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
10 % reads ``rho >= 0.71``), and ``rho < 1`` wherever the series plainly converges.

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
  series that does not terminate (raise the order), or a vanishing denominator under
  a nonzero numerator.
* ``nan`` where any used ``c_n`` is nan (NaN in, NaN out).

The function uses numpy only and no other name of this module, so that generated
modules include its source text verbatim (one implementation for the library and
every generated module); it works on any array type numpy dispatches to (dask stays
lazy) and loops over orders, never over points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["convergence_ratio"]


def convergence_ratio(c, nonzero, terminates=False):
    """Estimate ``Q0 / R`` of the series ``c(m) = sum_n c_n(m)`` from all its orders.

    ``rho = max (|c_j| / |c_i|) ** (1 / (j - i))`` over the anchors ``i`` = the two
    lowest nonzero orders and every later nonzero order ``j``; the choice is justified,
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
    nan = np.abs(size[0]) * 0.0 if not used else sum(used) * 0.0  # 0, or nan where c is nan
    if terminates and len(orders) == len(nonzero):
        return (nan + 0.0)[()]
    if len(orders) < 2:
        return (nan + np.inf)[()]
    rho = nan
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        for a, i in enumerate(orders[:2]):
            for j, top in zip(orders[a + 1:], used[a + 1:]):
                r = np.where(top == 0.0, 0.0, top / used[a]) ** (1.0 / (j - i))
                rho = np.maximum(rho, r)
    return rho[()]
