"""Where rendered modules go: files written atomically, or modules compiled in memory.

:func:`write_module` renders a derivation (:func:`~volterra_sym.codegen._emit.render_module`)
and writes it with :func:`write_atomic` (temporary file, then a rename; identical
bytes are not rewritten); :func:`compile_module` executes the same text into a fresh
module object (:func:`load_source`, shared with the numba back end).
"""

from __future__ import annotations

import dataclasses
import linecache
import os
import tempfile
import types
from pathlib import Path
from typing import Any, Iterable

from .._derivation import Derivation
from .._model import PolynomialODE
from ..errors import CodegenError
from ._emit import render_module
from ._smoke import smoke_check

__all__ = ["write_module", "write_atomic", "compile_module", "load_source"]


def write_module(der: Derivation, out_dir: str | os.PathLike, *, root: str | os.PathLike | None = None) -> Path:
    """Render ``der`` and write ``out_dir/<name>.py`` atomically (temporary file, then rename).

    The file is rewritten only when its bytes change (so ``make derive`` is idempotent
    and leaves modification times alone).
    """
    text = render_module(der, root=root if root is not None else Path(out_dir).resolve().parent)
    return write_atomic(Path(out_dir), der.name, text)


def write_atomic(out: Path, name: str, text: str) -> Path:
    """Write ``out/<name>.py`` through a temporary file and a rename; skip identical bytes."""
    out.mkdir(parents=True, exist_ok=True)
    target = out / f"{name}.py"
    data = text.encode("utf-8")
    if target.exists() and target.read_bytes() == data:
        return target
    fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=out)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.chmod(tmp, 0o644)
        os.replace(tmp, target)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    return target


def load_source(text: str, modname: str, filename: str, doc: str) -> types.ModuleType:
    """Execute generated ``text`` as a new module (source in ``__source__``, tracebacks show it)."""
    module = types.ModuleType(modname, doc)
    module.__file__ = filename
    module.__source__ = text
    linecache.cache[filename] = (len(text), None, text.splitlines(keepends=True), filename)
    exec(compile(text, filename, "exec"), module.__dict__)
    return module


def compile_module(
    obj: Derivation | PolynomialODE,
    *,
    name: str | None = None,
    orders: int | None = None,
    harmonics: Iterable[int] | None = None,
    **derivation_kwargs: Any,
) -> types.ModuleType:
    """The generated module for an ODE or a derivation, compiled in memory (no file written).

    Same templates, same contract and same numbers as ``generated/<name>.py``. Before
    the module is returned, every public function is called at every truncation order,
    harmonic and output on a fixed grid (:func:`~volterra_sym.codegen._smoke.smoke_check`).

    Parameters
    ----------
    obj : Derivation or PolynomialODE
        A derivation, or an ODE (then ``name``, ``orders``, ``harmonics`` and any
        other :class:`Derivation` field are taken from the keywords).
    name : str, optional
        Module name (default: the derivation's, or ``"oscillator"`` for an ODE).
    orders : int, optional
        Highest order (default 7 for an ODE; a derivation's own ``orders`` otherwise).
    harmonics : sequence of int, optional
        Harmonics (default ``(1,)`` for an ODE; a derivation's own otherwise).
    **derivation_kwargs
        Other :class:`Derivation` fields. With a derivation, every keyword given
        (``name``, ``orders``, ``harmonics`` included) replaces that field of a copy
        (:func:`dataclasses.replace`), checked as the constructor checks it.

    Returns
    -------
    types.ModuleType
        With ``H1..HN``, ``harmonic``, ``harmonic_orders``, ``amplitude``,
        ``convergence``, ``stable`` and the constants of a generated module; its
        source is in ``module.__source__``.

    Raises
    ------
    CodegenError
        ``obj`` is neither a derivation nor an ODE, a field is invalid, or the
        module fails the smoke-call check (a code-generation defect: the message
        names the function and its keywords).

    Examples
    --------
    >>> import sympy as sp
    >>> from volterra_sym import PolynomialODE
    >>> t = sp.Symbol("t"); y, u = sp.Function("y")(t), sp.Function("u")(t)
    >>> k, zeta, a = sp.symbols("k zeta a")
    >>> ode = PolynomialODE(y.diff(t, 2) + zeta*y.diff(t) + k*y + a*y**3 - u, y, u)
    >>> mod = compile_module(ode, orders=5, harmonics=(1, 3))
    >>> float(mod.amplitude(1.2, a=0.1, k=1.0, zeta=0.2, Q0=0.3)) > 0
    True
    """
    if isinstance(obj, PolynomialODE):
        der = Derivation(name=name or "oscillator", ode=obj, orders=7 if orders is None else orders,
                         harmonics=(1,) if harmonics is None else harmonics, **derivation_kwargs)
    elif isinstance(obj, Derivation):
        given = {"name": name, "orders": orders, "harmonics": harmonics}
        changes = {**{k: v for k, v in given.items() if v is not None}, **derivation_kwargs}
        der = dataclasses.replace(obj, **changes) if changes else obj
    else:
        raise CodegenError(f"`obj` must be a Derivation or a PolynomialODE; got {type(obj).__name__}")
    text = render_module(der)
    module = load_source(text, der.name, f"<volterra_sym.generated {der.name} (in memory)>",
                         f"in-memory module for {der.name}")
    smoke_check(module, f"the in-memory module {der.name!r}")
    return module
