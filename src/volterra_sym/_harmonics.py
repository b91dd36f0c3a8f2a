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
"""

from __future__ import annotations

import itertools
from functools import cached_property
from typing import Iterable, Mapping

import numpy as np
import sympy as sp
from sympy.polys.rings import ring
from sympy.printing.defaults import Printable

from .errors import ModelError, OrderError
from ._model import S, PolynomialODE
from ._probing import H, _factor_list, _param_env, check_order, kernel
from ._program import Program, interpret
from ._progress import progress_iter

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

#: Forcing frequency (rad/s) and amplitude symbols used by every harmonic expression.
OMEGA = sp.Symbol("Omega", real=True)
Q0 = sp.Symbol("Q0", real=True)


def G(m: int) -> sp.Symbol:
    """Symbol standing for ``1/L(j m Omega)`` inside harmonic programs."""
    return sp.Symbol(f"G_{m}" if m >= 0 else f"G_m{-m}", complex=True)


def _input_coeff(k: int) -> sp.Expr:
    """``U_k`` of ``Q0 sin(Omega t)``: ``-j Q0/2`` at ``k = +1`` and ``+j Q0/2`` at ``k = -1``."""
    return -sp.I * Q0 / 2 if k == 1 else sp.I * Q0 / 2


def _check_symbols(ode: PolynomialODE) -> None:
    for p in ode.params:
        if p.name in ("Omega", "Q0"):
            raise ModelError(
                f"parameter name {p.name!r} is reserved for the forcing u = Q0 sin(Omega t); rename it"
            )


def harmonic_program(
    ode: PolynomialODE, order: int, *, conjugate: bool = False, progress: bool | None = None
) -> Program:
    """Straight-line program of every contribution ``c_n(m)``, ``n <= order``.

    Outputs are keyed ``(n, m)`` for ``|m| <= n``, ``m = n mod 2`` (all other
    contributions vanish). The program reads ``Omega``, ``Q0``, the parameters and
    the assignments ``G_m = 1/L(j m Omega)``.

    Parameters
    ----------
    conjugate : bool
        If True, negative harmonics are written as ``conjugate(...)`` of positive
        ones, which halves the work but is valid only for real parameters and real
        ``Omega`` (the numeric evaluators use it).
    progress : bool or None
        Progress bar over the orders (:mod:`volterra_sym._progress`; None: package default).
    """
    order = check_order(order, "order")
    _check_symbols(ode)
    prog = Program(inputs=(OMEGA, Q0, *ode.params))
    Gv: dict[int, sp.Expr] = {}

    def g(m: int) -> sp.Expr:
        if m not in Gv:
            if conjugate and m < 0:
                Gv[m] = sp.conjugate(g(-m))
            else:
                Gv[m] = prog.assign(G(m).name, 1 / ode.L.subs(S, sp.I * m * OMEGA))
        return Gv[m]

    Y: dict[tuple[int, int], sp.Expr] = {}
    kinds = sorted({f for mono in ode.monomials for f in _factor_list(mono)})
    F: dict[tuple[str, int], dict[tuple[int, int], sp.Expr]] = {f: {} for f in kinds}
    # partial products P[(mono index, r)][(n, m)] over the first r factors, r >= 2
    P: dict[tuple[int, int], dict[tuple[int, int], sp.Expr]] = {}

    def harmonics_of(n: int) -> list[int]:
        ms = list(range(-n, n + 1, 2))
        if conjugate:  # negative harmonics read their positive partners: do those first
            ms.sort(key=lambda m: (m < 0, abs(m)))
        return ms

    orders = progress_iter(range(1, order + 1), desc=f"harmonic program, order {order}", unit="order", progress=progress)
    for n in orders:
        # 1. partial products at order n (they only read orders < n)
        for mi, mono in enumerate(ode.monomials):
            factors = _factor_list(mono)
            for r in range(2, len(factors) + 1):
                if r > n:
                    break
                table = P.setdefault((mi, r), {})
                prev = F[factors[0]] if r == 2 else P[(mi, r - 1)]
                fr = F[factors[r - 1]]
                for m in harmonics_of(n):
                    if conjugate and m < 0:
                        pos = table.get((n, -m), 0)
                        table[(n, m)] = sp.conjugate(pos) if pos != 0 else sp.Integer(0)
                        continue
                    terms = []
                    for (n1, m1), v1 in prev.items():
                        if n1 >= n:
                            continue
                        v2 = fr.get((n - n1, m - m1))
                        if v2 is not None and v2 != 0 and v1 != 0:
                            terms.append(v1 * v2)
                    if terms:
                        table[(n, m)] = prog.assign(f"P{mi}_{r}_{n}_{_mname(m)}", sp.Add(*terms))
        # 2. the contributions c_n(m)
        for m in harmonics_of(n):
            if conjugate and m < 0:
                pos = Y[(n, -m)]
                Y[(n, m)] = sp.conjugate(pos) if pos != 0 else sp.Integer(0)
                continue
            acc = ode.B.subs(S, sp.I * m * OMEGA) * _input_coeff(m) if n == 1 else sp.Integer(0)
            for mi, mono in enumerate(ode.monomials):
                table = P.get((mi, len(_factor_list(mono))), {})
                if (n, m) in table:
                    acc -= mono.coeff * table[(n, m)]
            Y[(n, m)] = prog.assign(f"Y_{n}_{_mname(m)}", g(m) * acc) if acc != 0 else sp.Integer(0)
        # 3. factor series at order n
        for kind, d in kinds:
            for m in harmonics_of(n):
                if kind == "y":
                    val = (sp.I * m * OMEGA) ** d * Y[(n, m)] if d else Y[(n, m)]
                elif n == 1:
                    val = (sp.I * m * OMEGA) ** d * _input_coeff(m) if d else _input_coeff(m)
                else:
                    continue
                if val != 0:
                    F[(kind, d)][(n, m)] = val
    for (n, m), v in Y.items():
        prog.outputs[(n, m)] = v
    return prog


def _mname(m: int) -> str:
    return str(m) if m >= 0 else f"m{-m}"


class _Ring:
    """Exact expansion of programs in a sparse polynomial ring (sympy.polys.rings)."""

    def __init__(self, ode: PolynomialODE, ms: Iterable[int]) -> None:
        self.ms = sorted(set(ms))
        gsyms = [G(m) for m in self.ms]
        try:
            gens = [*gsyms, OMEGA, Q0, *ode.params]
            self.R, *_ = ring(gens, sp.QQ_I)
            for mono in ode.monomials:
                self.R.from_expr(mono.coeff)
            self.ground: set = set()
        except Exception:  # non-polynomial coefficients: keep parameters in the ground domain
            gens = [*gsyms, OMEGA, Q0]
            self.R, *_ = ring(gens, sp.EX)
            self.ground = set(ode.params)
        self.env = {s: g for s, g in zip(gens, self.R.gens)}
        self.gsyms = gsyms

    def const(self, expr: sp.Expr):
        return self.R.ground_new(self.R.domain.from_sympy(expr))

    def evaluate(self, prog: Program) -> dict:
        env = dict(self.env)
        values = {}
        for sym, expr in prog.assignments:
            if sym.name.startswith("G_"):
                continue  # G_m stay generators
            env[sym] = self._interp(expr, env)
        for key, expr in prog.outputs.items():
            values[key] = self._interp(sp.sympify(expr), env)
        return values

    def _interp(self, expr, env):
        if self.ground and expr.free_symbols <= self.ground:
            return self.const(expr)
        if isinstance(expr, sp.Mul) and self.ground:
            coeff = [a for a in expr.args if a.free_symbols <= self.ground]
            rest = [a for a in expr.args if not a.free_symbols <= self.ground]
            out = self.const(sp.Mul(*coeff))
            for a in rest:
                out = out * self._interp(a, env)
            return out
        return interpret(expr, env, self.const)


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
    interprets the engine's program directly, without code generation.
    """
    order = check_order(order, "order")
    prog = harmonic_program(ode, order)
    env = {k: np.asarray(v, dtype=complex) for k, v in _param_env(ode, values, scalar=False).items()}
    Om = np.asarray(Omega, dtype=float)
    env[OMEGA] = Om.astype(complex)
    env[Q0] = np.asarray(Q0_value, dtype=complex)
    keys = [(n, m) for n in range(1, order + 1) if prog.outputs.get((n, m), 0) != 0]
    values = prog.pruned(keys).evaluate(env, complex)
    out = {n: values.get((n, m), 0j) for n in range(1, order + 1)}
    if per_order:
        return out
    return sum(out.values())


