"""The template context and rendering of a multi-tone generated module (issue 13).

A :class:`~volterra_sym._derivation.Derivation` with ``tones = K > 1`` is forced by
``u(t) = sum_k Q_k sin(Omega_k t + phi_k)``; its module evaluates the output lines
``c(m)``, ``m = (m_1..m_K)``, at the frequencies ``m.Omega = sum_k m_k Omega_k`` (the
intermodulation products). :func:`build_tone_context` runs the engine's
:func:`~volterra_sym._multitone.multitone_program` once (zero phase, negative lines
as conjugates), cuts it into one straight-line body per line listed in
``harmonics`` (stages by order, as for one tone), and gathers the kernels, the
Routh-Hurwitz conditions and the documentation from
:mod:`~volterra_sym.codegen._context`. :func:`~volterra_sym.codegen._emit.render_module` renders it
with ``templates/tone_module.py.jinja`` (numpy or numba, by the
:class:`~volterra_sym.codegen._emit.CodegenConfig`). A system with one input under ``K`` tones
(every tone on that input) is the same context with ``p`` outputs: its bodies return every
output at once (:func:`~volterra_sym._system_tones.system_multitone_program` on
:func:`~volterra_sym.codegen._system_context.coupling_outputs`), the templates branch on ``p > 1``.

Phases are not arguments of the bodies: every term of ``c_n(m)`` carries
``exp(j m.phi)``, so the public functions multiply the zero-phase value by it.
"""

from __future__ import annotations

import dataclasses
import os
import textwrap
from dataclasses import dataclass

import sympy as sp

from .._convolution import is_negative, mname
from .._derivation import Derivation
from .._indicator import indicator_source
from .._model import S
from .._multitone import multitone_program
from .._progress import progress_iter
from .._symbols import meaning, renamed
from .._system import PolynomialSystem
from .._system_tones import system_multitone_program
from ..errors import CodegenError
from ._context import (
    Argument,
    KernelContext,
    _arguments,
    _equilibrium,
    _kernel,
    _signature,
    _source_label,
    _stability,
)
from ._cost import block_size, harmonic_blocks
from ._explicit_path import StageContext, fix_denominator
from ._straight import Line, straight_line
from ._system_context import _harmonic as _system_line
from ._system_context import _stability as _system_stability
from ._system_context import _terminates as _system_terminates
from ._system_context import coupling_outputs

__all__ = ["TONE_TEMPLATE", "ToneLine", "ToneModuleContext", "build_tone_context", "line_name"]

#: The top-level template of a multi-tone module (both back ends).
TONE_TEMPLATE = "tone_module.py.jinja"

#: The public functions of a multi-tone module (besides the kernels).
_BUILTIN = ("harmonic", "harmonic_orders", "amplitude", "intermod", "convergence", "stable")


def line_name(m: tuple[int, ...]) -> str:
    """The intermodulation product of line ``m`` by name: ``(2, -1)`` is ``"2*Omega1-Omega2"``.

    Terms in tone order, coefficient ``1`` omitted, no spaces; ``(0, ..., 0)`` is ``"0"``.
    """
    text = ""
    for k, mk in enumerate(m, start=1):
        if mk:
            sign = "-" if mk < 0 else ("+" if text else "")
            text += f"{sign}{'' if abs(mk) == 1 else f'{abs(mk)}*'}Omega{k}"
    return text or "0"


@dataclass(frozen=True)
class ToneLine:
    """One generated line: ``index`` as the derivation lists it, its bodies ``_c{m}`` / ``_c{m}_orders``.

    ``body`` is the line the bodies compute (``index``, or ``-index`` when that is the
    non-negative one: the first nonzero entry positive); ``conjugate`` says whether the
    public value is the conjugate of the body's.
    """

    index: tuple[int, ...]
    body: tuple[int, ...]
    conjugate: bool
    m: str
    name: str
    orders: tuple[int, ...]
    stages: tuple[StageContext, ...]
    explicit: None = None
    blocks: tuple[int, ...] = ()
    blocks_orders: tuple[int, ...] = ()
    #: a system's line (``p > 1``): the list the body returns, and per output its nonzero orders
    result: str = ""
    output_orders: tuple[tuple[int, ...], ...] = ()


@dataclass(frozen=True)
class LinesStage:
    """Order ``n`` of the body computing every line at once: statements, and per line its ``c_n``.

    ``values`` holds ``(position in harm, printed c_n(m), whether it is the line's first order)``.
    """

    n: int
    lines: tuple[Line, ...]
    values: tuple[tuple[int, str, bool], ...]
    ops: int


