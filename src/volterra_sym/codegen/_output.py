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
    orders: int = 7,
    harmonics: Iterable[int] = (1,),
    **derivation_kwargs: Any,
) -> types.ModuleType:
    """The generated module for an ODE or a derivation, compiled in memory (no file written).

    Same templates, same contract and same numbers as ``generated/<name>.py``.

    Parameters
    ----------
    obj : Derivation or PolynomialODE
        A derivation, or an ODE (then ``name``, ``orders``, ``harmonics`` and any
        other :class:`Derivation` field are taken from the keywords).
    name : str, optional
        Module name (default: the derivation's, or ``"oscillator"`` for an ODE).

    Returns
    -------
    types.ModuleType
        With ``H1..HN``, ``harmonic``, ``harmonic_orders``, ``amplitude``,
        ``convergence``, ``stable`` and the constants of a generated module; its
        source is in ``module.__source__``.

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
        der = Derivation(name=name or "oscillator", ode=obj, orders=orders, harmonics=harmonics, **derivation_kwargs)
    elif isinstance(obj, Derivation):
        if derivation_kwargs or name is not None:
            der = dataclasses.replace(obj, name=name or obj.name, **derivation_kwargs)
        else:
            der = obj
    else:
        raise CodegenError(f"`obj` must be a Derivation or a PolynomialODE; got {type(obj).__name__}")
    text = render_module(der)
    return load_source(text, der.name, f"<volterra_sym.generated {der.name} (in memory)>",
                       f"in-memory module for {der.name}")
