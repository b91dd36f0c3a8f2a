"""The :class:`Derivation` spec: one system and what to generate for it.

A file in ``derivations/`` defines a module-level ``DERIVATION = Derivation(...)``;
``make derive`` (``volterra-sym derive derivations --out generated``) turns each
into ``generated/<name>.py``. The in-memory path
(:func:`volterra_sym.codegen.compile_module`) takes the same object.
"""

from __future__ import annotations

import keyword
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import sympy as sp

from .errors import CodegenError
from ._harmonics import OMEGA, Q0
from ._model import PolynomialODE

__all__ = ["Derivation", "FORCING"]

#: Names of the forcing ``u = Q0 sin(Omega t)``: always arguments of ``harmonic(...)``.
FORCING = ("Omega", "Q0")

_RESERVED = {"m", "order", "np", "numpy", "s"}


def _name_ok(name: object, what: str) -> str:
    if not isinstance(name, str) or not name.isidentifier() or keyword.iskeyword(name):
        raise CodegenError(f"{what} {name!r} is not a valid Python identifier; use letters, digits and _")
    if name.startswith("_"):
        raise CodegenError(f"{what} {name!r} starts with '_', which generated code reserves; rename it")
    if name in _RESERVED or (name.startswith("s") and name[1:].isdigit()):
        raise CodegenError(
            f"{what} {name!r} clashes with a name generated code uses "
            f"({', '.join(sorted(_RESERVED))}, s1, s2, ...); rename it"
        )
    return name


