"""Straight-line numpy code from engine programs: grouping, CSE, scheduling, printing.

The engine's :class:`~volterra_sym._program.Program` objects are dynamic
programmes over orders (kernels: interval DP; harmonics: convolutions of lower
orders). This module turns one into the body of a generated function:

1. **grouping** -- in every product, the factors that do not change from order to
   order (numbers, public arguments, ``G_m = 1/L(j m Omega)``) are collected into
   one sub-product, so ``-a*G_1`` is computed once and reused at every order;
2. **CSE** -- :func:`sympy.cse` over all statements finds the remaining common
   subexpressions (``conjugate(Y_1_1)``, ``Omega**2``, ...);
3. **scheduling** -- statements are emitted in *stages* (e.g. one per order, so a
   truncated evaluation can return early), each temporary just before its first
   use, in a deterministic order; temporaries are then numbered ``_tmp0, _tmp1, ...``
   in emission order;
4. **printing** -- through :class:`~volterra_sym.codegen._printer.StrictNumPyPrinter`,
   which knows which names hold real values.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable, Sequence

import sympy as sp

from ._cost import block_size, live_arrays, operation_count  # block sizing moved to _cost
from ._printer import StrictNumPyPrinter

__all__ = ["Line", "Stage", "straight_line", "block_size", "live_arrays"]


class Line(str):
    """One printed statement of a generated body, carrying what it writes, touches and costs.

    It is the statement's text (a ``str``, so templates print it as it is) plus typed
    data for the decisions made on it: ``target`` (the name assigned, ``None`` for a
    ``del``), ``names`` (the private names it writes or reads), ``ops`` (operations of
    the printed right-hand side, :func:`~volterra_sym.codegen._cost.operation_count`)
    and ``is_del``.
    """

    target: str | None
    names: frozenset
    ops: int
    is_del: bool

    def __new__(cls, text: str, *, target: str | None = None, names: Iterable[str] = (), ops: int = 0,
                is_del: bool = False) -> "Line":
        line = super().__new__(cls, text)
        line.target, line.names, line.ops, line.is_del = target, frozenset(names), ops, is_del
        return line

    @classmethod
    def assign(cls, printer: StrictNumPyPrinter, name: str, op: str, expr: sp.Expr, *, update: bool = False,
               rebind: bool = False) -> "Line":
        """``name op expr`` (``op`` one of ``=``, ``+=``, ``-=``, ``*=``).

        ``update``: a link of a nested chain (a sum operand in parentheses); ``rebind``:
        written ``name = name op expr`` (not in place).
        """
        text = printer.doprint(expr)
        ops = operation_count(expr)
        if update and isinstance(expr, sp.Add):
            text = f"({text})"
        if rebind:
            text, ops = f"{name} = {name} {op[0]} {text}", ops + 1
        else:
            text = f"{name} {op} {text}"
        names = {name} | {s.name for s in expr.free_symbols if s.name.startswith("_")}
        return cls(text, target=name, names=names, ops=ops)


@dataclass
class Stage:
    """One stage of a generated body: its lines, the printed value of each output and its expression."""

    key: object
    lines: list[Line]
    values: list[str]
    value_exprs: list[sp.Expr] = field(default_factory=list)

    @property
    def ops(self) -> int:
        """Operations of this stage: its statements (one per assignment) and its outputs."""
        lines = sum(ln.ops + 1 for ln in self.lines if not ln.is_del)
        return lines + sum(operation_count(e) + 1 for e in self.value_exprs)


def _group_invariants(expr: sp.Expr, invariant: set, memo: dict, defs: list) -> sp.Expr:
    """Replace the invariant part of every product in ``expr`` by a shared symbol."""

    def fix(node: sp.Expr) -> sp.Expr:
        if not isinstance(node, sp.Mul):
            return node
        inv, var = [], []
        for f in node.args:
            (inv if f.free_symbols <= invariant else var).append(f)
        if not var or len(inv) < 2 and not (inv and not inv[0].is_Symbol and not inv[0].is_Number):
            return node
        part = sp.Mul(*inv)
        if part.is_Symbol or not part.free_symbols:
            return node
        if part not in memo:
            sym = sp.Symbol(f"_inv{len(memo)}")
            memo[part] = sym
            defs.append((sym, part))
        return sp.Mul(memo[part], *var)

    return expr.replace(lambda n: isinstance(n, sp.Mul), fix)


def _power_chains(exprs: list[sp.Expr], defs: list[tuple[sp.Symbol, sp.Expr]]) -> list[sp.Expr]:
    """Share integer powers: ``x**3``, ``x**5``, ``x**7`` become ``x2 = x**2``, ``x3 = x2*x``, ``x5 = x3*x2``, ...

    New definitions are appended to ``defs``; returns ``exprs`` with the powers replaced.
    A lone ``x**2`` is left alone (numpy squares it in one pass).
    """
    powers: dict[sp.Expr, set[int]] = {}
    for e in exprs:
        for node in sp.preorder_traversal(e):
            if isinstance(node, sp.Pow) and node.exp.is_Integer and abs(int(node.exp)) >= 2 and not node.base.is_number:
                powers.setdefault(node.base, set()).add(abs(int(node.exp)))
    repl: dict[sp.Expr, sp.Expr] = {}
    for base in sorted(powers, key=sp.default_sort_key):
        wanted = sorted(powers[base])
        if wanted == [2]:
            continue
        have: dict[int, sp.Expr] = {1: base}

        def ensure(e: int) -> sp.Expr:
            if e in have:
                return have[e]
            pair = next(((h, e - h) for h in sorted(have, reverse=True) if e - h in have), None)
            if pair is None:
                pair = (e // 2, e - e // 2)
                ensure(pair[0])
                ensure(pair[1])
            x, y = have[pair[0]], have[pair[1]]
            sym = sp.Symbol(f"_pow{len(defs)}")
            defs.append((sym, x**2 if x == y else x * y))
            have[e] = sym
            return sym

        for e in wanted:
            sym = ensure(e)
            repl[sp.Pow(base, e)] = sym
            repl[sp.Pow(base, -e)] = 1 / sym
    if not repl:
        return list(exprs)
    return [e.xreplace(repl) for e in exprs]


def straight_line(
    assignments: Sequence[tuple[sp.Symbol, sp.Expr]],
    stages: Sequence[tuple[object, Sequence[sp.Symbol], Sequence[sp.Expr]]],
    *,
    real: Iterable[str],
    invariant: Iterable[sp.Symbol] = (),
    nested: bool = False,
) -> list[Stage]:
    """Schedule and print ``assignments`` in stages.

    Parameters
    ----------
    assignments : sequence of (Symbol, Expr)
        In dependency order; targets are private names (starting with ``_``).
    stages : sequence of (key, targets, outputs)
        For each stage the targets it must have computed (in order) and the output
        expressions it returns; a target is computed in the first stage that lists
        it (or that needs it).
    real : iterable of str
        Names of input symbols holding real values (public arguments).
    invariant : iterable of Symbol
        Symbols whose products are order-independent (inputs, ``G_m`` targets).
    nested : bool
        Evaluate nested forms ``f*(c + g*(d + ...))`` of the targets from the inside
        out, updating one array in place (see :func:`_nested_assign`).

    Returns
    -------
    list of Stage
    """
    names, exprs, inv_defs, n_outs = _grouped(assignments, stages, set(invariant))
    body, temps, outs = _common_subexpressions(names, exprs, inv_defs, n_outs, nested)
    return _Scheduler(StrictNumPyPrinter(real=real), body, temps, nested).run(stages, outs)


def _grouped(assignments, stages, invariant: set) -> tuple[list, list, list, int]:
    """Targets and invariant groups with their expressions, then the outputs (power chains shared)."""
    defs = dict(assignments)
    targets = [s for s, _ in assignments]
    memo: dict[sp.Expr, sp.Symbol] = {}
    inv_defs: list[tuple[sp.Symbol, sp.Expr]] = []
    grouped = {s: _group_invariants(defs[s], invariant, memo, inv_defs) for s in targets}
    out_exprs = [sp.sympify(e) for _, _, outs in stages for e in outs]
    chained = _power_chains([*(grouped[s] for s in targets), *(e for _, e in inv_defs), *out_exprs], inv_defs)
    k, n_outs = len(targets), len(out_exprs)
    inv_defs[: len(chained) - k - n_outs] = [
        (sym, e) for (sym, _), e in zip(inv_defs, chained[k : len(chained) - n_outs])
    ]
    names = [*targets, *(s for s, _ in inv_defs)]
    exprs = [*chained[:k], *(e for _, e in inv_defs), *chained[len(chained) - n_outs :]]
    return names, exprs, inv_defs, n_outs


def _common_subexpressions(names, exprs, inv_defs, n_outs, nested) -> tuple[dict, dict, list]:
    """CSE over every statement: the bodies of ``names``, the temporaries and the reduced outputs."""
    repl, reduced = sp.cse(exprs, symbols=sp.numbered_symbols("_cse"), order="none")
    numbers = {}
    for sym, e in repl:  # a number (3*I) or a negated symbol (-k) is not worth a temporary
        e = e.xreplace(numbers)
        if e.is_number or (e.could_extract_minus_sign() and (-e).is_Symbol):
            numbers[sym] = e
    if numbers:
        repl = [(sym, e.xreplace(numbers)) for sym, e in repl if sym not in numbers]
        reduced = [e.xreplace(numbers) for e in reduced]
    if nested:  # products that cse shared in some places but not in others (inside nested sums)
        for sym, e in repl:
            if isinstance(e, sp.Mul):  # (an expression without all of e's symbols cannot contain it)
                fs = e.free_symbols
                reduced = [r.subs(e, sym) if fs <= r.free_symbols else r for r in reduced]
    body = dict(zip(names, reduced[: len(names)]))
    outs = reduced[len(names) :]
    temps = dict(repl)
    temps.update({s: body[s] for s, _ in inv_defs})
    # sums inside products get their own (in-place accumulated) temporaries
    hoisted: dict[sp.Expr, sp.Symbol] = {}
    for sym in list(body):
        body[sym] = _hoist_sums(body[sym], hoisted, temps)
    for sym in list(temps):
        temps[sym] = _hoist_sums(temps[sym], hoisted, temps)
    return body, temps, [_hoist_sums(e, hoisted, temps) for e in outs]


class _Scheduler:
    """Emits statements in stages, each temporary just before its first use, numbered in order."""

    def __init__(self, printer: StrictNumPyPrinter, body: dict, temps: dict, nested: bool) -> None:
        self.printer, self.body, self.temps, self.nested = printer, body, temps, nested
        self.rename: dict[sp.Symbol, sp.Symbol] = {}
        self.emitted: set[sp.Symbol] = set()

    def run(self, stages, outs: list) -> list[Stage]:
        result, k = [], 0
        for key, stage_targets, stage_outs in stages:
            lines: list[Line] = []
            for s in stage_targets:
                if s not in self.emitted:
                    self.emit(s, lines)
            values, value_exprs = [], []
            for _ in stage_outs:
                e = outs[k]
                k += 1
                self.need(e, lines)
                e = e.xreplace(self.rename)
                value_exprs.append(e)
                values.append(self.printer.doprint(e))
            result.append(Stage(key, lines, values, value_exprs))
        _add_dels(result)
        return result

    def show(self, sym: sp.Symbol, expr: sp.Expr, lines: list) -> None:
        expr = expr.xreplace(self.rename)
        if sym in self.temps:
            new = sp.Symbol(f"_tmp{len(self.rename)}")
            self.rename[sym] = new
            sym = new
        if self.printer.is_real(expr):
            self.printer.real_names.add(sym.name)
        chain = _nested_assign(self.printer, sym.name, expr) if self.nested else None
        lines.extend(chain or _assign(self.printer, sym.name, expr))

    def need(self, expr: sp.Expr, lines: list) -> None:
        for s in sorted(expr.free_symbols, key=lambda x: x.name):
            if s in self.temps and s not in self.emitted:
                self.emitted.add(s)
                self.need(self.temps[s], lines)
                self.show(s, self.temps[s], lines)
            elif s in self.body and s not in self.emitted:
                self.emit(s, lines)

    def emit(self, s: sp.Symbol, lines: list) -> None:
        self.emitted.add(s)
        self.need(self.body[s], lines)
        self.show(s, self.body[s], lines)


def _hoist_sums(expr: sp.Expr, memo: dict, temps: dict) -> sp.Expr:
    """Give every sum of three or more terms that is a factor of a product its own temporary."""

    def fix(node: sp.Expr) -> sp.Expr:
        if not isinstance(node, sp.Mul):
            return node
        args = []
        for f in node.args:
            if isinstance(f, sp.Add) and len(f.args) >= 3:
                if f not in memo:
                    memo[f] = sp.Symbol(f"_sum{len(memo)}")
                    temps[memo[f]] = f
                f = memo[f]
            args.append(f)
        return sp.Mul(*args)

    return expr.replace(lambda n: isinstance(n, sp.Mul), fix)


def _fresh(expr: sp.Expr) -> bool:
    """Whether numpy evaluates ``expr`` into a new array (safe to update in place)."""
    return isinstance(expr, (sp.Mul, sp.Pow, sp.Function)) and not expr.could_extract_minus_sign()


def _assign(printer: StrictNumPyPrinter, name: str, expr: sp.Expr) -> list[Line]:
    """``name = expr``; a complex sum of products is accumulated in place (``+=``, ``-=``).

    The first term is a fresh complex product, so the updates never touch an input
    or another name's array; array types without in-place operators (dask) fall
    back to ``name = name + term``.
    """
    if not isinstance(expr, sp.Add) or printer.is_real(expr):
        return [Line.assign(printer, name, "=", expr)]
    terms = sorted(expr.args, key=sp.default_sort_key)
    first = next((t for t in terms if _fresh(t) and not printer.is_real(t)), None)
    if first is None:
        return [Line.assign(printer, name, "=", expr)]
    rest = [t for t in terms if t is not first]
    real = [t for t in rest if printer.is_real(t)]
    cplx = [t for t in rest if not printer.is_real(t)]
    lines = [Line.assign(printer, name, "=", first)]
    if real:
        lines.append(Line.assign(printer, name, "+=", sp.Add(*real)))
    for t in cplx:
        if t.could_extract_minus_sign():
            lines.append(Line.assign(printer, name, "-=", -t))
        else:
            lines.append(Line.assign(printer, name, "+=", t))
    return lines


def _unnest(expr: sp.Expr) -> tuple[sp.Expr, list[tuple[str, sp.Expr]]]:
    """``expr`` as an innermost term and the updates that rebuild it: ``[("*", f), ("+", c), ...]``.

    A product with exactly one sum factor is the sum times the other factors; a sum
    with exactly one such product among its terms is that product plus the rest.
    """
    ops: list[tuple[str, sp.Expr]] = []
    while True:
        if isinstance(expr, sp.Mul):
            sums = [f for f in expr.args if isinstance(f, sp.Add)]
            if len(sums) != 1:
                break
            ops.append(("*", sp.Mul(*(f for f in expr.args if f is not sums[0]))))
            expr = sums[0]
        elif isinstance(expr, sp.Add):
            inner = [t for t in expr.args if isinstance(t, sp.Mul) and any(isinstance(f, sp.Add) for f in t.args)]
            if len(inner) != 1:
                break
            ops.append(("+", sp.Add(*(t for t in expr.args if t is not inner[0]))))
            expr = inner[0]
        else:
            break
    return expr, ops[::-1]


def _nested_assign(printer: StrictNumPyPrinter, name: str, expr: sp.Expr) -> list[Line] | None:
    """``name = expr`` for a nested form, from the innermost sum outwards, in place.

    ``g*(c + f*(d + e))`` becomes ``name = d + e``, ``name *= f``, ``name += c``,
    ``name *= g``: one array for the whole chain instead of a temporary per level.
    Updates are in place only once ``name`` holds a fresh complex array (a real array
    cannot take a complex update in place, an input must not be changed); before
    that they are ``name = name * f``. ``None`` when ``expr`` is not nested.
    """
    inner, ops = _unnest(expr)
    if len(ops) < 2:
        return None
    lines = _assign(printer, name, inner)
    fresh = isinstance(inner, sp.Add) or _fresh(inner)
    cplx = not printer.is_real(inner)
    updates: list[tuple[str, sp.Expr]] = []
    for op, operand in ops:
        if op == "+" and isinstance(operand, sp.Add):  # real terms summed in float, complex ones one by one
            terms = sorted(operand.args, key=sp.default_sort_key)
            real = [t for t in terms if printer.is_real(t)]
            if real:
                updates.append(("+", sp.Add(*real)))
            updates.extend(("+", t) for t in terms if not printer.is_real(t))
        else:
            updates.append((op, operand))
    for op, operand in updates:
        sign = op
        if op == "+" and operand.could_extract_minus_sign():
            sign, operand = "-", -operand
        lines.append(Line.assign(printer, name, sign + "=", operand, update=True,
                                 rebind=not (fresh and cplx)))
        fresh = True
        cplx = cplx or not printer.is_real(operand)
    return lines


def _add_dels(stages: list[Stage]) -> None:
    """Insert ``del`` after the last use of each private temporary (keeps the working set in cache).

    Names read by a stage's output values, and the accumulator ``_c``, are kept.
    """
    last: dict[str, tuple[int, int]] = {}
    keep: set[str] = {"_c", "_zero"}
    for si, st in enumerate(stages):
        for li, line in enumerate(st.lines):
            for nm in line.names:
                last[nm] = (si, li)
        for v in st.value_exprs:
            keep.update(s.name for s in v.free_symbols)
    dead: dict[tuple[int, int], list[str]] = {}
    for nm, pos in last.items():
        if nm not in keep:
            dead.setdefault(pos, []).append(nm)
    for si, st in enumerate(stages):
        out = []
        for li, line in enumerate(st.lines):
            out.append(line)
            if (si, li) in dead:
                freed = sorted(dead[(si, li)])
                out.append(Line("del " + ", ".join(freed), names=freed, is_del=True))
        st.lines = out
