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
4. **printing** -- through :class:`~volterra_sym.codegen.printer.StrictNumPyPrinter`,
   which knows which names hold real values.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Iterable, Sequence

import sympy as sp

from .printer import StrictNumPyPrinter

__all__ = ["Stage", "straight_line", "live_arrays", "block_size", "BLOCK_BYTES", "BLOCK_MIN", "BLOCK_MAX"]


@dataclass
class Stage:
    """One stage of a generated body: its code lines and the printed value of each output."""

    key: object
    lines: list[str]
    values: list[str]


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
    defs = dict(assignments)
    targets = [s for s, _ in assignments]
    inv_set = set(invariant)
    memo: dict[sp.Expr, sp.Symbol] = {}
    inv_defs: list[tuple[sp.Symbol, sp.Expr]] = []
    grouped = {s: _group_invariants(defs[s], inv_set, memo, inv_defs) for s in targets}
    out_exprs = [sp.sympify(e) for _, _, outs in stages for e in outs]
    chained = _power_chains([*(grouped[s] for s in targets), *(e for _, e in inv_defs), *out_exprs], inv_defs)
    k = len(targets)
    grouped = dict(zip(targets, chained[:k]))
    inv_defs[: len(chained) - k - len(out_exprs)] = [
        (sym, e) for (sym, _), e in zip(inv_defs, chained[k : len(chained) - len(out_exprs)])
    ]
    out_exprs = chained[len(chained) - len(out_exprs) :]
    names = [*targets, *(s for s, _ in inv_defs)]
    exprs = [*(grouped[s] for s in targets), *(e for _, e in inv_defs), *out_exprs]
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
            if isinstance(e, sp.Mul):
                reduced = [r.subs(e, sym) for r in reduced]
    body = dict(zip(names, reduced[: len(names)]))
    reduced_outs = reduced[len(names) :]
    temps = dict(repl)
    temps.update({s: body[s] for s, _ in inv_defs})
    # sums inside products get their own (in-place accumulated) temporaries
    hoisted: dict[sp.Expr, sp.Symbol] = {}
    for sym in list(body):
        body[sym] = _hoist_sums(body[sym], hoisted, temps)
    for sym in list(temps):
        temps[sym] = _hoist_sums(temps[sym], hoisted, temps)
    reduced_outs = [_hoist_sums(e, hoisted, temps) for e in reduced_outs]
    printer = StrictNumPyPrinter(real=real)
    rename: dict[sp.Symbol, sp.Symbol] = {}
    emitted: set[sp.Symbol] = set()
    result: list[Stage] = []
    counter = [0]

    def show(sym: sp.Symbol, expr: sp.Expr, lines: list[str]) -> None:
        expr = expr.xreplace(rename)
        if sym in temps:
            new = sp.Symbol(f"_tmp{counter[0]}")
            counter[0] += 1
            rename[sym] = new
            sym = new
        if printer.is_real(expr):
            printer.real_names.add(sym.name)
        chain = _nested_assign(printer, sym.name, expr) if nested else None
        lines.extend(chain or _assign(printer, sym.name, expr))

    def need(expr: sp.Expr, lines: list[str]) -> None:
        for s in sorted(expr.free_symbols, key=lambda x: x.name):
            if s in temps and s not in emitted:
                emitted.add(s)
                need(temps[s], lines)
                show(s, temps[s], lines)
            elif s in body and s not in emitted:
                emit(s, lines)

    def emit(s: sp.Symbol, lines: list[str]) -> None:
        emitted.add(s)
        need(body[s], lines)
        show(s, body[s], lines)

    k = 0
    for key, stage_targets, outs in stages:
        lines: list[str] = []
        for s in stage_targets:
            if s not in emitted:
                emit(s, lines)
        values = []
        for _ in outs:
            e = reduced_outs[k]
            k += 1
            need(e, lines)
            values.append(printer.doprint(e.xreplace(rename)))
        result.append(Stage(key, lines, values))
    _add_dels(result)
    return result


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


