"""Line spectra of the output for any finite line input: the recursion in numbers.

Conventions
-----------
* The input is a finite sum of lines ``u(t) = sum_l U(l) e^{j w(l) t}`` over a set of
  *harmonics* ``l`` closed under negation, ``U(-l) = conj(U(l))`` (a real input). A
  harmonic is an integer ``r`` (the line at ``r Omega`` of a periodic input of
  fundamental ``Omega``: ``w(r) = r Omega``) or a multi-index (``K`` tones:
  ``w(m) = m.Omega``).
* The output of order ``n`` has lines only at the ``n``-fold sums of input harmonics
  (:func:`output_frequencies`, Lang & Billings 2005); its coefficient there is
  ``c_n(m) = sum_{l_1 + .. + l_n = m} H_n(j w(l_1), .., j w(l_n)) prod_i U(l_i)``.
* A periodic input ``u = sum_{r=1..R} A_r sin(r Omega t + phi_r)`` has the lines
  ``U(+r) = -j A_r/2 e^{j phi_r}`` (:func:`sine_lines`); its output is periodic with
  coefficients ``c(M)`` at ``M Omega``. Seen as ``R`` tones ``Omega_r = r Omega``, the
  multi-indices ``m`` with ``sum_r r m_r = M`` all fall on ``M Omega``: the line there
  is the **sum** of their coefficients (:func:`periodic_response`, ``method="tones"``).

:func:`line_spectrum` runs the one recursion (:class:`~volterra_sym._convolution.Convolution`)
on numbers, on any line set; :func:`brute_force_lines` is the plain sum over all
``(#lines)^n`` tuples of the symmetrised kernels (the test oracle).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence

import numpy as np
import sympy as sp

from ._convolution import Convolution, Harmonic, add_harmonics, negate_harmonic
from ._model import Monomial, PolynomialODE, S, s_symbols
from ._multitone import multitone_lines
from ._probing import _param_env, check_ode, check_order, kernel_program
from ._validation import MAX_ORDER, check_int, check_real, is_integer
from .errors import OrderError, VolterraError

__all__ = [
    "NumericAlgebra",
    "brute_force_lines",
    "line_spectrum",
    "output_frequencies",
    "output_frequency_bands",
    "periodic_response",
    "sine_lines",
]

#: The largest number of input lines :func:`brute_force_lines` takes at ``n = 5`` (``(#lines)^n`` tuples).
_MAX_TUPLES = 200_000


def _closed_lines(lines: Mapping, name: str) -> dict:
    """``lines`` (keyed by the positive harmonics, or by all) completed with ``U(-l) = conj(U(l))``."""
    if not isinstance(lines, Mapping) or not lines:
        raise VolterraError(f"`{name}` must be a non-empty mapping harmonic -> complex amplitude; got {lines!r:.60}")
    out: dict = {}
    for m, v in lines.items():
        m = _harmonic_key(m, name)
        if not (any(m) if isinstance(m, tuple) else m):
            raise VolterraError(f"`{name}` has a line at harmonic 0; the input must have zero mean (give lines l != 0)")
        out[m] = v
        out.setdefault(negate_harmonic(m), np.conj(v))
    kinds = {len(m) if isinstance(m, tuple) else None for m in out}
    if len(kinds) > 1:
        raise OrderError(f"`{name}` mixes harmonics of different kinds {sorted(map(str, kinds))}: key every line "
                         f"by an integer (one fundamental) or every line by a tuple of one length (tones)")
    return out


def _harmonic_key(m: object, name: str) -> Harmonic:
    if is_integer(m):
        return int(m)
    if isinstance(m, tuple) and m and all(is_integer(x) for x in m):
        return tuple(int(x) for x in m)
    raise OrderError(f"`{name}` must be keyed by integer harmonics or tuples of integers; got {m!r}")


def sine_lines(amplitudes: Sequence[float], phases: Sequence[float] | None = None) -> dict[int, complex]:
    """``U(r) = -j A_r/2 e^{j phi_r}``, ``r = 1..R``, of ``u = sum_r A_r sin(r Omega t + phi_r)``."""
    A = [check_real(a, f"amplitudes[{i}]") for i, a in enumerate(np.atleast_1d(amplitudes))]
    ph = [0.0] * len(A) if phases is None else [check_real(p, f"phases[{i}]")
                                                  for i, p in enumerate(np.atleast_1d(phases))]
    if len(ph) != len(A):
        raise VolterraError(f"`phases` must hold one phase per amplitude ({len(A)}); got {len(ph)}")
    return {r: -0.5j * a * np.exp(1j * p) for r, (a, p) in enumerate(zip(A, ph), start=1)}


class NumericAlgebra:
    """Base of the recursion's numeric algebras: complex numbers or numpy arrays, structural zeros the int ``0``.

    A subclass sets ``frequency`` (harmonic -> real angular frequency) and defines ``solve``, ``drive``,
    ``input`` and ``coefficient`` (:class:`volterra_sym._convolution.Algebra`).
    """

    zero = 0
    frequency: Callable

    def s(self, m: Harmonic):
        """``j`` times the frequency of harmonic ``m``."""
        return 1j * self.frequency(m)

    def is_zero(self, value) -> bool:
        return isinstance(value, int) and value == 0

    def total(self, terms: list):
        out = terms[0]
        for t in terms[1:]:
            out = out + t
        return out

    def name(self, label: str, value):
        return value

    def conjugate(self, value):
        return np.conj(value)


class _NumericAlgebra(NumericAlgebra):
    """One equation's values: ``1/L(j w)`` per harmonic, the input lines ``U``."""

    def __init__(self, ode: PolynomialODE, env: dict, frequency, U: dict) -> None:
        self.env, self.frequency, self.U = env, frequency, U
        params = list(env)
        args = [env[p] for p in params]
        L, B = (sp.lambdify([S, *params], e, "numpy") for e in (ode.L, ode.B))
        self._L = lambda s: L(s, *args)
        self._B = lambda s: B(s, *args)
        self._coeff: dict[int, complex] = {}
        self._inverse: dict = {}

    def solve(self, m: Harmonic, sums: list) -> list:
        if m not in self._inverse:
            self._inverse[m] = 1 / self._L(self.s(m))
        return [self._inverse[m] * sums[0]]

    def drive(self, i: int, m: Harmonic):
        return self._B(self.s(m)) * self.U[m]

    def input(self, j: int, m: Harmonic, d: int):
        return self.s(m) ** d * self.U[m] if d else self.U[m]

    def derivative(self, m: Harmonic, d: int, value):
        return self.s(m) ** d * value

    def coefficient(self, index: int, mono: Monomial):
        if index not in self._coeff:
            params = list(self.env)
            self._coeff[index] = complex(sp.lambdify(params, mono.coeff, "numpy")(*(self.env[p] for p in params)))
        return self._coeff[index]



