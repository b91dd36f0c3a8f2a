"""Code generation: a derivation to standalone numpy (and numba) modules.

The flow, one derivation at a time (``make derive`` / ``volterra-sym derive`` in
:mod:`~volterra_sym.codegen._derive`, or :func:`compile_module` in memory)::

    Derivation --build_context--> context --render_module(config)--> text --> file / module
                   (_build)                   (emit + templates)          (_output)

* :mod:`~volterra_sym.codegen._build` -- :func:`build_context`: the one place the model and
  the forcing pick the typed template context, built once per derivation from the engine
  programs: :mod:`~volterra_sym.codegen._context` (one equation:
  :class:`~volterra_sym.codegen._context.ModuleContext`, kernels, harmonic bodies,
  Routh-Hurwitz conditions from :mod:`volterra_sym._stability`, docs),
  :mod:`~volterra_sym.codegen._system_context` (a system) or
  :mod:`~volterra_sym.codegen._tone_context` (several tones, one equation or a system);
  each context names its top-level template;
* :mod:`~volterra_sym.codegen._straight` -- grouping, CSE and scheduling of each body
  into typed :class:`~volterra_sym.codegen._straight.Line` statements, printed by
* :mod:`~volterra_sym.codegen._printer` -- :class:`StrictNumPyPrinter`, the strict numpy printer;
* :mod:`~volterra_sym.codegen._explicit_path` -- the closed-form paths of ``c(m)``
  (factored per-order forms from :mod:`~volterra_sym.codegen._explicit`, nested
  truncations from :mod:`~volterra_sym.codegen._nested`) where cheaper;
* :mod:`~volterra_sym.codegen._cost` -- the cost model deciding that (operation
  counts of the expressions) and the cache-sized block of each body;
* :mod:`~volterra_sym.codegen._emit` -- :class:`CodegenConfig` (one per back end),
  :func:`render_module`: renders a context with ``templates/*.py.jinja``, which
  branch on the configuration;
* :mod:`~volterra_sym.codegen._numba_backend` -- :func:`render_numba_module` (the
  numba configuration and its fused loops), :func:`write_numba_module`,
  :func:`compile_numba_module`;
* :mod:`~volterra_sym.codegen._output` -- :func:`write_module`, :func:`write_atomic`
  (atomic files) and :func:`compile_module` (in memory);
* :mod:`~volterra_sym.codegen._smoke` -- the smoke-call check: every public function
  of a numpy module called at every order, harmonic and output before
  :func:`compile_module` returns it or ``derive`` writes it;
* :mod:`~volterra_sym.codegen._derive` -- loading ``derivations/*.py`` and the ``derive``
  command.

Symbols that carry a meaning (``_G_m = 1/L(j m Omega)``, ``_R_m = |G_m|**2``) are
read from the symbols themselves (:mod:`volterra_sym._symbols`), never parsed from their names.
"""

from ._build import build_context
from ._context import ModuleContext
from ._output import compile_module, write_atomic, write_module
from ._emit import NUMBA, NUMPY, TEMPLATES, CodegenConfig, render_module, template_environment
from ._numba_backend import compile_numba_module, render_numba_module, write_numba_module
from ._printer import StrictNumPyPrinter
from ._derive import derive, load_derivation
from ._balance import BALANCE_FOLDERS, compile_balance_module, render_balance_module

__all__ = [
    "StrictNumPyPrinter",
    "CodegenConfig",
    "NUMPY",
    "NUMBA",
    "ModuleContext",
    "build_context",
    "render_module",
    "render_numba_module",
    "write_module",
    "write_numba_module",
    "write_atomic",
    "compile_module",
    "compile_numba_module",
    "template_environment",
    "TEMPLATES",
    "derive",
    "load_derivation",
    "BALANCE_FOLDERS",
    "compile_balance_module",
    "render_balance_module",
]
