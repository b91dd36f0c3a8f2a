"""Link and asset check of the built site: every internal link, anchor and image resolves.

    .venv/bin/python docs/_tools/check_links.py build/docs

Parses every HTML page under the site folder and checks each ``href``/``src`` that
points inside the site (relative URLs): the target file exists and, for ``#anchor``
links, the target page defines that ``id``. External links (``http(s):``,
``mailto:``) are listed but not fetched (the build machines have no network).
Exit status 1 with one line per broken reference.
"""

from __future__ import annotations

import sys
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

EXTERNAL = ("http:", "https:", "mailto:", "data:", "javascript:")


class _Page(HTMLParser):
    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.refs: list[tuple[str, str]] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        for key, value in attrs:
            if key in ("id", "name") and value:
                self.ids.add(value)
            if value and ((key == "href" and tag in ("a", "link")) or (key == "src" and tag in ("img", "script"))):
                self.refs.append((tag, value))


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8", errors="replace"))
    return page


def check(site: Path) -> list[str]:
    """Broken internal references of the site under ``site``, one message each."""
    pages = {p.resolve(): _parse(p) for p in sorted(site.rglob("*.html"))}
    if not pages:
        return [f"{site}: no HTML pages (build the site first: make docs)"]
    broken = []
    for path, page in pages.items():
        for tag, ref in page.refs:
            if ref.startswith(EXTERNAL) or ref.startswith("//"):
                continue
            parts = urlsplit(ref)
            target = (path.parent / unquote(parts.path)).resolve() if parts.path else path
            if target.is_dir():
                target = target / "index.html"
            where = f"{path.relative_to(site.resolve())}: <{tag}> {ref}"
            if not target.is_file():
                broken.append(f"{where}: {target.name} does not exist")
            elif parts.fragment and target.suffix == ".html":
                ids = pages[target].ids if target in pages else _parse(target).ids
                if unquote(parts.fragment) not in ids:
                    broken.append(f"{where}: no anchor #{parts.fragment}")
    return broken


def main(argv: list[str]) -> int:
    site = Path(argv[1] if len(argv) > 1 else "build/docs")
    broken = check(site)
    for line in broken:
        print(line)
    n = len(list(site.rglob("*.html")))
    print(f"{n} pages checked: {len(broken)} broken internal link(s) or asset(s)")
    return 1 if broken else 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv))
