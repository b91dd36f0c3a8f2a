"""The polynomial ODE model: parse and validate once, read everywhere downstream.

A :class:`PolynomialODE` is the equation

.. math::

    L(D)\\,y + \\sum_i c_i \\prod_j (D^{d_{ij}} y) \\prod_l (D^{e_{il}} u) = B(D)\\,u,

with ``D = d/dt``, ``L`` and ``B`` polynomials (the linear operator on the output
and the input operator) and every other term a monomial of total degree >= 2 in
the output, the input and their derivatives. Coefficients are polynomials (or
rational functions) of the parameters only.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Iterable, Mapping, Sequence

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.printing.defaults import Printable

from ._model_checks import (
    as_expression,
    as_value,
    check_constant,
    check_functions,
    check_param_list,
    check_reserved_names,
    is_complex,
    offending_subexpression,
    taylor_expand,
)
from ._shift import find_equilibria, shift
from ._stability import is_stable
from ._symbols import S
from ._validation import check_positive_int
from .errors import ModelError, NonPolynomialError, VolterraError

__all__ = ["Monomial", "PolynomialODE", "s_symbols"]


def s_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """The frequency variables ``s1, ..., sn`` used by every kernel expression."""
    return sp.symbols(f"s1:{n + 1}")


@dataclass(frozen=True)
class Monomial:
    """One nonlinear term ``coeff * prod_j D^{y_orders[j]} y * prod_l D^{u_orders[l]} u``.

    ``y_orders`` and ``u_orders`` are sorted tuples of derivative orders, one entry
    per factor (``y*y'**2`` has ``y_orders == (0, 1, 1)``). The term sits on the
    left-hand side, with ``L(D) y``.
    """

    coeff: sp.Expr
    y_orders: tuple[int, ...]
    u_orders: tuple[int, ...]

    @property
    def degree(self) -> int:
        """Total degree in the output and the input."""
        return len(self.y_orders) + len(self.u_orders)

    @property
    def factors(self) -> tuple[tuple[str, int, int], ...]:
        """``(kind, channel, order)`` per factor, outputs first: ``("y", 0, d)``, then ``("u", 0, e)``.

        The same shape as :attr:`volterra_sym._system.SystemMonomial.factors`, with the one
        output and the one input as channel 0.
        """
        return tuple(("y", 0, d) for d in self.y_orders) + tuple(("u", 0, e) for e in self.u_orders)

    def expr(self, y: sp.Expr, u: sp.Expr | None, t: sp.Symbol) -> sp.Expr:
        """The term as a sympy expression in ``y(t)`` and ``u(t)``."""
        out = self.coeff
        for d in self.y_orders:
            out *= y.diff(t, d) if d else y
        for e in self.u_orders:
            out *= u.diff(t, e) if e else u
        return out


class PolynomialODE(Printable):
    """A polynomial ODE in an output ``y(t)`` driven by an input ``u(t)``.

    Parameters
    ----------
    equation : sympy.Expr or sympy.Eq
        The ODE. An expression means ``equation = 0``.
    y : sympy applied function
        The output, e.g. ``y(t)`` with ``y = sympy.Function("y")``.
    u : sympy applied function
        The input, a function of the same ``t``.
    params : sequence of sympy.Symbol, optional
        The parameter symbols. By default every free symbol other than ``t``;
        when given, every free symbol of the equation must be listed, and every
        listed symbol must appear.
    taylor : int, optional
        Expand each non-polynomial term (``sin(y)``, ``1/(1 + y)``, ...) in a Taylor
        series about ``y = u = 0`` up to this total degree. Polynomial terms are
        kept whole, whatever their degree (``sin(y) + a*y**5`` with ``taylor=3``
        keeps ``a*y**5``). Without it non-polynomial terms are an error.
    equilibrium : sympy expression, optional
        The value ``y0`` of the output at the equilibrium this model is written
        about (a sympy expression in the parameters, default 0): the modelled ``y``
        is the deviation ``x`` and the physical output is ``y0 + x``. Set by
        :func:`volterra_sym.about`.
    about : sympy expression or number, optional
        Write the model about this equilibrium ``y0`` instead of ``y = 0``: the
        same as ``volterra_sym.about(PolynomialODE(equation, y, u), y0)``, but
        usable when ``y = 0`` itself is unstable (a numeric double well, which is
        refused about ``y = 0``).

    Raises
    ------
    NonPolynomialError
        A term is not polynomial in the output, the input and their derivatives.
    ModelError
        The equation is not a sympy expression or ``Eq``; or it has no Volterra
        series about ``y = 0``: no linear term in the output, a constant term, no
        input, a coefficient depending on ``t``, an unknown function, a NaN, infinite
        or complex coefficient, a numeric ``L(s)`` with a root of real part >= 0
        (unstable or marginal), a symbol named ``s`` or ``s1, s2, ...`` (reserved for
        the Laplace variable and the kernel arguments), an unknown parameter, or
        ``y``/``u`` not functions of ``t``.

    Examples
    --------
    >>> import sympy as sp
    >>> t = sp.Symbol("t"); y, u = sp.Function("y")(t), sp.Function("u")(t)
    >>> zeta, k, a = sp.symbols("zeta k a")
    >>> ode = PolynomialODE(y.diff(t, 2) + zeta*y.diff(t) + k*y + a*y**3 - u, y, u)
    >>> ode.L
    k + s**2 + s*zeta
    """

    def __init__(
        self,
        equation: sp.Expr | sp.Eq,
        y: sp.Expr,
        u: sp.Expr | None = None,
        params: Sequence[sp.Symbol] | None = None,
        *,
        taylor: int | None = None,
        equilibrium: object = 0,
        about: object = None,
    ) -> None:
        self._build(equation, y, u, params, taylor, equilibrium)
        if about is not None:
            self.__dict__.update(shift(self, about).__dict__)
        self._check_stable()

    @classmethod
    def _unchecked(cls, equation, y, u, params=None, *, taylor=None, equilibrium=0) -> "PolynomialODE":
        """A model built without the stability check (for linearising about any equilibrium)."""
        out = cls.__new__(cls)
        out._build(equation, y, u, params, taylor, equilibrium)
        return out

    def _build(self, equation, y, u, params, taylor, equilibrium) -> None:
        """Parse and validate everything but stability (which ``about=`` checks after the shift)."""
        self.equilibrium: sp.Expr = sp.sympify(equilibrium)
        self.y, self.u, self.t = check_functions(y, u)
        self.equation: sp.Expr = sp.expand(as_expression(equation, y, u))
        if taylor is not None:
            taylor = check_positive_int(taylor, "taylor", error=ModelError, what="a positive integer degree")
        self.taylor: int | None = taylor
        self._parse(taylor)
        self.params: tuple[sp.Symbol, ...] = self._check_params(params)

    # ------------------------------------------------------------------ parsing
    def _derivative_symbols(self, expr: sp.Expr) -> tuple[sp.Expr, dict, dict]:
        """Replace ``D^k y`` and ``D^k u`` by placeholders ``Y_k``, ``U_k``.

        The placeholders are :class:`sympy.Dummy` symbols: no user symbol, whatever
        its name and assumptions, can be equal to one.
        """
        t = self.t
        orders: dict[str, int] = {"y": 0, "u": 0}
        for node in expr.atoms(sp.Derivative):
            if node.expr in (self.y, self.u) and set(node.variables) == {t}:
                key = "y" if node.expr == self.y else "u"
                orders[key] = max(orders[key], node.derivative_count)
        ysyms = tuple(sp.Dummy(f"Y_{k}", real=True) for k in range(orders["y"] + 1))
        usyms = tuple(sp.Dummy(f"U_{k}", real=True) for k in range(orders["u"] + 1))
        subs = {}
        for k in range(orders["y"], 0, -1):
            subs[self.y.diff(t, k)] = ysyms[k]
        for k in range(orders["u"], 0, -1):
            subs[self.u.diff(t, k)] = usyms[k]
        out = expr.subs(subs).subs({self.y: ysyms[0], self.u: usyms[0]})
        return out, dict(enumerate(ysyms)), dict(enumerate(usyms))

    def _readable(self, expr: sp.Expr) -> sp.Expr:
        back = {s: (self.y.diff(self.t, k) if k else self.y) for k, s in self._ysyms.items()}
        back.update({s: (self.u.diff(self.t, k) if k else self.u) for k, s in self._usyms.items()})
        return expr.xreplace(back)

    def _parse(self, taylor: int | None) -> None:
        check_reserved_names(self.equation, self.t)
        expr, self._ysyms, self._usyms = self._derivative_symbols(self.equation)
        gens = [*self._ysyms.values(), *self._usyms.values()]
        self._check_nodes(expr)
        if taylor is not None:
            expr = taylor_expand(expr, gens, taylor, self._readable)
        lin_y: dict[int, sp.Expr] = {}
        lin_u: dict[int, sp.Expr] = {}
        monos: dict[tuple[tuple[int, ...], tuple[int, ...]], sp.Expr] = {}
        ny = len(self._ysyms)
        for term in sp.Add.make_args(sp.expand(expr)):
            for exps, c in self._polynomial(term, gens).terms():
                yo = tuple(k for k in range(ny) for _ in range(exps[k]))
                uo = tuple(k for k in range(len(exps) - ny) for _ in range(exps[ny + k]))
                if not yo and not uo:
                    check_constant(c)
                elif len(yo) + len(uo) == 1 and yo:
                    lin_y[yo[0]] = lin_y.get(yo[0], 0) + c
                elif len(yo) + len(uo) == 1:
                    lin_u[uo[0]] = lin_u.get(uo[0], 0) + c
                else:
                    monos[(yo, uo)] = monos.get((yo, uo), 0) + c
        self.L: sp.Expr = sp.expand(sum(c * S**k for k, c in lin_y.items()))
        self.B: sp.Expr = sp.expand(-sum(c * S**k for k, c in lin_u.items()))
        self.monomials: tuple[Monomial, ...] = tuple(
            Monomial(sp.expand(c), yo, uo)
            for (yo, uo), c in sorted(monos.items(), key=lambda kv: (len(kv[0][0]) + len(kv[0][1]), kv[0]))
            if sp.expand(c) != 0
        )
        self._check_structure()

    def _check_nodes(self, expr: sp.Expr) -> None:
        """Refuse what is not a coefficient: other derivatives and unknown functions."""
        t = self.t
        for node in sp.preorder_traversal(expr):
            if isinstance(node, sp.Derivative):
                raise ModelError(
                    f"unsupported derivative {self._readable(node)}: only derivatives of "
                    f"{self.y} and {self.u} with respect to {t} may appear"
                )
            if isinstance(node, AppliedUndef) and t in node.free_symbols:
                raise ModelError(
                    f"unknown function {self._readable(node)} in the equation: only the "
                    f"output {self.y} and the input {self.u} may depend on {t}"
                )
            if isinstance(node, AppliedUndef):
                raise ModelError(
                    f"unknown function {node} of the parameters in the equation: a coefficient "
                    f"must be an explicit expression of the parameters; replace {node} by a "
                    f"symbol (e.g. sympy.Symbol('{node.func.__name__}')) or by its formula"
                )

    def _polynomial(self, term: sp.Expr, gens: list[sp.Symbol]) -> sp.Poly:
        """``term`` as a polynomial in the placeholders, with time-invariant real coefficients."""
        if self.t in term.free_symbols:
            raise ModelError(
                f"the term {self._readable(term)} depends on {self.t} explicitly: coefficients "
                f"must be constant (time-invariant); put time-varying forcing in the "
                f"input {self.u}"
            )
        try:
            p = sp.Poly(term, *gens)
        except sp.PolynomialError:
            p = None
        if p is None or any(g in c.free_symbols for c in p.coeffs() for g in gens):
            bad = offending_subexpression(term, gens)
            raise NonPolynomialError(
                f"only polynomial nonlinearities are supported; got {self._readable(bad)} "
                f"in the term {self._readable(term)}. Pass `taylor=N` to expand it to "
                f"degree N about y = 0, or rewrite it as a polynomial"
            )
        for c in p.coeffs():
            if is_complex(c):
                raise ModelError(
                    f"complex coefficient {c} in the term {self._readable(term)}: it is not real, "
                    f"and coefficients must be real (the engine and the generated code use c(-m) = conj(c(m)), "
                    f"true only for a real ODE). Write a complex system as two real equations"
                )
        return p

    def _check_structure(self) -> None:
        """Refuse an ODE with no first-order kernel or no input."""
        if self.L == 0:
            raise ModelError(
                f"no linear term in {self.y}: L(s) = 0, so the first-order kernel "
                f"H1 = B(s)/L(s) does not exist. A Volterra series about y = 0 needs a "
                f"linear restoring or damping term, e.g. k*{self.y}"
            )
        if self.B == 0 and not any(m.u_orders for m in self.monomials):
            raise ModelError(
                f"the input {self.u} does not appear in the equation: an autonomous system "
                f"has no Volterra series (a Volterra series maps an input to an output; "
                f"a self-excited oscillator such as Van der Pol has none about its "
                f"unstable equilibrium). Add the forcing term, e.g. '- {self.u}'"
            )

    def _check_stable(self) -> None:
        """Refuse a numeric ``L(s)`` with a root of real part >= 0 (no series exists about y = 0)."""
        if self.L.free_symbols - {S}:
            return  # symbolic coefficients: the stability conditions are the generated code's
        exact = self.L.xreplace({f: sp.Rational(f) for f in self.L.atoms(sp.Float)})  # exact: a zero is marginal
        if is_stable(exact, S):
            return
        roots = ", ".join(sp.sstr(sp.N(r, 4)) for r in sp.Poly(self.L, S).nroots(n=15))
        raise ModelError(
            f"L(s) = {sp.sstr(self.L)} has a root with real part >= 0 (its roots: {roots}): "
            f"y = 0 is an unstable or marginal equilibrium and no Volterra series exists about "
            f"it. Add damping, or expand about a stable equilibrium{self._stable_equilibria_hint()}"
        )

    def _stable_equilibria_hint(self) -> str:
        """``': PolynomialODE(..., about=y0) with y0 in [...]'`` for the stable real equilibria, if any."""
        try:
            stable = [e.y0 for e in find_equilibria(self) if e.y0 != 0 and e.stable]
        except VolterraError:  # e.g. a static polynomial sympy cannot solve
            return ""
        if not stable:
            return " (this model has no stable equilibrium)"
        listed = ", ".join(sp.sstr(sp.N(y0, 6)) for y0 in stable)
        return f": pass `about=y0` to PolynomialODE with y0 one of the stable equilibria {listed}"

    def _check_params(self, params: Sequence[sp.Symbol] | None) -> tuple[sp.Symbol, ...]:
        coeffs = [*self.lin_coefficients(), *(m.coeff for m in self.monomials)]
        used = set().union(*(sp.sympify(c).free_symbols for c in coeffs)) if coeffs else set()
        return check_param_list(params, used, self.t, single=True)

    def parameter_values(self, values: Mapping[sp.Symbol | str, object], *, complete: bool = False) -> dict[sp.Symbol, object]:
        """``values`` keyed by parameter symbol (keys may be symbols or their names).

        The one check of parameter names used across the package: a key that is not
        a parameter raises :class:`~volterra_sym.errors.ModelError` ("unknown
        parameter"); with ``complete=True`` a parameter without a value does too.
        """
        if not isinstance(values, Mapping):
            raise ModelError(f"parameter values must be a mapping such as {{'k': 1.0}}; got {values!r}")
        names = {p.name: p for p in self.params}
        out = {}
        for key, val in values.items():
            sym = names.get(key) if isinstance(key, str) else key
            if sym not in self.params:
                raise ModelError(f"unknown parameter {key!r}; the parameters are {list(names)}")
            out[sym] = val
        missing = [p.name for p in self.params if p not in out]
        if complete and missing:
            raise ModelError(f"missing value(s) for parameter(s) {', '.join(missing)}")
        return out

    def lin_coefficients(self) -> list[sp.Expr]:
        """Coefficients of ``L(s)`` and ``B(s)``."""
        return [*sp.Poly(self.L, S).coeffs(), *(sp.Poly(self.B, S).coeffs() if self.B != 0 else [])]

    # --------------------------------------------------------------- properties
    @property
    def s(self) -> sp.Symbol:
        """The Laplace variable of :attr:`L` and :attr:`B`."""
        return S

    @cached_property
    def H1(self) -> sp.Expr:
        """The linear transfer function ``H1(s) = B(s) / L(s)``."""
        return sp.cancel(self.B / self.L)

    @property
    def order(self) -> int:
        """Order of the linear operator ``L``."""
        return sp.degree(self.L, S)

    @cached_property
    def degrees(self) -> tuple[int, ...]:
        """Sorted degrees of the nonlinear monomials."""
        return tuple(sorted({m.degree for m in self.monomials}))

    def monomials_of_degree(self, degree: int) -> tuple[Monomial, ...]:
        """The nonlinear monomials of total degree ``degree``."""
        return tuple(m for m in self.monomials if m.degree == degree)

    @cached_property
    def is_odd(self) -> bool:
        """True when every term is odd in ``(y, u)``: then every even-order kernel is zero."""
        return all(m.degree % 2 == 1 for m in self.monomials)

    @cached_property
    def nonzero_orders(self) -> frozenset[int]:
        """Orders up to 64 whose kernel is not structurally zero (a superset of the true ones)."""
        return frozenset(n for n in range(1, 65) if self.kernel_is_nonzero(n))

    def kernel_is_nonzero(self, n: int) -> bool:
        """Whether ``H_n`` can be non-zero (structural test: no cancellation is assumed)."""
        return n in self._structural_orders(n)

    def _structural_orders(self, nmax: int) -> set[int]:
        alive: set[int] = {1} if self.B != 0 else set()
        for n in range(2, nmax + 1):
            for m in self.monomials:
                rest = n - len(m.u_orders)
                p = len(m.y_orders)
                if p == 0:
                    if rest == 0:
                        alive.add(n)
                    continue
                # can `rest` be written as a sum of p alive orders?
                reach = {0}
                for _ in range(p):
                    reach = {r + a for r in reach for a in alive if r + a <= rest}
                if rest in reach:
                    alive.add(n)
                    break
        return alive

    @cached_property
    def has_input_nonlinearity(self) -> bool:
        """Whether some nonlinear monomial contains the input."""
        return any(m.u_orders for m in self.monomials)

    def substitute(self, values: Mapping[sp.Symbol | str, object]) -> "PolynomialODE":
        """A new ODE with some parameters replaced by values or expressions."""
        out = self._substituted(values)
        out._check_stable()
        return out

    def _substituted(self, values: Mapping[sp.Symbol | str, object]) -> "PolynomialODE":
        """:meth:`substitute` without the stability check (equilibria linearise any point)."""
        subs = {sym: as_value(val, sym) for sym, val in self.parameter_values(values).items()}
        return PolynomialODE._unchecked(self.equation.subs(subs), self.y, self.u, taylor=self.taylor,
                                        equilibrium=self.equilibrium.subs(subs))

    # ----------------------------------------------------------------- display
    @staticmethod
    def _lin_terms(poly: sp.Expr) -> Iterable[tuple[int, sp.Expr]]:
        if poly == 0:
            return []
        return [(k[0], c) for k, c in sp.Poly(poly, S).terms()]

    def _latex(self, printer) -> str:
        # terms in the order of equation_str (highest derivative first, then the monomials),
        # each written coefficient first: \ddot{y} + \zeta \dot{y} + k y + a y^{3} = u
        y, u = self.y.func.__name__, self.u.func.__name__
        lhs = [(c, self._factor_latex(y, (k,))) for k, c in self._lin_terms(self.L)]
        lhs += [(m.coeff, " ".join(filter(None, (self._factor_latex(y, m.y_orders), self._factor_latex(u, m.u_orders)))))
                for m in self.monomials]
        rhs = [(c, self._factor_latex(u, (k,))) for k, c in self._lin_terms(self.B)]
        return f"{self._latex_side(printer, lhs)} = {self._latex_side(printer, rhs)}"

    @staticmethod
    def _factor_latex(name: str, orders: tuple[int, ...]) -> str:
        """``y^{2} \\dot{y}`` for orders ``(0, 0, 1)``: derivative order ascending."""
        parts = []
        for d in sorted(set(orders)):
            base = {0: name, 1: rf"\dot{{{name}}}", 2: rf"\ddot{{{name}}}", 3: rf"\dddot{{{name}}}"}.get(d, rf"{name}^{{({d})}}")
            n = orders.count(d)
            parts.append(base if n == 1 else (f"{base}^{{{n}}}" if d < 4 else rf"\left({base}\right)^{{{n}}}"))
        return " ".join(parts)

    @staticmethod
    def _latex_side(printer, terms: list[tuple[sp.Expr, str]]) -> str:
        out = ""
        for coeff, body in terms:
            coeff = sp.sympify(coeff)
            neg = coeff.could_extract_minus_sign()
            c = -coeff if neg else coeff
            if c == 1:
                text = body
            elif isinstance(c, sp.Add):
                text = rf"\left({printer._print(c)}\right) {body}"
            else:
                text = f"{printer._print(c)} {body}"
            if not out:
                out = f"- {text}" if neg else text
            else:
                out += f" - {text}" if neg else f" + {text}"
        return out or "0"

    def _sympystr(self, printer) -> str:
        return self.summary()

    def _prime_subs(self) -> dict:
        out = {}
        for f, kmax in ((self.y, len(self._ysyms) - 1), (self.u, len(self._usyms) - 1)):
            name = f.func.__name__
            for k in range(kmax, 0, -1):
                out[f.diff(self.t, k)] = sp.Symbol(name + ("'" * k if k < 4 else f"^({k})"))
            out[f] = sp.Symbol(name)
        return out

    def _side_str(self, terms: list[sp.Expr]) -> str:
        subs = self._prime_subs()
        out = ""
        for term in terms:
            txt = sp.sstr(term.subs(subs))
            if not out:
                out = txt
            elif txt.startswith("-"):
                out += " - " + txt[1:]
            else:
                out += " + " + txt
        return out or "0"

    def equation_str(self) -> str:
        """The ODE in prime notation, highest derivative first: ``y'' + zeta*y' + k*y + a*y**3 = u``."""
        t = self.t
        lhs = [c * (self.y.diff(t, k) if k else self.y) for k, c in self._lin_terms(self.L)]
        lhs += [m.expr(self.y, self.u, t) for m in self.monomials]
        rhs = [c * (self.u.diff(t, k) if k else self.u) for k, c in self._lin_terms(self.B)]
        return f"{self._side_str(lhs)} = {self._side_str(rhs)}"

    def summary(self) -> str:
        """A short readable description."""
        lines = [
            f"PolynomialODE  {self.equation_str()}",
            f"  L(s) = {sp.sstr(self.L)}    B(s) = {sp.sstr(self.B)}",
        ]
        for d in self.degrees:
            terms = [m.expr(self.y, self.u, self.t) for m in self.monomials_of_degree(d)]
            lines.append(f"  degree {d}: {self._side_str(terms)}")
        if not self.monomials:
            lines.append("  linear (no nonlinear terms)")
        elif self.is_odd:
            lines.append("  odd in (y, u): every even-order kernel is zero")
        if self.equilibrium != 0:
            lines.append(f"  about the equilibrium y0 = {sp.sstr(self.equilibrium)} (physical output y0 + {self.y.func.__name__})")
        lines.append(f"  parameters: {', '.join(map(str, self.params)) or 'none'}")
        return "\n".join(lines)

    def __repr__(self) -> str:
        return self.summary()

    def __eq__(self, other: object) -> bool:
        return (
            isinstance(other, PolynomialODE)
            and self.y == other.y
            and self.u == other.u
            and sp.expand(self.equation - other.equation) == 0
            and sp.expand(self.equilibrium - other.equilibrium) == 0
        )

    def __hash__(self) -> int:
        return hash((self.y, self.u, self.L, self.B, self.monomials, sp.expand(self.equilibrium)))