@dataclass(frozen=True)
class ToneModuleContext:
    """Everything the templates of a multi-tone module read (one per derivation, any back end)."""

    name: str
    title: str
    source_file: str
    equation: str
    forcing: str
    linear_operator: str
    description: tuple[str, ...]
    source: tuple[str, ...]
    tones: int
    max_order: int
    #: the lines as the derivation lists them (``HARMONICS``); their bodies in ``harm``
    supported_m: tuple[tuple[int, ...], ...]
    harm: tuple[ToneLine, ...]
    #: one body for every line (``intermod``: the lines share the lower orders), by order
    every_line: tuple[LinesStage, ...]
    every_line_blocks: tuple[int, ...]
    nonzero_orders: dict
    series_terminates: dict
    argument_names: tuple[str, ...]
    kernel_argument_names: tuple[str, ...]
    public: tuple[Argument, ...]
    kernel_arguments: tuple[Argument, ...]
    signature: str
    call: str
    kernel_call: str
    phases: tuple[str, ...]
    kernels: tuple[KernelContext, ...]
    stability: tuple[str, ...]
    stability_text: tuple[str, ...]
    always_unstable: bool
    equilibrium: str
    indicator_source: str
    exports: tuple[str, ...]
    derivation: Derivation
    #: a system (``p`` outputs, bodies returning every output): the outputs, per line their
    #: nonzero orders, ``det L(s)`` and the assignments its printed stability conditions use
    p: int = 1
    output_names: tuple[str, ...] = ()
    output_orders: dict = dataclasses.field(default_factory=dict)
    determinant: str = ""
    stability_lines: tuple[str, ...] = ()

    def template_for(self, backend: str) -> str:
        """The top-level template (both back ends: it branches on the configuration)."""
        return TONE_TEMPLATE

    def template_dict(self) -> dict:
        """The fields as a mapping (the top-level names the templates read), and ``forcing_text``."""
        return {**{name: getattr(self, name) for name in self.__dataclass_fields__},
                "forcing_text": f"``u(t) = {self.forcing}``"}


def _renamed(prog, values: dict) -> tuple[list, dict, set]:
    """The program's assignments on private names; ``1/L(j m.Omega)`` as ``ComplexInverse``."""
    rename, inverses = {}, set()
    for s, _ in prog.assignments:
        rename[s] = renamed(s, "_" + s.name)  # an inverse keeps its meaning
        info = meaning(s)
        if info is not None and info.kind == "tone inverse":
            inverses.add(rename[s])
    asg = []
    for s, e in prog.assignments:
        e = sp.sympify(e).xreplace(values).xreplace(rename)
        asg.append((rename[s], fix_denominator(e) if rename[s] in inverses else e))
    return asg, rename, inverses


def _line(prog, index, asg, rename, outputs, invariant, real, top) -> ToneLine:
    """The staged bodies of line ``index`` (one stage per nonzero order)."""
    body = tuple(-x for x in index) if is_negative(index) else index
    orders = tuple(n for n in range(1, top + 1) if outputs.get((n, body), 0) != 0)
    stages_in, done = [], set()
    for n in orders:
        pp = prog.pruned([(q, body) for q in orders if q <= n])
        targets = [rename[s] for s, _ in pp.assignments if rename[s] not in done]
        done |= set(targets)
        stages_in.append((n, targets, [outputs[(n, body)]]))
    stages = straight_line(asg, stages_in, real=real, invariant=invariant) if stages_in else []
    line = ToneLine(index, body, body != index, mname(body), line_name(index), orders,
                    tuple(StageContext.of(st) for st in stages))
    blocks, rows = harmonic_blocks(line, top)
    return dataclasses.replace(line, blocks=blocks, blocks_orders=rows)


def _every_line(prog, harm, asg, rename, outputs, invariant, real, top) -> tuple[tuple[LinesStage, ...], tuple]:
    """The body computing every line, staged by order, and its block sizes by truncation order."""
    stages_in, done, keys = [], set(), []
    for n in range(1, top + 1):
        here = [i for i, h in enumerate(harm) if n in h.orders]
        if not here:
            continue
        keys += [(n, harm[i].body) for i in here]
        targets = [rename[s] for s, _ in prog.pruned(keys).assignments if rename[s] not in done]
        done |= set(targets)
        stages_in.append((n, targets, [outputs[(n, harm[i].body)] for i in here], here))
    stages = straight_line(asg, [st[:3] for st in stages_in], real=real, invariant=invariant)
    out, seen = [], set()
    for (n, _, _, here), st in zip(stages_in, stages):
        out.append(LinesStage(n, tuple(st.lines), tuple((i, v, i not in seen) for i, v in zip(here, st.values)),
                              st.ops))
        seen |= set(here)
    blocks = tuple(block_size([ln for st in out if st.n <= N for ln in st.lines], rows=len(harm))
                   for N in range(1, top + 1))
    return tuple(out), blocks


