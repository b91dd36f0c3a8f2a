"""The forcing: which inputs are driven by which tones, with which amplitudes and phases.

One small value type, :class:`Forcing`, describes every input the harmonic engine
handles, checked once in its constructors:

* :meth:`Forcing.sine` -- ``u_j = Q0_j sin(Omega t + phase)`` (one input, or several
  inputs of a system driven at the same frequency); the default of every call;
* :meth:`Forcing.tones` -- ``K`` incommensurate tones ``Q_k sin(Omega_k t + phi_k)``,
  each on an input;
* :meth:`Forcing.periodic` -- a periodic input ``sum_r A_r sin(r Omega t + phi_r)``
  with ``R`` harmonics (per input for a system);
* :meth:`Forcing.lines` -- a periodic input given by its complex lines ``U(r)`` of
  ``e^{j r Omega t}`` (band-limited inputs for NOFRFs).

Frequencies must be finite and ``> 0``; amplitudes and phases finite and real; the
numbers may be numpy arrays that broadcast together (a grid of forcing points).
Inputs are named by index or name and resolved against the model where the forcing
is used (:meth:`Forcing.input_indices`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

import numpy as np

from ._validation import is_integer
from .errors import OrderError, VolterraError

__all__ = ["Forcing", "as_forcing", "forcing_array", "MAX_TONES"]

#: Most tones of one forcing (the lines per order grow like n^(K-1)).
MAX_TONES = 6


def forcing_array(value: object, name: str, what: str, *, positive: bool = False) -> np.ndarray:
    """``value`` as a finite real float array (``> 0`` with ``positive``), or a VolterraError naming ``name``."""
    if isinstance(value, (str, bytes)) or isinstance(value, (bool, np.bool_)) or value is None:
        raise VolterraError(f"`{name}` must be {what} (a real number or array); got {value!r:.60}")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError):
        raise VolterraError(f"`{name}` must be {what} (a real number or array); got {value!r:.60}") from None
    if arr.dtype.kind == "O":
        try:
            arr = np.asarray(arr.tolist(), dtype=complex)
        except (TypeError, ValueError):
            raise VolterraError(f"`{name}` must be {what} (a real number or array); got {value!r:.60}") from None
        if np.any(arr.imag != 0):
            raise VolterraError(f"`{name}` must be real ({what}); got a complex value {value!r:.60}")
        arr = arr.real
    if arr.dtype.kind == "c":
        raise VolterraError(f"`{name}` must be real ({what}); got a complex value {value!r:.60}")
    if arr.dtype.kind not in "iuf":
        raise VolterraError(f"`{name}` must be {what} (a real number or array); got {value!r:.60}")
    arr = arr.astype(float)
    if arr.size == 0:
        raise VolterraError(f"`{name}` must not be empty ({what})")
    if not np.all(np.isfinite(arr)):
        raise VolterraError(f"`{name}` must be a finite real number ({what}); got {value!r:.60}")
    if positive and not np.all(arr > 0):
        raise VolterraError(f"`{name}` must be > 0 ({what}); got {value!r:.60}. The series describes a "
                            f"forced response at a positive frequency; a static input is an equilibrium "
                            f"problem (equilibria)")
    return arr


def _input_key(value: object, name: str) -> int | str:
    if is_integer(value) and int(value) >= 0:
        return int(value)
    if isinstance(value, str) and value:
        return value
    raise VolterraError(f"`{name}` must be an input index (>= 0) or an input name; got {value!r:.60}")


def _sequence(value: object, name: str, what: str) -> list:
    if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, (Sequence, np.ndarray)) or len(value) == 0:
        raise VolterraError(f"`{name}` must be a non-empty sequence of {what}; got {value!r:.60}")
    return list(value)


def _broadcast(arrays: list[np.ndarray], name: str) -> tuple[int, ...]:
    try:
        return np.broadcast_shapes(*(a.shape for a in arrays))
    except ValueError:
        shapes = ", ".join(str(a.shape) for a in arrays)
        raise VolterraError(f"the arrays of `{name}` do not broadcast together (shapes {shapes}); give "
                            f"scalars or arrays of one shape") from None


class Forcing:
    """The input of a harmonic computation: tones on inputs, with amplitudes and phases.

    Build one with :meth:`sine`, :meth:`tones`, :meth:`periodic` or :meth:`lines`; the
    attributes are read-only.

    Attributes
    ----------
    kind : {"sine", "tones", "periodic", "lines"}
    Omega : numpy.ndarray
        ``sine``/``periodic``/``lines``: the (fundamental) frequency; ``tones``: shape
        ``(K, ...)``, one frequency per tone.
    amplitudes : tuple
        ``sine``: ``((input, Q0), ...)``; ``tones``: ``((input, Q_k), ...)`` per tone;
        ``periodic``: ``((input, (A_1, ..., A_R)), ...)``; ``lines``: ``((input, {r: U(r)}),)``.
    phases : tuple
        ``sine``: one phase array; ``tones``: one per tone; ``periodic``: per input, one per harmonic.
    shape : tuple of int
        The broadcast shape of every number given (``()`` for scalars).
    """

    __slots__ = ("kind", "Omega", "amplitudes", "phases", "shape")

    def __init__(self, kind: str, Omega, amplitudes: tuple, phases: tuple, shape: tuple) -> None:
        object.__setattr__(self, "kind", kind)
        object.__setattr__(self, "Omega", Omega)
        object.__setattr__(self, "amplitudes", amplitudes)
        object.__setattr__(self, "phases", phases)
        object.__setattr__(self, "shape", shape)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("a Forcing is immutable; build a new one")

    # ------------------------------------------------------------ constructors
    @classmethod
    def sine(cls, Omega: object, Q0: object, *, input: int | str = 0, phase: object = 0.0) -> "Forcing":
        """``u = Q0 sin(Omega t + phase)`` on ``input`` (default input 0).

        ``Q0`` may also be a mapping ``{input: amplitude}`` or a list (tuple) of one
        amplitude per input (several inputs of a system driven at the one frequency;
        inputs left out, or 0, are unforced). A grid of amplitudes is a numpy array.
        """
        Om = forcing_array(Omega, "Omega", "a forcing frequency in rad/s", positive=True)
        if isinstance(Q0, (list, tuple)):
            if not Q0:
                raise VolterraError("`Q0` must not be an empty list; give one amplitude per input")
            Q0 = dict(enumerate(Q0))
        if isinstance(Q0, Mapping):
            if not Q0:
                raise VolterraError("`Q0` must not be an empty mapping; give {input: amplitude}")
            amps = tuple((_input_key(k, f"Q0 key {k!r}"), forcing_array(v, f"Q0[{k!r}]", "a forcing amplitude"))
                         for k, v in Q0.items())
        else:
            amps = ((_input_key(input, "input"), forcing_array(Q0, "Q0", "a forcing amplitude")),)
        ph = forcing_array(phase, "phase", "a phase in rad")
        shape = _broadcast([Om, ph, *(a for _, a in amps)], "the sine")
        return cls("sine", Om, amps, (ph,), shape)

    @classmethod
    def tones(cls, Omegas: Sequence, amplitudes: Sequence, phases: Sequence | None = None,
              inputs: Sequence | None = None) -> "Forcing":
        """``K`` tones ``Q_k sin(Omega_k t + phi_k)``, tone ``k`` on ``inputs[k]`` (default all on input 0)."""
        om = _sequence(Omegas, "Omegas", "tone frequencies")
        K = len(om)
        if K > MAX_TONES:
            raise OrderError(f"`Omegas` holds {K} tones; at most {MAX_TONES} (the lines per order grow like n^(K-1))")
        qs = _sequence(amplitudes, "amplitudes", "tone amplitudes")
        ph = [0.0] * K if phases is None else _sequence(phases, "phases", "tone phases")
        ins = [0] * K if inputs is None else _sequence(inputs, "inputs", "input indices or names")
        for name, seq in (("amplitudes", qs), ("phases", ph), ("inputs", ins)):
            if len(seq) != K:
                raise VolterraError(f"`{name}` must hold one entry per tone ({K}, the length of `Omegas`); "
                                    f"got {len(seq)}")
        Om = [forcing_array(w, f"Omegas[{k}]", "a tone frequency in rad/s", positive=True) for k, w in enumerate(om)]
        Q = [forcing_array(q, f"amplitudes[{k}]", "a tone amplitude") for k, q in enumerate(qs)]
        P = [forcing_array(p, f"phases[{k}]", "a tone phase in rad") for k, p in enumerate(ph)]
        shape = _broadcast([*Om, *Q, *P], "the tones")
        amps = tuple((_input_key(j, f"inputs[{k}]"), q) for k, (j, q) in enumerate(zip(ins, Q)))
        return cls("tones", tuple(Om), amps, tuple(P), shape)

    @classmethod
    def periodic(cls, Omega: object, amplitudes: object, phases: object = None, *,
                 input: int | str = 0) -> "Forcing":
        """``u = sum_r A_r sin(r Omega t + phi_r)``, ``r = 1..R``, on ``input``.

        ``amplitudes`` is a sequence ``A_1..A_R`` or, for a system, a mapping
        ``{input: sequence}``; ``phases`` (default zeros) has the same structure.
        """
        Om = forcing_array(Omega, "Omega", "a fundamental frequency in rad/s", positive=True)
        if isinstance(amplitudes, Mapping):
            if not amplitudes:
                raise VolterraError("`amplitudes` must not be an empty mapping; give {input: sequence}")
            items = list(amplitudes.items())
            if phases is not None and not isinstance(phases, Mapping):
                raise VolterraError("`phases` must be a mapping {input: sequence} like `amplitudes`")
        else:
            items = [(input, amplitudes)]
            if phases is not None:
                phases = {input: phases}
        amps, phs, arrays = [], [], [Om]
        for key, seq in items:
            j = _input_key(key, "input" if len(items) == 1 else f"amplitudes key {key!r}")
            A = [forcing_array(a, f"amplitudes[{r}]", "a harmonic amplitude")
                 for r, a in enumerate(_sequence(seq, "amplitudes", "harmonic amplitudes A_1..A_R"))]
            if phases is not None and key in phases:
                P = [forcing_array(p, f"phases[{r}]", "a phase in rad")
                     for r, p in enumerate(_sequence(phases[key], "phases", "harmonic phases"))]
                if len(P) != len(A):
                    raise VolterraError(f"`phases` must hold one phase per amplitude ({len(A)}); got {len(P)}")
            else:
                P = [np.zeros(())] * len(A)
            amps.append((j, tuple(A)))
            phs.append(tuple(P))
            arrays += A + P
        shape = _broadcast(arrays, "the periodic input")
        return cls("periodic", Om, tuple(amps), tuple(phs), shape)

    @classmethod
    def lines(cls, Omega: object, lines: Mapping, *, input: int | str = 0) -> "Forcing":
        """A periodic input by its complex lines ``U(r)`` of ``e^{j r Omega t}``, ``r != 0`` (finite numbers).

        The negative lines default to the conjugates (a real input). ``Omega`` is the
        line spacing, one finite number ``> 0``.
        """
        Om = forcing_array(Omega, "Omega", "the line spacing in rad/s", positive=True)
        if Om.ndim:
            raise VolterraError(f"`Omega` of a line input must be one number; got shape {Om.shape}")
        if not isinstance(lines, Mapping) or not lines:
            raise VolterraError(f"`lines` must be a non-empty mapping harmonic -> complex amplitude; got {lines!r:.60}")
        out = {}
        for r, v in lines.items():
            if not is_integer(r) or int(r) == 0:
                raise OrderError(f"`lines` must be keyed by nonzero integer harmonics; got the key {r!r}")
            try:
                z = complex(v)
            except (TypeError, ValueError):
                raise VolterraError(f"`lines[{r!r}]` must be a complex number; got {v!r:.60}") from None
            if not (np.isfinite(z.real) and np.isfinite(z.imag)):
                raise VolterraError(f"`lines[{r!r}]` must be finite; got {v!r}")
            out[int(r)] = z
        return cls("lines", Om, ((_input_key(input, "input"), out),), (), ())

    # ----------------------------------------------------------------- queries
    @property
    def tone_count(self) -> int:
        """The number of incommensurate frequencies ``K`` (1 but for :meth:`tones`)."""
        return len(self.Omega) if self.kind == "tones" else 1

    @property
    def harmonic_count(self) -> int:
        """``R``: the highest input harmonic (1 for a sine or tones)."""
        if self.kind == "periodic":
            return max(len(A) for _, A in self.amplitudes)
        if self.kind == "lines":
            return max(abs(r) for r in self.amplitudes[0][1])
        return 1

    def input_indices(self, input_names: tuple[str, ...]) -> tuple[int, ...]:
        """The input index of each entry of :attr:`amplitudes`, resolved against ``input_names``."""
        out = []
        for key, _ in self.amplitudes:
            if isinstance(key, str):
                if key not in input_names:
                    raise VolterraError(f"the forcing drives the input {key!r}; the model's inputs are "
                                        f"{list(input_names)}")
                out.append(input_names.index(key))
            elif key >= len(input_names):
                raise VolterraError(f"the forcing drives input {key}; the model has {len(input_names)} input(s) "
                                    f"{list(input_names)} (indices 0..{len(input_names) - 1}). A list `Q0` gives "
                                    f"one amplitude per input; a grid of amplitudes is a numpy array")
            else:
                out.append(key)
        if self.kind != "tones" and len(set(out)) != len(out):
            raise VolterraError(f"the forcing names one input twice ({[k for k, _ in self.amplitudes]})")
        return tuple(out)

    def __eq__(self, other: object) -> bool:
        return isinstance(other, Forcing) and repr(self) == repr(other)

    def __hash__(self) -> int:
        return hash(repr(self))

    def __repr__(self) -> str:
        def num(a) -> str:
            a = np.asarray(a)
            return f"{float(a):.6g}" if a.ndim == 0 else f"array{a.shape}"
        if self.kind == "sine":
            amps = ", ".join(f"{k!r}: {num(a)}" for k, a in self.amplitudes)
            return f"Forcing.sine(Omega={num(self.Omega)}, Q0={{{amps}}}, phase={num(self.phases[0])})"
        if self.kind == "tones":
            body = ", ".join(f"({k!r}, {num(w)}, {num(a)}, {num(p)})"
                             for (k, a), w, p in zip(self.amplitudes, self.Omega, self.phases))
            return f"Forcing.tones[{body}]"
        if self.kind == "periodic":
            body = ", ".join(f"{k!r}: [{', '.join(num(a) for a in A)}]" for k, A in self.amplitudes)
            return f"Forcing.periodic(Omega={num(self.Omega)}, amplitudes={{{body}}})"
        key, lines = self.amplitudes[0]
        return f"Forcing.lines(Omega={num(self.Omega)}, {len(lines)} lines, input={key!r})"


def as_forcing(forcing: object, Q0: object = None, *, name: str = "forcing") -> Forcing:
    """A :class:`Forcing`, or the shorthand ``Omega, Q0`` (two numbers) as ``Forcing.sine(Omega, Q0)``."""
    if isinstance(forcing, Forcing):
        if Q0 is not None:
            raise VolterraError(f"give either a Forcing as `{name}` or the numbers `Omega, Q0`, not both")
        return forcing
    if Q0 is None:
        raise VolterraError(f"`{name}` must be a Forcing such as Forcing.sine(Omega=1.2, Q0=0.1), or give the two "
                            f"numbers Omega, Q0; got {forcing!r:.60}")
    return Forcing.sine(forcing, Q0)
