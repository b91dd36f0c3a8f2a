"""The template context of a generated module for a system of polynomial ODEs (issue 12).

A :class:`~volterra_sym._derivation.Derivation` whose ``ode`` is a
:class:`~volterra_sym._system.PolynomialSystem` becomes a
:class:`SystemModuleContext`: a :class:`~volterra_sym.codegen._context.ModuleContext`
(same header, arguments, documentation, runtime) whose harmonic bodies return **every
output at once**. Each body ``_c{m}`` is one straight-line program over the orders, from
:func:`~volterra_sym._system_harmonics.system_harmonic_program`: per harmonic
``1/det L(j m Omega)`` and the solver coefficients, then the convolution of every order, all
outputs sharing every table. The program is rewritten for fewer and cheaper array
operations, the same numbers (:func:`_solver_assignments`): each solve is collected over its
product tables (parameters folded into order-independent coefficients), the coefficients are
computed in real arithmetic from the real and imaginary parts of the determinant and the
adjugate entries (:mod:`~volterra_sym.codegen._system_solver`), the tables hold half their
value (no doubled factors) and a static table sums each conjugate pair once.
The bodies run the recursion on :func:`coupling_outputs` of the system: a power of a linear
form of the outputs (``a*(y1 - y2)**3``) is one auxiliary output with one power chain instead
of one product table per expanded monomial (the same numbers, half the operations on
two_dof); only the original outputs are returned.

Forcing: the ``q`` inputs share one frequency, ``u_j = Q0_j sin(Omega t)``. With one input
the amplitude argument is ``Q0`` (the single-equation convention); with ``q > 1`` the
public arguments are by default ``Omega, <params>, Q0_1, ..., Q0_q`` (the engine's
:func:`~volterra_sym._system_harmonics.amplitude_symbols`, in input order; ``arguments=``
may reorder them, but lists every amplitude), and ``Q0_j = 0`` leaves input ``j`` unforced.
Nonlinear input terms (``b*y1*u``, ``a*u**2``, ``y1*u'``) need nothing of their own: the
program convolves an input factor's lines ``U_j(+-1) = -+j Q0_j/2`` like an output's, so
they land in the product tables and the collected solves as any other monomial
(:func:`coupling_outputs` leaves a degree with an input factor expanded). Every
``c_{i,n}(m)`` stays homogeneous of degree ``n`` in the amplitudes, so ``convergence``
estimates the ratio to the radius of convergence along the ray of the given amplitudes
(``r (Q0_1, ..., Q0_q)``, at ``r = 1``).

The public functions (``templates/system_harmonics.py.jinja``) take ``output=``: an
output index (from 0), an output name, or ``None`` (the default) for every output
stacked on a leading axis of length ``p``. Stability is the Routh-Hurwitz conditions
of ``det L(s)`` (:mod:`volterra_sym._stability`), printed as Hurwitz minors of its
normalised coefficients. A system module has no kernel
evaluators (``KERNELS`` is empty; kernels per output and input tuple are
:func:`volterra_sym._system_probing.system_kernel`).
"""

from __future__ import annotations

import os
import textwrap
from dataclasses import dataclass

import sympy as sp

from .._convolution import OMEGA
from .._derivation import Derivation
from .._indicator import indicator_source
from .._model import S
from .._progress import progress_iter
from .._stability import hurwitz_conditions
from .._symbols import meaning
from .._system import PolynomialSystem
from .._system_harmonics import SOLVER_KINDS, amplitude_symbols, system_harmonic_program
from ._context import Argument, ModuleContext, _arguments, _signature, _source_label
from ._cost import block_size
from ._explicit_path import fix_denominator
from ._printer import StrictNumPyPrinter
from ._straight import Line, straight_line
from ._system_solver import real_coefficients

__all__ = ["SystemStage", "SystemHarmonic", "SystemModuleContext", "build_system_context", "coupling_outputs"]


