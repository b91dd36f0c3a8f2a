"""Harmonic outputs of a system of polynomial ODEs for sinusoidal inputs, at polynomial cost.

Conventions (those of :mod:`volterra_sym._harmonics`, per output and input)
---------------------------------------------------------------------------
* Inputs ``u_j(t) = Q0_j sin(Omega t)`` on any subset of the ``q`` inputs (one frequency;
  ``Q0_j = 0``: input ``j`` unforced), ``U_j(+-1) = -+j Q0_j/2``. With one input the
  amplitude is the symbol ``Q0`` of the single equation; with ``q > 1`` inputs the program
  reads ``Q0_1 .. Q0_q`` (:func:`amplitude_symbols`).
* Steady outputs ``y_i(t) = sum_m c_i(m) e^{j m Omega t}``, ``c_i(m) = sum_n c_{i,n}(m)``,
  ``c_i(-m) = conj(c_i(m))`` for real parameters.
* ``c_{i,n}(m) = sum_{k, J} H^{(i)}_J(j k_1 Omega, ..., j k_n Omega) prod_r U_{J_r}(k_r)``
  over ``k in {+-1}^n`` with ``sum k = m`` and input tuples ``J``
  (:func:`system_brute_force_value`, the test oracle).

Algorithm
---------
The one recursion (:mod:`volterra_sym._convolution`): the nonlinear terms of each equation
are convolved as for one equation and the ``p`` per-equation sums ``r(n, m)`` solved together,

.. math::

    c_{:,n}(m) = L(jm\\Omega)^{-1}\\big[\\delta_{n1} B(jm\\Omega) U(m) - r(n, m)\\big]
              = \\frac{\\operatorname{adj} L(jm\\Omega)}{\\det L(jm\\Omega)}\\big[\\dots\\big].

The program (:func:`system_harmonic_program`) assigns ``Det_m = det L(j m Omega)``, its
reciprocal ``DetInv_m`` and the nonzero adjugate entries ``Adj{i}{k}_m`` once per harmonic:
the closed form, never a numeric matrix inverse. A system with ``p = 1`` runs exactly the
program of :func:`~volterra_sym._harmonics.harmonic_program` (``G_m = 1/L``, same names),
so its numbers are bit-identical; with ``p > 1`` monomials whose leading factors agree
share their partial-product tables (the expanded ``(y1 - y2)**3`` of two equations share
all of them).
"""

from __future__ import annotations

import itertools
from typing import Any, Mapping

import numpy as np
import sympy as sp
from sympy.printing.defaults import Printable

from ._convolution import OMEGA, Q0, Convolution, Harmonic, is_negative, mname, negate_harmonic
from ._model import S, s_symbols
from ._probing import _param_env, check_order
from ._program import Program, ProgramAlgebra
from ._progress import progress_iter
from ._symbols import internal_symbol, inverse_symbol
from ._system import PolynomialSystem, SystemMonomial
from ._validation import MAX_ORDER, check_int, real_array
from .errors import ModelError, OrderError, VolterraError

__all__ = [
    "amplitude_symbols",
    "system_harmonic_program",
    "system_harmonic_value",
    "system_brute_force_value",
    "output_index",
    "SOLVER_KINDS",
    "h1_symbol",
    "inverse_entry",
    "SystemHarmonicSeries",
    "system_harmonic_series",
]


def _check_system(system: object) -> PolynomialSystem:
    if not isinstance(system, PolynomialSystem):
        raise ModelError(f"`system` must be a PolynomialSystem (a single equation: use harmonic_value); "
                         f"got {type(system).__name__}")
    return system


def amplitude_symbols(system: PolynomialSystem) -> tuple[sp.Symbol, ...]:
    """The forcing amplitude symbol of each input: ``(Q0,)`` for one input, else ``(Q0_1, ..., Q0_q)``."""
    if system.q == 1:
        return (Q0,)
    return tuple(sp.Symbol(f"Q0_{j + 1}", real=True) for j in range(system.q))


