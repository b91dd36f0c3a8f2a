"""Harmonic probing (Billings & Peyton Jones): Volterra kernels of a polynomial ODE.

Substituting the Volterra series ``y = sum_n y_n`` into the ODE and keeping the
terms of order ``n`` in the input gives, for every order,

.. math::

    L(s_1+\\dots+s_n)\\,H_n(s_{1:n}) = \\delta_{n1} B(s_1)
      - \\sum_{\\text{monomials } c\\,\\prod_r f_r} c
        \\sum_{\\text{compositions}} \\prod_r F_r(\\text{block}_r),

where a monomial with ``p`` output factors ``D^{d} y`` and ``q`` input factors
``D^{e} u`` is expanded over the compositions ``n = n_1 + ... + n_p + q``; the
output factor ``r`` takes the consecutive block of ``n_r`` arguments and
contributes ``(sum of its block)^{d_r} H_{n_r}(block)``, an input factor takes one
argument ``s`` and contributes ``s^{e}``.

The kernels built this way are **block** (unsymmetrised) kernels: products of lower
kernels on consecutive argument blocks. A block kernel defines the same Volterra
operator as its symmetrisation, and is far smaller; every function here states
which form it returns. :func:`symmetrize` and :func:`kernel_value` give the
symmetric kernel.
"""

from __future__ import annotations

import itertools
import math
from functools import lru_cache
from typing import Iterator, Mapping, Sequence

import sympy as sp
from sympy.printing.defaults import Printable

from .errors import ModelError, OrderError
from ._model import S, PolynomialODE, s_symbols
from ._program import Program
from ._progress import progress_iter
from ._validation import check_positive_int

__all__ = [
    "Relation",
    "KernelRelation",
    "kernel_relation",
    "kernel",
    "kernel_program",
    "symmetrize",
    "kernel_value",
    "check_order",
    "check_ode",
    "H",
]


def H(n: int) -> sp.Function:
    """The unevaluated kernel function ``H_n`` used in relations.

    Its order is the function's own attribute ``kernel_order`` (read back by
    :meth:`Relation.explicit`, never parsed from the name, never kept in a table).
    """
    return sp.Function(f"H_{n}", kernel_order=n)


def check_order(n: object, name: str = "n", maximum: int | None = None) -> int:
    """Validate an order argument: a positive integer (numpy integers accepted), at most ``maximum``."""
    return check_positive_int(n, name, maximum=maximum, what="a positive integer order")


def check_ode(ode: object, name: str = "ode") -> PolynomialODE:
    """``ode`` itself if it is a :class:`PolynomialODE`, else a :class:`ModelError` naming ``name``."""
    if not isinstance(ode, PolynomialODE):
        raise ModelError(
            f"`{name}` must be a PolynomialODE, e.g. PolynomialODE(y.diff(t, 2) + k*y + a*y**3 - u, y, u); "
            f"got {type(ode).__name__} {ode!r:.60}"
        )
    return ode


def compositions(total: int, parts: int, allowed: frozenset[int] | None = None) -> Iterator[tuple[int, ...]]:
    """Ordered tuples of ``parts`` positive integers summing to ``total`` (from ``allowed``)."""
    if parts == 0:
        if total == 0:
            yield ()
        return
    for first in range(1, total - parts + 2):
        if allowed is not None and first not in allowed:
            continue
        for rest in compositions(total - first, parts - 1, allowed):
            yield (first, *rest)


def _factor_list(mono) -> list[tuple[str, int]]:
    """Factors of a monomial in their fixed block order: output factors, then input factors."""
    return [("y", d) for d in mono.y_orders] + [("u", e) for e in mono.u_orders]


class Relation(Printable):
    """A printable kernel relation ``lhs = rhs`` (with an optional ``note``): the shared display.

    Subclasses set ``lhs``, ``rhs`` and ``note``; ``repr`` is bounded (``str`` gives the whole relation).
    """

    lhs: sp.Expr
    rhs: sp.Expr
    note: str = ""

    @property
    def eq(self) -> sp.Eq:
        """The relation as ``sympy.Eq(lhs, rhs)``."""
        return sp.Eq(self.lhs, self.rhs, evaluate=False)

    def _latex(self, printer) -> str:
        return printer._print(self.eq)

    def _sympystr(self, printer) -> str:
        text = f"{printer._print(self.lhs)} = {printer._print(self.rhs)}"
        return text + (f"   [{self.note}]" if self.note else "")

    def __repr__(self) -> str:
        text = sp.sstr(self)
        if len(text) <= _REPR_WIDTH:
            return text
        terms = len(sp.Add.make_args(sp.expand(sp.numer(sp.together(self.rhs)))))
        return f"{text[: _REPR_WIDTH - 40]} ... [{terms} terms; str() shows all]"


