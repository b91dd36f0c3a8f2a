"""Sphinx configuration of the volterra_sym documentation site (``make docs``).

The site is built from these pages, the docstrings of the public API (autodoc +
autosummary + numpydoc), the jupytext notebooks in ``../notebooks`` and the gallery
pages in ``gallery/`` (both executed by myst-nb at build time), and the output of
``make paper`` (``build/paper``: figures and the verdict table). Warnings are errors
(``sphinx-build -W``), so a broken reference or a docstring that does not parse fails
the build.
"""

from __future__ import annotations

import os
import re
import shutil
from pathlib import Path

import volterra_sym

ROOT = Path(__file__).resolve().parents[1]
DOCS = Path(__file__).resolve().parent
PAPER_OUT = ROOT / "build" / "paper"

project = "volterra_sym"
author = "the volterra_sym developers"
copyright = "2026, the volterra_sym developers"
release = version = volterra_sym.__version__

extensions = [
    "sphinx.ext.autodoc",
    "sphinx.ext.autosummary",
    "sphinx.ext.doctest",
    "sphinx.ext.mathjax",
    "numpydoc",
    "myst_nb",
]

# -- sources -------------------------------------------------------------------------
source_suffix = {".rst": "restructuredtext", ".md": "myst-nb", ".py": "myst-nb"}
nb_custom_formats = {".py": ["jupytext.reads", {"fmt": "py:percent"}]}
exclude_patterns = ["_build", "_tools", "conf.py", "paper_results/*.md", "**.ipynb_checkpoints"]
myst_enable_extensions = ["dollarmath", "amsmath", "colon_fence"]
myst_heading_anchors = 3

# -- notebooks: executed at every html build, any error fails it; the doctest build (which
#    runs only the ``{doctest}`` blocks) does not execute them a second time (:func:`setup`)
nb_execution_mode = "force"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

# -- doctests: the ``{doctest}`` blocks of the pages (docstring examples are not re-run here)
doctest_test_doctest_blocks = ""

# -- API reference: the public face only ------------------------------------------------
autosummary_generate = True
autosummary_imported_members = True
autodoc_typehints = "none"
autodoc_default_options = {"members": True, "inherited-members": False}
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_xref_param_type = False
numpydoc_validation_checks: set[str] = set()

nitpicky = False
suppress_warnings = ["mystnb.unknown_mime_type"]

html_theme = "furo"
html_title = "volterra_sym"

# -- math: MathJax 2 served from the site itself (the package jupyter-server-mathjax ships it),
#    so formulas render offline and the site needs no CDN
import jupyter_server_mathjax  # noqa: E402

html_static_path = ["_static", str(Path(jupyter_server_mathjax.__file__).parent / "static")]
mathjax_path = "MathJax.js?config=TeX-AMS-MML_HTMLorMML-full"
mathjax2_config = {"tex2jax": {"inlineMath": [["\\(", "\\)"]], "displayMath": [["\\[", "\\]"]],
                               "processEscapes": True}, "CommonHTML": {"linebreaks": {"automatic": True}}}
myst_update_mathjax = False


def _copy_notebooks() -> None:
    """The notebooks of ``../notebooks`` as gallery sources (copies, ignored by git)."""
    target = DOCS / "gallery" / "notebooks"
    target.mkdir(exist_ok=True)
    for src in sorted((ROOT / "notebooks").glob("[0-9]*.py")):
        dst = target / src.name
        if not dst.exists() or dst.read_bytes() != src.read_bytes():
            shutil.copyfile(src, dst)


def _copy_paper() -> None:
    """``make paper``'s figures and report into ``paper/_build`` (copies, ignored by git)."""
    target = DOCS / "paper_results"
    target.mkdir(exist_ok=True)
    if not (PAPER_OUT / "report.md").is_file():
        raise RuntimeError(f"{PAPER_OUT / 'report.md'} is missing: run `make paper` before `make docs`")
    for src in sorted(PAPER_OUT.glob("*.png")):
        shutil.copyfile(src, target / src.name)
    # the report is included from docs/paper.md: its figure links become relative to that page
    report = (PAPER_OUT / "report.md").read_text(encoding="utf-8")
    report = re.sub(r"\]\(([\w.-]+\.png)\)", r"](paper_results/\1)", report)
    (target / "report.md").write_text(report, encoding="utf-8")


_copy_notebooks()
_copy_paper()


def _execute_once(app) -> None:
    """The doctest builder reads the pages without executing the notebooks (the html build did).

    Unexecuted cells carry no kernel language, so their highlighting warning is moot there; the
    doctests print no progress bars.
    """
    if app.builder.name == "doctest":
        app.config.nb_execution_mode = "off"
        app.config.suppress_warnings = [*app.config.suppress_warnings, "myst-nb.lexer"]
        os.environ["VOLTERRA_SYM_PROGRESS"] = "0"


def setup(app):
    app.connect("builder-inited", _execute_once, priority=400)  # before myst-nb reads its configuration
    return {"parallel_read_safe": True}
