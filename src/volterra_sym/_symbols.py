"""Internal symbols of the engine and their meaning, held in a registry.

The engine and code generation introduce symbols of their own (``G_m = 1/L(j m
Omega)`` inside harmonic programs, their renamed copies in generated bodies, the
moduli ``R_m = |G_m|**2``). What such a symbol *means* is recorded here when it is
created and looked up by identity, never parsed back out of its name.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

__all__ = ["S", "Meaning", "register", "meaning", "inverse_symbol", "inverse_index"]


#: The Laplace variable of the linear operators ``L(s)`` and ``B(s)`` of every model.
S = sp.Symbol("s")


@dataclass(frozen=True)
class Meaning:
    """What an internal symbol stands for: a ``kind`` and an integer ``index``.

    Kinds: ``"inverse"`` (``1/L(j index Omega)``), ``"modulus"``
    (``|1/L(j index Omega)|**2``); code generation may register others.
    """

    kind: str
    index: int | tuple[int, ...]


_REGISTRY: dict[sp.Symbol, Meaning] = {}


def register(symbol: sp.Symbol, kind: str, index: int) -> sp.Symbol:
    """Record that ``symbol`` means ``(kind, index)`` and return it."""
    known = _REGISTRY.get(symbol)
    new = Meaning(kind, tuple(int(i) for i in index) if isinstance(index, tuple) else int(index))
    if known is not None and known != new:
        raise RuntimeError(f"internal symbol {symbol} registered as {known} and {new}")
    _REGISTRY[symbol] = new
    return symbol


def meaning(symbol: sp.Basic) -> Meaning | None:
    """The registered meaning of ``symbol``, or ``None`` for any other symbol or expression."""
    return _REGISTRY.get(symbol) if isinstance(symbol, sp.Symbol) else None


def inverse_symbol(m: int | tuple[int, ...]) -> sp.Symbol:
    """The symbol ``G_m`` standing for ``1/L(j m Omega)`` in harmonic programs.

    A multi-index ``m = (m_1, ..., m_K)`` (``K`` tones) stands for ``1/L(j sum_k m_k Omega_k)``
    and is named ``Gt_1_m2`` for ``(1, -2)``.
    """
    if isinstance(m, tuple):
        name = "Gt_" + "_".join(str(x) if x >= 0 else f"m{-x}" for x in m)
        return register(sp.Symbol(name, complex=True), "tone inverse", m)
    return register(sp.Symbol(f"G_{m}" if m >= 0 else f"G_m{-m}", complex=True), "inverse", m)


def inverse_index(symbol: sp.Basic) -> int | None:
    """``m`` if ``symbol`` stands for ``1/L(j m Omega)`` (one tone), else ``None``."""
    info = meaning(symbol)
    return info.index if info is not None and info.kind == "inverse" else None
