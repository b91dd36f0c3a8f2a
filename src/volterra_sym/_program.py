"""Straight-line programs: the shared representation between the engine and codegen.

The probing and harmonic algorithms are dynamic programmes over lower orders. Their
natural output is not one huge expression but an ordered list of assignments
``name = expr`` in which each ``expr`` refers to inputs and earlier names: a DAG
whose size grows polynomially with the order. A :class:`Program` holds it and can

* be pruned to what some outputs need (:meth:`Program.pruned`),
* be flattened into one sympy expression per output (:meth:`Program.expressions`),
* be interpreted in any commutative algebra that has ``+``, ``*`` and integer
  powers (:meth:`Program.evaluate`): numpy arrays, Python complex numbers, or sparse
  polynomial rings for exact expansion,
* be printed as code by :mod:`volterra_sym.codegen`.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Callable, Mapping

import numpy as np
import sympy as sp

__all__ = ["Program", "ProgramAlgebra", "interpret"]


@dataclass
class Program:
    """An ordered list of assignments with named inputs and outputs.

    Attributes
    ----------
    inputs : tuple of sympy.Symbol
        Free symbols the program reads.
    assignments : list of (sympy.Symbol, sympy.Expr)
        In dependency order; each expression reads inputs and earlier targets.
    outputs : dict
        Output key (any hashable, e.g. ``(n, m)``) to the expression giving it.
    """

    inputs: tuple[sp.Symbol, ...]
    assignments: list[tuple[sp.Symbol, sp.Expr]] = field(default_factory=list)
    outputs: dict[Any, sp.Expr] = field(default_factory=dict)

    def assign(self, name: str | sp.Symbol, expr: sp.Expr) -> sp.Expr:
        """Append ``name = expr`` and return the symbol (or ``expr`` itself if trivial).

        ``name`` is a string (a complex symbol of that name is made) or the target symbol
        itself (e.g. an internal one, :mod:`volterra_sym._symbols`).
        """
        expr = sp.sympify(expr)
        if expr.is_Atom or (isinstance(expr, sp.Mul) and len(expr.args) == 2 and expr.args[0].is_Number and expr.args[1].is_Symbol):
            return expr
        sym = name if isinstance(name, sp.Symbol) else sp.Symbol(name, complex=True)
        self.assignments.append((sym, expr))
        return sym

    def pruned(self, keys: list | None = None) -> "Program":
        """A copy keeping the outputs ``keys`` (default: all) and what they need."""
        keys = list(self.outputs) if keys is None else keys
        outputs = {k: self.outputs[k] for k in keys}
        need: set[sp.Symbol] = set().union(*(sp.sympify(e).free_symbols for e in outputs.values())) if outputs else set()
        kept = []
        for sym, expr in reversed(self.assignments):
            if sym in need:
                kept.append((sym, expr))
                need |= expr.free_symbols
        kept.reverse()
        return Program(self.inputs, kept, outputs)

    def expressions(self) -> dict[Any, sp.Expr]:
        """Each output as one nested (unexpanded) sympy expression of the inputs."""
        env: dict[sp.Symbol, sp.Expr] = {}
        for sym, expr in self.assignments:
            env[sym] = expr.xreplace(env)
        return {k: sp.sympify(e).xreplace(env) for k, e in self.outputs.items()}

    def evaluate(self, env: Mapping[sp.Symbol, Any], const: Callable[[sp.Expr], Any] = complex) -> dict[Any, Any]:
        """Interpret the program with input values ``env``; ``const`` converts numbers."""
        values: dict[sp.Symbol, Any] = dict(env)
        cache: dict[sp.Expr, Any] = {}
        for sym, expr in self.assignments:
            values[sym] = interpret(expr, values, const, cache)
        return {k: interpret(sp.sympify(e), values, const, cache) for k, e in self.outputs.items()}

    def count_ops(self) -> int:
        """Total operation count of the assignments and outputs (a size measure)."""
        return sum(sp.count_ops(e) for _, e in self.assignments) + sum(
            sp.count_ops(e) for e in self.outputs.values()
        )

    def __repr__(self) -> str:
        return (
            f"Program({len(self.inputs)} inputs, {len(self.assignments)} assignments, "
            f"{len(self.outputs)} outputs)"
        )


class ProgramAlgebra:
    """Base of the harmonic recursion's sympy algebras: every table entry an assignment of ``prog``.

    A subclass sets ``prog`` and defines ``frequency(m)`` (the real frequency of harmonic ``m``),
    ``line(j, m)`` (``U_j(m)``, the input line of channel ``j``), ``solve`` and ``drive``
    (:class:`volterra_sym._convolution.Algebra`); the rest is the same for every model and input.
    """

    zero = sp.Integer(0)
    prog: Program

    def frequency(self, m: Any) -> sp.Expr:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def line(self, j: int, m: Any) -> sp.Expr:  # pragma: no cover - every subclass defines it
        raise NotImplementedError

    def is_zero(self, value: sp.Expr) -> bool:
        return value == 0

    def input(self, j: int, m: Any, d: int) -> sp.Expr:
        return (sp.I * self.frequency(m)) ** d * self.line(j, m) if d else self.line(j, m)

    def derivative(self, m: Any, d: int, value: sp.Expr) -> sp.Expr:
        return (sp.I * self.frequency(m)) ** d * value

    def coefficient(self, index: int, mono: Any) -> sp.Expr:
        return mono.coeff

    def total(self, terms: list) -> sp.Expr:
        return sp.Add(*terms)

    def name(self, label: str, value: sp.Expr) -> sp.Expr:
        return self.prog.assign(label, value)

    def conjugate(self, value: sp.Expr) -> sp.Expr:
        return sp.conjugate(value)


def interpret(expr: sp.Expr, env: Mapping[sp.Symbol, Any], const: Callable[[sp.Expr], Any], cache: dict | None = None) -> Any:
    """Evaluate a sympy expression tree of ``+``, ``*`` and integer powers in another algebra.

    Symbols are looked up in ``env``; numbers (including ``I`` and rationals) go
    through ``const``; ``conjugate`` nodes (from ``harmonic_program(conjugate=True)``)
    apply ``numpy.conj``. Any other node is an error, never a silent approximation.
    """
    if cache is not None and expr in cache:
        return cache[expr]
    if expr.is_Symbol:
        out = env[expr]
    elif expr.is_Number or expr is sp.I or (expr.is_number and not expr.free_symbols):
        out = const(expr)
    elif isinstance(expr, sp.Add):
        args = [interpret(a, env, const, cache) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = out + a
    elif isinstance(expr, sp.Mul):
        args = [interpret(a, env, const, cache) for a in expr.args]
        out = args[0]
        for a in args[1:]:
            out = out * a
    elif isinstance(expr, sp.conjugate):
        out = np.conj(interpret(expr.args[0], env, const, cache))
    elif isinstance(expr, sp.Pow) and expr.exp.is_Integer:
        base = interpret(expr.base, env, const, cache)
        e = int(expr.exp)
        out = base**e if e >= 0 else 1 / (base ** (-e))
    else:
        raise TypeError(f"cannot interpret {type(expr).__name__} node {expr} in a program")
    if cache is not None:
        cache[expr] = out
    return out
