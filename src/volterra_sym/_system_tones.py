"""Multi-tone and periodic inputs of a system of polynomial ODEs: the one recursion in numbers.

Conventions (those of :mod:`volterra_sym._multitone` and :mod:`volterra_sym._spectrum`, per input)
-------------------------------------------------------------------------------------------------
* **Tones.** ``K`` tones ``(j_k, Omega_k, Q_k, phi_k)``: tone ``k`` adds
  ``Q_k sin(Omega_k t + phi_k)`` to input ``u_{j_k}`` (several tones may share an input,
  an input may have none). The order-1 lines are the multi-indices ``+-e_k`` with
  ``U_{j_k}(+e_k) = -j Q_k/2 e^{j phi_k}`` and ``U_j(+-e_k) = 0`` for ``j != j_k``.
  Outputs ``y_i(t) = sum_m c_i(m) e^{j (m.Omega) t}``, ``m.Omega = sum_k m_k Omega_k``.
* **Periodic.** ``u_j = sum_{r=1..R_j} A_{j,r} sin(r Omega t + phi_{j,r})`` on each input
  (one fundamental ``Omega``): the lines are the integers ``+-1..+-R`` with
  ``U_j(r) = -j A_{j,r}/2 e^{j phi_{j,r}}``; ``y_i(t) = sum_M c_i(M) e^{j M Omega t}``.
  For commensurate tones the coefficients of coinciding frequencies add: this is that
  sum, computed directly on the integer lines.
* Order ``n`` reaches only the lines of
  :func:`~volterra_sym._spectrum.output_frequencies` (and only the orders in
  :attr:`PolynomialSystem.nonzero_orders`); every other contribution is exactly zero.

Algorithm
---------
:class:`~volterra_sym._convolution.Convolution` (the one recursion) with
:class:`_SystemToneAlgebra`, whose values are complex numpy arrays broadcasting over
the points (frequencies, amplitudes, phases and parameter values may all be arrays);
structurally zero entries are the integer ``0``. ``solve`` applies ``L(j w)^{-1}``:
for ``p <= 3`` as the closed form ``adj L(j w) / det L(j w)`` (the entries of
:attr:`PolynomialSystem.adjugate` and :attr:`PolynomialSystem.determinant`, exactly
as the system program does), for ``p > 3`` by :func:`numpy.linalg.solve` on the stacked
``p x p`` matrices (the symbolic adjugate of a large ``L`` costs more than it saves).
Parameters and frequencies must be real: the negative harmonics are the conjugates of
the positive ones.

Entry points: :func:`system_multitone_value` (one line ``m``), :func:`system_multitone_lines`
(every line of every order in one run), :func:`system_periodic_response` (the summed
line spectrum of periodic inputs) and :func:`system_multitone_program` (the same recursion
as a straight-line program, shared with code generation). One tone on one input reproduces
:func:`~volterra_sym._system_harmonics.system_harmonic_value` (to rounding: the
closed forms are evaluated in another order); a ``p = 1`` system reproduces
:func:`~volterra_sym._multitone.multitone_value` and
:func:`~volterra_sym._spectrum.periodic_response`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np
import sympy as sp

from ._convolution import Convolution, Harmonic, negate_harmonic
from ._model import S
from ._multitone import MAX_TONES, _check_tones, check_multi_index, tone_frequency, tone_lines, tone_symbols
from ._probing import _param_env, check_order
from ._program import Program
from ._progress import progress_iter
from ._spectrum import NumericAlgebra, output_frequencies
from ._system import PolynomialSystem, SystemMonomial
from ._system_harmonics import _SystemProgramAlgebra, output_index
from ._system_probing import channel_index, check_system
from ._validation import MAX_ORDER, check_int, real_array
from .errors import OrderError, VolterraError

__all__ = ["MAX_CLOSED_FORM", "system_multitone_lines", "system_multitone_program", "system_multitone_value",
           "system_periodic_response"]

#: The largest number of outputs solved by the closed-form adjugate/determinant (beyond: numpy.linalg.solve).
MAX_CLOSED_FORM = 3


class _SystemToneAlgebra(NumericAlgebra):
    """The recursion's values for a system as complex arrays; structural zeros are the int ``0``.

    Parameters
    ----------
    system : PolynomialSystem
    env : dict
        Parameter symbol -> real value (scalar or array).
    frequency : callable
        Harmonic -> its angular frequency (a real array or scalar).
    U : dict
        ``(input j, harmonic) -> U_j(harmonic)`` for the nonzero lines (absent: zero).
    """

    def __init__(self, system: PolynomialSystem, env: dict, frequency, U: dict) -> None:
        self.sys, self.frequency, self.U = system, frequency, U
        self.params = list(env)
        self.args = [env[p] for p in self.params]
        self._B = self._entries(system.B)
        closed = system.p <= MAX_CLOSED_FORM
        self._L = None if closed else self._entries(system.L)
        self._adj = self._entries(system.adjugate) if closed else None
        self._det = self._numeric(system.determinant) if closed else None
        self._solvers: dict[Harmonic, tuple] = {}
        self._coeff: dict[int, object] = {}

    def _numeric(self, expr: sp.Expr):
        fun = sp.lambdify([S, *self.params], expr, "numpy")
        return lambda s: fun(s, *self.args)

    def _entries(self, matrix: sp.Matrix) -> list[list]:
        """Per entry: a numeric function of ``s``, or None where the entry is structurally zero."""
        return [[None if matrix[i, k] == 0 else self._numeric(matrix[i, k]) for k in range(matrix.shape[1])]
                for i in range(matrix.shape[0])]

    def _solver(self, m: Harmonic) -> tuple:
        """``(1/det, adjugate entries)`` (closed form) or the stacked matrices ``L(j w)`` at ``m``, once."""
        if m not in self._solvers:
            s = self.s(m)
            if self._L is None:
                adj = [[None if f is None else f(s) for f in row] for row in self._adj]
                self._solvers[m] = (1 / self._det(s), adj)
            else:
                rows = [[0j if f is None else f(s) for f in row] for row in self._L]
                shape = np.broadcast_shapes(*(np.shape(v) for row in rows for v in row))
                L = np.empty(shape + (self.sys.p, self.sys.p), complex)
                for i, row in enumerate(rows):
                    for k, v in enumerate(row):
                        L[..., i, k] = v
                self._solvers[m] = (L, None)
        return self._solvers[m]

    def solve(self, m: Harmonic, sums: list) -> list:
        first, adj = self._solver(m)
        if adj is None:  # p > MAX_CLOSED_FORM: numpy.linalg.solve on the stacked matrices
            rhs = [np.asarray(v, complex) for v in sums]
            shape = np.broadcast_shapes(first.shape[:-2], *(v.shape for v in rhs))
            b = np.stack([np.broadcast_to(v, shape) for v in rhs], axis=-1)[..., None]
            x = np.linalg.solve(np.broadcast_to(first, shape + first.shape[-2:]), b)[..., 0]
            return [x[..., i] for i in range(self.sys.p)]
        out = []
        for row in adj:
            terms = [first * a * v for a, v in zip(row, sums) if a is not None and not self.is_zero(v)]
            out.append(self.total(terms) if terms else 0)
        return out

    def drive(self, i: int, m: Harmonic):
        s = self.s(m)
        terms = [f(s) * self.U[(j, m)] for j, f in enumerate(self._B[i]) if f is not None and (j, m) in self.U]
        return self.total(terms) if terms else 0

    def input(self, j: int, m: Harmonic, d: int):
        if (j, m) not in self.U:
            return 0
        return self.s(m) ** d * self.U[(j, m)] if d else self.U[(j, m)]

    def derivative(self, m: Harmonic, d: int, value):
        return value if self.is_zero(value) else self.s(m) ** d * value

    def coefficient(self, index: int, mono: SystemMonomial):
        if index not in self._coeff:
            self._coeff[index] = sp.lambdify(self.params, mono.coeff, "numpy")(*self.args)
        return self._coeff[index]


class _SystemToneProgramAlgebra(_SystemProgramAlgebra):
    """The system program's algebra on multi-indices: ``K`` tones, tone ``k`` on input ``inputs[k]``."""

    def __init__(self, system: PolynomialSystem, prog: Program, inputs: tuple[int, ...], conjugate: bool) -> None:
        super().__init__(system, prog, conjugate)
        self.omegas, self.tone_amps = tone_symbols(len(inputs))
        self.inputs = inputs

    def frequency(self, m: tuple) -> sp.Expr:
        return tone_frequency(m, self.omegas)

    def line(self, j: int, m: tuple) -> sp.Expr:
        """``U_j(m)`` at zero phase: ``-+j Q_k/2`` at ``m = +-e_k`` on the input of tone ``k``, else 0."""
        k = next(i for i, x in enumerate(m) if x)
        return -m[k] * sp.I * self.tone_amps[k] / 2 if self.inputs[k] == j else sp.Integer(0)