def line_spectrum(
    ode: PolynomialODE,
    Omega,
    lines: Mapping[Harmonic, complex],
    values: Mapping[sp.Symbol | str, float],
    *,
    order: int,
) -> dict[tuple[int, Harmonic], complex]:
    """Every ``c_n(m)``, ``n <= order``, of the output for the line input ``lines`` (the recursion).

    Parameters
    ----------
    Omega : float or sequence of float
        The fundamental (integer harmonics: ``w(r) = r Omega``) or one frequency per
        tone (multi-indices: ``w(m) = m.Omega``).
    lines : mapping
        Harmonic -> complex amplitude ``U(l)`` of ``e^{j w(l) t}``; the negative lines
        default to the conjugates (a real input).
    values : mapping
        Real parameter values by symbol or name.

    Returns
    -------
    dict
        ``(n, m) -> c_n(m)`` for every ``m`` of :func:`output_frequencies` (the
        structurally zero lines are left out).
    """
    ode = check_ode(ode)
    order = check_order(order, "order", maximum=MAX_ORDER)
    U = _closed_lines(lines, "lines")
    multi = isinstance(next(iter(U)), tuple)
    Om = np.atleast_1d(np.asarray(Omega, dtype=float)) if multi else float(Omega)
    if multi and any(len(m) != len(Om) for m in U):
        raise VolterraError(f"`Omega` must hold one frequency per tone ({len(next(iter(U)))}); got {Omega!r}")
    frequency = (lambda m: float(np.dot(m, Om))) if multi else (lambda m: m * Om)
    env = _param_env(ode, values)
    if any(v.imag for v in env.values()):
        raise VolterraError("`values` must be real (the negative lines are the conjugates of the positive ones)")
    conv = Convolution(ode, _NumericAlgebra(ode, env, frequency, U), conjugate=True, lines=sorted(U))
    for _ in range(order):
        conv.advance()
    return {key: complex(v) for key, v in conv.Y.items() if not (isinstance(v, int) and v == 0)}


