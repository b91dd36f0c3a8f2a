"""Generated numpy evaluators, one module per file in ``derivations/``.

The modules are build products of ``make derive`` and live in the top-level
``generated/`` folder of the repository. In a wheel they are copied here; in an
editable install (or a source checkout) this package's path is extended to that
folder, so ``from volterra_sym.generated import duffing`` works in both.
"""

from pathlib import Path as _Path



def _checkout_folder() -> _Path | None:
    """``generated/`` of the source checkout this package lives in: the nearest ancestor
    folder holding both ``pyproject.toml`` and ``generated/`` (None in an installed wheel)."""
    for folder in _Path(__file__).resolve().parents:
        if folder.name in ("site-packages", "dist-packages"):
            return None  # an installed package carries its modules itself
        if (folder / "pyproject.toml").is_file() and (folder / "generated").is_dir():
            return folder / "generated"
    return None


_checkout = _checkout_folder()
if _checkout is not None and str(_checkout) not in __path__:
    __path__.append(str(_checkout))
