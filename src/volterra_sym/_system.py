"""Systems of polynomial ODEs: ``p`` equations in outputs ``y_1..y_p`` driven by inputs ``u_1..u_q``.

A :class:`PolynomialSystem` is

.. math::

    L(D)\\,y + N(y, u) = B(D)\\,u, \\qquad
    N_i = \\sum_m c_{im} \\prod_r D^{d_r} y_{k_r} \\prod_l D^{e_l} u_{j_l},

with ``D = d/dt``, ``L(s)`` a ``p x p`` matrix of polynomials (entry ``(i, k)`` the linear
operator on output ``k`` in equation ``i``), ``B(s)`` a ``p x q`` matrix (minus the linear input
operator), and every other term a monomial of total degree >= 2 in the outputs, the inputs
and their derivatives, cross products included (``(y1 - y2)**3``, ``y1*y2'``). A single
equation is the case ``p = q = 1`` but stays a :class:`~volterra_sym.PolynomialODE`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.printing.defaults import Printable

from ._model import PolynomialODE, S
from ._model_checks import (
    as_expression,
    as_value,
    check_function_list,
    check_harmonic_names,
    check_param_list,
    check_reserved_names,
    is_complex,
    offending_subexpression,
    taylor_expand,
)
from ._stability import is_stable
from ._validation import check_positive_int
from .errors import ModelError, NonPolynomialError

__all__ = ["PolynomialSystem", "SystemMonomial"]


@dataclass(frozen=True)
class SystemMonomial:
    """One nonlinear term ``coeff * prod D^d y_k * prod D^e u_j`` of one equation.

    ``y_factors`` holds sorted ``(output index, derivative order)`` pairs and ``u_factors``
    sorted ``(input index, derivative order)`` pairs, one per factor (indices from 0):
    ``y1*y2'**2`` is ``y_factors == ((0, 0), (1, 1), (1, 1))``.
    """

    coeff: sp.Expr
    y_factors: tuple[tuple[int, int], ...]
    u_factors: tuple[tuple[int, int], ...]

    @property
    def degree(self) -> int:
        """Total degree in the outputs and the inputs."""
        return len(self.y_factors) + len(self.u_factors)

    @property
    def factors(self) -> tuple[tuple[str, int, int], ...]:
        """``(kind, channel, order)`` per factor, outputs first: ``("y", k, d)``, then ``("u", j, e)``."""
        return tuple(("y", k, d) for k, d in self.y_factors) + tuple(("u", j, e) for j, e in self.u_factors)

    def expr(self, outputs: Sequence[sp.Expr], inputs: Sequence[sp.Expr], t: sp.Symbol) -> sp.Expr:
        """The term as a sympy expression in the output and input functions."""
        out = self.coeff
        for kind, k, d in self.factors:
            f = outputs[k] if kind == "y" else inputs[k]
            out *= f.diff(t, d) if d else f
        return out


class PolynomialSystem(Printable):
    """A system of ``p`` polynomial ODEs in outputs ``y_1(t)..y_p(t)`` driven by ``u_1(t)..u_q(t)``.

    Parameters
    ----------
    equations : sequence of sympy.Expr or sympy.Eq
        The ``p`` equations; an expression means ``expression = 0``.
    outputs : sequence of sympy applied functions
        The ``p`` outputs, e.g. ``[y1(t), y2(t)]``, all of one ``t``.
    inputs : sequence of sympy applied functions
        The ``q >= 1`` inputs, functions of the same ``t``.
    params : sequence of sympy.Symbol, optional
        The parameters; by default every free symbol other than ``t``, sorted by name.
    taylor : int, optional
        Expand each non-polynomial term about ``y = u = 0`` to this total degree
        (polynomial terms are kept whole), as :class:`~volterra_sym.PolynomialODE` does.

    Attributes
    ----------
    L : sympy.ImmutableMatrix
        ``p x p`` in ``s``; entry ``(i, k)`` is the linear operator on output ``k`` in equation ``i``.
    B : sympy.ImmutableMatrix
        ``p x q`` in ``s``, minus the linear input operator: ``L y + ... = B u``.
    monomials : tuple of tuples of SystemMonomial
        Per equation, its nonlinear terms sorted by ``(degree, factors)``.
    equations : tuple of sympy.Expr
        The equations as given, expanded, each ``= 0`` (before any Taylor expansion).

    Raises
    ------
    NonPolynomialError
        A term is not polynomial in the outputs, inputs and their derivatives.
    ModelError
        Anything else that leaves no Volterra series about ``y = 0``; the message names the
        equation (``equations[i]``) and the term.

    Examples
    --------
    >>> import sympy as sp
    >>> t = sp.Symbol("t"); y1, y2, u = (sp.Function(n)(t) for n in ("y1", "y2", "u"))
    >>> k, a = sp.symbols("k a")
    >>> sys = PolynomialSystem([y1.diff(t, 2) + y1.diff(t) + k*(y1 - y2) + a*y1**3 - u,
    ...                         y2.diff(t) + y2 - y1], [y1, y2], [u])
    >>> sys.L
    Matrix([
    [k + s**2 + s,    -k],
    [          -1, s + 1]])
    """

    def __init__(
        self,
        equations: Sequence[sp.Expr | sp.Eq],
        outputs: Sequence[sp.Expr],
        inputs: Sequence[sp.Expr],
        params: Sequence[sp.Symbol] | None = None,
        *,
        taylor: int | None = None,
    ) -> None:
        self.outputs, self.t = check_function_list(outputs, "outputs")
        self.inputs, _ = check_function_list(inputs, "inputs", self.t)
        self._check_disjoint()
        self.taylor = None if taylor is None else check_positive_int(
            taylor, "taylor", error=ModelError, what="a positive integer degree")
        self.equations: tuple[sp.Expr, ...] = self._expressions(equations)
        self._placeholders()
        self._parse()
        used = set().union(*(c.free_symbols for c in (*self.L, *self.B)),
                           *(m.coeff.free_symbols for row in self.monomials for m in row)) - {S}
        self.params: tuple[sp.Symbol, ...] = check_param_list(params, used, self.t)
        self._check_stable()

    # ------------------------------------------------------------------ checks
    @property
    def p(self) -> int:
        """Number of outputs (and equations)."""
        return len(self.outputs)

    @property
    def q(self) -> int:
        """Number of inputs."""
        return len(self.inputs)

    @property
    def output_names(self) -> tuple[str, ...]:
        """The output function names, e.g. ``("y1", "y2")``."""
        return tuple(f.func.__name__ for f in self.outputs)

    @property
    def input_names(self) -> tuple[str, ...]:
        """The input function names, e.g. ``("u",)``."""
        return tuple(f.func.__name__ for f in self.inputs)

    def _check_disjoint(self) -> None:
        both = set(self.output_names) & set(self.input_names)
        if both:
            raise ModelError(f"{', '.join(sorted(both))} is both an output and an input: "
                             f"`outputs` and `inputs` must be different functions")

    def _expressions(self, equations: object) -> tuple[sp.Expr, ...]:
        if isinstance(equations, (str, sp.Basic)) or not isinstance(equations, Sequence):
            raise ModelError(
                f"`equations` must be a sequence of {self.p} sympy expressions or Eqs, one per output "
                f"(for a single equation use PolynomialODE); got {type(equations).__name__} {equations!r:.60}")
        if len(equations) != self.p:
            raise ModelError(
                f"`equations` has {len(equations)} entries but `outputs` has {self.p}: a system needs "
                f"exactly one equation per output")
        out = []
        for i, eq in enumerate(equations):
            try:
                expr = sp.expand(as_expression(eq, self.outputs[0], self.inputs[0]))
                check_reserved_names(expr, self.t)
                check_harmonic_names(expr)
            except ModelError as exc:
                raise ModelError(f"`equations[{i}]`: {exc}") from None
            out.append(expr)
        return tuple(out)

    # ------------------------------------------------------------------ parsing
    def _placeholders(self) -> None:
        """Dummy symbols ``(kind, channel, order) -> Dummy`` for every derivative present."""
        top: dict[tuple[str, int], int] = {}
        funcs = [("y", k, f) for k, f in enumerate(self.outputs)] + [("u", j, f) for j, f in enumerate(self.inputs)]
        for expr in self.equations:
            for node in expr.atoms(sp.Derivative):
                for kind, k, f in funcs:
                    if node.expr == f and set(node.variables) == {self.t}:
                        top[kind, k] = max(top.get((kind, k), 0), node.derivative_count)
        self._gens: dict[tuple[str, int, int], sp.Dummy] = {}
        self._to_gen: dict[sp.Expr, sp.Dummy] = {}
        for kind, k, f in funcs:
            for d in range(top.get((kind, k), 0) + 1):
                sym = sp.Dummy(f"{f.func.__name__}_{d}", real=True)
                self._gens[kind, k, d] = sym
                self._to_gen[f.diff(self.t, d) if d else f] = sym

    def _readable(self, expr: sp.Expr) -> sp.Expr:
        return expr.xreplace({sym: f for f, sym in self._to_gen.items()})

    def _parse(self) -> None:
        gens = list(self._gens.values())
        keys = list(self._gens)
        L = sp.zeros(self.p, self.p)
        B = sp.zeros(self.p, self.q)
        rows = []
        for i, equation in enumerate(self.equations):
            where = f"`equations[{i}]`: "
            expr = equation.xreplace(self._to_gen)
            self._check_nodes(expr, where)
            if self.taylor is not None:
                expr = taylor_expand(expr, gens, self.taylor, self._readable, where)
            monos: dict[tuple, sp.Expr] = {}
            for term in sp.Add.make_args(sp.expand(expr)):
                for exps, c in self._polynomial(term, gens, where).terms():
                    factors = [keys[g] for g, e in enumerate(exps) for _ in range(e)]
                    if not factors:
                        raise ModelError(
                            f"{where}constant term {c}: y = 0 is not an equilibrium, so there is no "
                            f"Volterra series about it. Shift the outputs to an equilibrium and drop the constant")
                    if len(factors) == 1 and factors[0][0] == "y":
                        L[i, factors[0][1]] += c * S ** factors[0][2]
                    elif len(factors) == 1:
                        B[i, factors[0][1]] -= c * S ** factors[0][2]
                    else:
                        yf = tuple(sorted((k, d) for kind, k, d in factors if kind == "y"))
                        uf = tuple(sorted((j, e) for kind, j, e in factors if kind == "u"))
                        monos[yf, uf] = monos.get((yf, uf), 0) + c
            row = [SystemMonomial(sp.expand(c), yf, uf) for (yf, uf), c in monos.items() if sp.expand(c) != 0]
            rows.append(tuple(sorted(row, key=lambda m: (m.degree, m.factors))))
        self.L: sp.ImmutableMatrix = sp.ImmutableMatrix(L.applyfunc(sp.expand))
        self.B: sp.ImmutableMatrix = sp.ImmutableMatrix(B.applyfunc(sp.expand))
        self.monomials: tuple[tuple[SystemMonomial, ...], ...] = tuple(rows)
        self._check_structure()

    def _check_nodes(self, expr: sp.Expr, where: str) -> None:
        """Refuse what is not a coefficient: other derivatives and unknown functions."""
        names = ", ".join(map(str, (*self.outputs, *self.inputs)))
        for node in sp.preorder_traversal(expr):
            if isinstance(node, sp.Derivative):
                raise ModelError(f"{where}unsupported derivative {self._readable(node)}: only derivatives of "
                                 f"{names} with respect to {self.t} may appear")
            if isinstance(node, AppliedUndef) and self.t in node.free_symbols:
                raise ModelError(f"{where}unknown function {self._readable(node)}: only the outputs and inputs "
                                 f"({names}) may depend on {self.t}; list it in `outputs` or `inputs`")
            if isinstance(node, AppliedUndef):
                raise ModelError(
                    f"{where}unknown function {node} of the parameters: a coefficient must be an explicit "
                    f"expression of the parameters; replace {node} by a symbol "
                    f"(e.g. sympy.Symbol('{node.func.__name__}')) or by its formula")

    def _polynomial(self, term: sp.Expr, gens: list[sp.Symbol], where: str) -> sp.Poly:
        """``term`` as a polynomial in the placeholders, with time-invariant real coefficients."""
        if self.t in term.free_symbols:
            raise ModelError(f"{where}the term {self._readable(term)} depends on {self.t} explicitly: "
                             f"coefficients must be constant; put time-varying forcing in an input")
        try:
            poly = sp.Poly(term, *gens)
        except sp.PolynomialError:
            poly = None
        if poly is None or any(g in c.free_symbols for c in poly.coeffs() for g in gens):
            bad = offending_subexpression(term, gens)
            raise NonPolynomialError(
                f"{where}only polynomial nonlinearities are supported; got {self._readable(bad)} in the "
                f"term {self._readable(term)}. Pass `taylor=N` to expand it to degree N about y = u = 0, "
                f"or rewrite it as a polynomial")
        for c in poly.coeffs():
            if is_complex(c):
                raise ModelError(
                    f"{where}complex coefficient {c} in the term {self._readable(term)}: coefficients must "
                    f"be real (the engine uses c(-m) = conj(c(m))). Write a complex equation as two real ones")
        return poly

    def _check_structure(self) -> None:
        """Refuse a system with no first-order kernel (singular ``L``) or an absent input."""
        for i in range(self.p):
            if all(e == 0 for e in self.L.row(i)):
                raise ModelError(
                    f"`equations[{i}]` has no linear term in any output: row {i} of L(s) is zero, so L(s) is "
                    f"singular and H1 = L(s)^-1 B(s) does not exist. Each equation needs a linear term")
        for k, y in enumerate(self.outputs):
            if all(e == 0 for e in self.L.col(k)):
                raise ModelError(
                    f"no linear term in {y} in any equation: column {k} of L(s) is zero, so L(s) is "
                    f"singular and H1 = L(s)^-1 B(s) does not exist. Add a linear term in {y}, e.g. k*{y}")
        if self.determinant == 0:
            raise ModelError(
                f"L(s) = {self.L.tolist()} is singular: det L(s) = 0 identically, so H1 = L(s)^-1 B(s) does "
                f"not exist. The linear parts of the equations are dependent; combine or drop an equation")
        used = {j for i in range(self.p) for j in range(self.q) if self.B[i, j] != 0}
        used |= {j for row in self.monomials for m in row for j, _ in m.u_factors}
        if not used:
            raise ModelError(
                "no input appears in any equation: an autonomous system has no Volterra series "
                "(it maps inputs to outputs). Add the forcing term, e.g. '- u' in the first equation")
        for j, u in enumerate(self.inputs):
            if j not in used:
                raise ModelError(f"the input `inputs[{j}]` = {u} appears in no equation; drop it from `inputs`")

    def _check_stable(self) -> None:
        """Refuse a numeric ``det L(s)`` with a root of real part >= 0 (no series about y = 0)."""
        det = self.determinant
        if det.free_symbols - {S}:
            return  # symbolic coefficients: the stability conditions are the generated code's
        exact = det.xreplace({f: sp.Rational(f) for f in det.atoms(sp.Float)})
        if is_stable(exact, S):
            return
        roots = ", ".join(sp.sstr(sp.N(r, 4)) for r in sp.Poly(det, S).nroots(n=15))
        raise ModelError(
            f"det L(s) = {sp.sstr(det)} has a root with real part >= 0 (its roots: {roots}): y = 0 is an "
            f"unstable or marginal equilibrium and no Volterra series exists about it. Add damping or "
            f"stiffness, or expand about a stable equilibrium")

    # --------------------------------------------------------------- properties
    @property
    def s(self) -> sp.Symbol:
        """The Laplace variable of :attr:`L` and :attr:`B`."""
        return S

    @cached_property
    def determinant(self) -> sp.Expr:
        """``det L(s)``, expanded: its roots are the poles of every kernel."""
        return sp.expand(self.L.det(method="berkowitz"))

    @cached_property
    def adjugate(self) -> sp.ImmutableMatrix:
        """``adj L(s)`` (expanded), so that ``L(s)^-1 = adj L(s) / det L(s)``."""
        return sp.ImmutableMatrix(self.L.adjugate(method="berkowitz").applyfunc(sp.expand))

    @cached_property
    def H1(self) -> sp.ImmutableMatrix:
        """The first-order kernel ``H1(s) = L(s)^-1 B(s) = adj L(s) B(s) / det L(s)`` (``p x q``)."""
        return sp.ImmutableMatrix((self.adjugate * self.B).applyfunc(lambda e: sp.factor(sp.cancel(e / self.determinant))))

    @cached_property
    def highest_orders(self) -> tuple[int, ...]:
        """The highest derivative of each output present anywhere (linear or nonlinear part)."""
        out = []
        for k in range(self.p):
            orders = [sp.degree(e, S) for e in self.L.col(k) if e != 0]
            orders += [d for row in self.monomials for m in row for kk, d in m.y_factors if kk == k]
            out.append(max(orders))
        return tuple(out)

    @cached_property
    def mass_matrix(self) -> sp.ImmutableMatrix:
        """Entry ``(i, k)``: the coefficient of ``D^{highest_orders[k]} y_k`` in the linear part of equation ``i``."""
        return sp.ImmutableMatrix(self.p, self.p, lambda i, k: sp.expand(self.L[i, k]).coeff(S, self.highest_orders[k]))

    @cached_property
    def degrees(self) -> tuple[int, ...]:
        """Sorted degrees of the nonlinear monomials of all equations."""
        return tuple(sorted({m.degree for row in self.monomials for m in row}))

    @cached_property
    def is_odd(self) -> bool:
        """True when every nonlinear term is odd in ``(y, u)``: then every even-order kernel is zero."""
        return all(m.degree % 2 == 1 for row in self.monomials for m in row)

    @cached_property
    def nonzero_orders(self) -> frozenset[int]:
        """Orders up to 64 at which some kernel may be non-zero (structural: a superset of the true ones).

        ``L(s)^-1`` couples every output, so one set serves all outputs and input tuples.
        """
        alive: set[int] = {1} if any(e != 0 for e in self.B) else set()
        monos = [m for row in self.monomials for m in row]
        for n in range(2, 65):
            for m in monos:
                reach = {0}
                for _ in m.y_factors:
                    reach = {r + k for r in reach for k in alive if r + k <= n - len(m.u_factors)}
                if n - len(m.u_factors) in reach:
                    alive.add(n)
                    break
        return frozenset(alive)

    @cached_property
    def has_input_nonlinearity(self) -> bool:
        """Whether some nonlinear monomial contains an input."""
        return any(m.u_factors for row in self.monomials for m in row)

    @cached_property
    def polynomial_equations(self) -> tuple[sp.Expr, ...]:
        """The model as polynomial equations ``L(D) y + N(y, u) - B(D) u = 0``, one per output.

        After any Taylor expansion (``taylor=N``): what the engine and the simulations use.
        """
        def operator(poly: sp.Expr, f: sp.Expr) -> sp.Expr:
            terms = sp.Poly(poly, S).terms() if poly != 0 else []
            return sp.Add(*(c * (f.diff(self.t, d) if d else f) for (d,), c in terms))

        out = []
        for i in range(self.p):
            linear = sp.Add(*(operator(self.L[i, k], y) for k, y in enumerate(self.outputs)))
            forcing = sp.Add(*(operator(self.B[i, j], u) for j, u in enumerate(self.inputs)))
            nonlinear = sp.Add(*(m.expr(self.outputs, self.inputs, self.t) for m in self.monomials[i]))
            out.append(linear + nonlinear - forcing)
        return tuple(out)

    def parameter_values(self, values: Mapping[sp.Symbol | str, object], *, complete: bool = False) -> dict[sp.Symbol, object]:
        """``values`` keyed by parameter symbol (keys may be symbols or names), as PolynomialODE's."""
        return PolynomialODE.parameter_values(self, values, complete=complete)

    def substitute(self, values: Mapping[sp.Symbol | str, object]) -> PolynomialSystem:
        """A new system with some parameters replaced by values or expressions (checked again)."""
        subs = {sym: as_value(val, sym) for sym, val in self.parameter_values(values).items()}
        return PolynomialSystem([e.subs(subs) for e in self.equations], self.outputs, self.inputs, taylor=self.taylor)

    # ----------------------------------------------------------------- display
    def _prime_subs(self) -> dict:
        out = {}
        for (kind, k, d) in self._gens:
            f = self.outputs[k] if kind == "y" else self.inputs[k]
            name = f.func.__name__
            out[f.diff(self.t, d) if d else f] = sp.Symbol(name + ("'" * d if d < 4 else f"^({d})"))
        return out

    def _terms(self, i: int) -> tuple[list[tuple[sp.Expr, tuple]], list[tuple[sp.Expr, tuple]]]:
        """``(coefficient, factors)`` of equation ``i``: left side (linear, then monomials) and right side."""
        own_first = [i, *(k for k in range(self.p) if k != i)]
        lhs = [(c, (("y", k, d),)) for k in own_first for (d,), c in _terms(self.L[i, k])]
        lhs += [(m.coeff, m.factors) for m in self.monomials[i]]
        rhs = [(c, (("u", j, e),)) for j in range(self.q) for (e,), c in _terms(self.B[i, j])]
        return lhs, rhs

    def _side_str(self, terms: list[tuple[sp.Expr, tuple]]) -> str:
        subs = self._prime_subs()
        pieces = []
        for coeff, factors in terms:
            body = sp.Integer(1)
            for kind, k, d in factors:
                f = self.outputs[k] if kind == "y" else self.inputs[k]
                body *= subs[f.diff(self.t, d) if d else f]
            pieces.append((coeff, sp.sstr(body)))
        return _join(pieces)

    def equation_strs(self) -> tuple[str, ...]:
        """Each equation in prime notation, linear terms first: ``y1'' + c*y1' - k*y2 + a*y1**3 = u``."""
        return tuple(f"{self._side_str(lhs)} = {self._side_str(rhs)}" for lhs, rhs in map(self._terms, range(self.p)))

    def summary(self) -> str:
        """A short readable description (equations, variables, parameters, linear part)."""
        lines = [f"PolynomialSystem of {self.p} equation{'s' * (self.p > 1)}",
                 f"  outputs:    {', '.join(map(str, self.outputs))}",
                 f"  inputs:     {', '.join(map(str, self.inputs))}",
                 f"  parameters: {', '.join(map(str, self.params)) or 'none'}"]
        lines += [f"  {text}" for text in self.equation_strs()]
        lines.append(f"  det L(s) = {_join([(c, sp.sstr(S**d)) for (d,), c in _terms(self.determinant)])}")
        if not self.degrees:
            lines.append("  linear (no nonlinear terms)")
        else:
            count = sum(map(len, self.monomials))
            lines.append(f"  {count} nonlinear term{'s' * (count > 1)} of degree {', '.join(map(str, self.degrees))}"
                         + ("; odd in (y, u): every even-order kernel is zero" if self.is_odd else ""))
        return "\n".join(lines)

    def __repr__(self) -> str:
        return self.summary()

    def _sympystr(self, printer) -> str:
        return self.summary()

    def _latex(self, printer) -> str:
        names = {("y", k): sp.latex(sp.Symbol(n)) for k, n in enumerate(self.output_names)}
        names.update({("u", j): sp.latex(sp.Symbol(n)) for j, n in enumerate(self.input_names)})

        def body(factors: tuple) -> str:
            groups: dict[tuple, list[int]] = {}
            for kind, k, d in factors:
                groups.setdefault((kind, k), []).append(d)
            return " ".join(PolynomialODE._factor_latex(names[key], tuple(groups[key])) for key in sorted(groups, key=lambda g: (g[0] == "u", g[1])))

        rows = []
        for lhs, rhs in map(self._terms, range(self.p)):
            left = PolynomialODE._latex_side(printer, [(c, body(f)) for c, f in lhs])
            right = PolynomialODE._latex_side(printer, [(c, body(f)) for c, f in rhs])
            rows.append(f"{left} &= {right}")
        return r"\begin{aligned} " + r" \\ ".join(rows) + r" \end{aligned}"

    def __eq__(self, other: object) -> bool:
        return (isinstance(other, PolynomialSystem) and self.outputs == other.outputs and self.inputs == other.inputs
                and self.L == other.L and self.B == other.B and self.monomials == other.monomials)

    def __hash__(self) -> int:
        return hash((self.outputs, self.inputs, self.L, self.B, self.monomials))


def _terms(entry: sp.Expr) -> list[tuple[tuple[int], sp.Expr]]:
    """``((order,), coefficient)`` of a polynomial in ``s``, highest order first; empty for 0."""
    return [] if entry == 0 else sp.Poly(entry, S).terms()


def _join(pieces: list[tuple[sp.Expr, str]]) -> str:
    """``coeff*body`` terms joined with signs: ``y1'' + (c1 + c2)*y1' - k2*y2``; ``"0"`` when empty."""
    out = ""
    for coeff, body in pieces:
        coeff = sp.sympify(coeff)
        neg = coeff.could_extract_minus_sign()
        c = -coeff if neg else coeff
        if body == "1":
            text = sp.sstr(c)
        elif c == 1:
            text = body
        else:
            text = f"({sp.sstr(c)})*{body}" if isinstance(c, sp.Add) else f"{sp.sstr(c)}*{body}"
        out += (f"-{text}" if neg else text) if not out else (f" - {text}" if neg else f" + {text}")
    return out or "0"