class KernelRelation(Relation):
    """The recursive relation ``H_n(s_1..s_n) = rhs`` for one order, in block form.

    ``rhs`` contains unevaluated lower kernels ``H_k(...)`` (sympy functions ``H_k``)
    applied to consecutive argument blocks, times ``1/L(s_1+...+s_n)``, written
    ``H_1(s_1+...+s_n)/B`` when the input operator ``B`` is a constant.
    """

    def __init__(self, ode: PolynomialODE, n: int, rhs: sp.Expr, note: str = "") -> None:
        self.ode, self.n, self.rhs, self.note = ode, n, rhs, note
        self.args_s = s_symbols(n)
        self.lhs = H(n)(*self.args_s)

    def explicit(self) -> sp.Expr:
        """The right-hand side with every lower kernel replaced by its explicit block form."""
        reps = {}
        for f in self.rhs.atoms(sp.Function):
            k = getattr(f.func, "kernel_order", None)
            if k is not None:
                reps[f] = kernel(self.ode, k).xreplace(dict(zip(s_symbols(k), f.args)))
        return self.rhs.xreplace(reps)


#: Longest plain ``repr`` of a :class:`KernelRelation` (``str`` gives the whole relation).
_REPR_WIDTH = 240


def kernel_relation(ode: PolynomialODE, n: int) -> KernelRelation:
    """The probing relation for ``H_n`` in terms of lower-order kernels (block form).

    Kernels that are structurally zero (e.g. every even order of an odd-symmetric
    system) are left out of the right-hand side; if ``H_n`` itself is zero the
    relation reads ``H_n = 0`` and :attr:`KernelRelation.note` says why.
    """
    ode = check_ode(ode)
    n = check_order(n)
    svars = s_symbols(n)
    total = sum(svars)
    alive = ode.nonzero_orders if n <= 64 else None
    if n == 1:
        return KernelRelation(ode, 1, ode.B.subs(S, svars[0]) / ode.L.subs(S, total))
    terms = []
    for mono in ode.monomials:
        factors = _factor_list(mono)
        p, q = len(mono.y_orders), len(mono.u_orders)
        for comp in compositions(n - q, p, alive):
            args = iter(svars)
            prod = mono.coeff
            for (kind, d), size in zip(factors, (*comp, *([1] * q))):
                block = [next(args) for _ in range(size)]
                if kind == "y":
                    prod *= sum(block) ** d * H(size)(*block)
                else:
                    prod *= block[0] ** d
            terms.append(prod)
    note = ""
    if not terms:
        note = (
            "zero: the system is odd in (y, u), so every even-order kernel vanishes"
            if ode.is_odd and n % 2 == 0
            else "zero: no nonlinear term produces this order"
        )
        return KernelRelation(ode, n, sp.Integer(0), note)
    return KernelRelation(ode, n, -sp.Add(*terms) * _outer(ode, total))


def _outer(ode: PolynomialODE, total: sp.Expr) -> sp.Expr:
    """``1/L(total)``, written ``H_1(total)/B`` when ``B`` is a constant (as the paper writes it)."""
    if ode.B != 0 and S not in ode.B.free_symbols:
        return H(1)(total) / ode.B
    return 1 / ode.L.subs(S, total)


def kernel_program(
    ode: PolynomialODE, n: int, svars: Sequence[sp.Symbol] | None = None, *, progress: bool | None = None
) -> Program:
    """Straight-line program for the block kernel ``H_n(s_1..s_n)``: interval DP.

    Every block kernel is a product of lower kernels on *consecutive* argument
    intervals, so ``H_n`` needs only the ``O(n^2)`` interval kernels
    ``K[i, j] = H_{j-i+1}(s_i..s_j)``; the composition sums are computed with
    partial products over intervals, at polynomial cost in ``n``. The output key is
    ``n``.
    """
    ode = check_ode(ode)
    n = check_order(n)
    svars = tuple(svars) if svars is not None else s_symbols(n)
    prog = Program(inputs=(*svars, *ode.params))
    K: dict[tuple[int, int], sp.Expr] = {}
    memo: dict[tuple[str, int, int, int], sp.Expr] = {}

    def factor(kind: str, d: int, i: int, j: int) -> sp.Expr:
        key = (kind, d, i, j)
        if key not in memo:
            if kind == "u":
                memo[key] = svars[i] ** d if i == j else sp.Integer(0)
            else:
                memo[key] = sp.Add(*svars[i : j + 1]) ** d * K[i, j] if d else K[i, j]
        return memo[key]

    for length in progress_iter(range(1, n + 1), desc=f"kernel H{n}", unit="order", progress=progress):
        for i in range(0, n - length + 1):
            j = i + length - 1
            total = sp.Add(*svars[i : j + 1])
            acc = ode.B.subs(S, svars[i]) if length == 1 else sp.Integer(0)
            for mono in ode.monomials:
                factors = _factor_list(mono)
                if len(factors) > length:
                    continue
                # P[r][c] = sum over splits of [i, c] into the first r factors
                p = len(factors)
                prev = {c: factor(*factors[0], i, c) for c in range(i, j - p + 2)}
                for r, f in enumerate(factors[1:], start=2):
                    cur = {}
                    for c in range(i + r - 1, j - p + r + 1):
                        cur[c] = sp.Add(*(prev[b] * factor(*f, b + 1, c) for b in range(i + r - 2, c)))
                    prev = cur
                acc -= mono.coeff * prev.get(j, 0)
            K[i, j] = prog.assign(f"K_{i}_{j}", acc / ode.L.subs(S, total))
    prog.outputs[n] = K[0, n - 1]
    return prog