def _lines(der: Derivation, real: list[str]) -> tuple[tuple[ToneLine, ...], tuple[LinesStage, ...], tuple]:
    """The per-line bodies and the every-line body of ``der``."""
    prog = multitone_program(der.ode, der.tones, der.orders, conjugate=True, progress=False)
    asg, rename, inverses = _renamed(prog, der.internal_values())
    outputs = {k: sp.sympify(v).xreplace(rename) for k, v in prog.outputs.items()}
    invariant = {der.symbol(n) for n, _ in der.public} | inverses
    harm = tuple(_line(prog, m, asg, rename, outputs, invariant, real, der.orders)
                 for m in progress_iter(der.harmonics, desc=f"{der.name}: lines", unit="line"))
    return (harm, *_every_line(prog, harm, asg, rename, outputs, invariant, real, der.orders))


def _system_renamed(prog, values: dict) -> tuple[list, dict, set]:
    """A system program on private names: ``DetInv_m`` (or ``1/L``) as ``ComplexInverse`` of the expanded determinant.

    The ``Det_m`` assignments are folded into their reciprocals; the reciprocals and the adjugate
    entries are returned as order-independent (with the public symbols, added by the caller).
    """
    rename, dets, asg, invariant = {}, {}, [], set()
    for s, e in prog.assignments:
        kind = getattr(meaning(s), "kind", None)
        e = sp.sympify(e).xreplace(values)
        rename[s] = sp.Symbol("_" + s.name)
        if kind == "determinant":
            dets[s] = sp.expand(e)
            continue
        if kind in ("determinant inverse", "tone inverse"):
            e = fix_denominator(e.xreplace(dets))
        if kind in ("determinant inverse", "tone inverse", "adjugate"):
            invariant.add(rename[s])
        asg.append((rename[s], e.xreplace(rename)))
    return asg, rename, invariant


def _system_every_line(prog, harm, p, ctx, top) -> tuple[tuple[LinesStage, ...], tuple]:
    """The body computing every output of every line (entry ``line * p + output``), staged by order."""
    asg, rename, invariant, real, _ = ctx
    defined = {s for s, _ in asg}
    outputs = {k: sp.sympify(v).xreplace(rename) for k, v in prog.outputs.items()}
    stages_in, done, keys = [], set(), []
    for n in range(1, top + 1):
        here = [(j, i) for j, h in enumerate(harm) for i in range(p) if n in h.output_orders[i]]
        if not here:
            continue
        keys += [(i, n, harm[j].body) for j, i in here]
        targets = [rename[s] for s, _ in prog.pruned(keys).assignments
                   if rename[s] not in done and rename[s] in defined]
        done |= set(targets)
        stages_in.append((n, targets, [outputs[(i, n, harm[j].body)] for j, i in here], [j * p + i for j, i in here]))
    stages = straight_line(asg, [st[:3] for st in stages_in], real=real, invariant=invariant)
    out, seen = [], set()
    for (n, _, _, here), st in zip(stages_in, stages):
        out.append(LinesStage(n, tuple(st.lines), tuple((i, v, i not in seen) for i, v in zip(here, st.values)),
                              st.ops))
        seen |= set(here)
    blocks = tuple(block_size([ln for st in out if st.n <= N for ln in st.lines], rows=len(harm) * p)
                   for N in range(1, top + 1))
    return tuple(out), blocks


def _system_lines(der: Derivation, real: list[str]) -> tuple[tuple[ToneLine, ...], tuple[LinesStage, ...], tuple]:
    """The per-line bodies (every output at once) and the every-line body of a system under ``der.tones`` tones.

    The recursion runs on :func:`~volterra_sym.codegen._system_context.coupling_outputs` of the
    system (a power of a linear form of the outputs is one auxiliary output); only the original
    outputs are returned.
    """
    system, N = der.ode, der.orders
    prog = system_multitone_program(coupling_outputs(system), der.tones, N, conjugate=True, progress=False)
    asg, rename, invariant = _system_renamed(prog, der.internal_values())
    invariant |= {der.symbol(n) for n, _ in der.public}
    ctx = (asg, rename, invariant, real, "(" + " + ".join(real) + ") * 0j")
    harm = []
    for m in progress_iter(der.harmonics, desc=f"{der.name}: lines", unit="line"):
        body = tuple(-x for x in m) if is_negative(m) else m
        per_output = tuple(tuple(n for n in range(1, N + 1) if prog.outputs.get((i, n, body), 0) != 0)
                           for i in range(system.p))
        orders = tuple(sorted(set().union(*per_output)))
        h = _system_line(prog, body, system.p, orders, N, ctx)
        harm.append(ToneLine(m, body, body != m, mname(body), line_name(m), orders, h.stages, blocks=h.blocks,
                             blocks_orders=h.blocks_orders, result=h.result, output_orders=per_output))
    harm = tuple(harm)
    return (harm, *_system_every_line(prog, harm, system.p, ctx, N))