def system_multitone_program(
    system: PolynomialSystem,
    tones: int,
    order: int,
    *,
    inputs: Sequence[int | str] | None = None,
    conjugate: bool = False,
    progress: bool | None = None,
) -> Program:
    """Straight-line program of every ``c_{i,n}(m)``, ``n <= order``, of a ``tones``-tone forcing.

    Tone ``k`` is ``Q_k sin(Omega_k t)`` (zero phase: multiply ``c(m)`` by ``exp(j m.phi)``) on
    the input ``inputs[k]`` (default: every tone on the first input). Outputs are keyed
    ``(i, n, m)`` (output ``i`` from 0, ``m`` a tuple of ``tones`` integers); the program reads
    ``Omega1..OmegaK``, ``Q1..QK`` and the parameters, and per line assigns ``Det_m``,
    ``DetInv_m`` and the adjugate entries as
    :func:`~volterra_sym._system_harmonics.system_harmonic_program` does at ``j m.Omega``.
    ``conjugate``: negative lines as conjugates of positive ones (real arguments).

    Raises
    ------
    ModelError
        ``system`` is not a PolynomialSystem.
    OrderError
        ``tones`` or ``order`` is not a positive integer (``tones`` at most ``MAX_TONES``), or
        ``inputs`` does not name one input per tone.
    """
    system = check_system(system)
    order = check_order(order, "order")
    K = _check_tones(tones)
    raw = [0] * K if inputs is None else list(inputs)
    if len(raw) != K:
        raise OrderError(f"`inputs` must name one input per tone ({K}); got {inputs!r}")
    chans = tuple(channel_index(j, system.input_names, f"inputs[{k}]", "input") for k, j in enumerate(raw))
    omegas, amps = tone_symbols(K)
    prog = Program(inputs=(*omegas, *amps, *system.params))
    conv = Convolution(system, _SystemToneProgramAlgebra(system, prog, chans, conjugate), conjugate=conjugate,
                       share=system.p > 1, lines=tone_lines(K))
    for _ in progress_iter(range(order), desc=f"system {K}-tone program, order {order}", unit="order",
                           progress=progress):
        conv.advance()
    for i, table in enumerate(conv.outputs):
        prog.outputs.update({(i, n, m): v for (n, m), v in table.items()})
    return prog