@dataclass(frozen=True)
class SystemStage:
    """Order ``n`` of a system body: statements, then per output the printed ``c_{i,n}(m)`` ("" if zero).

    ``before`` is the list returned when the truncation stops before this order.
    """

    n: int
    lines: tuple[Line, ...]
    values: tuple[str, ...]
    first: tuple[bool, ...]
    before: str
    ops: int


@dataclass(frozen=True)
class SystemHarmonic:
    """The bodies ``_c{m}`` (every output) and ``_c{m}_orders`` of harmonic ``m``."""

    m: int
    orders: tuple[int, ...]
    stages: tuple[SystemStage, ...]
    result: str
    blocks: tuple[int, ...]
    blocks_orders: tuple[int, ...]


@dataclass(frozen=True)
class SystemModuleContext(ModuleContext):
    """A :class:`ModuleContext` for a system: ``p`` outputs, bodies returning all of them."""

    p: int
    #: the number of inputs; ``forcing`` is their forcing as docstring text (``u(t) = Q0 sin(Omega t)``
    #: for one input, one ``uj(t) = Q0_j sin(Omega t)`` per input for ``q > 1``)
    q: int
    forcing: str
    #: the amplitude arguments, ``("Q0",)`` or ``("Q0_1", ..., "Q0_q")``
    amplitude_names: tuple[str, ...]
    #: the nonlinear terms holding an input, as printed (empty when none)
    input_terms: tuple[str, ...]
    output_names: tuple[str, ...]
    equations: tuple[str, ...]
    determinant: str
    #: assignments of the normalised coefficients of ``det L(s)`` the printed ``stability`` conditions use
    stability_lines: tuple[str, ...]
    #: for each harmonic, per output, the orders whose contribution is not identically zero
    output_orders: dict
    system_harm: tuple[SystemHarmonic, ...]

    @property
    def forcing_text(self) -> str:
        """The forcing as docstring text, one ``u_j(t) = Q0_j sin(Omega t)`` per input."""
        return self.forcing

    def template_for(self, backend: str) -> str:
        """The top-level template of ``backend`` ("numpy" or "numba") for a system module."""
        return "system_module.py.jinja" if backend == "numpy" else "system_numba_module.py.jinja"


def _solver_assignments(prog, values: dict, params: set = frozenset()) -> tuple[list, dict, set]:
    """The program on private names, each solve ``sum_j M_j P_j`` with real-arithmetic coefficients.

    Every coefficient ``M_j`` of a harmonic ``m != 0`` is rewritten by
    :func:`~volterra_sym.codegen._system_solver.real_coefficients` (real and imaginary parts of
    ``det L`` and of the adjugate entries in ``w = m Omega``, one complex assembly each); the
    solver entries it does not read are dropped. A coefficient it cannot rewrite keeps the
    complex form: ``det L(s_m)`` and the adjugate entries in Horner form in ``_s_m = j m Omega``
    and ``DetInv_m`` the reciprocal of the determinant's Horner form. The static harmonic
    (real) keeps its closed form. ``params`` (the public argument symbols) and the solver
    symbols are returned as order-independent.
    """
    rename = {s: sp.Symbol("_" + s.name) for s, _ in prog.assignments}
    dets, asg, invariant, frequencies, polys, solver = {}, [], set(), {}, {}, {}
    for s, e in prog.assignments:
        kind = getattr(meaning(s), "kind", None)
        e = sp.sympify(e).xreplace(values)
        if kind in SOLVER_KINDS:
            polys[s] = e.xreplace(polys)
            solver[rename[s]] = (kind, _harmonic_of(s), polys[s])
        if kind in ("determinant", "adjugate"):
            e = _horner_in_frequency(e, _harmonic_of(s), asg, frequencies, invariant)
        if kind == "determinant":
            dets[s] = e
            continue
        if kind == "inverse":
            e = fix_denominator(e)
        elif kind == "determinant inverse":
            e = e.xreplace(dets) if _harmonic_of(s) else fix_denominator(e.xreplace(dets))
        if kind in SOLVER_KINDS:
            invariant.add(rename[s])
        asg.append((rename[s], e.xreplace(rename)))
    asg = _half_tables(asg)
    asg = [b for s, e in asg for b in _static_table(s, _collect_solve(e, set(solver)))]
    solver.update({s: ("frequency", 0, e) for s, e in asg if s in frequencies.values()})
    invariant |= set(params)
    return real_coefficients(asg, solver, invariant), rename, invariant


