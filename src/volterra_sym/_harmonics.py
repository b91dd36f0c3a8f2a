"""Harmonic outputs of the Volterra series for a sinusoidal input, at polynomial cost.

Conventions (stated once, tested in ``tests/test_conventions.py``)
-----------------------------------------------------------------
* Input ``u(t) = Q0 sin(Omega t) = sum_{k=+-1} U_k e^{j k Omega t}`` with
  ``U_{+1} = -j Q0/2`` and ``U_{-1} = +j Q0/2``.
* Steady output ``y(t) = sum_m c(m) e^{j m Omega t}``, ``c(-m) = conj(c(m))`` for
  real parameters; ``c(m) = sum_n c_n(m)`` over the orders ``n`` of the series.
* ``c_n(m) = sum_{k in {+-1}^n, sum k = m} H_n(j k_1 Omega, ..., j k_n Omega) prod U_{k_i}``.
* The amplitude of harmonic ``m >= 1`` is ``2 |c(m)|``; the static offset is ``c(0)``.

Algorithm
---------
With block kernels the tuple sum factorises block by block: each monomial's
contribution at order ``n`` and harmonic ``m`` is a 2-D convolution, over orders
and harmonics, of the lower orders' contributions,

.. math::

    c_n(m) = \\frac{1}{L(jm\\Omega)}\\Big[\\delta_{n1} B(jm\\Omega) U_m
        - \\sum_{\\text{monomials}} c \\sum_{n_r, m_r} \\prod_r F_r(n_r, m_r)\\Big],

with ``F(n, m) = (j m Omega)^d c_n(m)`` for a factor ``D^d y`` and
``F(1, +-1) = (+-j Omega)^e U_{+-1}`` for a factor ``D^e u``. The cost is
polynomial in the order; the plain sum over ``2^n`` tuples
(:func:`brute_force_contribution`) is kept as a test oracle.

The recursion itself lives in :mod:`volterra_sym._convolution`; here it builds the
straight-line program (:func:`harmonic_program`), and :class:`HarmonicSeries` gets its
expanded closed forms from the one exact expansion, :mod:`volterra_sym._expansion`.
"""

from __future__ import annotations

import itertools
from functools import cached_property
from typing import Mapping

import numpy as np
import sympy as sp
from sympy.printing.defaults import Printable

from .errors import ModelError, OrderError
from ._convolution import OMEGA, Q0, Convolution, input_coeff
from ._expansion import Expansion, Poly
from ._model import S, PolynomialODE
from ._probing import H, _param_env, check_ode, check_order, kernel
from ._program import Program, ProgramAlgebra
from ._progress import progress_iter
from ._symbols import inverse_symbol
from ._validation import MAX_ORDER, check_int, real_array

__all__ = [
    "OMEGA",
    "Q0",
    "HarmonicSeries",
    "harmonic_series",
    "harmonic_program",
    "harmonic_value",
    "brute_force_contribution",
    "G",
]

#: ``G(m)``: the symbol of ``1/L(j m Omega)`` (an alias of :func:`volterra_sym._symbols.inverse_symbol`).
G = inverse_symbol
#: ``U_k`` of the forcing (kept under its old name for the tests of the conventions).
_input_coeff = input_coeff

#: The expanded forms refuse (:class:`OrderError`) an order predicted to hold more terms than this
#: (the quadratic + cubic oscillator: order 12 has 3e5 terms, 16 s; order 13 8e5, 1 min; order 14 is refused)
MAX_EXPANDED_TERMS = 1_000_000


def _check_symbols(ode: PolynomialODE) -> None:
    for p in ode.params:
        if p.name in ("Omega", "Q0"):
            raise ModelError(
                f"parameter name {p.name!r} is reserved for the forcing u = Q0 sin(Omega t); rename it"
            )


class _ProgramAlgebra(ProgramAlgebra):
    """The recursion's values as sympy expressions, every table entry a named program assignment."""

    def __init__(self, ode: PolynomialODE, prog: Program, conjugate: bool) -> None:
        self.ode, self.prog, self.conj = ode, prog, conjugate
        self._inverse: dict[int, sp.Expr] = {}

    def inverse(self, m: int) -> sp.Expr:
        if m not in self._inverse:
            if self.conj and m < 0:
                self._inverse[m] = sp.conjugate(self.inverse(-m))
            else:
                self._inverse[m] = self.prog.assign(inverse_symbol(m), 1 / self.ode.L.subs(S, sp.I * m * OMEGA))
        return self._inverse[m]

    def solve(self, m: int, sums: list) -> list:
        return [self.inverse(m) * sums[0]]

    def drive(self, i: int, m: int) -> sp.Expr:
        return self.ode.B.subs(S, sp.I * m * OMEGA) * input_coeff(m)

    def frequency(self, m: int) -> sp.Expr:
        return m * OMEGA

    def line(self, j: int, m: int) -> sp.Expr:
        return input_coeff(m)


