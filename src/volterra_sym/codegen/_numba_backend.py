"""The numba backend: the same derivations, rendered into fused compiled evaluators.

A numba module (``generated/numba/NAME.py``) is rendered from the same
:class:`~volterra_sym._derivation.Derivation`, the same template context and the same
templates as the numpy module ``generated/NAME.py`` (``module.py.jinja``'s sections
are included by ``numba_module.py.jinja``), so both expose the same functions with
the same docstrings, argument rules and numbers. What differs is the run-time
entry point: ``templates/numba_runtime.py.jinja`` compiles every straight-line body
with ``numba.njit`` and wraps it in a ``prange`` loop over the points, so one call
is one pass over the grid with no temporary array of the grid's size; broadcasting
is index arithmetic over strides (no copies).

The two back ends differ only by their :class:`~volterra_sym.codegen._emit.CodegenConfig`
(:data:`~volterra_sym.codegen._emit.NUMBA`, and here :class:`VectorConfig`, the same
with the block kernels below): the shared templates leave out the
``del`` statements (which the numpy bodies use to release temporaries early and numba
does not compile) and name the numpy entry point ``_numpy_run``, so that the module
defines ``_run`` once, in ``numba_runtime.py.jinja``.

The harmonic bodies are moreover rewritten into SIMD block kernels
(:mod:`~volterra_sym.codegen._vector_body`): :func:`render_numba_module` renders the
module once, rewrites the bodies it finds in it and renders again with a
:class:`VectorConfig` carrying the kernels, whose loops then evaluate ``_VW`` points
per kernel call in real arithmetic that LLVM vectorises (about 2x the scalar bodies
per core); a body the rewrite does not accept keeps its scalar loop.

Rendering needs no numba; importing a rendered module does. ``make derive`` writes
the numba modules next to the numpy ones and ``make check-generated`` checks them
(see :func:`volterra_sym.codegen._derive.derive`).
"""

from __future__ import annotations

import ast
import os
import types
from dataclasses import dataclass
from pathlib import Path

from .._derivation import Derivation
from ..errors import CodegenError
from ._build import build_context
from ._context import ModuleContext
from ._emit import NUMBA, CodegenConfig, render_module
from ._output import load_source, write_atomic
from ._vector_body import VectorKernel, vector_kernels

__all__ = [
    "NUMBA_SUBDIR",
    "VectorConfig",
    "compile_numba_module",
    "numba_available",
    "render_numba_module",
    "write_numba_module",
]

#: Sub-folder of the output folder (``generated/numba``) holding the numba modules.
NUMBA_SUBDIR = "numba"

#: The template of a numba module.
NUMBA_TEMPLATE = NUMBA.template


@dataclass(frozen=True)
class VectorConfig(CodegenConfig):
    """The numba configuration with the SIMD block kernels of the module's bodies.

    Attributes
    ----------
    kernels : tuple of VectorKernel
        The block kernels (:func:`~volterra_sym.codegen._vector_body.vector_kernels`).
    vector_width : int
        Points per kernel call (``_VW``); 8 measured best on AVX2/AVX-512 (4 to 16 within 3 %).
    """

    backend: str = "numba"
    kernels: tuple[VectorKernel, ...] = ()
    vector_width: int = 8

    def vector(self, body: str) -> VectorKernel | None:
        """The block kernel of the body named ``body``, or None (a scalar loop)."""
        return next((k for k in self.kernels if k.body == body), None)


def _harmonic_bodies(tree: ast.Module) -> list[str]:
    """Names of the harmonic bodies the fused loops call (``_c<m>``, ``_c<m>_orders``): ``(order, *arguments)``."""
    return [n.name for n in tree.body
            if isinstance(n, ast.FunctionDef) and n.name.startswith("_c")
            and len(n.args.args) > 1 and n.args.args[0].arg == "order"]


def numba_available() -> bool:
    """Whether numba can be imported (the optional ``numba`` extra)."""
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def render_numba_module(der: Derivation, *, root: str | os.PathLike | None = None,
                        context: ModuleContext | None = None) -> str:
    """The numba module's source text for ``der`` (numba itself is not needed here).

    Parameters
    ----------
    der : Derivation
    root : path, optional
        As in :func:`~volterra_sym.codegen._emit.render_module`.
    context : ModuleContext, optional
        The context the numpy module was rendered from (built here when omitted).

    Raises
    ------
    CodegenError
        As :func:`~volterra_sym.codegen._emit.render_module`.
    """
    if context is None and isinstance(der, Derivation):
        context = build_context(der, root)  # once for both renderings
    scalar = render_module(der, root=root, config=NUMBA, context=context)
    tree = ast.parse(scalar)  # the kernels add no import: checking the scalar module's suffices
    imports = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            imports |= {a.name.split(".")[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            imports.add((node.module or "").split(".")[0])
    if not imports <= {"numpy", "numba"}:  # pragma: no cover - a template bug
        raise CodegenError(f"generated numba module for {der.name!r} imports {sorted(imports)}; only numpy and numba are allowed")
    config = VectorConfig(chunk=NUMBA.chunk, numba_block=NUMBA.numba_block,
                          kernels=vector_kernels(tree, _harmonic_bodies(tree)))
    text = render_module(der, root=root, config=config, context=context)  # (parsed there)
    return text


def write_numba_module(der: Derivation, out_dir: str | os.PathLike, *, root: str | os.PathLike | None = None,
                       context: ModuleContext | None = None) -> Path:
    """Render ``der`` with the numba backend and write ``out_dir/<name>.py`` atomically.

    ``out_dir`` is the numba folder itself (``generated/numba``); ``root`` defaults
    to the project root two levels up. Rewritten only when its bytes change.
    """
    out = Path(out_dir)
    text = render_numba_module(der, root=root if root is not None else out.resolve().parent.parent, context=context)
    return write_atomic(out, der.name, text)


def compile_numba_module(der: Derivation, *, name: str | None = None) -> types.ModuleType:
    """The numba module for ``der``, executed in memory (needs numba).

    Raises
    ------
    CodegenError
        numba is not installed (install the extra: ``pip install 'volterra-sym[numba]'``).
    """
    if not isinstance(der, Derivation):
        raise CodegenError(f"`der` must be a Derivation; got {type(der).__name__}")
    if not numba_available():
        raise CodegenError(
            "`compile_numba_module` needs numba: install the optional extra "
            "(pip install 'volterra-sym[numba]') or use compile_module (numpy backend)"
        )
    text = render_numba_module(der)
    modname = name or f"{der.name}_numba"
    return load_source(text, modname, f"<volterra_sym.generated.numba {modname} (in memory)>",
                       f"in-memory numba module for {der.name}")
