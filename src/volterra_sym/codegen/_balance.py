"""Generated multi-harmonic balance evaluators: ``generated/balance/<name>.py`` (and ``numba/balance/``).

Why a module of its own, in a sub-folder, and not more functions in ``generated/<name>.py``:
the balance evaluators share nothing with the series bodies (no kernels, no harmonic
programs), they take another argument (the real Fourier unknowns ``x``) and the number of
harmonics ``H`` at run time, and the series module is large (order 21 for the joint); a
separate module keeps both readable and lets a user copy only the balance. The sub-folder keeps
the output folder's contract (one module per derivation and back end, named after it) and its
importable name, ``volterra_sym.generated.balance.<name>``. Both are written by the same ``make
derive`` pass from the same derivation, with the same header, so stale modules are found the same way.

What is derived (exactly, from the structure :mod:`volterra_sym._mhb._fourier` uses): the
polynomial nonlinearities become finite Fourier convolutions, so the only system-specific data
are the monomials' derivative orders (:attr:`~volterra_sym._mhb._fourier.BalanceSystem.structure`,
printed as constant arrays) and the coefficient vector ``theta = [l_0.., b_0.., c_1.., Omega, Q0]``
as an expression of the derivation's public arguments (printed with CSE, with its gradient, each
block with its ``Total ops``). The convolution kernels work for any ``H`` and are copied verbatim
from :mod:`volterra_sym._mhb._kernel` (numpy) and :mod:`volterra_sym._mhb._loops` (numba, under
``numba.njit``): the generated module and the library's solver run the same code.
"""

from __future__ import annotations

import dataclasses
import inspect
import os
import textwrap
import types
from dataclasses import dataclass

import sympy as sp

from .._derivation import Derivation
from .._harmonics import OMEGA, Q0
from .._model import PolynomialODE, S
from .._mhb import _kernel, _loops, _system_kernel
from .._mhb._fourier import MAX_H, BalanceSystem, coefficient_exprs
from .._mhb._system import SystemBalance
from .._system import PolynomialSystem
from ..errors import CodegenError
from ._context import Argument, _arguments, _signature, _source_label
from ._emit import template_environment
from ._output import load_source
from ._straight import Line, straight_line

__all__ = ["BalanceContext", "BALANCE_FOLDERS", "has_balance_module", "build_balance_context", "render_balance_module", "balance_texts",
           "compile_balance_module"]

#: Sub-folders of the output folder with the balance modules: numpy, numba.
BALANCE_FOLDERS = ("balance", "numba/balance")

_NUMPY_KERNELS = ("kernel_spectrum", "_centred", "kernel_products", "real_rows", "real_jacobian_rows",
                  "kernel_evaluate", "kernel_hill", "_binomial")


@dataclass(frozen=True)
class BalanceContext:
    """What ``templates/balance_module.py.jinja`` reads (one per derivation, both back ends)."""

    name: str
    module: str
    source_file: str
    equation: str
    description: tuple[str, ...]
    public: tuple[Argument, ...]
    argument_names: tuple[str, ...]
    signature: str
    call: str
    structure: tuple
    theta_names: tuple[str, ...]
    odd: bool
    order: int
    hill_ok: bool
    max_h: int
    coeff_lines: tuple[Line, ...]
    coeff_values: tuple[str, ...]
    coeff_ops: int
    grad_lines: tuple[Line, ...]
    grad_values: tuple[tuple[str, ...], ...]
    grad_ops: int
    numpy_source: str
    numba_source: str
    #: a system: ``p`` outputs (unknowns and rows ``p (2H + 1)``), the kernels of ``_mhb._system_kernel``
    p: int = 1


def _theta_names(ode: PolynomialODE, nL: int, nB: int) -> tuple[str, ...]:
    mono = [sp.sstr(m.expr(ode.y, ode.u, ode.t) / m.coeff).replace("(t)", "") for m in ode.monomials]
    return (*(f"l{i}" for i in range(nL)), *(f"b{i}" for i in range(nB)), *(f"c[{m}]" for m in mono),
            "Omega", "Q0")


def _block(exprs: list[sp.Expr], real: list[str]):
    """CSE'd lines, printed values and total operation count of ``exprs``."""
    stage = straight_line([], [("balance", [], exprs)], real=real)[0]
    return tuple(stage.lines), tuple(stage.values), stage.ops