def output_frequencies(lines, n: int, ode: PolynomialODE | None = None) -> list:
    """The harmonics (or frequencies) at which order ``n`` can produce output (Lang & Billings 2005).

    For a line input they are the ``n``-fold sums of the input lines (both signs):
    for one tone ``-n, -n+2, .., n``; for ``K`` tones the multi-indices with
    ``sum_k |m_k| <= n`` of the parity of ``n``; for a periodic input with harmonics
    ``1..R`` every integer in ``[-nR, nR]``. With ``ode``, orders whose kernel is
    structurally zero (every even order of an odd system) give none.

    Parameters
    ----------
    lines : iterable
        The input harmonics (integers or tuples of integers: exact), or the input
        frequencies in rad/s (real numbers: sums equal to 12 significant digits are one
        frequency); the negatives are added.
    n : int
        The order.
    ode : PolynomialODE, optional
        Skip the orders whose kernel is structurally zero.
    """
    n = check_order(n, "n")
    items = list(lines) if not isinstance(lines, (str, bytes)) and hasattr(lines, "__iter__") else []
    if not items:
        raise VolterraError(f"`lines` must be a non-empty iterable of integer harmonics, tuples of them or "
                            f"frequencies; got {lines!r:.60}")
    if all(is_integer(x) or isinstance(x, tuple) for x in items):
        keys = [_harmonic_key(m, "lines") for m in items]
        add, neg, key = add_harmonics, negate_harmonic, (lambda x: x)
    else:
        keys = [check_real(x, "lines") for x in items]
        digits = 12 - int(np.floor(np.log10(max(abs(x) for x in keys) * n or 1.0)))
        add, neg, key = (lambda a, b: a + b), (lambda a: -a), (lambda x: round(x, digits) + 0.0)
    if ode is not None and n not in check_ode(ode).nonzero_orders:
        return []
    base = sorted({key(m) for m in keys} | {key(neg(m)) for m in keys})
    level = set(base)
    for _ in range(n - 1):
        level = {key(add(a, b)) for a in level for b in base}
    return sorted(level)


def output_frequency_bands(band: tuple[float, float], n: int) -> list[tuple[float, float]]:
    """The frequency intervals (``>= 0``) where order ``n`` can produce output for an input in ``band``.

    For an input spectrum confined to ``a <= |w| <= b`` (Lang & Billings 2005), order
    ``n`` sums ``n - i`` positive and ``i`` negative input frequencies: the union over
    ``i = 0..n`` of ``[(n - i) a - i b, (n - i) b - i a]`` (a set symmetric about 0),
    here its part at ``w >= 0``, merged where intervals overlap.
    """
    n = check_order(n, "n")
    try:
        lo, hi = (float(x) for x in band)
    except (TypeError, ValueError):
        raise VolterraError(f"`band` must be a pair (a, b) of frequencies with 0 <= a < b; got {band!r}") from None
    if not 0 <= lo < hi:
        raise VolterraError(f"`band` must be a pair (a, b) of frequencies with 0 <= a < b; got {band!r}")
    pieces = []
    for i in range(n + 1):
        left, right = (n - i) * lo - i * hi, (n - i) * hi - i * lo
        if right >= 0:  # the set is symmetric: its part at w >= 0 is all of it
            pieces.append((max(left, 0.0), right))
    pieces.sort()
    merged = [pieces[0]]
    for left, right in pieces[1:]:
        if left <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], right))
        else:
            merged.append((left, right))
    return merged


