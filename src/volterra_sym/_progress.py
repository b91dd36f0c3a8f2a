"""Progress bars for long derivations and sweeps: one switch for the whole package.

Every long-running loop in volterra_sym (high-order harmonic and kernel programs,
code generation, parameter sweeps) asks this module for its bar, so one setting
turns all of them on or off. Bars come from ``tqdm.auto`` (a widget in Jupyter, text
on a terminal), an optional dependency (``pip install 'volterra-sym[progress]'``).

The switch
----------
Each call site takes a ``progress=`` argument:

``progress=False``
    No bar, and nothing is printed, whatever the defaults.
``progress=True``
    A bar, shown at once. If tqdm is not installed this is the only case that says
    so: a :class:`ProgressWarning` is issued (once per process) and the work goes on
    without a bar -- a cosmetic feature never stops a derivation.
``progress=None`` (the default everywhere)
    Use the package default: :func:`set_progress` (or the :func:`progress_setting`
    context manager) if it was called, else the environment variable
    ``VOLTERRA_SYM_PROGRESS``, else ``"auto"``.

The package default is one of

``"auto"`` (the initial default)
    A bar if tqdm is installed, silently none if it is not; the bar appears only
    after :data:`AUTO_DELAY` seconds, so quick calls print nothing at all.
``True`` / ``"on"``
    As ``progress=True`` at every call site (a missing tqdm is reported).
``False`` / ``"off"``
    No bars anywhere (``VOLTERRA_SYM_PROGRESS=0`` in CI or batch jobs).

``VOLTERRA_SYM_PROGRESS`` accepts ``0/off/false/no``, ``1/on/true/yes`` and
``auto`` (case-insensitive); anything else raises :class:`ProgressError` the first
time a bar is requested.

Use
---
>>> from volterra_sym._progress import progress_bar, progress_iter
>>> with progress_bar(total=3, desc="points", progress=False) as bar:
...     for _ in range(3):
...         bar.update()
>>> [n for n in progress_iter(range(3), desc="orders", progress=False)]
[0, 1, 2]
"""

from __future__ import annotations

import contextlib
import os
import sys
import warnings
from typing import Any, Iterable, Iterator, TypeVar

from .errors import ProgressError

__all__ = ["ProgressWarning", "set_progress", "get_progress", "progress_setting", "progress_bar", "progress_iter"]

#: Environment variable giving the package default when :func:`set_progress` was not called.
ENV_VAR = "VOLTERRA_SYM_PROGRESS"
#: Seconds before an ``"auto"`` bar appears (quick work prints nothing).
AUTO_DELAY = 1.0

_ON = {"1", "on", "true", "yes"}
_OFF = {"0", "off", "false", "no"}
_UNSET = object()
_default: Any = _UNSET  # True, False, "auto" or _UNSET (then the environment decides)
_warned = False

T = TypeVar("T")


class ProgressWarning(UserWarning):
    """A progress bar was requested explicitly but tqdm is not installed."""


def _parse(value: object, name: str) -> bool | str:
    if value is True or value is False:
        return value
    if value is None:
        return "auto"
    if isinstance(value, str):
        low = value.strip().lower()
        if low in _ON:
            return True
        if low in _OFF:
            return False
        if low == "auto":
            return "auto"
    raise ProgressError(
        f"{name} must be True, False, None/'auto', 'on' or 'off' (or 1/0, yes/no); got {value!r}"
    )


def set_progress(value: bool | str | None) -> None:
    """Set the package default for ``progress=None`` call sites.

    Parameters
    ----------
    value : bool, {"auto", "on", "off"} or None
        ``True``/``"on"``: bars everywhere; ``False``/``"off"``: none, nothing
        printed; ``None``/``"auto"``: bars when tqdm is installed, after
        :data:`AUTO_DELAY` seconds. The environment variable is not consulted
        again until :func:`progress_setting` restores an unset default.

    Raises
    ------
    ProgressError
        ``value`` is not one of the accepted settings.
    """
    global _default
    _default = _parse(value, "`value`")


def get_progress() -> bool | str:
    """The package default now in force: ``True``, ``False`` or ``"auto"``.

    Raises
    ------
    ProgressError
        :data:`ENV_VAR` holds an unknown value (and :func:`set_progress` was not called).
    """
    if _default is not _UNSET:
        return _default
    env = os.environ.get(ENV_VAR)
    if env is None or env.strip() == "":
        return "auto"
    return _parse(env, f"the environment variable {ENV_VAR}")


