"""Harmonic balance in generated modules: the ``balance.py.jinja`` extension point of codegen.

A :class:`~volterra_sym.Derivation` may append template-rendered code to its module
through ``extras=((template_name, context), ...)``. :func:`balance_extra` returns that
pair for the single-harmonic balance of the derivation's ODE, so the module gains

* ``amplitude_hb_roots(<public arguments>)`` -- every positive amplitude ``A`` of
  ``y = A sin(Omega t + psi)`` with its slow-flow stability, and
* ``amplitude_hb(<public arguments>, *, branch="max-stable")`` -- the observed one,

in the derivation's own public arguments (its substitutions applied), like every
other generated function. The coefficients of the amplitude polynomial in ``X = A^2``
and the slow-flow trace and determinant come from :class:`HarmonicBalance`; the root
solver and the branch choice are the library's own functions, included as source
text (:mod:`volterra_sym.balance._roots`), so the generated code runs the same code.

Example (a derivation file)::

    from dataclasses import replace
    from volterra_sym import Derivation
    from volterra_sym.balance import balance_extra

    _BASE = Derivation(name="duffing_hb", ode=ODE, params=("zeta", "k", "a"))
    DERIVATION = replace(_BASE, extras=(balance_extra(_BASE),))
"""

from __future__ import annotations

import inspect
from typing import Any

import sympy as sp

from .._derivation import Derivation
from ..errors import CodegenError
from ._equations import AMP, XSQ, HarmonicBalance
from ._roots import BRANCHES, _companion_real_roots, _stable_branch

__all__ = ["balance_extra", "TEMPLATE"]

#: The library template rendered by :func:`balance_extra` (in ``volterra_sym/codegen/templates``).
TEMPLATE = "balance.py.jinja"


def balance_extra(derivation: Derivation, *, check: str | None = None) -> tuple[str, dict[str, Any]]:
    """The ``(template_name, context)`` extra adding harmonic balance to a derivation's module.

    Parameters
    ----------
    derivation : Derivation
        Its ODE must be supported by :class:`HarmonicBalance` (second order, input
        entering linearly, odd nonlinearities in ``y`` and ``y'``). Its ``extras`` are
        not used, so the usual pattern is ``replace(base, extras=(balance_extra(base),))``.
    check : str, optional
        Name of a function the module defines (in another extra) that takes the tuple
        of public argument values and returns them checked and converted, e.g. a
        ``_physical`` that refuses a negative tension. Default: the module's ``_real``
        conversion of each argument, the same as ``harmonic``.

    Returns
    -------
    (str, dict)
        :data:`TEMPLATE` and its context: ``hb_coefficients`` (``{"_c0": expr, ...}``,
        constant term first, in the public symbols), ``hb_stability`` (``{"_tr": trace,
        "_det": determinant}`` in ``_A`` and the public symbols), ``hb_degree``,
        ``hb_polynomial`` (printed, in the ODE's symbols), ``hb_branches``, ``hb_check``
        and ``hb_solver_source`` (the shared numpy root solver and branch choice).

    Raises
    ------
    CodegenError
        ``derivation`` is not a :class:`Derivation`, or ``check`` is not an identifier.
    ModelError
        The ODE is outside what :class:`HarmonicBalance` supports (the message names the term).
    """
    if not isinstance(derivation, Derivation):
        raise CodegenError(f"`derivation` must be a volterra_sym.Derivation; got {type(derivation).__name__}")
    if check is not None and not (isinstance(check, str) and check.isidentifier()):
        raise CodegenError(f"`check` must be the name of a function of the generated module; got {check!r}")
    hb = HarmonicBalance(derivation.ode)
    internal = derivation.internal_values()
    amp = sp.Symbol("_A", real=True)
    coefficients = {f"_c{i}": sp.sympify(c).xreplace(internal) for i, c in enumerate(hb.coefficients)}
    stability = {
        "_tr": sp.sympify(hb.trace).xreplace(internal).xreplace({AMP: amp}),
        "_det": sp.sympify(hb.determinant).xreplace(internal).xreplace({AMP: amp}),
    }
    source = "\n\n".join(inspect.getsource(f).rstrip("\n") for f in (_companion_real_roots, _stable_branch))
    return TEMPLATE, {
        "hb_coefficients": coefficients,
        "hb_stability": stability,
        "hb_degree": hb.degree,
        "hb_polynomial": f"{sp.sstr(hb.squared_amplitude_polynomial)} = 0 with {XSQ} = A**2",
        "hb_branches": BRANCHES,
        "hb_check": check,
        "hb_solver_source": source,
    }