def harmonic_program(
    ode: PolynomialODE, order: int, *, conjugate: bool = False, progress: bool | None = None
) -> Program:
    """Straight-line program of every contribution ``c_n(m)``, ``n <= order``.

    Outputs are keyed ``(n, m)`` for ``|m| <= n``, ``m = n mod 2`` (all other
    contributions vanish). The program reads ``Omega``, ``Q0``, the parameters and
    the assignments ``G_m = 1/L(j m Omega)`` (symbols :func:`G`).

    Parameters
    ----------
    conjugate : bool
        If True, negative harmonics are written as ``conjugate(...)`` of positive
        ones, which halves the work but is valid only for real parameters and real
        ``Omega`` (the numeric evaluators use it).
    progress : bool or None
        Progress bar over the orders (:mod:`volterra_sym._progress`; None: package default).
    """
    ode = check_ode(ode)
    order = check_order(order, "order")
    _check_symbols(ode)
    prog = Program(inputs=(OMEGA, Q0, *ode.params))
    conv = Convolution(ode, _ProgramAlgebra(ode, prog, conjugate), conjugate=conjugate)
    for _ in progress_iter(range(order), desc=f"harmonic program, order {order}", unit="order", progress=progress):
        conv.advance()
    prog.outputs.update(conv.Y)
    return prog


def equilibrium(ode: PolynomialODE) -> sp.Expr:
    """The equilibrium the series is taken about (``ode.equilibrium``, 0 when it has none)."""
    return sp.sympify(getattr(ode, "equilibrium", 0))


def harmonic_value(
    ode: PolynomialODE,
    Omega: float | np.ndarray,
    Q0_value: float | np.ndarray,
    values: Mapping[sp.Symbol | str, float],
    *,
    m: int = 1,
    order: int,
    per_order: bool = False,
):
    """Numeric ``c(m)`` truncated at ``order``, straight from the program (a numeric recursion).

    ``Omega``, ``Q0_value`` and the parameter values may be numpy arrays that
    broadcast together. Returns the sum over orders, or with ``per_order=True`` a
    dict ``n -> c_n(m)``. An independent check of the generated evaluators: it
    interprets the engine's program directly, without code generation. ``c(0)`` is
    the equilibrium of the ODE (its ``equilibrium``, 0 when it has none) plus the
    series' static offset; the per-order values exclude the equilibrium.

    Raises
    ------
    OrderError
        ``m`` is not an integer, or ``order`` not a positive integer.
    VolterraError
        ``Omega`` or ``Q0_value`` is not real.
    """
    ode = check_ode(ode)
    order = check_order(order, "order", maximum=MAX_ORDER)
    m = check_int(m, "m", what="an integer harmonic")
    Om = real_array(Omega, "Omega", "a forcing frequency in rad/s")
    q0 = real_array(Q0_value, "Q0_value", "a forcing amplitude")
    prog = harmonic_program(ode, order)
    params = _param_env(ode, values, scalar=False)
    env = {k: np.asarray(v, dtype=complex) for k, v in params.items()}
    env[OMEGA] = Om.astype(complex)
    env[Q0] = q0.astype(complex)
    keys = [(n, m) for n in range(1, order + 1) if prog.outputs.get((n, m), 0) != 0]
    out = prog.pruned(keys).evaluate(env, complex)
    out = {n: out.get((n, m), 0j) for n in range(1, order + 1)}
    if per_order:
        return out
    total = sum(out.values())
    y0 = equilibrium(ode)
    if m == 0 and y0 != 0:
        total = total + sp.lambdify(list(ode.params), y0, "numpy")(*(params[p] for p in ode.params))
    return total


