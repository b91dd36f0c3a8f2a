"""Harmonic outputs for a multi-tone input: the one recursion over multi-indices.

Conventions
-----------
* Input ``u(t) = sum_{k=1..K} Q_k sin(Omega_k t + phi_k)``; its lines are the
  multi-indices ``+-e_k`` with ``U(+e_k) = -j Q_k/2 e^{j phi_k}`` and
  ``U(-e_k) = conj(U(+e_k))``.
* Output ``y(t) = sum_m c(m) e^{j (m.Omega) t}`` over multi-indices ``m = (m_1..m_K)``,
  ``m.Omega = sum_k m_k Omega_k``; ``c(-m) = conj(c(m))`` for real parameters.
* Order ``n`` contributes at ``m`` only where ``sum_k |m_k| <= n`` and
  ``n - sum_k |m_k|`` is even.
* Phases enter exactly as a factor: every term of ``c_n(m)`` carries
  ``prod_k e^{j m_k phi_k}``, so ``c_n(m; phi) = c_n(m; 0) e^{j m.phi}``; the program
  is written at zero phase and evaluators multiply by ``e^{j m.phi}``.
* For *commensurate* tones (``Omega_k`` integer multiples of one fundamental) distinct
  multi-indices can share a frequency: the line at that frequency is the **sum** of
  their coefficients (the tones are then one periodic input:
  :func:`~volterra_sym._spectrum.periodic_response` gives the summed line spectrum).

Entry points: :func:`multitone_program` (the straight-line program, shared with code
generation), :func:`multitone_value` (one line, interpreted), :func:`multitone_lines`
(every line at once) and :func:`multitone_series` (closed forms). With ``K = 1`` the recursion performs exactly the operations of the single-tone
:func:`~volterra_sym._harmonics.harmonic_program` (same harmonics, same order, same
names), so its numbers are bit-identical.
"""

from __future__ import annotations

from collections.abc import Mapping
from functools import lru_cache

import numpy as np
import sympy as sp
from sympy.printing.defaults import Printable

from ._convolution import Convolution, Harmonic
from ._model import PolynomialODE, S
from ._probing import _param_env, check_ode, check_order
from ._program import Program, ProgramAlgebra
from ._progress import progress_iter
from ._symbols import inverse_symbol, meaning
from ._validation import MAX_ORDER, check_positive_int
from .errors import ModelError, OrderError, VolterraError

__all__ = [
    "MultitoneSeries",
    "multitone_lines",
    "multitone_program",
    "multitone_series",
    "multitone_value",
    "tone_frequency",
    "tone_lines",
    "tone_symbols",
]

#: The most tones the engine takes (the harmonics of order n grow like n^(K-1) per order).
MAX_TONES = 6


def tone_symbols(K: int) -> tuple[tuple[sp.Symbol, ...], tuple[sp.Symbol, ...]]:
    """The frequency and amplitude symbols ``(Omega1..OmegaK), (Q1..QK)`` of a ``K``-tone input."""
    omegas = tuple(sp.Symbol(f"Omega{k}", real=True) for k in range(1, K + 1))
    amps = tuple(sp.Symbol(f"Q{k}", real=True) for k in range(1, K + 1))
    return omegas, amps


def tone_lines(K: int) -> list[tuple[int, ...]]:
    """The order-1 lines ``+-e_k`` of a ``K``-tone input."""
    out = []
    for k in range(K):
        for sign in (1, -1):
            out.append(tuple(sign if i == k else 0 for i in range(K)))
    return sorted(out)


def tone_frequency(m: tuple[int, ...], omegas) -> sp.Expr:
    """``m.Omega = sum_k m_k Omega_k`` (works on symbols and on numbers)."""
    return sum((mk * w for mk, w in zip(m, omegas)), sp.Integer(0))


def _check_tones(tones: object) -> int:
    K = check_positive_int(tones, "tones", error=OrderError, what="a positive number of tones")
    if K > MAX_TONES:
        raise OrderError(f"`tones` must be at most {MAX_TONES} (the lines per order grow like n^(K-1)); got {K}")
    return K