def output_index(system: PolynomialSystem, output: object, name: str = "output") -> int:
    """``output`` (an index from 0 or an output name) as an index, or an :class:`OrderError` naming ``name``."""
    if isinstance(output, str):
        if output in system.output_names:
            return system.output_names.index(output)
    elif isinstance(output, (int, np.integer)) and not isinstance(output, bool) and 0 <= output < system.p:
        return int(output)
    raise OrderError(f"`{name}` must be an output index 0..{system.p - 1} or a name in {system.output_names} "
                     f"(or None for all outputs); got {output!r}")


#: Kinds of the internal symbols a system program assigns once per harmonic (order-independent).
SOLVER_KINDS = ("inverse", "determinant", "determinant inverse", "adjugate")


def _symbol(name: str, kind: str, index) -> sp.Symbol:
    return internal_symbol(name, kind, index, complex=True)


class _SystemProgramAlgebra(ProgramAlgebra):
    """The recursion's values for a system as sympy expressions, every entry a program assignment.

    ``solve`` applies ``adj L(j m Omega) / det L(j m Omega)`` (``p > 1``) or ``G_m = 1/L``
    (``p = 1``, as :class:`~volterra_sym._harmonics._ProgramAlgebra`).
    """

    def __init__(self, system: PolynomialSystem, prog: Program, conjugate: bool) -> None:
        self.sys, self.prog, self.conj = system, prog, conjugate
        self.amps = amplitude_symbols(system)
        self._solvers: dict[Harmonic, tuple] = {}

    def line(self, j: int, m: int) -> sp.Expr:
        """``U_j(m)``: ``-j Q0_j/2`` at ``m = +1``, ``+j Q0_j/2`` at ``m = -1``."""
        return -sp.I * self.amps[j] / 2 if m == 1 else sp.I * self.amps[j] / 2

    def _solver(self, m: int) -> tuple:
        """``(inverse determinant or G_m, adjugate entries)`` at ``j m Omega``, assigned once."""
        if m not in self._solvers:
            s_m = sp.I * self.frequency(m)
            if self.conj and is_negative(m):
                inv, adj = self._solver(negate_harmonic(m))
                self._solvers[m] = (sp.conjugate(inv), [[sp.conjugate(a) for a in row] for row in adj])
            elif self.sys.p == 1:
                self._solvers[m] = (self.prog.assign(inverse_symbol(m), 1 / self.sys.L[0, 0].subs(S, s_m)), [[1]])
            else:
                det = self.prog.assign(_symbol(f"Det_{mname(m)}", "determinant", m),
                                       sp.expand(self.sys.determinant.subs(S, s_m)))
                inv = self.prog.assign(_symbol(f"DetInv_{mname(m)}", "determinant inverse", m), 1 / det)
                adj = [[self.prog.assign(_symbol(f"Adj{i}{k}_{mname(m)}", "adjugate",
                                                         (i, k, *m) if isinstance(m, tuple) else (i, k, m)),
                                         sp.expand(self.sys.adjugate[i, k].subs(S, s_m)))
                        for k in range(self.sys.p)] for i in range(self.sys.p)]
                self._solvers[m] = (inv, adj)
        return self._solvers[m]

    def solve(self, m: int, sums: list) -> list:
        inv, adj = self._solver(m)
        # (inv * a) per entry: the products are the L^{-1} entries, order-independent
        return [sp.Add(*(inv * a * v for a, v in zip(row, sums))) for row in adj]

    def drive(self, i: int, m: int) -> sp.Expr:
        return sp.Add(*(self.sys.B[i, j].subs(S, sp.I * self.frequency(m)) * self.line(j, m)
                        for j in range(self.sys.q)))

    def frequency(self, m: int) -> sp.Expr:
        return m * OMEGA