def _real_env(system: PolynomialSystem, values: Mapping) -> dict:
    """Every parameter as a real float array (the conjugate symmetry needs real parameters)."""
    env = _param_env(system, values, scalar=False)
    return {p: real_array(v, f"values[{p.name!r}]", "a parameter value") for p, v in env.items()}


def _line_tables(system: PolynomialSystem, lines: list, frequency, U: dict, env: dict, order: int) -> list[dict]:
    """The recursion's tables ``(n, m) -> c_{i,n}(m)`` per output ``i`` for a line input, ``n <= order``.

    ``lines``: the order-1 harmonics (closed under negation); ``frequency``: harmonic ->
    angular frequency; ``U``: ``(input j, positive harmonic) -> U_j`` (the negative lines
    are the conjugates, lines left out are zero); ``env``: :func:`_real_env`. Structurally
    zero entries are the integer ``0``.
    """
    full = dict(U)
    full.update({(j, negate_harmonic(m)): np.conj(v) for (j, m), v in U.items()})
    conv = Convolution(system, _SystemToneAlgebra(system, env, frequency, full), conjugate=True,
                       share=system.p > 1, lines=lines)
    for _ in range(order):
        conv.advance()
    return conv.outputs


def _tones(system: PolynomialSystem, tones: object) -> list[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
    """``tones`` as ``(input index, Omega_k, Q_k, phi_k)`` with real arrays (``phi_k`` default 0)."""
    if isinstance(tones, (str, bytes)) or not isinstance(tones, Sequence) or not tones:
        raise VolterraError(f"`tones` must be a non-empty sequence of (input, Omega_k, Q_k[, phi_k]) tuples; "
                            f"got {tones!r:.60}")
    if len(tones) > MAX_TONES:
        raise OrderError(f"`tones` holds {len(tones)} tones; at most {MAX_TONES} (the lines per order grow "
                         f"like n^(K-1))")
    out = []
    for k, tone in enumerate(tones):
        if not isinstance(tone, (tuple, list)) or len(tone) not in (3, 4):
            raise VolterraError(f"`tones[{k}]` must be (input, Omega_k, Q_k) or (input, Omega_k, Q_k, phi_k); "
                                f"got {tone!r:.60}")
        j = channel_index(tone[0], system.input_names, f"tones[{k}][0]", "input")
        Om, Q = (real_array(v, f"tones[{k}][{r}]", what) for r, v, what in
                 ((1, tone[1], "a frequency in rad/s"), (2, tone[2], "an amplitude")))
        phi = real_array(tone[3] if len(tone) == 4 else 0.0, f"tones[{k}][3]", "a phase in rad")
        out.append((j, Om, Q, phi))
    return out


def _pick(per: dict, rows: list[int], output: object, per_order: bool):
    """Stack the outputs on a leading axis (``output=None``) or pick one; sum over orders unless ``per_order``."""
    pick = (lambda v: v[0]) if output is not None else np.stack
    if per_order:
        return {n: pick(v) for n, v in per.items()}
    return pick([sum(per[n][r] for n in per) for r in range(len(rows))])


def _tone_run(system: PolynomialSystem, tones: object, values: Mapping, order: int):
    """The recursion for ``tones``: ``(per-output tables, the lines, the broadcast shape)``."""
    parsed = _tones(system, tones)
    K = len(parsed)
    unit = [tuple(int(i == k) for i in range(K)) for k in range(K)]
    U = {(j, unit[k]): -0.5j * Q * np.exp(1j * phi) for k, (j, _, Q, phi) in enumerate(parsed)}
    omegas = [Om for _, Om, _, _ in parsed]
    frequency = lambda h: sum(hk * w for hk, w in zip(h, omegas) if hk)
    lines = tone_lines(K)
    env = _real_env(system, values)
    outputs = _line_tables(system, lines, frequency, U, env, order)
    shape = np.broadcast_shapes(*(a.shape for tone in parsed for a in tone[1:]), *(v.shape for v in env.values()))
    return outputs, lines, shape


def system_multitone_lines(
    system: PolynomialSystem,
    tones: Sequence[tuple],
    values: Mapping[sp.Symbol | str, float],
    *,
    order: int,
) -> dict[tuple[int, int, tuple[int, ...]], np.ndarray]:
    """Every nonzero-able ``c_{i,n}(m)``, ``n <= order``, of a multi-tone input: ``(i, n, m) -> value``.

    One run of the recursion for all lines; the keys are those of
    :func:`~volterra_sym._spectrum.output_frequencies` at the orders of
    :attr:`PolynomialSystem.nonzero_orders` (every other contribution is exactly zero).
    Arguments as for :func:`system_multitone_value`.
    """
    system = check_system(system)
    order = check_order(order, "order", maximum=MAX_ORDER)
    outputs, lines, shape = _tone_run(system, tones, values, order)
    zero = np.zeros(shape, complex)[()]
    return {(i, n, m): table.get((n, m), 0) + zero for i, table in enumerate(outputs)
            for n in range(1, order + 1) if n in system.nonzero_orders for m in output_frequencies(lines, n)}


def system_multitone_value(
    system: PolynomialSystem,
    tones: Sequence[tuple],
    values: Mapping[sp.Symbol | str, float],
    *,
    m: Harmonic,
    order: int,
    output: int | str | None = None,
    per_order: bool = False,
):
    """Numeric ``c_i(m)`` of a multi-tone input truncated at ``order`` (the recursion on arrays).

    Parameters
    ----------
    system : PolynomialSystem
    tones : sequence of tuple
        ``K`` tones ``(input, Omega_k, Q_k)`` or ``(input, Omega_k, Q_k, phi_k)``: the input by
        index or name, ``Q_k sin(Omega_k t + phi_k)`` added to it (real scalars or arrays).
    values : mapping
        Every parameter's real value, by symbol or name (arrays broadcast).
    m : tuple of int
        The multi-index (``K`` integers; an integer when ``K = 1``): the line at ``m.Omega``.
    order : int
        Truncation order.
    output : int, str or None
        An output index or name; None (default) stacks every output on a leading axis.
    per_order : bool
        Return a dict ``n -> c_{i,n}(m)`` instead of the sum over ``n``.

    Raises
    ------
    ModelError
        ``system`` is not a PolynomialSystem, or ``values`` names an unknown parameter.
    OrderError
        ``m``, ``order``, ``output`` or a tone's input invalid, or more than ``MAX_TONES`` tones.
    VolterraError
        A tone is malformed or not real, or a parameter value is not real.
    """
    system = check_system(system)
    order = check_order(order, "order", maximum=MAX_ORDER)
    K = len(_tones(system, tones))
    m = check_multi_index(m, K)
    rows = list(range(system.p)) if output is None else [output_index(system, output)]
    lines = tone_lines(K)
    orders = [n for n in range(1, order + 1) if n in system.nonzero_orders and m in output_frequencies(lines, n)]
    outputs, _, shape = _tone_run(system, tones, values, max(orders, default=1))
    zero = np.zeros(shape, complex)[()]
    per = {n: [(outputs[i].get((n, m), 0) if n in orders else 0) + zero for i in rows]
           for n in range(1, order + 1)}
    return _pick(per, rows, output, per_order)

def _per_input(system: PolynomialSystem, value: object, name: str) -> dict[int, list]:
    """Per-harmonic values by input: a mapping ``{input: sequence}``, or one sequence for a one-input system."""
    if isinstance(value, Mapping):
        items = [(channel_index(key, system.input_names, f"{name}[{key!r}]", "input"), v) for key, v in value.items()]
    elif system.q == 1:
        items = [(0, value)]
    else:
        raise VolterraError(f"`{name}` must be a mapping {{input: sequence of harmonics 1..R}} for a system with "
                            f"{system.q} inputs {system.input_names} (inputs left out are unforced); "
                            f"got {value!r:.60}")
    out = {}
    for j, seq in items:
        if isinstance(seq, (str, bytes)) or not isinstance(seq, (Sequence, np.ndarray)) or len(seq) == 0:
            raise VolterraError(f"`{name}` must give a non-empty sequence (harmonics 1..R) for input "
                                f"{system.input_names[j]}; got {seq!r:.60}")
        out[j] = [real_array(v, f"{name}[{system.input_names[j]}][{r}]", "a real number")
                  for r, v in enumerate(seq)]
    return out


def system_periodic_response(
    system: PolynomialSystem,
    Omega,
    amplitudes: object,
    phases: object,
    values: Mapping[sp.Symbol | str, float],
    *,
    order: int,
    harmonics: int,
    output: int | str | None = None,
    per_order: bool = False,
):
    """Output coefficients ``c_i(M)``, ``M = 0..harmonics``, for periodic inputs of fundamental ``Omega``.

    Parameters
    ----------
    system : PolynomialSystem
    Omega : float or array
        The fundamental (rad/s), shared by every input.
    amplitudes : sequence or mapping
        ``A_{j,1..R_j}`` of ``u_j = sum_r A_{j,r} sin(r Omega t + phi_{j,r})``: a mapping
        ``{input (name or index): sequence}`` (inputs left out are unforced), or one
        sequence for a one-input system; entries are real scalars or arrays.
    phases : sequence, mapping or None
        ``phi_{j,r}`` in the structure of ``amplitudes`` (None: all zero).
    values : mapping
        Every parameter's real value (arrays broadcast).
    order, harmonics : int
        Truncation order; highest output harmonic returned.
    output : int, str or None
        An output index or name; None (default) stacks every output on a leading axis.
    per_order : bool
        Return a dict ``n -> coefficients`` of order ``n`` instead of the sum.

    Returns
    -------
    numpy.ndarray or dict
        ``[i,] ..., M`` (outputs first, the broadcast shape of the arguments, the harmonic
        ``M`` last). The rest state is ``y = 0`` (a system has no constant terms), so
        ``c(0)`` is the series' static offset only.
    """
    system = check_system(system)
    order = check_order(order, "order", maximum=MAX_ORDER)
    harmonics = check_int(harmonics, "harmonics", minimum=0, what="a non-negative integer (highest harmonic)")
    rows = list(range(system.p)) if output is None else [output_index(system, output)]
    Om = real_array(Omega, "Omega", "a fundamental frequency in rad/s")
    amps = _per_input(system, amplitudes, "amplitudes")
    phis = {} if phases is None else _per_input(system, phases, "phases")
    for j, seq in phis.items():
        if j not in amps or len(seq) != len(amps[j]):
            raise VolterraError(f"`phases` must hold one phase per amplitude of input {system.input_names[j]} "
                                f"({len(amps.get(j, []))}); got {len(seq)}")
    U = {(j, r): -0.5j * A * np.exp(1j * phis[j][r - 1]) if j in phis else -0.5j * A
         for j, seq in amps.items() for r, A in enumerate(seq, start=1)}
    R = max(len(seq) for seq in amps.values())
    lines = [r for r in range(-R, R + 1) if r]
    env = _real_env(system, values)
    outputs = _line_tables(system, lines, lambda r: r * Om, U, env, order)
    shape = np.broadcast_shapes(Om.shape, *(np.shape(v) for v in U.values()), *(v.shape for v in env.values()))
    per = {}
    for n in range(1, order + 1):
        reach = set(output_frequencies(range(1, R + 1), n)) if n in system.nonzero_orders else set()
        per[n] = [np.stack([outputs[i].get((n, M), 0) + np.zeros(shape, complex) if M in reach
                            else np.zeros(shape, complex) for M in range(harmonics + 1)], axis=-1)
                  for i in rows]
    return _pick(per, rows, output, per_order)