def _sources(names: tuple[str, ...], module: types.ModuleType, decorator: str = "") -> str:
    parts = [textwrap.dedent(inspect.getsource(getattr(module, n))).strip("\n") for n in names]
    return "\n\n\n".join(decorator + p for p in parts)


#: The functions of :mod:`volterra_sym._mhb._kernel` the system kernels call.
_SYSTEM_HELPERS = ("kernel_spectrum", "_centred", "real_rows", "real_jacobian_rows", "_binomial")


def _system_balance_context(der: Derivation, root: str | os.PathLike | None) -> BalanceContext:
    """The context of a one-input system's balance module: theta and the kernels of ``_mhb._system_kernel``."""
    system = der.ode
    balance = SystemBalance(system, 1)
    values = der.internal_values()
    p, nL, nB = system.p, balance.nL, balance.nB
    exprs = [c for i in range(p) for k in range(p) for c in _poly(system.L[i, k], nL)]
    exprs += [c for i in range(p) for c in _poly(system.B[i, 0], nB)]
    exprs += [mono.coeff for row in system.monomials for mono in row]
    theta = [sp.sympify(e).xreplace(values) for e in exprs] + [values[OMEGA], values[Q0]]
    real = [n for n, _ in der.public]
    grad = [sp.diff(e, der.symbol(n)) for n in real for e in theta]
    coeff_lines, coeff_values, coeff_ops = _block(theta, real)
    grad_lines, grad_flat, grad_ops = _block(grad, real)
    nt = len(theta)
    monos = [sp.sstr(m.expr(system.outputs, system.inputs, system.t) / m.coeff).replace("(t)", "")
             for row in system.monomials for m in row]
    names = (*(f"l{i}{k}_{r}" for i in range(p) for k in range(p) for r in range(nL)),
             *(f"b{i}_{r}" for i in range(p) for r in range(nB)),
             *(f"c{i}[{m}]" for i, m in zip(balance.eq, monos)), "Omega", "Q0")
    return BalanceContext(
        name=der.name,
        module=f"balance.{der.name}",
        source_file=_source_label(der, root),
        equation="; ".join(system.equation_strs()),
        description=tuple(textwrap.wrap(" ".join(der.description.split()), 88)) if der.description else (),
        public=_arguments(der, der.public),
        argument_names=tuple(real),
        signature=_signature(der.public),
        call=", ".join(real),
        structure=balance.structure,
        theta_names=names,
        odd=bool(system.is_odd),
        order=max(balance.orders),
        hill_ok=not balance._refused,
        max_h=MAX_H,
        coeff_lines=coeff_lines,
        coeff_values=coeff_values,
        coeff_ops=coeff_ops,
        grad_lines=grad_lines,
        grad_values=tuple(grad_flat[i * nt:(i + 1) * nt] for i in range(len(real))),
        grad_ops=grad_ops,
        numpy_source=_sources(_SYSTEM_HELPERS, _kernel) + "\n\n\n" + _sources(_system_kernel.SYSTEM_KERNELS,
                                                                             _system_kernel),
        numba_source="",
        p=p,
    )


def _poly(expr: sp.Expr, n: int) -> list[sp.Expr]:
    """The coefficients of ``s**0 .. s**(n-1)`` of ``expr`` (as :class:`SystemBalance` orders them)."""
    poly = sp.Poly(sp.expand(expr), S)
    return [poly.coeff_monomial(S**r) for r in range(n)]