def system_harmonic_program(
    system: PolynomialSystem, order: int, *, conjugate: bool = False, progress: bool | None = None
) -> Program:
    """Straight-line program of every contribution ``c_{i,n}(m)``, ``n <= order``, of every output.

    Outputs are keyed ``(i, n, m)`` (output index ``i`` from 0) for ``|m| <= n``,
    ``m = n mod 2`` (all other contributions vanish; a structurally zero one is ``0``).
    The program reads ``Omega``, the amplitudes :func:`amplitude_symbols` and the
    parameters; per harmonic it assigns ``Det_m``, ``DetInv_m = 1/Det_m`` and the adjugate
    entries ``Adj{i}{k}_m`` of ``L(j m Omega)`` (``p = 1``: ``G_m = 1/L(j m Omega)``, exactly
    the program of :func:`~volterra_sym._harmonics.harmonic_program`).

    Parameters
    ----------
    system : PolynomialSystem
    order : int
        Highest order, >= 1.
    conjugate : bool
        Negative harmonics as ``conjugate(...)`` of positive ones (real parameters and
        ``Omega`` only: the generated evaluators use it).
    progress : bool or None
        Progress bar over the orders (None: the package default).

    Raises
    ------
    ModelError
        ``system`` is not a PolynomialSystem (forcing names are refused by the model itself).
    OrderError
        ``order`` is not a positive integer.
    """
    system = _check_system(system)
    order = check_order(order, "order")
    prog = Program(inputs=(OMEGA, *amplitude_symbols(system), *system.params))
    conv = Convolution(system, _SystemProgramAlgebra(system, prog, conjugate), conjugate=conjugate,
                       share=system.p > 1)
    for _ in progress_iter(range(order), desc=f"system harmonic program, order {order}", unit="order",
                           progress=progress):
        conv.advance()
    for i, table in enumerate(conv.outputs):
        prog.outputs.update({(i, n, m): v for (n, m), v in table.items()})
    return prog


def _amplitudes(system: PolynomialSystem, value: object) -> list[np.ndarray]:
    """``Q0`` as one real array per input: a scalar/array (one input), a sequence or a mapping."""
    q = system.q
    if isinstance(value, Mapping):
        out = [np.float64(0.0)] * q
        for key, v in value.items():
            if isinstance(key, str) and key in system.input_names:
                j = system.input_names.index(key)
            elif isinstance(key, (int, np.integer)) and not isinstance(key, bool) and 0 <= key < q:
                j = int(key)
            else:
                raise VolterraError(f"`Q0` has the key {key!r}: keys must be input names {system.input_names} "
                                    f"or indices 0..{q - 1} (missing inputs are unforced)")
            out[j] = real_array(v, f"Q0[{key!r}]", "a forcing amplitude")
        return out
    if isinstance(value, (list, tuple)):
        if len(value) != q:
            raise VolterraError(f"`Q0` has {len(value)} entries but the system has {q} inputs "
                                f"{system.input_names}: give one amplitude per input (0: unforced)")
        return [real_array(v, f"Q0[{j}]", "a forcing amplitude") for j, v in enumerate(value)]
    if q > 1:
        raise VolterraError(f"`Q0` must give one amplitude per input {system.input_names} (a sequence or a "
                            f"mapping by name, 0 = unforced); got the single value {value!r:.60}")
    return [real_array(value, "Q0", "a forcing amplitude")]


def _outputs_of(system: PolynomialSystem, output: object) -> list[int]:
    return list(range(system.p)) if output is None else [output_index(system, output)]