def _assign(printer: StrictNumPyPrinter, name: str, expr: sp.Expr) -> list[str]:
    """``name = expr``; a complex sum of products is accumulated in place (``+=``, ``-=``).

    The first term is a fresh complex product, so the updates never touch an input
    or another name's array; array types without in-place operators (dask) fall
    back to ``name = name + term``.
    """
    if not isinstance(expr, sp.Add) or printer.is_real(expr):
        return [f"{name} = {printer.doprint(expr)}"]
    terms = sorted(expr.args, key=sp.default_sort_key)
    first = next((t for t in terms if _fresh(t) and not printer.is_real(t)), None)
    if first is None:
        return [f"{name} = {printer.doprint(expr)}"]
    rest = [t for t in terms if t is not first]
    real = [t for t in rest if printer.is_real(t)]
    cplx = [t for t in rest if not printer.is_real(t)]
    lines = [f"{name} = {printer.doprint(first)}"]
    if real:
        lines.append(f"{name} += {printer.doprint(sp.Add(*real))}")
    for t in cplx:
        if t.could_extract_minus_sign():
            lines.append(f"{name} -= {printer.doprint(-t)}")
        else:
            lines.append(f"{name} += {printer.doprint(t)}")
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


def _nested_assign(printer: StrictNumPyPrinter, name: str, expr: sp.Expr) -> list[str] | None:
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
        text = printer.doprint(operand)
        if isinstance(operand, sp.Add):
            text = f"({text})"
        if fresh and cplx:
            lines.append(f"{name} {sign}= {text}")
        else:
            lines.append(f"{name} = {name} {sign} {text}")
        fresh = True
        cplx = cplx or not printer.is_real(operand)
    return lines


_TARGET = re.compile(r"^(_\w+) [-+*]?= ")


def live_arrays(lines: Iterable[str]) -> int:
    """Most private names alive at once in straight-line ``lines`` (assignments minus ``del``)."""
    live: set[str] = set()
    most = 0
    for line in lines:
        text = line.strip()
        if text.startswith("del "):
            live.difference_update(n.strip() for n in text[4:].split(","))
            continue
        m = _TARGET.match(text)
        if m:
            live.add(m.group(1))
            most = max(most, len(live))
    return most


#: Working set of one block of a generated body, bytes (about the per-core L2 cache).
BLOCK_BYTES = 3 * 2**19
#: Points per block: a power of two from ``BLOCK_MIN`` to ``BLOCK_MAX``.
BLOCK_MIN, BLOCK_MAX = 2048, 8192


def block_size(lines: list[str], rows: int = 0) -> int:
    """Points per block for a body whose ``lines`` keep at most ``live_arrays(lines)`` arrays alive.

    Counts 16 bytes (complex128) per live array and point, two more for the temporaries
    of an expression and ``rows`` for the per-order results; the largest power of two
    whose block fits :data:`BLOCK_BYTES` (bigger blocks: less call overhead per point,
    smaller ones: temporaries stay in cache).
    """
    per_point = 16 * (live_arrays(lines) + 2 + rows)
    chunk = BLOCK_MAX
    while chunk > BLOCK_MIN and chunk * per_point > BLOCK_BYTES:
        chunk //= 2
    return chunk


#: Private names of generated bodies: temporaries ``_tmpN`` and program targets ``_G_1``, ``_Y_3_1``, ...
_NAME = re.compile(r"\b_(?:tmp\d+|[A-Z][A-Za-z0-9_]*)\b")


def _add_dels(stages: list[Stage]) -> None:
    """Insert ``del`` after the last use of each private temporary (keeps the working set in cache).

    Names read by a stage's output values, and the accumulator ``_c``, are kept.
    """
    last: dict[str, tuple[int, int]] = {}
    keep: set[str] = {"_c", "_zero"}
    for si, st in enumerate(stages):
        for li, line in enumerate(st.lines):
            for nm in _NAME.findall(line):
                last[nm] = (si, li)
        for v in st.values:
            keep.update(_NAME.findall(v))
    dead: dict[tuple[int, int], list[str]] = {}
    for nm, pos in last.items():
        if nm not in keep:
            dead.setdefault(pos, []).append(nm)
    for si, st in enumerate(stages):
        out = []
        for li, line in enumerate(st.lines):
            out.append(line)
            if (si, li) in dead:
                out.append("del " + ", ".join(sorted(dead[(si, li)])))
        st.lines = out