class _ToneAlgebra(ProgramAlgebra):
    """The recursion's values for ``K`` tones as sympy expressions, every entry a program assignment."""

    def __init__(self, ode: PolynomialODE, prog: Program, K: int, conjugate: bool) -> None:
        self.ode, self.prog, self.conj = ode, prog, conjugate
        self.omegas, self.amps = tone_symbols(K)
        self._inverse: dict[tuple, sp.Expr] = {}

    def frequency(self, m: tuple) -> sp.Expr:
        return tone_frequency(m, self.omegas)

    def line(self, j: int, m: tuple) -> sp.Expr:
        """``U(m)`` at zero phase: ``-+j Q_k/2`` at ``m = +-e_k``."""
        k = next(i for i, x in enumerate(m) if x)
        return -m[k] * sp.I * self.amps[k] / 2

    def inverse(self, m: tuple) -> sp.Expr:
        if m not in self._inverse:
            neg = tuple(-x for x in m)
            if self.conj and next((x < 0 for x in m if x), False):
                self._inverse[m] = sp.conjugate(self.inverse(neg))
            else:
                value = 1 / self.ode.L.subs(S, sp.I * self.frequency(m))
                self._inverse[m] = self.prog.assign(inverse_symbol(m), value)
        return self._inverse[m]

    def solve(self, m: tuple, sums: list) -> list:
        return [self.inverse(m) * sums[0]]

    def drive(self, i: int, m: tuple) -> sp.Expr:
        return self.ode.B.subs(S, sp.I * self.frequency(m)) * self.line(0, m)


def _check_names(ode: PolynomialODE, K: int) -> None:
    omegas, amps = tone_symbols(K)
    reserved = {s.name for s in (*omegas, *amps)} | {"Omega", "Q0"}
    for p in ode.params:
        if p.name in reserved:
            raise ModelError(
                f"parameter name {p.name!r} is reserved for the {K}-tone forcing "
                f"u = sum_k Q_k sin(Omega_k t + phi_k); rename it"
            )


def multitone_program(
    ode: PolynomialODE, tones: int, order: int, *, conjugate: bool = False, progress: bool | None = None
) -> Program:
    """Straight-line program of every ``c_n(m)``, ``n <= order``, for a ``tones``-tone input.

    Outputs are keyed ``(n, m)`` with ``m`` a tuple of ``tones`` integers (only the
    nonzero-able lines: ``sum |m_k| <= n``, same parity as ``n``). The program reads
    ``Omega1..OmegaK``, ``Q1..QK`` and the parameters, at zero phase (multiply by
    ``exp(j m.phi)`` for phases). ``conjugate`` as for
    :func:`~volterra_sym._harmonics.harmonic_program`.
    """
    ode = check_ode(ode)
    order = check_order(order, "order")
    K = _check_tones(tones)
    _check_names(ode, K)
    omegas, amps = tone_symbols(K)
    prog = Program(inputs=(*omegas, *amps, *ode.params))
    conv = Convolution(ode, _ToneAlgebra(ode, prog, K, conjugate), conjugate=conjugate, lines=tone_lines(K))
    for _ in progress_iter(range(order), desc=f"{K}-tone program, order {order}", unit="order", progress=progress):
        conv.advance()
    prog.outputs.update(conv.Y)
    return prog


def _real(value: object, name: str) -> np.ndarray:
    arr = np.asarray(value)
    if arr.dtype.kind not in "biuf":
        raise VolterraError(f"`{name}` must be real; got {value!r:.60}")
    return arr.astype(float)


def _tone_count(value: object) -> int:
    """How many per-tone entries ``value`` has (a list/tuple may mix arrays and scalars); 0 for a scalar."""
    if isinstance(value, (list, tuple)):
        return len(value)
    return len(value) if np.ndim(value) else 0  # type: ignore[arg-type]


