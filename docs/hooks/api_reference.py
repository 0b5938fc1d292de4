"""mkdocs hook: the API reference pages list every name of ``genie_inr.__all__``, read at build time.

Each page under ``docs/reference/api/`` holds a marker ``<!-- api: genie_inr.shapes genie_inr.sampling -->``;
this hook replaces it with one mkdocstrings directive (``::: genie_inr.NAME``) per public name that the root
package re-exports from those subpackages, in the order of its imports (``genie_inr/__init__.py``). The marker
``<!-- api: the rest -->`` takes every public name no other page claims, and ``<!-- api-table -->`` writes the
table of names per page. A name added to, renamed in or removed from ``__all__`` changes the reference with it.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src"
API_DIR = ROOT / "docs" / "reference" / "api"
MARKER = re.compile(r"<!-- api: (?P<modules>[^>]*?) -->")
TABLE = "<!-- api-table -->"
REST = "the rest"
#: The pages in the order of the data flow (and of the site's navigation); a page not listed comes last.
ORDER = (
    "shapes-and-sampling.md",
    "models-and-training.md",
    "checkpoints.md",
    "gram-and-modes.md",
    "edits.md",
    "meshes-metrics-pictures.md",
    "design-space.md",
    "index.md",
)


def public_names() -> dict[str, str]:
    """Return {public name: the subpackage it is re-exported from}, in the order of ``genie_inr/__init__.py``."""
    if str(SRC) not in sys.path:
        sys.path.insert(0, str(SRC))
    import genie_inr
    from genie_inr.lazy_exports import exported_names

    exported = {name: module for name, (module, _) in exported_names("genie_inr", genie_inr.__file__).items()}
    names = {name: exported.get(name, "genie_inr") for name in exported if name in genie_inr.__all__}
    names.update({name: "genie_inr" for name in genie_inr.__all__ if name not in names})
    return names


def page_markers() -> dict[str, list[str]]:
    """Return {page file name: the subpackages its marker claims} for every API page."""
    pages = {}
    rank = {name: i for i, name in enumerate(ORDER)}
    for page in sorted(API_DIR.glob("*.md"), key=lambda p: (rank.get(p.name, len(ORDER)), p.name)):
        match = MARKER.search(page.read_text(encoding="utf-8"))
        if match:
            pages[page.name] = match.group("modules").split()
    return pages


def names_by_page() -> dict[str, list[str]]:
    """Return {page file name: its public names}; the page marked ``the rest`` gets every unclaimed name."""
    names = public_names()
    markers = page_markers()
    claimed = {module for modules in markers.values() if " ".join(modules) != REST for module in modules}
    result = {}
    for page, modules in markers.items():
        if " ".join(modules) == REST:
            result[page] = [name for name, module in names.items() if module not in claimed]
        else:
            result[page] = [name for name, module in names.items() if module in modules]
    return result


def _titles() -> dict[str, str]:
    return {
        p.name: p.read_text(encoding="utf-8").splitlines()[0].lstrip("# ").strip() for p in sorted(API_DIR.glob("*.md"))
    }


def on_page_markdown(markdown: str, page, config, files) -> str:
    if not page.file.src_uri.startswith("reference/api/"):
        return markdown
    by_page = names_by_page()
    name = Path(page.file.src_uri).name
    if MARKER.search(markdown):
        directives = "\n\n".join(f"::: genie_inr.{n}" for n in by_page.get(name, []))
        markdown = MARKER.sub(lambda _: directives, markdown)
    if TABLE in markdown:
        titles = _titles()
        rows = ["| page | names |", "| --- | --- |"]
        for other, names in by_page.items():
            link = "this page" if other == name else f"[{titles[other]}]({other})"
            rows.append(f"| {link} | {', '.join(f'`{n}`' for n in names)} |")
        markdown = markdown.replace(TABLE, "\n".join(rows))
    return markdown