@dataclass(frozen=True)
class Derivation:
    """One system for code generation: the ODE, its public arguments, orders and harmonics.

    Parameters
    ----------
    name : str
        Module name: the output is ``generated/<name>.py``, importable as
        ``volterra_sym.generated.<name>``. A Python identifier.
    ode : PolynomialODE
        The system ``L(D) y + nonlinear terms = B(D) u``, forced by ``u = Q0 sin(Omega t)``.
    params : sequence of str, optional
        Order of the ODE's parameters in the generated signatures, by name (default
        :attr:`PolynomialODE.params`). Must list every parameter exactly once.
    orders : int
        Highest order ``N`` generated: kernels ``H1..HN`` and harmonic truncations up
        to total order ``N``.
    harmonics : sequence of int
        Harmonics ``m >= 0`` whose coefficient ``c(m)`` is generated. The module also
        accepts every other ``0 <= m <= max(harmonics)`` whose ``c(m)`` is identically
        zero (e.g. even harmonics of an odd system) and returns zeros for it.
    source : str
        Citation of the model (paper, book section); printed in the module docstring.
    description : str
        One paragraph on the system; printed in the module docstring.
    arguments : sequence of str or (str, float), optional
        The public arguments of ``harmonic(...)``, in positional order, each a name
        or ``(name, default)``. Default: ``("Omega", *params, "Q0")``. ``"Omega"``
        (forcing frequency, rad/s) and ``"Q0"`` (forcing amplitude) must be among
        them, or be given by ``substitutions``. Arguments with defaults must come
        after those without (Python's rule). Kernels ``Hn(s1..sn, ...)`` take the
        arguments that the ODE parameters depend on, in the same order.
    substitutions : mapping of str to sympy expression, optional
        Internal symbols (ODE parameters, ``Omega``, ``Q0``) expressed through the
        public arguments, e.g. ``{"k": kappa(F) / I0, "a": alpha(F) / I0}`` for a
        joint whose public argument is a physical tension ``F``. Expressions use
        sympy symbols named like the public arguments (any assumptions), and may
        use the functions the strict printer knows (``exp``, ``sqrt``, ``log``, ...).
        Every internal symbol must be a public argument or substituted.
    extras : sequence of (str, dict), optional
        Additional template-rendered code appended to the module: ``(template_name,
        context)``. The template is looked up in ``volterra_sym/codegen/templates``
        and then next to the derivation file; it is rendered with the module's
        context (``name``, ``public``, ``kernel_args``, ``max_order``, the
        ``signature``/``call`` strings, the ``pyexpr`` filter printing a sympy
        expression with the strict printer, ``cse_lines`` for a block of
        CSE-optimised assignments) plus ``context``. The rendered code may call the
        module's runtime helpers (``_real``/``_complex`` argument checks, ``_run``
        broadcasting and blocked evaluation, the bodies ``_HARMONIC[m]`` and
        ``_HARMONIC_ORDERS[m]``, ``ArgumentError``) and read its constants
        (``ARGUMENTS``, ``MAX_ORDER``, ``NONZERO_ORDERS``, ...). A public function an extra
        defines replaces the built-in one of the same name (e.g. a system-specific
        ``convergence``), and is listed in ``__all__``.
    argument_docs : mapping of str to str, optional
        One-line descriptions (with units) of public arguments for the generated
        docstrings, e.g. ``{"F": "cable tension (N)"}``.
    path : str, optional
        The derivation file (set by the loader; used in the generated header).
    """

    name: str
    ode: PolynomialODE
    params: Sequence[str] | None = None
    orders: int = 7
    harmonics: Sequence[int] = (1,)
    source: str = ""
    description: str = ""
    arguments: Sequence[str | tuple[str, float]] | None = None
    substitutions: Mapping[str, Any] = field(default_factory=dict)
    extras: Sequence[tuple[str, Mapping[str, Any]]] = ()
    argument_docs: Mapping[str, str] = field(default_factory=dict)
    path: str | None = None

    def __post_init__(self) -> None:
        _name_ok(self.name, "derivation `name`")
        if not isinstance(self.ode, PolynomialODE):
            raise CodegenError(f"`ode` must be a PolynomialODE; got {type(self.ode).__name__}")
        if isinstance(self.orders, bool) or not isinstance(self.orders, int) or not 1 <= self.orders <= 40:
            raise CodegenError(f"`orders` must be an integer from 1 to 40; got {self.orders!r}")
        hs = tuple(self.harmonics)
        if not hs or any(isinstance(m, bool) or not isinstance(m, int) or m < 0 for m in hs):
            raise CodegenError(f"`harmonics` must be non-negative integers, e.g. (1, 3); got {self.harmonics!r}")
        if max(hs) > self.orders:
            raise CodegenError(
                f"`harmonics` {hs} asks for m = {max(hs)} but `orders` = {self.orders}: harmonic m first "
                f"appears at order m, so raise `orders` or drop the harmonic"
            )
        object.__setattr__(self, "harmonics", tuple(sorted(set(hs))))
        for extra in self.extras:
            if not (isinstance(extra, tuple) and len(extra) == 2 and isinstance(extra[0], str) and isinstance(extra[1], Mapping)):
                raise CodegenError(f"`extras` entries must be (template_name, context dict); got {extra!r}")
        self.param_names  # validate now
        self.public  # validate now

    # ------------------------------------------------------------- parameters
    @property
    def param_names(self) -> tuple[str, ...]:
        """The ODE parameter names in generated-signature order."""
        names = [p.name for p in self.ode.params]
        if self.params is None:
            return tuple(names)
        given = tuple(self.params)
        if sorted(given) != sorted(names) or len(set(given)) != len(given):
            raise CodegenError(
                f"`params` {given} must list each ODE parameter exactly once: {tuple(names)}"
            )
        return given

    @property
    def public(self) -> tuple[tuple[str, float | None], ...]:
        """Public arguments as ``(name, default or None)`` in positional order."""
        raw = self.arguments if self.arguments is not None else ("Omega", *self.param_names, "Q0")
        out: list[tuple[str, float | None]] = []
        seen_default = False
        for item in raw:
            if isinstance(item, str):
                nm, default = item, None
            elif isinstance(item, tuple) and len(item) == 2 and isinstance(item[0], str):
                nm, default = item[0], float(item[1])
            else:
                raise CodegenError(f"`arguments` entries must be a name or (name, default); got {item!r}")
            _name_ok(nm, "argument")
            if default is None and seen_default:
                raise CodegenError(
                    f"argument {nm!r} without a default follows one with a default in `arguments`; "
                    f"put the arguments with defaults last"
                )
            seen_default |= default is not None
            out.append((nm, default))
        names = [n for n, _ in out]
        if len(set(names)) != len(names):
            raise CodegenError(f"`arguments` lists a name twice: {names}")
        subs = self.substitution_map
        internal = [*self.param_names, *FORCING]
        for nm in internal:
            if nm not in names and nm not in subs:
                raise CodegenError(
                    f"{nm!r} is neither a public argument nor given by `substitutions`; "
                    f"add it to `arguments` or substitute it"
                )
        used = set()
        for nm in internal:
            if nm in subs:
                used |= {s.name for s in subs[nm].free_symbols}
            else:
                used.add(nm)
        for nm in names:
            if nm not in used:
                raise CodegenError(f"argument {nm!r} is not used by the ODE, the forcing or `substitutions`")
        return tuple(out)

    @property
    def substitution_map(self) -> dict[str, sp.Expr]:
        """``substitutions`` with every value sympified and every key checked."""
        internal = {*self.param_names, *FORCING}
        out = {}
        for key in sorted(self.substitutions):
            if key not in internal:
                raise CodegenError(
                    f"`substitutions` key {key!r} is not an ODE parameter or Omega/Q0 "
                    f"(those are {sorted(internal)})"
                )
            out[key] = sp.sympify(self.substitutions[key])
        return out

    def symbol(self, name: str) -> sp.Symbol:
        """The real sympy symbol generated code uses for the public argument ``name``."""
        return sp.Symbol(name, real=True)

    def internal_values(self) -> dict[sp.Symbol, sp.Expr]:
        """Each internal symbol (ODE parameter, ``Omega``, ``Q0``) as an expression of public symbols."""
        pub = {n: self.symbol(n) for n, _ in self.public}
        subs = self.substitution_map
        out: dict[sp.Symbol, sp.Expr] = {}
        internal = [(p, p.name) for p in self.ode.params] + [(OMEGA, "Omega"), (Q0, "Q0")]
        for sym, nm in internal:
            if nm in subs:
                expr = subs[nm]
                out[sym] = expr.xreplace({s: pub[s.name] for s in expr.free_symbols if s.name in pub})
                bad = [s.name for s in out[sym].free_symbols if s.name not in pub]
                if bad:
                    raise CodegenError(
                        f"`substitutions`[{nm!r}] uses {', '.join(sorted(bad))}, which are not public `arguments`"
                    )
            else:
                out[sym] = pub[nm]
        return out

    @property
    def kernel_arguments(self) -> tuple[tuple[str, float | None], ...]:
        """Public arguments the ODE parameters depend on (the kernels' extra arguments)."""
        vals = self.internal_values()
        used = set()
        for p in self.ode.params:
            used |= {s.name for s in vals[p].free_symbols}
        return tuple((n, d) for n, d in self.public if n in used)

    def __repr__(self) -> str:
        return (
            f"Derivation({self.name!r}: {self.ode.equation_str()}; orders={self.orders}, "
            f"harmonics={self.harmonics}, arguments={tuple(n for n, _ in self.public)})"
        )