@lru_cache(maxsize=256)
def _kernel_cached(ode: PolynomialODE, n: int) -> sp.Expr:
    return kernel_program(ode, n).expressions()[n]


def kernel(ode: PolynomialODE, n: int, *, h1: bool = False) -> sp.Expr:
    """The explicit **block** kernel ``H_n(s1..sn)`` as a nested sympy expression.

    Parameters
    ----------
    ode : PolynomialODE
    n : int
        Order, >= 1.
    h1 : bool
        If True, write first-order factors as the applied function ``H_1(s)``
        (``H_1(s1+...+sn)`` for the outer ``1/L``, when ``B`` is constant), as the
        paper writes its kernels. Otherwise fully explicit in the parameters.

    Returns
    -------
    sympy.Expr
        The block (unsymmetrised) kernel in ``s1..sn``; use :func:`symmetrize` for
        the symmetric kernel.
    """
    ode = check_ode(ode)
    n = check_order(n)
    expr = _kernel_cached(ode, n)
    if not h1:
        return expr
    return _rewrite_with_h1(ode, expr)


def _rewrite_with_h1(ode: PolynomialODE, expr: sp.Expr) -> sp.Expr:
    """Replace ``1/L(x)`` by ``H_1(x)/B`` (constant ``B``) and ``B(x)/L(x)`` by ``H_1(x)``."""
    if ode.B == 0 or S in ode.B.free_symbols:
        return expr
    h1 = H(1)
    L = ode.L

    def repl(node: sp.Expr) -> sp.Expr:
        if isinstance(node, sp.Pow) and node.exp.is_Integer and node.exp < 0:
            base = node.base
            # identify base == L(x) for x a sum of the s's
            svars = sorted(base.free_symbols & set(s_symbols(64)), key=str)
            if svars:
                arg = sp.Add(*svars)
                if sp.expand(base - L.subs(S, arg)) == 0:
                    return (h1(arg) / ode.B) ** (-node.exp)
        return node

    return expr.replace(lambda e: isinstance(e, sp.Pow), repl)


def symmetrize(expr: sp.Expr, svars: Sequence[sp.Symbol]) -> sp.Expr:
    """Symbolic symmetrisation ``(1/n!) sum_perm expr(s_perm)``; costs ``n!`` terms."""
    svars = tuple(svars)
    n = len(svars)
    if n > 7:
        raise OrderError(f"symbolic symmetrisation of order {n} needs {math.factorial(n)} terms; use n <= 7")
    terms = [expr.xreplace(dict(zip(svars, perm))) for perm in itertools.permutations(svars)]
    return sp.Add(*terms) / math.factorial(n)


def kernel_value(
    ode: PolynomialODE,
    n: int,
    s: Sequence[complex],
    values: Mapping[sp.Symbol | str, float],
    *,
    symmetric: bool = True,
) -> complex:
    """Numeric kernel value at one frequency tuple.

    Parameters
    ----------
    s : sequence of n complex numbers
        The Laplace arguments (``j*omega`` on the imaginary axis).
    values : mapping
        Parameter values by symbol or name.
    symmetric : bool
        True (default) averages the block kernel over all ``n!`` argument orders
        (the symmetric kernel; affordable for ``n <= 9``); False returns the block
        kernel value.
    """
    ode = check_ode(ode)
    n = check_order(n)
    if len(s) != n:
        raise OrderError(f"`s` must hold {n} frequencies for H_{n}; got {len(s)}")
    env = _param_env(ode, values)
    prog = kernel_program(ode, n)
    svars = s_symbols(n)
    if not symmetric:
        tuples = [tuple(s)]
    else:
        if n > 9:
            raise OrderError(f"symmetrising H_{n} numerically needs {math.factorial(n)} evaluations; use n <= 9")
        tuples = list(itertools.permutations(s))
    total = 0j
    for tup in tuples:
        env_s = {**env, **{v: complex(x) for v, x in zip(svars, tup)}}
        total += prog.evaluate(env_s)[n]
    return total / len(tuples)


def _param_env(ode: PolynomialODE, values: Mapping[sp.Symbol | str, float], scalar: bool = True) -> dict:
    """Every parameter's value (complex scalars, or as given), through the model's one check."""
    env = ode.parameter_values(values, complete=True)
    return {sym: complex(val) if scalar else val for sym, val in env.items()}