def system_harmonic_value(
    system: PolynomialSystem,
    Omega: float | np.ndarray,
    Q0: object,
    values: Mapping[sp.Symbol | str, float],
    *,
    m: int = 1,
    order: int,
    output: int | str | None = None,
    per_order: bool = False,
):
    """Numeric ``c_i(m)`` truncated at ``order``, interpreted straight from the program.

    Parameters
    ----------
    system : PolynomialSystem
    Omega : float or array
        Forcing frequency (rad/s), shared by every forced input.
    Q0 : float, array, sequence or mapping
        The amplitudes of ``u_j = Q0_j sin(Omega t)``: a scalar or array (one input), a
        sequence of one per input, or a mapping input name (or index) -> amplitude
        (inputs left out, or given 0, are unforced).
    values : mapping
        Every parameter's value, by symbol or name (arrays broadcast with ``Omega``, ``Q0``).
    m : int
        Harmonic.
    order : int
        Truncation order.
    output : int, str or None
        An output index or name; None (default) stacks every output on a leading axis.
    per_order : bool
        Return a dict ``n -> c_{i,n}(m)`` instead of the sum over ``n``.

    Raises
    ------
    OrderError
        ``m``, ``order`` or ``output`` invalid.
    VolterraError
        ``Omega`` or an amplitude is not real, or ``Q0`` does not fit the inputs.
    """
    system = _check_system(system)
    order = check_order(order, "order", maximum=MAX_ORDER)
    m = check_int(m, "m", what="an integer harmonic")
    rows = _outputs_of(system, output)
    Om = real_array(Omega, "Omega", "a forcing frequency in rad/s")
    amps = _amplitudes(system, Q0)
    prog = system_harmonic_program(system, order)
    env = {k: np.asarray(v, dtype=complex) for k, v in _param_env(system, values, scalar=False).items()}
    env[OMEGA] = Om.astype(complex)
    env.update({s: a.astype(complex) for s, a in zip(amplitude_symbols(system), amps)})
    keys = [(i, n, m) for i in rows for n in range(1, order + 1) if prog.outputs.get((i, n, m), 0) != 0]
    out = prog.pruned(keys).evaluate(env, complex)
    shape = np.broadcast_shapes(Om.shape, *(a.shape for a in amps), *(np.shape(v) for v in env.values()))
    zero = np.zeros(shape, complex)[()]
    res = {n: [out.get((i, n, m), zero) + zero for i in rows] for n in range(1, order + 1)}
    pick = (lambda v: v[0]) if output is not None else np.stack
    if per_order:
        return {n: pick(v) for n, v in res.items()}
    return pick([sum(res[n][r] for n in res) for r in range(len(rows))])


def system_brute_force_value(
    system: PolynomialSystem,
    Omega: float,
    Q0: object,
    values: Mapping[sp.Symbol | str, float],
    *,
    n: int,
    m: int,
) -> np.ndarray:
    """``c_{i,n}(m)`` of every output by the plain sum over frequency and input tuples (test oracle).

    Sums the block kernels :func:`~volterra_sym._system_probing.system_kernel_program` at
    ``(j k_1 Omega, ..., j k_n Omega)`` times ``prod_r U_{J_r}(k_r)`` over every
    ``k in {+-1}^n`` with ``sum k = m`` and every tuple ``J`` of forced inputs
    (``2^n q^n`` terms; the block kernels summed over all orderings give the symmetric
    kernel's sum). ``n <= 7``; scalar ``Omega`` and amplitudes. Returns shape ``(p,)``.
    """
    from ._system_probing import system_kernel_program

    system = _check_system(system)
    n = check_order(n, "n", 7)
    m = check_int(m, "m", what="an integer harmonic")
    Om = float(real_array(Omega, "Omega", "a forcing frequency in rad/s"))
    amps = [float(a) for a in _amplitudes(system, Q0)]
    env = {k: complex(v) for k, v in _param_env(system, values).items()}
    svars = s_symbols(n)
    forced = [j for j, a in enumerate(amps) if a != 0.0]
    total = np.zeros(system.p, complex)
    for J in itertools.product(forced, repeat=n):
        prog = system_kernel_program(system, n, J)
        for ks in itertools.product((1, -1), repeat=n):
            if sum(ks) != m:
                continue
            weight = np.prod([-1j * k * amps[j] / 2 for j, k in zip(J, ks)])
            vals = prog.evaluate({**env, **{s: 1j * k * Om for s, k in zip(svars, ks)}})
            total += weight * np.array([complex(vals[i]) for i in range(system.p)])
    return total