def _per_tone(value: object, name: str, K: int) -> list[np.ndarray]:
    if _tone_count(value) != K:
        raise VolterraError(f"`{name}` must be a sequence of {K} values, one per tone; got {value!r:.60}")
    return [_real(v, f"{name}[{k}]") for k, v in enumerate(value)]  # type: ignore[arg-type]


def check_multi_index(m: object, K: int) -> tuple[int, ...]:
    """``m`` as a tuple of ``K`` integers (an integer when ``K = 1``), or an :class:`OrderError` naming `m`."""
    if isinstance(m, (int, np.integer)) and K == 1:
        return (int(m),)
    if not isinstance(m, tuple) or len(m) != K or not all(isinstance(x, (int, np.integer)) for x in m):
        raise OrderError(f"`m` must be a tuple of {K} integers (one harmonic index per tone); got {m!r}")
    return tuple(int(x) for x in m)


def multitone_value(
    ode: PolynomialODE,
    Omegas,
    Qs,
    values: Mapping[sp.Symbol | str, float],
    *,
    m: Harmonic,
    order: int,
    phases=None,
    per_order: bool = False,
):
    """Numeric ``c(m)`` of a multi-tone input truncated at ``order`` (the interpreted program).

    ``Omegas``, ``Qs`` (and ``phases``, default zeros) are sequences of ``K`` values (or
    arrays that broadcast together), ``m`` a tuple of ``K`` integers. Returns the sum over
    orders or, with ``per_order=True``, a dict ``n -> c_n(m)``. ``c(0, ..., 0)`` excludes
    the equilibrium (the series' static offset only).
    """
    ode = check_ode(ode)
    order = check_order(order, "order", maximum=MAX_ORDER)
    K = _check_tones(_tone_count(Omegas))
    m = check_multi_index(m, K)
    om = _per_tone(Omegas, "Omegas", K)
    qs = _per_tone(Qs, "Qs", K)
    ph = _per_tone([0.0] * K if phases is None else phases, "phases", K)
    prog = multitone_program(ode, K, order)
    omegas, amps = tone_symbols(K)
    env = {k: np.asarray(v, dtype=complex) for k, v in _param_env(ode, values, scalar=False).items()}
    env.update({s: v.astype(complex) for s, v in zip(omegas, om)})
    env.update({s: v.astype(complex) for s, v in zip(amps, qs)})
    keys = [(n, m) for n in range(1, order + 1) if prog.outputs.get((n, m), 0) != 0]
    out = prog.pruned(keys).evaluate(env, complex)
    shift = np.exp(1j * sum(mk * p for mk, p in zip(m, ph))) if any(m) and phases is not None else 1.0
    res = {n: out.get((n, m), 0j) * shift for n in range(1, order + 1)}
    return res if per_order else sum(res.values())


@lru_cache(maxsize=16)
def _cached_program(ode: PolynomialODE, K: int, order: int) -> Program:
    return multitone_program(ode, K, order, conjugate=True, progress=False)


def multitone_lines(
    ode: PolynomialODE,
    Omegas,
    Qs,
    values: Mapping[sp.Symbol | str, float],
    *,
    order: int,
    phases=None,
) -> dict[tuple[int, tuple[int, ...]], object]:
    """Every numeric ``c_n(m)``, ``n <= order``, of a multi-tone input: ``(n, m) -> value``.

    One evaluation of the (cached, conjugate-symmetric) program for all lines; the
    structurally zero ones are left out. Arguments as for :func:`multitone_value`;
    the parameter values must be real.
    """
    ode = check_ode(ode)
    order = check_order(order, "order", maximum=MAX_ORDER)
    K = _check_tones(_tone_count(Omegas))
    om = _per_tone(Omegas, "Omegas", K)
    qs = _per_tone(Qs, "Qs", K)
    ph = _per_tone([0.0] * K if phases is None else phases, "phases", K)
    prog = _cached_program(ode, K, order)
    omegas, amps = tone_symbols(K)
    env = {k: np.asarray(v, dtype=complex) for k, v in _param_env(ode, values, scalar=False).items()}
    env.update({s: v.astype(complex) for s, v in zip(omegas, om)})
    env.update({s: v.astype(complex) for s, v in zip(amps, qs)})
    keys = [key for key, e in prog.outputs.items() if e != 0]
    out = prog.pruned(keys).evaluate(env, complex)
    return {(n, m): v * np.exp(1j * sum(mk * p for mk, p in zip(m, ph))) for (n, m), v in out.items()}


