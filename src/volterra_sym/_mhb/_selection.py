"""The Floquet exponents chosen from a Hill spectrum, checked by Liouville's formula, and the verdict.

The truncated Hill spectrum holds every Floquet exponent ``lambda`` ``2H + 1`` times, as copies
``lambda + j k Omega`` (:mod:`._stability`). Which ``n`` eigenvalues stand for the ``n`` families
cannot be told from the imaginary parts alone: where a multiplier is real the central copies of
its family sit on the edge of the strip, ``|Im| = Omega/2`` for a negative multiplier (and, in the
odd-harmonic block of an odd solution, ``|Im| = Omega`` for a positive one), next to those of
another family, and ranking them by ``|Im|`` with hand-set tolerances flips with rounding (issue 24:
a saddle reported stable). The eigenvectors' weight on the central harmonics ties at the same
edges, so it cannot decide there either.

The choice here rests on an identity instead: **Liouville's formula**. The product of the
multipliers is ``det Phi(T) = exp(int_0^T tr J(t) dt)``, ``J`` the Jacobian of the first-order
form along the periodic solution; its trace is ``-M^{-1}`` times the coefficient of the
next-to-highest derivatives, linear part plus the derivative of the nonlinear terms, whose mean over
the period is the ``m = 0`` entry of the Hill matrix ``A_{n-1}`` (exact from the harmonics,
:func:`liouville_log`). For ``y'' + zeta y' + ...`` it is ``exp(-zeta T)``.

:func:`select_exponents` takes the ``n`` eigenvalues of smallest ``|Im|`` (the central copies, Moore
2005; Lazarus & Thomas 2010) when they are *consistent*: the sum of the exponents times ``T`` equals
:func:`liouville_log` to :data:`LIOUVILLE_TOL` (real part, and imaginary part modulo ``2 pi``).
Two copies of one family in place of two families fail it (``mu_1^2`` is not ``mu_1 mu_2``;
``mu^2`` is not ``|mu|^2`` unless ``mu`` is real), so does a set not closed under conjugation:
a tie in ``|Im|`` broken the wrong way by rounding is caught, not reported. Otherwise every
``n``-subset of the ``2n`` eigenvalues of smallest ``|Im|`` is tried, and the consistent one of least
Liouville error is taken (at a tie in ``|Im|`` between the edge copies of two real families, the
set that pairs each with the other's conjugate satisfies the identity exactly, the others only to
the copies' truncation error). The selection is **ambiguous** when no subset is consistent, or
when two consistent subsets disagree on the verdict (with a linear damping every conjugate pair of
copies with ``Re = -zeta/2`` is consistent for ``n = 2``, including the spurious complex pairs the
truncation makes where two real families meet at the edge); the caller then computes the multipliers
from the monodromy matrix (the variational equation integrated over one period,
:func:`._stability.floquet_multipliers`), accepts them if they satisfy Liouville to
:data:`MONODROMY_TOL`, and otherwise reports the point **undetermined** rather than guess
(:func:`resolve`).

The verdict (:func:`verdict`) is one of :data:`STABILITIES`, from ``top``, the largest
``log |mu| = T Re lambda``: ``"marginal"`` when ``|top| <= MARGINAL_TOL`` (the largest ``|mu|`` is 1:
a fold, where an exponent is 0, or an undamped conservative solution, whose multipliers lie on the
unit circle; first-order stability does not decide there); ``"stable"`` when ``top < 0`` and
``"unstable"`` when ``top > 0``, provided ``|top|`` exceeds the Liouville error of the exponents (the
estimate of their accuracy); ``"undetermined"`` when it does not, and as above.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations
from typing import Callable, Iterable

import numpy as np

from ..errors import SimulationError

__all__ = ["LIOUVILLE_TOL", "MONODROMY_TOL", "MARGINAL_TOL", "STABILITIES", "Selection", "liouville_log",
           "liouville_error", "select_exponents", "select_from_blocks", "verdict", "resolve"]

#: Largest ``|sum(lambda) T - log det Phi(T)|`` (real part, imaginary part modulo ``2 pi``) of a consistent
#: choice of exponents: the product of the multipliers right to 0.1 %. The truncated Hill spectrum misses the
#: identity by its truncation error (rounding for a Duffing oscillator, whose ``e^{zeta t/2}``-scaled
#: linearisation is Hamiltonian; ``5e-4`` measured for the two-mass chain at ``H = 7``, ``1e-7`` at ``H = 14``);
#: a wrong choice by the log of a ratio of multipliers (``0.3`` for the saddle of issue 24).
LIOUVILLE_TOL = 1e-3
#: The same bound for the multipliers of the monodromy matrix (``solve_ivp``, ``rtol = 1e-11``, from the balance
#: state), against the balance solution's trace: with a nonlinear damping they differ by its truncation.
MONODROMY_TOL = LIOUVILLE_TOL
#: ``|log |mu||`` (``= T |Re lambda|``) up to which the largest multiplier counts as on the unit circle: marginal.
MARGINAL_TOL = 1e-6
#: The verdicts, in :attr:`Analysis.stability` and :attr:`FrequencyResponse.stability`.
STABILITIES = ("stable", "unstable", "marginal", "undetermined")


@dataclass(frozen=True)
class Selection:
    """The exponents chosen from a Hill spectrum (decreasing real part) and how sure the choice is."""

    exponents: np.ndarray  #: the ``n`` exponents, decreasing real part
    error: float  #: their Liouville error (:func:`liouville_error`)
    ambiguous: bool  #: no consistent subset, or two consistent subsets with different verdicts


def liouville_log(A: list[np.ndarray], orders: tuple[int, ...], Minv: np.ndarray, H: int, Omega: float) -> float:
    """``T`` times the mean trace of the first-order Jacobian: ``log`` of the product of the multipliers.

    Parameters
    ----------
    A : list of numpy.ndarray
        The Hill matrices ``A_0, A_1, ...`` in the real layout, output-major blocks of ``2H + 1``
        (entry ``0`` of a block: the real part of harmonic 0).
    orders : tuple of int
        The highest derivative ``n_k`` of each output.
    Minv : numpy.ndarray
        Inverse of the mass matrix (the coefficients of the highest derivatives), ``(p, p)``.
    H : int
        Highest harmonic.
    Omega : float
        Forcing frequency; ``T = 2 pi / Omega``.

    Returns
    -------
    float
        ``T * mean(tr J) = -T sum_k sum_i Minv[k, i] A_{n_k - 1}[(i, 0), (k, 0)]``.
    """
    N = 2 * H + 1
    trace = -sum(Minv[k, i] * A[orders[k] - 1][i * N, k * N] for k in range(len(orders)) for i in range(len(orders)))
    return float(np.real(trace)) * 2 * np.pi / Omega


def liouville_error(exponents: np.ndarray, log_det: float, Omega: float) -> np.ndarray:
    """``|Re e| + |Im e|`` (imaginary part taken modulo ``2 pi``), ``e = T sum(exponents) - log_det``.

    ``exponents`` may carry leading axes (one set per row); the sum runs over the last one.
    """
    e = np.sum(exponents, axis=-1) * (2 * np.pi / Omega) - log_det
    return np.abs(e.real) + np.abs((e.imag + np.pi) % (2 * np.pi) - np.pi)


def verdict(exponents: np.ndarray, Omega: float, error: float = 0.0) -> str:
    """The verdict from ``top = max log |mu| = T max Re(exponents)``, given the exponents' Liouville ``error``.

    ``"marginal"`` when ``|top| <= MARGINAL_TOL``; ``"undetermined"`` when ``top`` is beyond that band
    but not beyond ``error`` (the multipliers are not known well enough to tell); else ``"unstable"``
    (``top > 0``) or ``"stable"``.
    """
    top = float(np.max(np.real(exponents))) * 2 * np.pi / Omega
    if abs(top) <= MARGINAL_TOL:
        return "marginal"
    if abs(top) <= error:
        return "undetermined"
    return "unstable" if top > 0 else "stable"


def select_exponents(spectrum: np.ndarray, n: int, Omega: float, log_det: float) -> Selection:
    """The ``n`` Floquet exponents from a Hill spectrum, chosen to satisfy Liouville's formula.

    Parameters
    ----------
    spectrum : numpy.ndarray
        Every eigenvalue of the Hill problem (complex; a real matrix's, so closed under conjugation).
    n : int
        Dimension of the first-order form: how many exponents.
    Omega : float
        Forcing frequency.
    log_det : float
        :func:`liouville_log`: what ``T sum(exponents)`` must equal (modulo ``2 pi j``).

    Returns
    -------
    Selection
        The ``n`` most central eigenvalues if consistent; else the consistent subset of least
        Liouville error among the ``2n`` most central, flagged ambiguous if consistent subsets
        disagree on the verdict; if none is consistent, the one of least Liouville error, flagged
        ambiguous.
    """
    spectrum = np.asarray(spectrum, dtype=complex)
    order = np.argsort(np.abs(spectrum.imag), kind="stable")
    central = spectrum[order[:n]]
    err = float(liouville_error(central, log_det, Omega))
    if err <= LIOUVILLE_TOL:
        return Selection(_sorted(central), err, False)
    pool = spectrum[order[:min(len(spectrum), 2 * n, n + 6)]]
    subsets = np.array(list(combinations(range(len(pool)), n)), dtype=int).reshape(-1, n)
    sets = pool[subsets]
    errs = liouville_error(sets, log_det, Omega)
    ok = np.flatnonzero(errs <= LIOUVILLE_TOL)
    if ok.size == 0:
        best = int(np.argmin(errs))
        return Selection(_sorted(sets[best]), float(errs[best]), True)
    best = int(ok[np.argmin(errs[ok])])
    verdicts = {verdict(sets[i], Omega, errs[i]) for i in ok}
    return Selection(_sorted(sets[best]), float(errs[best]), len(verdicts) > 1)


def select_from_blocks(blocks: Iterable[Callable[[], np.ndarray]], n: int, Omega: float,
                       log_det: float) -> tuple[Selection, np.ndarray]:
    """:func:`select_exponents` on the spectra of the Hill blocks, solved only as far as needed.

    ``blocks`` yields functions returning the eigenvalues of each block (for an odd solution: the odd
    block, then the even one). After each block, if the ``n`` eigenvalues of smallest ``|Im|`` so far
    are consistent they are taken; otherwise the next block is solved, and the whole spectrum decides.
    Returns the selection and the eigenvalues computed.
    """
    parts: list[np.ndarray] = []
    for block in blocks:
        parts.append(np.asarray(block(), dtype=complex))
        spectrum = np.concatenate(parts)
        central = spectrum[np.argsort(np.abs(spectrum.imag), kind="stable")[:n]]
        if len(central) == n and liouville_error(central, log_det, Omega) <= LIOUVILLE_TOL:
            break
    return select_exponents(spectrum, n, Omega, log_det), spectrum


def _sorted(ex: np.ndarray) -> np.ndarray:
    """By decreasing real part, then decreasing imaginary part; conjugated if the first has ``Im < 0``.

    The conjugate of a consistent set is consistent with the same error (the spectrum of a real matrix
    is closed under conjugation): where two real families are represented by edge copies, ``{a, conj b}``
    and ``{conj a, b}`` tie exactly, and this picks one whatever the order rounding gave them.
    """
    ex = ex[np.lexsort((-ex.imag, -ex.real))]
    if ex[0].imag < 0:
        ex = np.conj(ex)
        ex = ex[np.lexsort((-ex.imag, -ex.real))]
    return ex


def resolve(selection: Selection, monodromy: Callable[[], np.ndarray], Omega: float,
            log_det: float) -> tuple[np.ndarray, str, str]:
    """``(exponents, stability, method)``: Hill's choice, or the monodromy's where Hill's is ambiguous.

    ``monodromy()`` returns the ``n`` multipliers of the monodromy matrix (it is called only when
    ``selection.ambiguous``). Their exponents are ``log(mu) / T`` (principal branch). When they too
    fail Liouville by more than :data:`MONODROMY_TOL`, or the integration fails, the point is
    ``"undetermined"`` and Hill's least-error choice is returned. ``method`` is ``"hill"``,
    ``"monodromy"`` or ``"none"``.
    """
    if not selection.ambiguous:
        return selection.exponents, verdict(selection.exponents, Omega, selection.error), "hill"
    try:
        mu = np.asarray(monodromy(), dtype=complex)
    except SimulationError:
        return selection.exponents, "undetermined", "none"
    if np.all(np.isfinite(mu)) and np.all(mu != 0):
        ex = _sorted(np.log(mu) * (Omega / (2 * np.pi)))
        err = float(liouville_error(ex, log_det, Omega))
        if err <= MONODROMY_TOL:
            return ex, verdict(ex, Omega, err), "monodromy"
    return selection.exponents, "undetermined", "none"