class _SeriesAlgebra:
    """The recursion's values as expanded sympy polynomials in the ``H_1`` and ``L^{-1}`` entry symbols."""

    zero = sp.Integer(0)

    def __init__(self, system: PolynomialSystem) -> None:
        self.sys = system
        self.amps = amplitude_symbols(system)
        self._drives: dict[Any, tuple[int, int]] = {}

    def is_zero(self, value: sp.Expr) -> bool:
        return value == 0

    def line(self, j: int, m: int) -> sp.Expr:
        return -sp.I * self.amps[j] / 2 if m == 1 else sp.I * self.amps[j] / 2

    def drive(self, i: int, m: int) -> sp.Expr:
        marker = sp.Dummy(f"drive{i}_{m}")  # order 1: solved as H_1 U, see solve
        self._drives[marker] = (i, m)
        return marker

    def solve(self, m: int, sums: list) -> list:
        if sums[0] in self._drives:  # order 1: c_{i,1}(m) = sum_j H1_ij(j m Omega) U_j(m)
            return [sp.Add(*(h1_symbol(self.sys, i, j, m) * self.line(j, m) for j in range(self.sys.q)
                             if self.sys.H1[i, j] != 0)) for i in range(self.sys.p)]
        return [sp.expand(sp.Add(*(inverse_entry(self.sys, i, k, m) * v for k, v in enumerate(sums))))
                for i in range(self.sys.p)]

    def input(self, j: int, m: int, d: int) -> sp.Expr:
        return (sp.I * m * OMEGA) ** d * self.line(j, m) if d else self.line(j, m)

    def derivative(self, m: int, d: int, value: sp.Expr) -> sp.Expr:
        return sp.expand((sp.I * m * OMEGA) ** d * value)

    def coefficient(self, index: int, mono: SystemMonomial) -> sp.Expr:
        return mono.coeff

    def total(self, terms: list) -> sp.Expr:
        return sp.expand(sp.Add(*terms))

    def name(self, label: str, value: sp.Expr) -> sp.Expr:
        return value

    def conjugate(self, value: sp.Expr) -> sp.Expr:  # pragma: no cover - the series runs without conjugation
        return sp.conjugate(value)


def h1_symbol(system: PolynomialSystem, i: int, j: int, k: int) -> sp.Expr:
    """``H1_<output>_<input>(j k Omega)``: entry ``(i, j)`` of ``H_1`` as an applied function."""
    return sp.Function(f"H1_{system.output_names[i]}_{system.input_names[j]}")(sp.I * k * OMEGA)


def inverse_entry(system: PolynomialSystem, i: int, k: int, m: int) -> sp.Expr:
    """Entry ``(i, k)`` of ``L(j m Omega)^{-1}`` in the ``"H1"`` form.

    ``H1_ij / B_kj`` where column ``j`` of ``B`` has its only nonzero entry in row ``k``
    (``H_1`` then holds that column of ``L^{-1}``); else the symbol ``Linv_{i+1}{k+1}(j m Omega)``;
    0 where the adjugate entry vanishes.
    """
    if system.adjugate[i, k] == 0:
        return sp.Integer(0)
    for j in range(system.q):
        column = [system.B[r, j] != 0 for r in range(system.p)]
        if column[k] and sum(column) == 1:
            return h1_symbol(system, i, j, m) / system.B[k, j].subs(S, sp.I * m * OMEGA)
    return sp.Function(f"Linv_{i + 1}{k + 1}")(sp.I * m * OMEGA)