def build_balance_context(der: Derivation, root: str | os.PathLike | None = None) -> BalanceContext:
    """The template context of ``der``'s balance module (one :class:`PolynomialODE`, or a one-input system)."""
    if isinstance(der.ode, PolynomialSystem):
        return _system_balance_context(der, root)
    ode = der.ode
    system = BalanceSystem(ode, 1)
    values = der.internal_values()
    theta = [sp.sympify(e).xreplace(values) for e in coefficient_exprs(ode)] + [values[OMEGA], values[Q0]]
    real = [n for n, _ in der.public]
    grad = [sp.diff(e, der.symbol(n)) for n in real for e in theta]
    coeff_lines, coeff_values, coeff_ops = _block(theta, real)
    grad_lines, grad_flat, grad_ops = _block(grad, real)
    nt = len(theta)
    nL, nB, *arrays = system.structure
    hill_ok = all(max(m.y_orders, default=0) < system.order for m in ode.monomials)
    return BalanceContext(
        name=der.name,
        module=f"balance.{der.name}",
        source_file=_source_label(der, root),
        equation=ode.equation_str(),
        description=tuple(textwrap.wrap(" ".join(der.description.split()), 88)) if der.description else (),
        public=_arguments(der, der.public),
        argument_names=tuple(real),
        signature=_signature(der.public),
        call=", ".join(real),
        structure=(nL, nB, *(tuple(int(v) for v in a) for a in arrays)),
        theta_names=_theta_names(ode, nL, nB),
        odd=bool(ode.is_odd),
        order=system.order,
        hill_ok=hill_ok,
        max_h=MAX_H,
        coeff_lines=coeff_lines,
        coeff_values=coeff_values,
        coeff_ops=coeff_ops,
        grad_lines=grad_lines,
        grad_values=tuple(grad_flat[i * nt:(i + 1) * nt] for i in range(len(real))),
        grad_ops=grad_ops,
        numpy_source=_sources(_NUMPY_KERNELS, _kernel),
        numba_source=_sources(_loops.LOOP_FUNCTIONS, _loops, "@_nb.njit(cache=False)\n"),
    )


def render_balance_module(der: Derivation, *, root: str | os.PathLike | None = None, backend: str = "numpy",
                          context: BalanceContext | None = None) -> str:
    """The source text of ``der``'s balance module for ``backend`` (``"numpy"`` or ``"numba"``).

    Raises
    ------
    CodegenError
        ``der`` is not a Derivation of a single polynomial ODE, or ``backend`` is unknown.
    """
    if not isinstance(der, Derivation) or not has_balance_module(der):
        raise CodegenError(f"`der` must be a Derivation of a PolynomialODE or a one-input PolynomialSystem, "
                           f"forced by one tone; got {der!r}")
    if backend not in ("numpy", "numba"):
        raise CodegenError(f"`backend` must be 'numpy' or 'numba'; got {backend!r}")
    if backend == "numba" and isinstance(der.ode, PolynomialSystem):
        raise CodegenError("`backend` 'numba' has no system balance kernels yet (the system kernels are numpy); "
                           "render the system's balance module with backend='numpy'")
    context = build_balance_context(der, root) if context is None else context
    data = {f.name: getattr(context, f.name) for f in dataclasses.fields(context)}
    text = template_environment().get_template("balance_module.py.jinja").render(data, numba=backend == "numba")
    return text


def has_balance_module(der: Derivation) -> bool:
    """Whether ``der`` gets balance modules: one ODE, or a system with one input, forced by ``u = Q0 sin(Omega t)``.

    Multi-tone derivations and systems of several inputs have none (several tones have no periodic
    balance; the library's system balance forces one input). A system's module is numpy only.
    """
    if der.tones != 1:
        return False
    return isinstance(der.ode, PolynomialODE) or (isinstance(der.ode, PolynomialSystem) and der.ode.q == 1)


def balance_texts(der: Derivation, root: str | os.PathLike | None) -> dict[str, str]:
    """``{sub-folder: text}`` of the back ends (:data:`BALANCE_FOLDERS`; a system: numpy only); empty unless
    :func:`has_balance_module`."""
    if not has_balance_module(der):
        return {}
    context = build_balance_context(der, root)
    backends = ("numpy",) if isinstance(der.ode, PolynomialSystem) else ("numpy", "numba")
    return {sub: render_balance_module(der, root=root, backend=backend, context=context)
            for sub, backend in zip(BALANCE_FOLDERS, backends)}


def compile_balance_module(obj: Derivation | PolynomialODE, *, backend: str = "numpy",
                           name: str = "oscillator") -> types.ModuleType:
    """``der``'s balance module compiled in memory (no file): the text of ``generated/balance/<name>.py``.

    ``obj`` is a :class:`Derivation` or a :class:`PolynomialODE` (then a derivation named ``name``
    with the default arguments ``Omega, *params, Q0``).
    """
    if isinstance(obj, PolynomialODE):
        obj = Derivation(name=name, ode=obj, orders=1)
    if not isinstance(obj, Derivation):
        raise CodegenError(f"`obj` must be a Derivation or a PolynomialODE; got {type(obj).__name__}")
    text = render_balance_module(obj, backend=backend)
    return load_source(text, f"balance.{obj.name}", f"<volterra_sym.generated.balance {obj.name} ({backend}, in memory)>",
                       f"in-memory balance module for {obj.name}")