def _half_tables(asg: list) -> list:
    """Every product table ``_P...`` holds half its value; its consumers (the solves) take twice it.

    A square's table ``sum 2*Y_a*Y_b + Y_c**2`` then needs no doubled factors (``2*Y_a``), the
    factor 2 folded into the order-independent solve coefficients; a higher power's table
    (``P_3 = sum P_2*Y``) keeps its form.
    """
    tables = {s for s, _ in asg if s.name.startswith("_P")}
    twice = {s: 2 * s for s in tables}
    return [(s, sp.expand(e.xreplace(twice) / 2) if s in tables else e.xreplace(twice)) for s, e in asg]


def _static_table(sym: sp.Symbol, expr: sp.Expr) -> list[tuple[sp.Symbol, sp.Expr]]:
    """A product table at harmonic 0 (``_P..._0``, real) as ``H + conj(H) + U``, each conjugate pair once.

    Its terms come in conjugate pairs ``t + conj(t)`` (``Y_{a,i} conj(Y_{b,i})`` and its mirror)
    besides the self-conjugate ones ``U``; ``H`` sums one term of each pair, halving the products.
    Returns ``[(H, sum), (sym, H + conj(H) + U)]``, or ``[(sym, expr)]`` without pairs.
    """
    if not (sym.name.startswith("_P") and sym.name.endswith("_0")) or not isinstance(expr, sp.Add):
        return [(sym, expr)]
    rest, half = list(expr.args), []
    for t in expr.args:
        mirror = sp.conjugate(t)
        if t in rest and mirror != t and mirror in rest:
            rest.remove(t)
            rest.remove(mirror)
            half.append(t)
    if not half:
        return [(sym, expr)]
    h = sp.Symbol(sym.name.replace("_P", "_Ph", 1))
    return [(h, sp.Add(*half)), (sym, h + sp.conjugate(h) + sp.Add(*rest))]


def _harmonic_of(symbol: sp.Symbol) -> int:
    index = meaning(symbol).index
    return index[-1] if isinstance(index, tuple) else index


def _horner_in_frequency(expr: sp.Expr, m: int, asg: list, frequencies: dict, invariant: set) -> sp.Expr:
    """``expr`` (a polynomial in ``Omega`` at harmonic ``m != 0``) in Horner form in ``_s_m = j m Omega``.

    ``_s_m`` is appended to ``asg`` (and ``invariant``) the first time; ``m = 0`` is returned unchanged.
    """
    if m == 0 or OMEGA not in expr.free_symbols:
        return expr
    if m not in frequencies:
        frequencies[m] = sp.Symbol(f"_s_{m}" if m > 0 else f"_s_m{-m}")
        asg.append((frequencies[m], sp.I * m * OMEGA))
        invariant.add(frequencies[m])
    s = frequencies[m]
    try:
        poly = sp.Poly(sp.expand(expr.xreplace({OMEGA: s / (sp.I * m)})), s)
    except sp.PolynomialError:
        return expr
    if any(c.has(sp.I) for c in poly.coeffs()):
        return expr
    out = sp.Integer(0)  # Horner in s alone: the coefficients (rational in the parameters) stay whole
    for c in poly.all_coeffs():
        out = out * s + c
    return out


def _collect_solve(expr: sp.Expr, solver: set) -> sp.Expr:
    """A solve ``Adj L(j k Omega) r / det`` as ``sum_j M_j P_j``: one order-independent coefficient per table.

    ``r`` is linear in the product tables ``P_j`` (its entries ``-b*P0 - a*P1``, ``a*P1``); collected, each
    output costs one complex product per table, the parameters folded into the coefficients ``M_j``
    (on two_dof a coefficient can vanish: ``Y0_n_0`` needs no ``P1``). Other assignments are returned as is.
    """
    free = expr.free_symbols
    if not free & solver:
        return expr
    tables = sorted((s for s in free if s.name.startswith("_P")), key=lambda x: x.name)
    if not tables:
        return expr
    parts = sp.collect(sp.expand(expr), tables, evaluate=False)
    if any(k not in tables for k in parts):
        return expr
    return sp.Add(*(k * sp.factor_terms(parts[k]) for k in tables if k in parts))