class SystemHarmonicSeries(Printable):
    """All harmonic contributions ``c_{i,n}(m)`` of a system up to some order, as closed forms.

    Create with :func:`system_harmonic_series`. The forms of a contribution:

    * ``"H1"``: expanded polynomial in the entries ``H1_<output>_<input>(j k Omega)`` of
      ``H_1``, the amplitudes and the nonlinear coefficients; an entry of
      ``L(j m Omega)^{-1}`` that ``H_1`` does not hold (no input acts on that equation alone)
      stays a symbol ``Linv_{i}{k}(j m Omega)`` (:func:`inverse_entry`);
    * ``"explicit"``: the same with every symbol replaced by its rational function of
      ``Omega`` (``H_1 = adj L B / det L``, ``L^{-1} = adj L / det L``): fully explicit;
    * ``"nested"``: the unexpanded nested form straight from the program.

    The expanded forms are computed with sympy, all orders at once on first use: fine
    for low orders (``order <= 5`` in seconds), slow beyond.
    """

    def __init__(self, system: PolynomialSystem, order: int) -> None:
        self.system = _check_system(system)
        self.order = check_order(order, "order")
        self.program = system_harmonic_program(system, self.order)
        self._expanded: list[dict] | None = None

    def __repr__(self) -> str:
        return (f"SystemHarmonicSeries(order={self.order}, outputs {self.system.output_names}, "
                f"{len(self.program.assignments)} recursion steps)")

    def _sympystr(self, printer) -> str:
        return repr(self)

    def _expansion(self) -> list[dict]:
        if self._expanded is None:
            conv = Convolution(self.system, _SeriesAlgebra(self.system))
            for _ in range(self.order):
                conv.advance()
            self._expanded = conv.outputs
        return self._expanded

    def _explicit(self, expr: sp.Expr) -> sp.Expr:
        sys = self.system
        subs = {}
        for fn in expr.atoms(sp.core.function.AppliedUndef):
            name, s_k = fn.func.__name__, fn.args[0]
            if name.startswith("Linv_"):
                i, k = int(name[5]) - 1, int(name[6]) - 1
                subs[fn] = sys.adjugate[i, k].subs(S, s_k) / sys.determinant.subs(S, s_k)
            else:
                i, j = next((i, j) for i in range(sys.p) for j in range(sys.q)
                            if name == f"H1_{sys.output_names[i]}_{sys.input_names[j]}")
                subs[fn] = sys.H1[i, j].subs(S, s_k)
        return expr.xreplace(subs)

    def contribution(self, output: int | str, n: int, m: int = 1, form: str = "H1") -> sp.Expr:
        """The closed-form contribution ``c_{output,n}(m)`` of order ``n`` at harmonic ``m``."""
        i = output_index(self.system, output)
        check_order(n, "n", self.order)
        m = check_int(m, "m", what="an integer harmonic")
        if form not in ("H1", "explicit", "nested"):
            raise OrderError(f"`form` must be 'H1', 'explicit' or 'nested'; got {form!r}")
        if abs(m) > n or (n - m) % 2:
            return sp.Integer(0)
        if form == "nested":
            key = (i, n, m)
            return self.program.pruned([key]).expressions()[key] if self.program.outputs.get(key, 0) != 0 else sp.Integer(0)
        value = self._expansion()[i].get((n, m), sp.Integer(0))
        return self._explicit(value) if form == "explicit" else value

    def total(self, output: int | str, m: int = 1, order: int | None = None, form: str = "H1") -> sp.Expr:
        """``c_{output}(m)`` truncated at ``order`` (default: the series order)."""
        order = self.order if order is None else check_order(order, "order", self.order)
        return sp.Add(*(self.contribution(output, n, m, form) for n in range(1, order + 1)))


def system_harmonic_series(system: PolynomialSystem, order: int) -> SystemHarmonicSeries:
    """Harmonic contributions ``c_{i,n}(m)`` of ``system`` for ``u_j = Q0_j sin(Omega t)``, ``n <= order``."""
    return SystemHarmonicSeries(system, order)
