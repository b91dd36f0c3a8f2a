"""Harmonic probing of a :class:`~volterra_sym._system.PolynomialSystem`: kernels per output and input tuple.

A system with ``q`` inputs has, at order ``n``, one kernel per output ``i`` and input-channel
tuple ``J = (j_1..j_n)``: ``y_i = sum_n sum_J int h^{(i)}_J(tau) prod_r u_{j_r}(t - tau_r) dtau``.
Probing (Volterra; Billings & Peyton Jones) substitutes the exponential inputs
``u_j = sum_{r : j_r = j} exp(s_r t)`` (each exponent once) into the equations; the coefficient of
``exp((s_1+...+s_n) t)`` in ``y_i`` is ``n!`` times the symmetric kernel ``H^{(i)}_J(s_1..s_n)``
(symmetric under permuting the pairs ``(j_r, s_r)`` together). Collecting the terms of order
``n`` gives, for the vector ``H_J = (H^{(1)}_J, ..., H^{(p)}_J)`` of **block** kernels,

.. math::

    L(s_1+\\dots+s_n)\\,H_J(s_{1:n}) = \\delta_{n1} B_{:, j_1}(s_1) - R_J(s_{1:n}), \\qquad
    H_J = \\frac{\\operatorname{adj} L(\\sigma)}{\\det L(\\sigma)}\\,\\bigl(\\delta_{n1} B_{:, j_1} - R_J\\bigr),

where ``sigma = s_1 + ... + s_n`` and ``R_{J,k}`` sums, over the monomials ``c prod_r f_r`` of
equation ``k`` and the compositions of ``n`` into consecutive argument blocks (one per factor,
output factors first), the products of the factors: an output factor ``D^d y_m`` on a block
contributes ``(sum of its block)^d H^{(m)}_{J_block}(block)``, an input factor ``D^e u_j``
takes one argument ``s_r`` and contributes ``s_r^e`` when ``j_r = j`` (zero otherwise). So
``H_1 = adj L B / det L = L^{-1} B`` (``p x q``), and the inverse is the closed-form adjugate
over the determinant: no numeric inverse is formed.

For ``p = q = 1`` the adjugate is ``1`` and the determinant is ``L``: these are exactly the
relations of :mod:`volterra_sym._probing` for a :class:`~volterra_sym.PolynomialODE`, and the
kernels agree with :func:`volterra_sym.kernel`. As there, kernels are built in block form and
symmetrised only on request.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from functools import cache, lru_cache

import sympy as sp

from ._model import S, s_symbols
from ._probing import Relation, check_order, compositions
from ._program import Program
from ._system import PolynomialSystem
from ._validation import is_integer
from .errors import ModelError, OrderError

__all__ = [
    "SystemKernelRelation",
    "channel_index",
    "check_channels",
    "check_system",
    "system_kernel",
    "system_kernel_function",
    "system_kernel_program",
    "system_kernel_relation",
    "system_kernel_value",
]


def check_system(system: object, name: str = "system") -> PolynomialSystem:
    """``system`` itself if it is a :class:`PolynomialSystem`, else a :class:`ModelError` naming ``name``."""
    if not isinstance(system, PolynomialSystem):
        raise ModelError(
            f"`{name}` must be a PolynomialSystem, e.g. PolynomialSystem([eq1, eq2], [y1, y2], [u]); "
            f"got {type(system).__name__} {system!r:.60}")
    return system


def channel_index(value: object, names: tuple[str, ...], argument: str, kind: str) -> int:
    """An output/input given by index (from 0) or by function name, as an index."""
    if isinstance(value, str) and value in names:
        return names.index(value)
    if is_integer(value) and 0 <= int(value) < len(names):
        return int(value)
    raise OrderError(f"`{argument}` must be an {kind} index 0..{len(names) - 1} or one of the names "
                     f"{', '.join(names)}; got {value!r}")


def check_channels(system: PolynomialSystem, n: int, output: object, inputs: object) -> tuple[int, tuple[int, ...]]:
    """``(output index, input-channel tuple)`` checked against ``system`` and the order ``n``."""
    i = channel_index(output, system.output_names, "output", "output")
    if inputs is None:
        if system.q > 1:
            raise OrderError(f"`inputs` must name the {n} input channels of H_{n} (the system has "
                             f"{system.q} inputs: {', '.join(system.input_names)}), e.g. inputs={(0,) * n}")
        return i, (0,) * n
    if isinstance(inputs, (str, bytes)) or is_integer(inputs) or not isinstance(inputs, Sequence):
        raise OrderError(f"`inputs` must be a sequence of {n} input channels, e.g. {(0,) * n}; got {inputs!r}")
    if len(inputs) != n:
        raise OrderError(f"`inputs` must hold {n} input channels for H_{n}; got {len(inputs)}")
    return i, tuple(channel_index(j, system.input_names, "inputs", "input") for j in inputs)


@cache
def system_kernel_function(n: int, output: str, inputs: tuple[str, ...]) -> sp.Function:
    """The unevaluated kernel ``H_n^{output;inputs}`` used in relations, e.g. ``H_2^{y1;u,u}``."""
    return sp.Function(f"H_{n}^{{{output};{','.join(inputs)}}}")


def _applied(system: PolynomialSystem, k: int, J: tuple[int, ...], block: Sequence[sp.Symbol]) -> sp.Expr:
    names = tuple(system.input_names[j] for j in J)
    return system_kernel_function(len(J), system.output_names[k], names)(*block)


class SystemKernelRelation(Relation):
    """The probing relation ``H^{(i)}_J(s_1..s_n) = rhs`` of one output and input tuple (block form).

    ``rhs`` holds unevaluated lower kernels (:func:`system_kernel_function`) on consecutive
    argument blocks, combined through ``adj L(sigma) / det L(sigma)``; ``residuals`` is the
    vector ``delta_{n1} B_{:, j_1} - R_J`` with ``L(sigma) H_J = residuals``.
    """

    def __init__(self, system: PolynomialSystem, n: int, output: int, inputs: tuple[int, ...],
                 residuals: sp.Matrix, lower: dict, note: str = "") -> None:
        self.system, self.n, self.output, self.inputs, self.note = system, n, output, inputs, note
        self.args_s = s_symbols(n)
        self.residuals = sp.ImmutableMatrix(residuals)
        self._lower = lower
        self.lhs = _applied(system, output, inputs, self.args_s)
        sigma = sp.Add(*self.args_s)
        adj = system.adjugate.row(output).subs(S, sigma)
        self.rhs: sp.Expr = sp.Add(*(a * r for a, r in zip(adj, self.residuals))) / system.determinant.subs(S, sigma)

    def explicit(self) -> sp.Expr:
        """The right-hand side with every lower kernel replaced by its explicit block form."""
        reps = {}
        for f in self.rhs.atoms(sp.Function):
            if type(f) in self._lower:
                k, J = self._lower[type(f)]
                reps[f] = system_kernel(self.system, len(J), output=k, inputs=J).xreplace(dict(zip(s_symbols(len(J)), f.args)))
        return self.rhs.xreplace(reps)



def system_kernel_relation(system: PolynomialSystem, n: int, output: int | str = 0,
                           inputs: Sequence[int | str] | None = None) -> SystemKernelRelation:
    """The probing relation for ``H^{(output)}_{inputs}`` of order ``n`` in terms of lower kernels.

    Parameters
    ----------
    system : PolynomialSystem
    n : int
        Order, >= 1.
    output : int or str
        The output, by index (from 0) or name; default the first.
    inputs : sequence of int or str, optional
        The ``n`` input channels ``(j_1..j_n)``; may be omitted when the system has one input.
    """
    system = check_system(system)
    n = check_order(n)
    i, J = check_channels(system, n, output, inputs)
    svars = s_symbols(n)
    residuals = sp.zeros(system.p, 1)
    lower: dict = {}
    alive = system.nonzero_orders if n <= 64 else None  # structurally zero lower kernels are left out
    if n == 1:
        residuals = sp.Matrix(system.B.col(J[0]).subs(S, svars[0]))
    for k, row in enumerate(system.monomials):
        for mono in row:
            ny = len(mono.y_factors)
            for comp in compositions(n - len(mono.u_factors), ny, alive):
                sizes = (*comp, *([1] * len(mono.u_factors)))
                term, start = mono.coeff, 0
                for (kind, ch, d), size in zip(mono.factors, sizes):
                    block, Jb = svars[start:start + size], J[start:start + size]
                    start += size
                    if kind == "u":
                        term *= block[0] ** d if Jb[0] == ch else 0
                    else:
                        f = _applied(system, ch, Jb, block)
                        lower[type(f)] = (ch, Jb)
                        term *= sp.Add(*block) ** d * f
                residuals[k] -= term
    note = ""
    if all(r == 0 for r in residuals):
        note = ("zero: the system is odd in (y, u), so every even-order kernel vanishes" if system.is_odd and n % 2 == 0
                else "zero: no term produces this order and input tuple")
    return SystemKernelRelation(system, n, i, J, residuals, lower, note)


def system_kernel_program(system: PolynomialSystem, n: int, inputs: Sequence[int | str] | None = None,
                          svars: Sequence[sp.Symbol] | None = None) -> Program:
    """Straight-line program for the block kernels ``H^{(i)}_J(s_1..s_n)`` of every output ``i``.

    The interval dynamic programme of :func:`volterra_sym._probing.kernel_program`, vector-valued:
    ``K[a, b]`` is the vector of the kernels on the consecutive arguments ``s_a..s_b`` with the
    channels ``J[a..b]``, obtained from its residual vector by ``adj L(sigma)`` and one
    ``1/det L(sigma)``. The outputs are keyed by the output index ``i``.
    """
    system = check_system(system)
    n = check_order(n)
    _, J = check_channels(system, n, 0, inputs)
    svars = tuple(svars) if svars is not None else s_symbols(n)
    prog = Program(inputs=(*svars, *system.params))
    K: dict[tuple[int, int], list[sp.Expr]] = {}

    def factor(kind: str, ch: int, d: int, a: int, b: int) -> sp.Expr:
        if kind == "u":
            return svars[a] ** d if a == b and J[a] == ch else sp.Integer(0)
        return sp.Add(*svars[a:b + 1]) ** d * K[a, b][ch]

    for length in range(1, n + 1):
        for a in range(n - length + 1):
            b = a + length - 1
            sigma = sp.Add(*svars[a:b + 1])
            acc = []
            for k, row in enumerate(system.monomials):
                total = system.B[k, J[a]].subs(S, svars[a]) if length == 1 else sp.Integer(0)
                for mono in row:
                    total -= mono.coeff * _split_product(mono.factors, a, b, factor)
                acc.append(prog.assign(f"R_{a}_{b}_{k}", total))
            inv = prog.assign(f"G_{a}_{b}", 1 / system.determinant.subs(S, sigma))
            adj = system.adjugate.subs(S, sigma)
            K[a, b] = [prog.assign(f"K_{a}_{b}_{i}", inv * sp.Add(*(adj[i, k] * acc[k] for k in range(system.p))))
                       for i in range(system.p)]
    prog.outputs.update(enumerate(K[0, n - 1]))
    return prog


def _split_product(factors: tuple, a: int, b: int, factor) -> sp.Expr:
    """Sum over splits of ``[a, b]`` into consecutive blocks, one per factor, of the factor products."""
    p = len(factors)
    if p > b - a + 1:
        return sp.Integer(0)
    prev = {c: factor(*factors[0], a, c) for c in range(a, b - p + 2)}
    for r, f in enumerate(factors[1:], start=2):
        prev = {c: sp.Add(*(prev[e] * factor(*f, e + 1, c) for e in range(a + r - 2, c)))
                for c in range(a + r - 1, b - p + r + 1)}
    return prev[b]


@lru_cache(maxsize=512)
def _kernels_cached(system: PolynomialSystem, n: int, J: tuple[int, ...]) -> tuple[sp.Expr, ...]:
    exprs = system_kernel_program(system, n, J).expressions()
    return tuple(exprs[i] for i in range(system.p))


@lru_cache(maxsize=512)
def _program_cached(system: PolynomialSystem, n: int, J: tuple[int, ...]) -> Program:
    return system_kernel_program(system, n, J)


def system_kernel(system: PolynomialSystem, n: int, output: int | str = 0,
                  inputs: Sequence[int | str] | None = None, *, symmetric: bool = False) -> sp.Expr:
    """The explicit kernel ``H^{(output)}_{inputs}(s1..sn)`` as a sympy expression.

    Parameters
    ----------
    system : PolynomialSystem
    n : int
        Order, >= 1.
    output : int or str
        The output, by index (from 0) or name.
    inputs : sequence of int or str, optional
        The ``n`` input channels; may be omitted when the system has one input.
    symmetric : bool
        False (default): the block kernel. True: its average over the ``n!`` joint
        permutations of the pairs ``(j_r, s_r)`` (the symmetric kernel; ``n <= 7``).

    Returns
    -------
    sympy.Expr
        In ``s1..sn`` and the parameters; ``system_kernel(sys, 1, i, (j,))`` is ``H1[i, j]`` at ``s1``.
    """
    system = check_system(system)
    n = check_order(n)
    i, J = check_channels(system, n, output, inputs)
    if not symmetric:
        return _kernels_cached(system, n, J)[i]
    if n > 7:
        raise OrderError(f"symbolic symmetrisation of order {n} needs {math.factorial(n)} terms; use n <= 7")
    svars = s_symbols(n)
    terms = []
    for perm in itertools.permutations(range(n)):
        block = _kernels_cached(system, n, tuple(J[r] for r in perm))[i]
        terms.append(block.xreplace({svars[r]: svars[perm[r]] for r in range(n)}))
    return sp.Add(*terms) / math.factorial(n)


def system_kernel_value(system: PolynomialSystem, n: int, s: Sequence[complex],
                        values: Mapping[sp.Symbol | str, float], output: int | str = 0,
                        inputs: Sequence[int | str] | None = None, *, symmetric: bool = True) -> complex:
    """Numeric kernel value ``H^{(output)}_{inputs}(s)`` at one frequency tuple.

    Parameters
    ----------
    s : sequence of n complex numbers
        The Laplace arguments (``j*omega`` on the imaginary axis).
    values : mapping
        Parameter values by symbol or name (every parameter).
    symmetric : bool
        True (default) averages the block kernel over the ``n!`` joint permutations of
        ``(j_r, s_r)`` (``n <= 9``); False returns the block kernel value.
    """
    system = check_system(system)
    n = check_order(n)
    i, J = check_channels(system, n, output, inputs)
    if isinstance(s, (str, bytes)) or not isinstance(s, Sequence) or len(s) != n:
        raise OrderError(f"`s` must hold {n} frequencies for H_{n}; got {s!r}")
    env = {sym: complex(val) for sym, val in system.parameter_values(values, complete=True).items()}
    if symmetric and n > 9:
        raise OrderError(f"symmetrising H_{n} numerically needs {math.factorial(n)} evaluations; use n <= 9")
    perms = list(itertools.permutations(range(n))) if symmetric else [tuple(range(n))]
    svars = s_symbols(n)
    total = 0j
    for perm in perms:
        prog = _program_cached(system, n, tuple(J[r] for r in perm))
        env_s = {**env, **{v: complex(s[r]) for v, r in zip(svars, perm)}}
        total += prog.evaluate(env_s)[i]
    return total / len(perms)