def _harmonic(prog, m: int, p: int, orders: tuple, top: int, ctx: tuple) -> SystemHarmonic:
    asg, rename, invariant, real, zero = ctx
    keys = [(i, n, m) for n in orders for i in range(p)]
    outputs = {k: sp.sympify(prog.outputs.get(k, 0)).xreplace(rename) for k in keys}
    stages_in, done, defined = [], set(), {s for s, _ in asg}
    for n in orders:
        pp = prog.pruned([k for k in keys if k[1] <= n and outputs[k] != 0])
        targets = [rename[s] for s, _ in pp.assignments if rename[s] not in done and rename[s] in defined]
        done |= set(targets)
        stages_in.append((n, targets, [outputs[(i, n, m)] for i in range(p) if outputs[(i, n, m)] != 0]))
    printed = straight_line(asg, stages_in, real=real, invariant=invariant)
    stages, seen = [], [False] * p
    for n, st in zip(orders, printed):
        it = iter(st.values)
        values = tuple(next(it) if outputs[(i, n, m)] != 0 else "" for i in range(p))
        before = "[" + ", ".join(f"_acc{i}" if seen[i] else zero for i in range(p)) + "]"
        first = tuple(bool(v) and not seen[i] for i, v in enumerate(values))
        seen = [s or bool(v) for s, v in zip(seen, values)]
        stages.append(SystemStage(n, tuple(st.lines), values, first, before, st.ops))
    result = "[" + ", ".join(f"_acc{i}" if seen[i] else zero for i in range(p)) + "]"
    lines = [[ln for st in stages if st.n <= k for ln in st.lines] for k in range(1, top + 1)]
    blocks = tuple(block_size(body, rows=p) for body in lines)
    rows = tuple(block_size(body, rows=p * k) for k, body in enumerate(lines, 1))
    return SystemHarmonic(m, orders, tuple(stages), result, blocks, rows)


def _stability(der: Derivation, real: list[str]) -> tuple[tuple[str, ...], tuple[str, ...], bool, tuple[str, ...]]:
    """Routh-Hurwitz conditions of ``det L(s)`` in the public arguments (printed, readable, never, lines).

    With a numeric leading coefficient the printed conditions are the Hurwitz minors in the
    normalised coefficients ``_h{i}`` of ``s**i`` (``lines`` assigns them): the same polynomials
    as the expanded conditions in the text, a third of their array operations.
    """
    values = der.internal_values()
    conditions = [sp.sympify(c).xreplace(values) for c in hurwitz_conditions(der.ode.determinant, S)]
    coeffs = sp.Poly(sp.expand(der.ode.determinant), S).all_coeffs()[::-1]
    lines, printed_forms = [], conditions
    if coeffs[-1].is_number:
        normed = [sp.expand(c / coeffs[-1]).xreplace(values) for c in coeffs]
        names = [f"_h{i}" for i in range(len(normed))]
        generic = [c if c.is_number else sp.Symbol(n) for c, n in zip(normed, names)]
        printed_forms = hurwitz_conditions(sp.Add(*(c * S**i for i, c in enumerate(generic))), S)
        printer = StrictNumPyPrinter(real=real)
        lines = [f"{n} = {printer.doprint(c)}" for c, n in zip(normed, names) if not c.is_number]
    printer = StrictNumPyPrinter(real=[*real, *(f"_h{i}" for i in range(len(coeffs)))])
    printed, text, never = [], [], False
    for expr, form in zip(conditions, printed_forms):
        if expr.is_number:
            never = never or not bool(expr > 0)
            continue
        printed.append(printer.doprint(form))
        text.append(f"{sp.sstr(expr)} > 0")
    return tuple(printed), tuple(text), never, tuple(lines)