#: Highest order :meth:`MultitoneSeries.contribution` expands (the expanded terms grow like (2K)^n).
MAX_EXPANDED_ORDER = 5


class MultitoneSeries(Printable):
    """All contributions ``c_n(m)`` of a ``K``-tone input up to some order, as sympy expressions.

    Create with :func:`multitone_series`. Forms of a contribution (at zero phase;
    multiply by ``exp(j m.phi)`` for phases):

    * ``"nested"``: the unexpanded nested form straight from the recursion, explicit in
      ``Omega1..OmegaK``, ``Q1..QK`` and the parameters;
    * ``"expanded"``: an expanded polynomial in ``Q_k``, the parameters, the
      frequencies and the symbols ``Gt_m = 1/L(j m.Omega)`` (:attr:`inverses` gives
      their values), for ``n <= MAX_EXPANDED_ORDER``.
    """

    def __init__(self, ode: PolynomialODE, tones: int, order: int) -> None:
        self.ode = check_ode(ode)
        self.order = check_order(order, "order")
        self.tones = _check_tones(tones)
        self.program = multitone_program(self.ode, self.tones, self.order, progress=False)

    def __repr__(self) -> str:
        return (f"MultitoneSeries({self.tones} tones, order={self.order}, {len(self.program.outputs)} lines, "
                f"{len(self.program.assignments)} recursion steps; {self.ode.equation_str()})")

    def _sympystr(self, printer) -> str:
        return repr(self)

    @property
    def inverses(self) -> dict[sp.Symbol, sp.Expr]:
        """``Gt_m -> 1/L(j m.Omega)`` for every inverse symbol of the program."""
        return {sym: e for sym, e in self.program.assignments if meaning(sym) is not None}

    def contribution(self, n: int, m, form: str = "nested") -> sp.Expr:
        """The closed-form contribution ``c_n(m)`` (0 off the lines of order ``n``)."""
        check_order(n, "n", self.order)
        m = check_multi_index(m, self.tones)
        if form not in ("nested", "expanded"):
            raise OrderError(f"`form` must be 'nested' or 'expanded'; got {form!r}")
        if (n, m) not in self.program.outputs:
            return sp.Integer(0)
        prog = self.program.pruned([(n, m)])
        if form == "nested":
            return prog.expressions()[(n, m)]
        if n > MAX_EXPANDED_ORDER:
            raise OrderError(f"`n` = {n}: the expanded form is limited to n <= {MAX_EXPANDED_ORDER}; "
                             f"use form='nested'")
        env: dict[sp.Symbol, sp.Expr] = {}
        for sym, expr in prog.assignments:
            if meaning(sym) is None:  # keep Gt_m as symbols
                env[sym] = sp.expand(expr.xreplace(env))
        return sp.expand(sp.sympify(prog.outputs[(n, m)]).xreplace(env))

    def total(self, m, order: int | None = None, form: str = "nested") -> sp.Expr:
        """``c(m)`` truncated at ``order`` (default: the series order); no equilibrium included."""
        order = self.order if order is None else check_order(order, "order", self.order)
        return sp.Add(*(self.contribution(n, m, form) for n in range(1, order + 1)))


def multitone_series(ode: PolynomialODE, tones: int, order: int) -> MultitoneSeries:
    """Contributions ``c_n(m)`` of ``ode`` for ``u = sum_k Q_k sin(Omega_k t)``, ``n <= order``."""
    return MultitoneSeries(ode, tones, order)