class HarmonicSeries(Printable):
    """All harmonic contributions ``c_n(m)`` of an ODE up to some order.

    Create with :func:`harmonic_series`. The forms of a contribution:

    * ``"H1"``: expanded polynomial in ``H_1(j k Omega)`` values (as the paper's
      Eq. OutputFT is written), ``Q0`` and the nonlinear coefficients;
    * ``"explicit"``: the same with ``H_1`` replaced by ``B/L`` (fully explicit);
    * ``"nested"``: the unexpanded nested form straight from the recursion.

    The expanded forms are computed exactly (:mod:`volterra_sym._expansion`), order
    by order as they are asked for; ``c(0)`` from :meth:`total` includes the ODE's
    equilibrium (its ``equilibrium``, 0 when it has none).
    """

    def __init__(self, ode: PolynomialODE, order: int) -> None:
        self.ode = check_ode(ode)
        self.order = check_order(order, "order")
        self.program = harmonic_program(ode, self.order)

    def __repr__(self) -> str:
        return (
            f"HarmonicSeries(order={self.order}, harmonics -{self.order}..{self.order}, "
            f"{len(self.program.assignments)} recursion steps; {self.ode.equation_str()})"
        )

    def _sympystr(self, printer) -> str:
        return repr(self)

    @cached_property
    def expansion(self) -> Expansion:
        """The exact polynomials behind the ``"H1"`` and ``"explicit"`` forms (computed on demand)."""
        return Expansion(self.ode, self.order, max_terms=MAX_EXPANDED_TERMS)

    def _check(self, n: int, m: int) -> None:
        check_order(n, "n", self.order)
        check_int(m, "m", what="an integer harmonic")

    def contribution(self, n: int, m: int = 1, form: str = "H1") -> sp.Expr:
        """The closed-form contribution ``c_n(m)`` of order ``n`` at harmonic ``m``."""
        self._check(n, m)
        if form not in ("H1", "explicit", "nested"):
            raise OrderError(f"`form` must be 'H1', 'explicit' or 'nested'; got {form!r}")
        if abs(m) > n or (n - m) % 2:
            return sp.Integer(0)
        if form == "nested":
            return self.program.pruned([(n, m)]).expressions()[(n, m)]
        return self.expansion.expression(self.expansion.polynomial(n, m), self._inverse(form))

    def _inverse(self, form: str) -> dict[int, sp.Expr]:
        """``k -> 1/L(j k Omega)`` in ``form``: ``H_1(j k Omega)/B(j k Omega)`` or ``1/L`` expanded."""
        out = {}
        for k in range(-self.order, self.order + 1):
            s_k = sp.I * k * OMEGA
            if form == "H1" and self.ode.B != 0:
                out[k] = H(1)(s_k) / self.ode.B.subs(S, s_k)
            else:
                out[k] = 1 / sp.expand(self.ode.L.subs(S, s_k))
        return out

    def total(self, m: int = 1, order: int | None = None, form: str = "H1") -> sp.Expr:
        """``c(m)`` truncated at ``order`` (default: the series order).

        ``c(0)`` is the equilibrium (``ode.equilibrium``, 0 when absent) plus the
        static offset of the series; :meth:`contribution` never includes it.
        """
        order = self.order if order is None else check_order(order, "order", self.order)
        self._check(1, m)
        if form == "nested":
            parts = [self.contribution(n, m, form) for n in range(1, order + 1)]
        else:  # one polynomial over the orders: one conversion to sympy
            self.contribution(1, 1, form)  # checks the form
            poly = Poly.sum(self.expansion.polynomial(n, m) for n in range(1, order + 1) if (n - m) % 2 == 0)
            parts = [self.expansion.expression(poly, self._inverse(form))]
        if m == 0:
            parts.insert(0, equilibrium(self.ode))
        return sp.Add(*parts)

    def _latex(self, printer) -> str:
        # every non-zero c_n(m), m >= 0 (c(-m) is the conjugate), grouped by harmonic;
        # orders up to 5 (higher ones: contribution(n, m))
        top = min(self.order, 5)
        rows = [
            rf"c_{{{n}}}({m}) &= {printer._print(self.contribution(n, m))}"
            for m in range(0, top + 1)
            for n in range(max(m, 1), top + 1)
            if (n - m) % 2 == 0 and self.contribution(n, m) != 0
        ]
        if not rows:
            return r"c_n(m) = 0"
        return r"\begin{aligned}" + r"\\ ".join(rows) + r"\end{aligned}"


def harmonic_series(ode: PolynomialODE, order: int) -> HarmonicSeries:
    """Harmonic contributions ``c_n(m)`` of ``ode`` for ``u = Q0 sin(Omega t)``, ``n <= order``."""
    return HarmonicSeries(ode, order)


def brute_force_contribution(ode: PolynomialODE, n: int, m: int) -> sp.Expr:
    """``c_n(m)`` by the plain sum over the ``2^n`` input frequency tuples (test oracle).

    Returns an expanded polynomial in the ``G_k = 1/L(j k Omega)`` symbols, ``Q0``
    and the parameters (comparable with ``HarmonicSeries`` ring values).
    """
    ode = check_ode(ode)
    n = check_order(n, "n", 10)
    m = check_int(m, "m", what="an integer harmonic")
    block = kernel(ode, n)
    svars = sp.symbols(f"s1:{n + 1}")
    lvals = {}
    for k in range(-n, n + 1):
        lvals[sp.expand(ode.L.subs(S, sp.I * k * OMEGA))] = G(k)

    def repl(e: sp.Expr) -> sp.Expr:
        base = sp.expand(e.base)
        if base in lvals:
            return lvals[base] ** (-e.exp)
        return e

    total = sp.Integer(0)
    for ks in itertools.product((1, -1), repeat=n):
        if sum(ks) != m:
            continue
        val = block.xreplace({s: sp.I * k * OMEGA for s, k in zip(svars, ks)})
        val = val.replace(lambda e: isinstance(e, sp.Pow) and e.exp.is_Integer and e.exp < 0, repl)
        weight = sp.Mul(*(_input_coeff(k) for k in ks))
        total += val * weight
    return sp.expand(total)
