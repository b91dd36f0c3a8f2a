"""The cost model of generated bodies: operation counts and cache-sized blocks.

Two decisions of code generation rest on it, both made on typed data (sympy
expressions and :class:`~volterra_sym.codegen._straight.Line` records), never on
printed text:

* **which path evaluates ``c(m)``** -- the closed forms of ``c_n(m)`` are used up to
  the highest order where they cost fewer operations than the recursion
  (:func:`operation_count`, :func:`cumulative_ops`);
* **points per block** -- each body is run in blocks whose live temporaries fit about
  the per-core L2 cache (:func:`live_arrays`, :func:`block_size`).

:func:`operation_count` counts the numpy operations the strict printer emits for an
expression: one per binary ``+``/``-``/``*``/``/``, unary minus and function call, integer powers
as the products the printer writes (``x**2`` and ``x**n``, ``n > 8``: one), and the
modulus ``re**2 + im**2`` and division that a two-argument ``_inverse`` computes.
"""

from __future__ import annotations

from typing import Iterable, Sequence

import sympy as sp

from ._printer import ComplexInverse, ScaledComplex

__all__ = ["operation_count", "cumulative_ops", "live_arrays", "block_size", "BLOCK_BYTES", "BLOCK_MIN", "BLOCK_MAX"]

#: Working set of one block of a generated body, bytes (about the per-core L2 cache).
BLOCK_BYTES = 3 * 2**19
#: Points per block: a power of two from ``BLOCK_MIN`` to ``BLOCK_MAX``.
BLOCK_MIN, BLOCK_MAX = 2048, 8192


def _power_ops(exp: sp.Expr) -> int:
    if not exp.is_Integer:
        return 1
    n = abs(int(exp))
    own = 1 if n == 2 or n > 8 else max(n - 1, 0)
    return own + (1 if exp.is_negative else 0)


def _product_ops(expr: sp.Mul) -> int:
    """A product as printed: ``-c*x*y/z`` (sign once, a division in place of a product).

    The numeric factors (``0.5``, ``I``) are one literal (``0.5j``); a negative real one
    is one unary minus.
    """
    const = sp.Mul(*(f for f in expr.args if f.is_number))
    factors = [f for f in expr.args if not f.is_number]
    inner = 0
    for f in factors:
        den = isinstance(f, sp.Pow) and f.exp.is_number and f.exp.is_negative
        inner += operation_count(1 / f) if den else operation_count(f)
    n = len(factors) + (const not in (1, -1))
    return inner + n - 1 + bool(const.is_negative)


def operation_count(expr: sp.Expr) -> int:
    """Numpy operations of ``expr`` as printed by :class:`~volterra_sym.codegen._printer.StrictNumPyPrinter`.

    Examples
    --------
    >>> import sympy as sp
    >>> x, y = sp.symbols("x y")
    >>> operation_count(3*x*y + x**3)
    4
    """
    expr = sp.sympify(expr)
    if expr.is_Atom:
        return 1 if expr.is_Number and expr.is_negative else 0
    if isinstance(expr, sp.Add):  # a negative term is subtracted; all negative: one unary minus
        signs = [t.could_extract_minus_sign() for t in expr.args]
        inner = sum(operation_count(-t if neg else t) for t, neg in zip(expr.args, signs))
        return inner + len(expr.args) - 1 + all(signs)
    if isinstance(expr, sp.Mul):
        return _product_ops(expr)
    inner = sum(operation_count(a) for a in expr.args)
    if isinstance(expr, sp.Pow):
        return operation_count(expr.base) + _power_ops(expr.exp)
    if isinstance(expr, ComplexInverse):
        return inner + (4 if len(expr.args) == 2 else 2)
    if isinstance(expr, ScaledComplex):
        return inner + 2
    return inner + 1


def cumulative_ops(stages: Sequence) -> list[int]:
    """Operations after each stage (:attr:`Stage.ops <volterra_sym.codegen._straight.Stage.ops>`, summed)."""
    total, out = 0, []
    for st in stages:
        total += st.ops
        out.append(total)
    return out


def live_arrays(lines: Iterable) -> int:
    """Most private names alive at once in straight-line ``lines`` (assigned minus deleted)."""
    live: set[str] = set()
    most = 0
    for line in lines:
        if line.is_del:
            live.difference_update(line.names)
        elif line.target is not None and line.target.startswith("_"):
            live.add(line.target)
            most = max(most, len(live))
    return most


def block_size(lines: list, rows: int = 0) -> int:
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


def harmonic_blocks(entry, top: int) -> tuple[tuple[int, ...], tuple[int, ...]]:
    """Block sizes of ``_c{m}`` and ``_c{m}_orders`` for the truncation orders ``1..top``.

    ``entry`` is a :class:`~volterra_sym.codegen._context.HarmonicEntry`: a truncation
    uses the nested body where one exists, the factored closed forms up to ``K`` for
    the per-order rows, and the recursion's stages otherwise.
    """
    ex = entry.explicit
    truncs = ex.truncations if ex else ()
    staged = ex.stages if ex else ()
    one, rows = [], []
    for N in range(1, top + 1):
        dp_lines = [ln for st in entry.stages if st.n <= N for ln in st.lines]
        body = [t for t in truncs if t.n <= N]
        if truncs and N <= truncs[-1].n:
            one.append(block_size(body[-1].lines) if body else BLOCK_MAX)
        else:
            one.append(block_size(dp_lines))
        if ex and N <= ex.K:
            rows.append(block_size([ln for st in staged if st.n <= N for ln in st.lines], rows=N))
        else:
            rows.append(block_size(dp_lines, rows=N))
    return tuple(one), tuple(rows)