def periodic_response(
    ode: PolynomialODE,
    Omega: float,
    amplitudes: Sequence[float],
    phases: Sequence[float] | None,
    values: Mapping[sp.Symbol | str, float],
    *,
    order: int,
    harmonics: int,
    method: str = "lines",
    per_order: bool = False,
):
    """Output coefficients ``c(M)``, ``M = 0..harmonics``, for ``u = sum_r A_r sin(r Omega t + phi_r)``.

    ``method="lines"`` runs the recursion on the lines ``+-1..+-R``
    (:func:`line_spectrum`); ``method="tones"`` runs the ``R``-tone recursion
    (:func:`~volterra_sym._multitone.multitone_lines` with ``Omega_r = r Omega``) and
    sums the coefficients of the multi-indices that coincide at ``M Omega``. Returns a
    complex array of ``harmonics + 1`` entries (``c(0)`` includes the equilibrium
    ``ode.equilibrium``), or with ``per_order=True`` a dict ``n -> array`` (without it).
    Its convergence indicator (one for every line, as a generated module's
    ``convergence``) is :func:`volterra_sym._indicator.orders_convergence` of that dict.
    """
    ode = check_ode(ode)
    order = check_order(order, "order", maximum=MAX_ORDER)
    harmonics = check_int(harmonics, "harmonics", minimum=0, what="a non-negative integer (highest harmonic)")
    U = sine_lines(amplitudes, phases)
    R = len(U)
    if method == "lines":
        fold = line_spectrum(ode, Omega, U, values, order=order)
    elif method == "tones":
        raw = multitone_lines(ode, [r * Omega for r in range(1, R + 1)], list(amplitudes), values,
                              order=order, phases=None if phases is None else list(phases))
        fold = {}
        for (n, m), v in raw.items():  # multi-indices at the same frequency add
            key = (n, sum(r * mr for r, mr in enumerate(m, start=1)))
            fold[key] = fold.get(key, 0j) + v
    else:
        raise VolterraError(f"`method` must be 'lines' or 'tones'; got {method!r}")
    per = {n: np.zeros(harmonics + 1, dtype=complex) for n in range(1, order + 1)}
    for n, row in per.items():  # only the lines order n can reach (the others are structurally zero)
        for M in output_frequencies(range(1, R + 1), n, ode):
            if 0 <= M <= harmonics:
                row[M] = fold.get((n, M), 0j)
    if per_order:
        return per
    total = sum(per.values())
    y0 = sp.sympify(getattr(ode, "equilibrium", 0))
    if y0 != 0:
        env = _param_env(ode, values)
        total[0] += complex(y0.xreplace(env))
    return total


def brute_force_lines(
    ode: PolynomialODE,
    n: int,
    lines: Mapping[Harmonic, tuple[float, complex]],
    values: Mapping[sp.Symbol | str, float],
) -> dict[Harmonic, complex]:
    """``c_n(m)`` by the plain sum over all ``(#lines)^n`` tuples of the symmetrised kernel (test oracle).

    ``lines`` maps every harmonic ``l`` (both signs) to ``(w(l), U(l))``. The symmetric
    kernel at a tuple is the mean of the block kernel over the ``n!`` orders of its
    arguments (:func:`~volterra_sym._probing.symmetrize`, numerically); the block kernel
    is evaluated once on every tuple, vectorised.
    """
    ode = check_ode(ode)
    n = check_order(n, "n", 6)
    keys = list(lines)
    P = len(keys)
    if P**n > _MAX_TUPLES:
        raise OrderError(f"`n` = {n} with {P} lines needs {P**n} tuples (at most {_MAX_TUPLES}); lower either")
    idx = np.array(list(itertools.product(range(P), repeat=n)), dtype=np.int64)
    w = np.array([lines[k][0] for k in keys], dtype=float)
    U = np.array([lines[k][1] for k in keys], dtype=complex)
    env = {**_param_env(ode, values), **{s: 1j * w[idx[:, i]] for i, s in enumerate(s_symbols(n))}}
    block = np.broadcast_to(kernel_program(ode, n).evaluate(env, complex)[n], (len(idx),))
    weights = P ** np.arange(n - 1, -1, -1)
    sym = np.zeros(len(idx), dtype=complex)
    for perm in itertools.permutations(range(n)):
        sym += block[idx[:, list(perm)] @ weights]
    sym /= math.factorial(n)
    terms = sym * np.prod(U[idx], axis=1)
    out: dict[Harmonic, complex] = {}
    for row, value in zip(idx, terms):
        m = keys[row[0]]
        for i in row[1:]:
            m = add_harmonics(m, keys[i])
        out[m] = out.get(m, 0j) + value
    return out
