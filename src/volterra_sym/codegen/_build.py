"""One entry point from a derivation to its typed template context: :func:`build_context`.

The context is built once per derivation and rendered by every back end
(:func:`~volterra_sym.codegen._emit.render_module`). The model and the forcing pick the
builder here, and only here: several tones (one equation or a system with one input,
:mod:`~volterra_sym.codegen._tone_context`), a system under one tone
(:mod:`~volterra_sym.codegen._system_context`), or one equation under one tone
(:mod:`~volterra_sym.codegen._context`). Each context names its own top-level template
(``template_for(backend)``), so rendering does not look at the model again.
"""

from __future__ import annotations

import os

from .._derivation import Derivation
from .._system import PolynomialSystem
from ..errors import CodegenError
from ._context import ModuleContext, build_equation_context
from ._system_context import build_system_context
from ._tone_context import ToneModuleContext, build_tone_context

__all__ = ["build_context"]


def build_context(der: Derivation, root: str | os.PathLike | None = None) -> ModuleContext | ToneModuleContext:
    """The typed template context of ``der`` (engine programs, CSE, cost decisions, docs).

    ``root`` is the directory the header's derivation path is relative to. Extras
    (``der.extras``) are rendered later, by :func:`~volterra_sym.codegen._emit.render_module`.

    Raises
    ------
    CodegenError
        ``der`` is not a Derivation.
    """
    if not isinstance(der, Derivation):
        raise CodegenError(f"`der` must be a Derivation; got {type(der).__name__}")
    if der.tones > 1:
        return build_tone_context(der, root)
    if isinstance(der.ode, PolynomialSystem):
        return build_system_context(der, root)
    return build_equation_context(der, root)
