"""Symbols of the engine: the Laplace variable, and internal symbols that carry their meaning.

The engine and code generation introduce symbols of their own (``G_m = 1/L(j m
Omega)`` inside harmonic programs, their renamed copies in generated bodies, the
moduli ``R_m = |G_m|**2``). What such a symbol *means* travels with the symbol: it is
an :class:`InternalSymbol`, a sympy ``Symbol`` with a :class:`Meaning` attribute, set
when it is created and read by :func:`meaning` -- never parsed back out of its name,
and never kept in a table (this module holds no mutable state: two runs, two
derivations or two threads cannot see each other's symbols).

An internal symbol behaves as the plain ``Symbol`` of its name and assumptions in
every ordering sympy makes (its class reports the name ``Symbol`` to sympy's
``Basic.compare``, ``class_key`` and hash), so expressions holding it print, sort and
simplify exactly as they would with a plain symbol: generated code does not depend on
the representation. It is *not equal* to that plain symbol (sympy compares types), and
two internal symbols are equal when their names, assumptions and meanings are.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from .errors import VolterraError

__all__ = ["S", "Meaning", "InternalSymbol", "internal_symbol", "renamed", "meaning", "inverse_symbol",
           "inverse_index"]

#: The Laplace variable of the linear operators ``L(s)`` and ``B(s)`` of every model.
S = sp.Symbol("s")


@dataclass(frozen=True)
class Meaning:
    """What an internal symbol stands for: a ``kind`` and an integer ``index``.

    Kinds: ``"inverse"`` (``1/L(j index Omega)``), ``"modulus"``
    (``|1/L(j index Omega)|**2``), ``"tone inverse"`` (a multi-index); the system
    programs and code generation use others.
    """

    kind: str
    index: int | tuple[int, ...]


class InternalSymbol(sp.Symbol):
    """A sympy ``Symbol`` that carries its :class:`Meaning` (attribute ``meaning``).

    Parameters
    ----------
    name : str
        The symbol's name (what printers write).
    meaning : Meaning
        What it stands for.
    **assumptions
        Sympy assumptions, as for ``sympy.Symbol``.
    """

    __slots__ = ("meaning",)

    meaning: Meaning

    def __new__(cls, name: str, meaning: Meaning, **assumptions: bool) -> "InternalSymbol":
        if not isinstance(meaning, Meaning):
            raise VolterraError(f"`meaning` must be a Meaning(kind, index); got {meaning!r}")
        cls._sanitize(assumptions, cls)
        obj = sp.Symbol.__xnew__(cls, name, **assumptions)
        obj.meaning = meaning
        return obj

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, InternalSymbol):
            return False
        return self.meaning == other.meaning and sp.Symbol.__eq__(self, other)

    def __ne__(self, other: object) -> bool:
        return not self == other

    __hash__ = sp.Symbol.__hash__

    def __getnewargs_ex__(self):
        return ((self.name, self.meaning), self._assumptions_orig)

    def __getstate__(self):
        return None


# sympy orders (Basic.compare, class_key) and hashes atoms by their class *name*: reporting the
# name of sympy's Symbol keeps every ordering, hence every printed expression, as with a plain symbol
InternalSymbol.__name__ = "Symbol"


def _index(index: int | tuple[int, ...]) -> int | tuple[int, ...]:
    return tuple(int(i) for i in index) if isinstance(index, tuple) else int(index)


def internal_symbol(name: str, kind: str, index: int | tuple[int, ...], **assumptions: bool) -> InternalSymbol:
    """The symbol ``name`` meaning ``(kind, index)`` (with the sympy ``assumptions``)."""
    return InternalSymbol(name, Meaning(kind, _index(index)), **assumptions)


def renamed(symbol: sp.Symbol, name: str) -> sp.Symbol:
    """``symbol`` under a new ``name``, without assumptions, keeping its meaning if it has one.

    Code generation moves a program onto private names this way (``G_1 -> _G_1``).
    """
    info = meaning(symbol)
    return sp.Symbol(name) if info is None else InternalSymbol(name, info)


def meaning(symbol: sp.Basic) -> Meaning | None:
    """The meaning ``symbol`` carries, or ``None`` for any other symbol or expression."""
    return symbol.meaning if isinstance(symbol, InternalSymbol) else None


def inverse_symbol(m: int | tuple[int, ...]) -> InternalSymbol:
    """The symbol ``G_m`` standing for ``1/L(j m Omega)`` in harmonic programs.

    A multi-index ``m = (m_1, ..., m_K)`` (``K`` tones) stands for ``1/L(j sum_k m_k Omega_k)``
    and is named ``Gt_1_m2`` for ``(1, -2)``.
    """
    if isinstance(m, tuple):
        name = "Gt_" + "_".join(str(x) if x >= 0 else f"m{-x}" for x in m)
        return internal_symbol(name, "tone inverse", m, complex=True)
    return internal_symbol(f"G_{m}" if m >= 0 else f"G_m{-m}", "inverse", m, complex=True)


def inverse_index(symbol: sp.Basic) -> int | None:
    """``m`` if ``symbol`` stands for ``1/L(j m Omega)`` (one tone), else ``None``."""
    info = meaning(symbol)
    return info.index if info is not None and info.kind == "inverse" else None