def _terminates(der: Derivation, m: tuple[int, ...]) -> bool:
    """Whether every structurally nonzero order of ``c(m)`` is ``<= der.orders``."""
    p = sum(map(abs, m))
    return max((n for n in der.ode.nonzero_orders if n >= p and (n - p) % 2 == 0), default=0) <= der.orders


def build_tone_context(der: Derivation, root: str | os.PathLike | None = None) -> ToneModuleContext:
    """The typed template context of a multi-tone derivation (``der.tones > 1``; one equation or a system)."""
    if not isinstance(der, Derivation) or der.tones < 2:
        raise CodegenError("`der` must be a Derivation with `tones` >= 2 (one tone: build_context)")
    real = [n for n, _ in der.public]
    K = der.tones
    if isinstance(der.ode, PolynomialSystem):
        system = der.ode
        harm, every_line, every_line_blocks = _system_lines(der, real)
        kernels: tuple[KernelContext, ...] = ()
        stability, stability_text, never, stability_lines = _system_stability(der, real)
        equation = "; ".join(system.equation_strs())
        system_fields = dict(
            p=system.p, output_names=system.output_names, stability_lines=stability_lines,
            output_orders={h.index: h.output_orders for h in harm},
            determinant=sp.sstr(sp.collect(system.determinant, S)))
        terminates = {h.index: not h.orders or _system_terminates(system, der.orders) for h in harm}
        linear_operator, equilibrium = sp.sstr(system.L.tolist()), ""
        title = f"{der.name}: generated {K}-tone Volterra-series evaluators for the system {equation}."
    else:
        harm, every_line, every_line_blocks = _lines(der, real)
        kernels = tuple(_kernel(der, n, real)
                        for n in progress_iter(range(1, der.orders + 1), desc=f"{der.name}: kernels", unit="order"))
        stability, stability_text, never = _stability(der, real)
        equation, system_fields = der.ode.equation_str(), {}
        terminates = {h.index: _terminates(der, h.index) for h in harm}
        linear_operator, equilibrium = sp.sstr(der.ode.L), _equilibrium(der, real)
        title = f"{der.name}: generated {K}-tone Volterra-series evaluators for {equation}."
    description = textwrap.wrap(" ".join(der.description.split()), 88) if der.description else []
    return ToneModuleContext(
        name=der.name,
        title=title,
        source_file=_source_label(der, root),
        equation=equation,
        forcing=" + ".join(f"Q{k} sin(Omega{k} t + phi{k})" for k in range(1, K + 1)),
        linear_operator=linear_operator,
        description=tuple(description),
        source=tuple(textwrap.wrap("Source: " + " ".join(der.source.split()), 88) if der.source.strip() else []),
        tones=K,
        max_order=der.orders,
        supported_m=tuple(h.index for h in harm),
        harm=harm,
        every_line=every_line,
        every_line_blocks=every_line_blocks,
        nonzero_orders={h.index: h.orders for h in harm},
        series_terminates=terminates,
        argument_names=tuple(n for n, _ in der.public),
        kernel_argument_names=tuple(n for n, _ in der.kernel_arguments),
        public=_arguments(der, der.public),
        kernel_arguments=_arguments(der, der.kernel_arguments),
        signature=_signature(der.public),
        call=", ".join(n for n, _ in der.public),
        kernel_call=", ".join(n for n, _ in der.kernel_arguments),
        phases=tuple(f"phi{k}" for k in range(1, K + 1)),
        kernels=kernels,
        stability=stability,
        stability_text=stability_text,
        always_unstable=never,
        equilibrium=equilibrium,
        indicator_source=indicator_source(),
        exports=(*(f"H{k.n}" for k in kernels), "KERNELS", *_BUILTIN, "ArgumentError"),
        derivation=der,
        **system_fields,
    )