@contextlib.contextmanager
def progress_setting(value: bool | str | None) -> Iterator[None]:
    """Context manager: :func:`set_progress` for the duration of a ``with`` block.

    >>> with progress_setting(False):
    ...     get_progress()
    False
    """
    global _default
    previous = _default
    set_progress(value)
    try:
        yield
    finally:
        _default = previous


def _tqdm():
    try:
        from tqdm.auto import tqdm
    except ImportError:
        return None
    return tqdm


def _resolve(progress: bool | str | None = None) -> tuple[bool, bool]:
    """Decide a call site's bar: ``(show, explicit)``.

    Parameters
    ----------
    progress : bool, str or None
        The call site's ``progress=`` argument (``None``: the package default).

    Returns
    -------
    show : bool
        Whether a bar is wanted (before checking that tqdm is installed).
    explicit : bool
        Whether it was asked for explicitly (``True`` here or as the default): then a
        missing tqdm is reported, and the bar shows without delay.

    Raises
    ------
    ProgressError
        ``progress`` (or the default) is not an accepted setting.
    """
    value = _parse(progress, "`progress`")
    if value == "auto" and progress is None:
        value = get_progress()
    if value == "auto":
        return True, False
    return bool(value), bool(value)


class _NullBar:
    """A do-nothing stand-in for a tqdm bar (``update``, ``close``, iteration, ``with``)."""

    def __init__(self, iterable: Iterable | None = None, total: int | None = None) -> None:
        self.iterable = iterable
        self.total = total
        self.n = 0

    def __iter__(self):
        return iter(() if self.iterable is None else self.iterable)

    def update(self, n: int = 1) -> None:
        """Count ``n`` more steps (kept in :attr:`n`, nothing shown)."""
        self.n += n

    def close(self) -> None:
        """Nothing to close."""

    def __enter__(self) -> "_NullBar":
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def progress_bar(
    iterable: Iterable | None = None,
    *,
    total: int | None = None,
    desc: str | None = None,
    unit: str = "it",
    progress: bool | str | None = None,
    **tqdm_kwargs: Any,
):
    """A ``tqdm.auto`` bar, or a null bar when bars are off or tqdm is missing.

    Parameters
    ----------
    iterable : iterable, optional
        Wrap it (iterate the returned bar); else use ``total`` and ``update()``.
    total : int, optional
        Number of steps (default ``len(iterable)`` when it has one).
    desc, unit : str
        Label and unit of the bar.
    progress : bool, str or None
        The switch (see the module docstring): ``False`` never prints.
    **tqdm_kwargs
        Passed to tqdm (``leave``, ``smoothing``, ``file``, ...). By default the bar
        writes to ``sys.stderr``, does not stay after it closes when it was shown
        automatically, and an ``"auto"`` bar waits :data:`AUTO_DELAY` seconds.

    Returns
    -------
    tqdm.auto.tqdm or a null bar
        Both support ``update``, ``close``, iteration and ``with``.

    Warns
    -----
    ProgressWarning
        ``progress=True`` (or the default ``"on"``) but tqdm is not installed; once
        per process.
    """
    global _warned
    show, explicit = _resolve(progress)
    if total is None and iterable is not None and hasattr(iterable, "__len__"):
        total = len(iterable)
    if not show:
        return _NullBar(iterable, total)
    tqdm = _tqdm()
    if tqdm is None:
        if explicit and not _warned:
            _warned = True
            warnings.warn(
                "a progress bar was requested (progress=True or VOLTERRA_SYM_PROGRESS=on) but tqdm is "
                "not installed: pip install 'volterra-sym[progress]' (or tqdm); continuing without a bar",
                ProgressWarning,
                stacklevel=2,
            )
        return _NullBar(iterable, total)
    kwargs = {"file": sys.stderr, "leave": explicit, "delay": 0.0 if explicit else AUTO_DELAY}
    kwargs.update(tqdm_kwargs)
    return tqdm(iterable, total=total, desc=desc, unit=unit, **kwargs)


def progress_iter(
    iterable: Iterable[T],
    *,
    desc: str | None = None,
    total: int | None = None,
    unit: str = "it",
    progress: bool | str | None = None,
    **tqdm_kwargs: Any,
) -> Iterator[T]:
    """Iterate ``iterable`` with a bar (see :func:`progress_bar`); closes it at the end.

    The shape to drop into a loop: ``for n in progress_iter(range(1, order + 1),
    desc="orders", progress=progress): ...``.
    """
    bar = progress_bar(iterable, total=total, desc=desc, unit=unit, progress=progress, **tqdm_kwargs)
    try:
        yield from bar
    finally:
        bar.close()
