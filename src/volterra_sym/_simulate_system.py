"""Time-domain references for systems of polynomial ODEs: vector state, one ``c(m)`` per output.

:func:`simulate_polynomial_system` (reached through
:func:`volterra_sym._simulate.simulate_ode`, which dispatches on the model type) is the
system counterpart of the single-equation reference, with the same two methods, the
same transient rule and periodicity test (:mod:`volterra_sym._simulate`,
:mod:`volterra_sym._steady`):

* **Forcing.** ``u_j(t) = Q0_j sin(Omega t)`` on any subset of the inputs, all at one
  frequency: ``Q0`` is a number for a one-input system, else a sequence (one amplitude
  per input) or a mapping ``{input: Q0_j}`` (names, functions or indices; inputs left
  out are not forced). Input derivatives are evaluated from the analytic forcing.
* **First order.** With ``n_i`` the highest derivative of output ``y_i`` anywhere in
  the equations, the state is ``(y_1, ..., y_1^(n_1-1), y_2, ..., y_p^(n_p-1))`` (the
  order of an ``x0`` you pass). Every equation is affine in the highest derivatives
  ``h = (y_1^(n_1), ..., y_p^(n_p))``: ``M h + r(x, t) = 0`` with the *mass matrix*
  ``M`` constant (a term multiplying a highest derivative by anything but parameters
  is refused). ``M`` is inverted once per parameter point, and refused when singular
  (an algebraic constraint), naming the outputs whose highest derivatives it cannot
  give.
* **Transient.** The decay rate is that of the slowest linear mode: ``min(-Re(s))``
  over the roots of ``det L(s)`` at the values.
* **Result.** A :class:`SimulationResult` (also named ``SystemSimulationResult``; the
  single-equation entry points return its ``p = 1`` form): ``c`` of shape ``(p, M + 1)`` (row ``i``
  is output ``i``), ``amplitude`` of shape ``(p,)`` (``2|c_i(1)|``), and
  :meth:`SystemSimulationResult.harmonic` for one output or all. It pickles, so
  sweeps over processes carry it (``sweep(partial(simulate_ode, system, values, Q0=...),
  Omegas)``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any, Callable, Mapping, NamedTuple, Sequence

import numpy as np
import sympy as sp

from ._steady import (
    check_finite,
    check_options,
    check_positive,
    decay_rate_of,
    float_values,
    forcing_derivative,
    steady_response,
    transient_rate,
)
from ._validation import is_integer
from .errors import SimulationError

__all__ = ["SimulationResult", "SystemSimulationResult", "result_of", "SystemFirstOrder", "system_first_order", "simulate_polynomial_system",
           "input_amplitudes", "model_equations", "compile_equations"]


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """The steady periodic response at one forcing point: ``p`` outputs, ``q`` inputs.

    One class for every model: a :class:`~volterra_sym._system.PolynomialSystem` gives
    the general form, a single equation (or a raw ``rhs``) the ``p = q = 1`` case built
    with ``single=True``, whose attributes drop the output axis (a number for
    ``amplitude``, ``Q0`` and ``ripple``, one row for ``c``, one complex value from
    :meth:`harmonic`), as the single-equation result always read.

    Attributes
    ----------
    method : str
        ``"converged"`` or ``"paper"``.
    Omega : float
        The forcing frequency.
    Q0 : tuple of float, or float (single)
        The amplitude on each input (0 for an input not forced; nan if a raw ``rhs`` hid it).
    amplitude : numpy.ndarray, or float (single)
        Shape ``(p,)``: ``2 |c_i(1)|`` (converged) or the mean Hilbert envelope (paper)
        of each output; nan if not ok.
    c : numpy.ndarray or None
        Shape ``(p, M + 1)`` (single: ``(M + 1,)``): complex ``c_i(0..M)`` of output ``i``
        (converged; nan if not ok); None (paper).
    ok : bool
        The integration succeeded and the response has period ``2 pi/Omega``.
    reason : str
        Empty when ok, else why the point failed.
    periods, window : int
        Periods integrated in total; whole periods in the analysis window.
    periodicity : float
        Relative change of the state over the last period (converged: the
        residual-transient estimate of :mod:`volterra_sym._simulate`), over the whole state.
    ripple : numpy.ndarray, or float (single)
        Shape ``(p,)``: paper method's relative envelope ripple per output (else nan).
    nfev : int
        Right-hand-side evaluations.
    output_names, input_names : tuple of str
        The model's outputs and inputs, in order (``("y",)``, ``("u",)`` for a single equation).
    single : bool
        The single-equation form (the output axis dropped).

    The stored fields behind ``Q0``, ``amplitude``, ``c`` and ``ripple`` keep both axes
    in either form: ``input_amplitudes`` (one float per input), ``output_amplitudes`` and
    ``ripples`` (shape ``(p,)``) and ``coefficients`` (``(p, M + 1)`` or None).
    """

    method: str
    Omega: float
    input_amplitudes: tuple[float, ...]
    output_amplitudes: np.ndarray
    coefficients: np.ndarray | None
    ok: bool
    reason: str
    periods: int
    window: int
    periodicity: float
    ripples: np.ndarray
    nfev: int
    output_names: tuple[str, ...]
    input_names: tuple[str, ...]
    single: bool = False

    @property
    def Q0(self) -> tuple[float, ...] | float:
        return self.input_amplitudes[0] if self.single else self.input_amplitudes

    @property
    def amplitude(self) -> np.ndarray | float:
        return self.output_amplitudes[0] if self.single else self.output_amplitudes

    @property
    def c(self) -> np.ndarray | None:
        if self.coefficients is None or not self.single:
            return self.coefficients
        return self.coefficients[0]

    @property
    def ripple(self) -> np.ndarray | float:
        return self.ripples[0] if self.single else self.ripples

    def output_index(self, output: int | str) -> int:
        """The row of ``output``: an index ``0..p-1`` or an output name."""
        names = self.output_names
        if is_integer(output) and 0 <= int(output) < len(names):
            return int(output)
        if isinstance(output, str) and output in names:
            return names.index(output)
        raise SimulationError(f"`output` must be an index in 0..{len(names) - 1} or one of the output names "
                              f"{list(names)}; got {output!r}")

    def harmonic(self, m: int, output: int | str | None = None) -> complex | np.ndarray:
        """``c_i(m)`` for ``0 <= |m| <= M`` (``c(-m) = conj(c(m))``: the outputs are real).

        ``output`` is an index or a name (one complex value); the default None stacks
        every output, an array of shape ``(p,)`` in the order of :attr:`output_names`
        (single form: the one complex value).
        """
        if self.coefficients is None:
            raise SimulationError("the paper method measures only the envelope amplitude; use "
                                  "`method='converged'` for the Fourier coefficients c(m)")
        M = self.coefficients.shape[1] - 1
        if not is_integer(m) or abs(m) > M:
            raise SimulationError(f"`m` must be an integer with |m| <= {M} (the `harmonics` simulated); got {m!r}")
        col = self.coefficients[:, m] if m >= 0 else np.conj(self.coefficients[:, -m])
        if output is None and self.single:
            output = 0
        return col.copy() if output is None else complex(col[self.output_index(output)])

    def __repr__(self) -> str:
        status = "ok" if self.ok else f"FAILED ({self.reason})"
        if self.single:
            return (f"SimulationResult({self.method}, Omega={self.Omega:.6g}, amplitude={self.amplitude:.10g}, "
                    f"{status}, periods={self.periods}, periodicity={self.periodicity:.2g})")
        amps = ", ".join(f"{n}={a:.10g}" for n, a in zip(self.output_names, self.amplitude))
        return (f"SystemSimulationResult({self.method}, Omega={self.Omega:.6g}, amplitude: {amps}, "
                f"{status}, periods={self.periods}, periodicity={self.periodicity:.2g})")


#: The name of :class:`SimulationResult` for systems (the same class).
SystemSimulationResult = SimulationResult


def result_of(st, Omega: float, Q0: tuple[float, ...], output_names: tuple[str, ...],
              input_names: tuple[str, ...], *, single: bool = False) -> SimulationResult:
    """The :class:`SimulationResult` of a :class:`~volterra_sym._steady.Steady` record."""
    c = None if st.c is None else np.array(st.c)
    return SimulationResult(st.method, float(Omega), tuple(Q0), np.array(st.amplitude, dtype=float), c, st.ok,
                            st.reason, st.periods, st.window, st.periodicity, np.array(st.ripple, dtype=float),
                            st.nfev, tuple(output_names), tuple(input_names), single)


# ---------------------------------------------------- system -> first order
class _Compiled(NamedTuple):
    fun: Callable  # f(t, x, *Q0_j, Omega, *params, *Minv.flat)
    orders: tuple[int, ...]  # highest derivative of each output
    mass: sp.Matrix  # coefficients of the highest derivatives, equation x output


def _derivative_order(der: sp.Derivative, t: sp.Symbol) -> int:
    if any(v != t for v, _ in der.variable_count):
        raise SimulationError(f"the derivative {der} is not with respect to {t} alone")
    return int(der.derivative_count)


def _highest_orders(equations, outputs, t) -> tuple[int, ...]:
    orders = {f: 0 for f in outputs}
    for eq in equations:
        for der in eq.atoms(sp.Derivative):
            if der.expr in orders:
                orders[der.expr] = max(orders[der.expr], _derivative_order(der, t))
    for f, n in orders.items():
        if n == 0:
            raise SimulationError(f"the output {f} appears in no derivative (an algebraic output): simulation "
                                  f"needs every output in the first-order state, a derivative of each")
    return tuple(orders[f] for f in outputs)


def _state_substitution(equations, outputs, inputs, t, orders, states, highest, Q0s, w, tt) -> dict:
    """Every output and input node of the equations -> its state symbol, highest symbol or forcing."""
    subs: dict = {}
    for i, f in enumerate(outputs):
        subs[f] = states[i][0]
    for j, u in enumerate(inputs):
        subs[u] = forcing_derivative(0, Q0s[j], w, tt)
    for eq in equations:
        for der in eq.atoms(sp.Derivative):
            d = _derivative_order(der, t)
            if der.expr in outputs:
                i = outputs.index(der.expr)
                subs[der] = highest[i] if d == orders[i] else states[i][d]
            elif der.expr in inputs:
                subs[der] = forcing_derivative(d, Q0s[inputs.index(der.expr)], w, tt)
    return subs


def _mass_row(eq: sp.Expr, i: int, subs: dict, highest, params: frozenset) -> list[sp.Expr]:
    """Coefficients of the highest derivatives in equation ``i``; refuse a non-constant one."""
    for term in sp.Add.make_args(sp.expand(eq)):
        sub = term.xreplace(subs)
        if any(not sub.diff(h).free_symbols <= params for h in highest):
            raise SimulationError(
                f"the term {term} of equation {i} multiplies the highest derivative of an output by an "
                f"output, input or derivative: the system cannot be solved for its highest derivatives. Only "
                f"terms in derivatives of lower order can be nonlinear (the mass matrix must be constant)")
    sub = sp.expand(eq.xreplace(subs))
    return [sub.diff(h) for h in highest]


@lru_cache(maxsize=64)
def compile_equations(equations: tuple, outputs: tuple, inputs: tuple, t: sp.Symbol, params: tuple) -> _Compiled:
    """Lambdify the first-order right-hand side of ``equations`` (each ``= 0``) once per system (per process).

    The function is ``f(t, x, Q0_1, ..., Q0_q, Omega, *params, *Minv.flat)`` with ``Minv``
    the inverse mass matrix (row-major), ``x`` ordered as the module docstring says.
    """
    orders = _highest_orders(equations, outputs, t)
    # named (not Dummy) symbols: the same code in every process; the prefix keeps them apart from parameters
    states = [sp.symbols(f"_vs_x{i}_0:{n}", real=True) for i, n in enumerate(orders)]
    highest = sp.symbols(f"_vs_h0:{len(outputs)}", real=True)
    Q0s = sp.symbols(f"_vs_Q0_0:{len(inputs)}", real=True)
    w, tt = sp.Symbol("_vs_Omega", real=True), sp.Symbol("_vs_t", real=True)
    subs = _state_substitution(equations, outputs, inputs, t, orders, states, highest, Q0s, w, tt)
    known = {*params, *highest, *Q0s, w, tt, *(x for row in states for x in row)}
    for i, eq in enumerate(equations):
        sub = eq.xreplace(subs)
        left = sub.free_symbols - known
        if left or sub.atoms(sp.core.function.AppliedUndef):
            raise SimulationError(f"equation {i} ({eq} = 0) contains {sorted(map(str, left)) or 'a function'} that "
                                  f"is neither a parameter, an output nor an input; list it in `params`")
    mass = sp.Matrix([_mass_row(eq, i, subs, highest, frozenset(params)) for i, eq in enumerate(equations)])
    zero = dict.fromkeys(highest, 0)
    residual = [sp.expand(eq.xreplace(subs)).xreplace(zero) for eq in equations]
    p = len(outputs)
    minv = sp.symbols(f"_vs_m0:{p * p}", real=True)
    exprs = []
    for i in range(p):
        exprs.extend(states[i][1:])
        exprs.append(-sp.Add(*(minv[i * p + k] * residual[k] for k in range(p))))
    flat = [x for row in states for x in row]
    fun = sp.lambdify((tt, flat, *Q0s, w, *params, *minv), exprs, modules="math", cse=True)
    return _Compiled(fun, orders, mass)


def _mass_inverse(compiled: _Compiled, env: dict, outputs: tuple) -> np.ndarray:
    """The inverse of the numeric mass matrix; a :class:`SimulationError` naming the outputs if singular."""
    M = np.array([[float(e.xreplace(env)) for e in row] for row in compiled.mass.tolist()], dtype=float)
    sv = np.linalg.svd(M, compute_uv=False)
    if sv[0] == 0 or sv[-1] <= 1e-12 * sv[0]:
        null = np.abs(np.linalg.svd(M)[2][-1])
        stuck = [i for i, v in enumerate(null) if v > 1e-8 * null.max()]
        highest = ", ".join(str(outputs[i].diff(outputs[i].args[0], compiled.orders[i])) for i in stuck)
        raise SimulationError(
            f"the mass matrix {M.tolist()} of the highest derivatives is singular at the given `values`: "
            f"the equations cannot be solved for {highest} (outputs "
            f"{', '.join(str(outputs[i].func) for i in stuck)}); an algebraic constraint cannot be "
            f"simulated, change `values` or the model")
    return np.linalg.inv(M)


@dataclass(frozen=True)
class SystemFirstOrder:
    """``x' = f(t, x)`` of a system at given values and forcing (picklable, like ``FirstOrderSystem``).

    :attr:`output_states` are the state indices of ``y_1..y_p``; :attr:`fun` with
    :attr:`args` is the raw compiled function.
    """

    system: Any
    args: tuple[float, ...]
    n_state: int
    decay_rate: float
    output_states: tuple[int, ...]
    fun: Callable = field(repr=False, compare=False)

    def __call__(self, t: float, x: Sequence[float]) -> list[float]:
        return self.fun(t, x, *self.args)

    def __reduce__(self):
        return (_rebuild, (self.system, self.args, self.n_state, self.decay_rate, self.output_states))


def model_equations(system) -> tuple[sp.Expr, ...]:
    """The polynomial model as equations ``L(D) y + N - B(D) u = 0`` (:attr:`PolynomialSystem.polynomial_equations`)."""
    return system.polynomial_equations


def _compiled_of(system) -> _Compiled:
    return compile_equations(model_equations(system), tuple(system.outputs), tuple(system.inputs),
                             system.t, tuple(system.params))


def _rebuild(system, args, n_state, decay_rate, output_states) -> SystemFirstOrder:
    return SystemFirstOrder(system, args, n_state, decay_rate, output_states, _compiled_of(system).fun)


def input_amplitudes(system, Q0: object) -> tuple[float, ...]:
    """``Q0`` (a number, a sequence per input, or a mapping ``{input: value}``) as one float per input."""
    names, q = tuple(system.input_names), len(system.inputs)
    if isinstance(Q0, Mapping):
        out = [0.0] * q
        for key, value in Q0.items():
            if is_integer(key) and 0 <= int(key) < q:
                j = int(key)
            elif key in names or key in system.inputs:
                j = names.index(key) if isinstance(key, str) else tuple(system.inputs).index(key)
            else:
                raise SimulationError(f"`Q0` names an unknown input {key!r}; the inputs are {list(names)}")
            out[j] = check_finite(value, f"Q0[{names[j]}]")
        return tuple(out)
    if isinstance(Q0, (str, bytes)) or np.ndim(Q0) == 0:
        if q != 1:
            raise SimulationError(f"`Q0` is a single number but the system has {q} inputs {list(names)}; give one "
                                  f"amplitude per input as a sequence, or a mapping {{name: Q0}} (inputs left out "
                                  f"are not forced)")
        return (check_finite(Q0, "Q0"),)
    values = list(Q0)
    if len(values) != q:
        raise SimulationError(f"`Q0` must give {q} amplitudes, one per input {list(names)}; got {len(values)}")
    return tuple(check_finite(v, f"Q0[{n}]") for v, n in zip(values, names))


def system_first_order(system, values: Mapping[sp.Symbol | str, float], Q0: object,
                       Omega: float) -> SystemFirstOrder:
    """The first-order system of a :class:`~volterra_sym._system.PolynomialSystem` for ``u_j = Q0_j sin(Omega t)``.

    Parameters
    ----------
    system : PolynomialSystem
        ``L(D) y + N(...) = B(D) u``, p outputs and q inputs.
    values : mapping
        A real number for every parameter (keys are symbols or their names).
    Q0 : float, sequence or mapping
        Forcing amplitudes (see the module docstring).
    Omega : float
        Forcing frequency (rad per unit time).

    Returns
    -------
    SystemFirstOrder
        With ``decay_rate = min(-Re(roots of det L))`` (not positive if ``L`` is not stable).

    Raises
    ------
    SimulationError
        A term multiplies a highest derivative by a state or an input, an output appears
        in no derivative, the mass matrix is singular at ``values``, or an argument is bad.
    """
    compiled = _compiled_of(system)
    params = float_values(system, values)
    env = dict(zip(system.params, params))
    minv = _mass_inverse(compiled, env, tuple(system.outputs))
    amplitudes = input_amplitudes(system, Q0)
    Omega = check_positive(Omega, "Omega")
    offsets = tuple(int(v) for v in np.cumsum((0,) + compiled.orders[:-1]))
    args = (*amplitudes, Omega, *params, *(float(v) for v in minv.ravel()))
    rate = decay_rate_of(system.determinant, env)
    return SystemFirstOrder(system, args, sum(compiled.orders), rate, offsets, compiled.fun)


def simulate_polynomial_system(
    system,
    values: Mapping[sp.Symbol | str, float],
    Omega: float,
    Q0: object,
    *,
    method: str = "converged",
    harmonics: int = 3,
    decay_rate: float | None = None,
    **options,
) -> SystemSimulationResult:
    """Steady response of a polynomial system to ``u_j = Q0_j sin(Omega t)``.

    Parameters
    ----------
    system, values
        The system and a real value for each parameter.
    Omega : float
        Forcing frequency (> 0).
    Q0 : float, sequence or mapping
        A number (one-input system), one amplitude per input, or ``{input: amplitude}``.
    method, harmonics, **options
        As in :func:`volterra_sym._simulate.simulate_system` (``x0`` in the state order of
        the module docstring).
    decay_rate : float, optional
        Override the transient decay rate (default: from the roots of ``det L(s)``).
    """
    first = system_first_order(system, values, Q0, Omega)
    rate = transient_rate(first.decay_rate, decay_rate, f"det L(s) = {system.determinant}")
    check_options(options)
    st = steady_response(first.fun, first.n_state, Omega, decay_rate=rate, method=method, harmonics=harmonics,
                         args=first.args, outputs=first.output_states, restart_clock=True,
                         **options)
    return result_of(st, Omega, first.args[:len(system.inputs)], system.output_names, system.input_names)