class HarmonicSeries(Printable):
    """All harmonic contributions ``c_n(m)`` of an ODE up to some order.

    Create with :func:`harmonic_series`. The forms of a contribution:

    * ``"H1"``: expanded polynomial in ``H_1(j k Omega)`` values (as the paper's
      Eq. OutputFT is written), ``Q0`` and the nonlinear coefficients;
    * ``"explicit"``: the same with ``H_1`` replaced by ``B/L`` (fully explicit);
    * ``"nested"``: the unexpanded nested form straight from the recursion.
    """

    def __init__(self, ode: PolynomialODE, order: int) -> None:
        self.ode = ode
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
    def _expanded(self) -> dict:
        ms = [int(s.name[2:]) if not s.name.startswith("G_m") else -int(s.name[3:])
              for s, _ in self.program.assignments if s.name.startswith("G_")]
        self._ring = _Ring(self.ode, ms)
        return self._ring.evaluate(self.program)

    def _check(self, n: int, m: int) -> None:
        check_order(n, "n", self.order)
        if not isinstance(m, (int, np.integer)) or isinstance(m, bool):
            raise OrderError(f"`m` must be an integer harmonic; got {m!r}")

    def contribution(self, n: int, m: int = 1, form: str = "H1") -> sp.Expr:
        """The closed-form contribution ``c_n(m)`` of order ``n`` at harmonic ``m``."""
        self._check(n, m)
        if abs(m) > n or (n - m) % 2:
            return sp.Integer(0)
        if form == "nested":
            return self.program.pruned([(n, m)]).expressions()[(n, m)]
        if form not in ("H1", "explicit"):
            raise OrderError(f"`form` must be 'H1', 'explicit' or 'nested'; got {form!r}")
        poly = self._expanded[(n, m)]
        expr = poly.as_expr() if hasattr(poly, "as_expr") else sp.sympify(poly)
        return expr.xreplace(self._g_subs(form))

    def _g_subs(self, form: str) -> dict:
        out = {}
        h1 = H(1)
        for sym in self._ring.gsyms:
            name = sym.name
            m = -int(name[3:]) if name.startswith("G_m") else int(name[2:])
            s_m = sp.I * m * OMEGA
            if form == "H1" and self.ode.B != 0:
                out[sym] = h1(s_m) / self.ode.B.subs(S, s_m)
            else:
                out[sym] = 1 / sp.expand(self.ode.L.subs(S, s_m))
        return out

    def total(self, m: int = 1, order: int | None = None, form: str = "H1") -> sp.Expr:
        """``c(m)`` truncated at ``order`` (default: the series order)."""
        order = self.order if order is None else check_order(order, "order", self.order)
        return sp.Add(*(self.contribution(n, m, form) for n in range(1, order + 1)))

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
    n = check_order(n, "n", 10)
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