def _power_of_linear_form(poly: sp.Expr, ys: list) -> tuple[sp.Expr, sp.Expr, int] | None:
    """``(c, l, d)`` when the homogeneous ``poly`` is ``c * l**d`` with ``l`` a linear form in two or more outputs."""
    coeff, factors = sp.factor_list(poly, *ys)
    if len(factors) != 1 or factors[0][1] < 2:
        return None
    form, d = factors[0]
    if sp.Poly(form, *ys).total_degree() != 1 or len(form.free_symbols & set(ys)) < 2:
        return None
    lead = sp.Poly(form, *ys).coeffs()[0]
    return (coeff * lead ** d, sp.expand(form / lead), d) if lead.is_number else None


def coupling_outputs(system: PolynomialSystem) -> PolynomialSystem:
    """``system`` with each power of a linear form in the outputs (``a*(y1 - y2)**3``) made one auxiliary output.

    A term ``c * (w . y)**d`` of an equation (the whole degree-``d`` part of that equation, no
    derivatives or inputs) becomes ``c * z**d`` with the new output ``z`` and the equation
    ``z - w . y = 0``: the same system (``det L`` unchanged), whose recursion keeps one power
    chain of ``z`` instead of one table per expanded monomial (two_dof: 7 product tables become 3).
    The auxiliary outputs come after the original ones; returns ``system`` itself when none is found.
    """
    ys = [sp.Dummy(f"y{k}") for k in range(system.p)]
    forms: list[sp.Expr] = []
    equations = list(system.equations)
    for i, row in enumerate(system.monomials):
        for d in sorted({m.degree for m in row}):
            monos = [m for m in row if m.degree == d]
            if any(m.u_factors or any(e for _, e in m.y_factors) for m in monos):
                continue
            found = _power_of_linear_form(sp.Add(*(m.coeff * sp.Mul(*(ys[k] for k, _ in m.y_factors)) for m in monos)), ys)
            if found is None:
                continue
            coeff, form, d = found
            if form not in forms:
                forms.append(form)
            z = sp.Function(f"_coupling{forms.index(form)}")(system.t)
            equations[i] += coeff * z ** d - sp.Add(*(m.expr(system.outputs, system.inputs, system.t) for m in monos))
    if not forms:
        return system
    back = dict(zip(ys, system.outputs))
    zs = [sp.Function(f"_coupling{k}")(system.t) for k in range(len(forms))]
    equations += [z - form.xreplace(back) for z, form in zip(zs, forms)]
    return PolynomialSystem(equations, [*system.outputs, *zs], system.inputs, params=system.params)


def _harmonics(der: Derivation, real: list[str], zero: str) -> tuple[tuple, tuple, dict, dict]:
    system, N = der.ode, der.orders
    prog = system_harmonic_program(coupling_outputs(system), N, conjugate=True)
    params = {der.symbol(n) for n, _ in der.public}
    asg, rename, invariant = _solver_assignments(prog, der.internal_values(), params)
    top = max(der.harmonics)
    per_output = {m: tuple(tuple(n for n in range(1, N + 1) if prog.outputs.get((i, n, m), 0) != 0)
                           for i in range(system.p)) for m in range(top + 1)}
    nonzero = {m: tuple(sorted(set().union(*per_output[m]))) for m in per_output}
    supported = tuple(m for m in range(top + 1) if m in der.harmonics or not nonzero[m])
    ctx = (asg, rename, invariant, real, zero)
    harm = tuple(_harmonic(prog, m, system.p, nonzero[m], N, ctx)
                 for m in progress_iter(supported, desc=f"{der.name}: harmonics", unit="harmonic"))
    return harm, supported, {m: nonzero[m] for m in supported}, {m: per_output[m] for m in supported}


