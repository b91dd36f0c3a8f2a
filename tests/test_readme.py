"""The README's examples, and those of the docs pages that carry them, run as doctests.

(So neither can drift from the code; the ``{doctest}`` blocks of ``docs/getting_started.md`` run in
``make docs``.)
"""

from __future__ import annotations

import doctest
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
#: Docs pages whose ``>>>`` examples run here, with the least number of examples each holds.
DOC_PAGES = {"docs/systems.md": 3, "docs/rich_forcing.md": 3, "docs/balance.md": 6}
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def test_readme_examples():
    result = doctest.testfile(str(README), module_relative=False, optionflags=FLAGS)
    assert result.attempted >= 8
    assert result.failed == 0


@pytest.mark.parametrize(("page", "least"), sorted(DOC_PAGES.items()))
def test_docs_page_examples(page, least):
    result = doctest.testfile(str(ROOT / page), module_relative=False, optionflags=FLAGS)
    assert result.attempted >= least
    assert result.failed == 0


def test_readme_shows_the_two_commands_first():
    text = README.read_text()
    first_block = text.split("```")[1]
    assert "make derive" in first_block and "make test" in first_block


def test_readme_links_resolve():
    """Every relative link of the README names a file of the repository."""
    targets = re.findall(r"\]\(([^)#]+)\)", README.read_text())
    assert targets
    missing = [t for t in targets if "://" not in t and not (ROOT / t).exists()]
    assert missing == []