def _forcing(system: PolynomialSystem) -> str:
    """The forcing as docstring text: ``u(t) = Q0 sin(Omega t)`` for one input, else one per input."""
    if system.q == 1:
        return "``u(t) = Q0 sin(Omega t)``"
    amps = amplitude_symbols(system)
    return ", ".join(f"``{u}(t) = {a} sin(Omega t)``" for u, a in zip(system.input_names, amps))


def _public(der: Derivation, items) -> tuple[Argument, ...]:
    """The documented arguments; with ``q > 1`` inputs ``Omega`` and each ``Q0_j`` say which input they force."""
    system, out = der.ode, _arguments(der, items)
    if system.q == 1:
        return out
    amps = {a.name: u for u, a in zip(system.input_names, amplitude_symbols(system))}
    docs = {"Omega": "Forcing frequency (rad/s) of every input, u_j(t) = Q0_j sin(Omega t)."}
    docs.update({a: f"Forcing amplitude of the input {u}: {u}(t) = {a} sin(Omega t) (0: unforced)."
                 for a, u in amps.items()})
    return tuple(Argument(a.name, a.default, docs[a.name]) if a.name in docs and a.name not in der.argument_docs
                 else a for a in out)


def _terminates(system: PolynomialSystem, N: int) -> bool:
    """Whether the series is a polynomial of degree ``<= N`` in the amplitudes.

    A linear system, or one whose nonlinear terms hold inputs only (``a*u**2``): no output
    factor feeds a product back, so no order exceeds the highest degree of a term.
    """
    monos = [m for row in system.monomials for m in row]
    return all(not m.y_factors for m in monos) and max((m.degree for m in monos), default=1) <= N


def _common(der: Derivation, root: str | os.PathLike | None, equation: str) -> dict:
    """The fields a system module shares with a single-equation one (names, arguments, docs)."""
    description = textwrap.wrap(" ".join(der.description.split()), 88) if der.description else []
    return dict(
        name=der.name,
        title=f"{der.name}: generated Volterra-series evaluators for the system {equation}.",
        source_file=_source_label(der, root),
        equation=equation,
        description=tuple(description),
        source=tuple(textwrap.wrap("Source: " + " ".join(der.source.split()), 88) if der.source.strip() else []),
        max_order=der.orders,
        argument_names=tuple(n for n, _ in der.public),
        kernel_argument_names=tuple(n for n, _ in der.kernel_arguments),
        public=_public(der, der.public),
        kernel_arguments=_arguments(der, der.kernel_arguments),
        signature=_signature(der.public),
        call=", ".join(n for n, _ in der.public),
        kernel_call=", ".join(n for n, _ in der.kernel_arguments),
        indicator_source=indicator_source(),
        derivation=der,
    )


def build_system_context(der: Derivation, root: str | os.PathLike | None = None) -> SystemModuleContext:
    """The typed template context of a system derivation (see the module docstring)."""
    system = der.ode
    real = [n for n, _ in der.public]
    zero = "(" + " + ".join(real) + ") * 0j"
    harm, supported, nonzero, per_output = _harmonics(der, real, zero)
    stability, stability_text, never, stability_lines = _stability(der, real)
    equations = system.equation_strs()
    common = _common(der, root, "; ".join(equations))
    terminates = {m: not nonzero[m] or _terminates(system, der.orders) for m in supported}
    base = dict(common, linear_operator=sp.sstr(system.L.tolist()), supported_m=supported,
                zero_m=tuple(m for m in supported if not nonzero[m]), nonzero_orders=nonzero, kernels=(), harm=(),
                stability=stability, stability_text=stability_text, always_unstable=never, equilibrium="",
                series_terminates=terminates)
    return SystemModuleContext(
        **base, p=system.p, q=system.q, forcing=_forcing(system),
        amplitude_names=tuple(a.name for a in amplitude_symbols(system)), output_names=system.output_names,
        input_terms=tuple(system._side_str([(m.coeff, m.factors)]) for row in system.monomials for m in row
                          if m.u_factors), equations=equations,
        stability_lines=stability_lines,
        determinant=sp.sstr(sp.collect(system.determinant, S)), output_orders=per_output, system_harm=harm)

