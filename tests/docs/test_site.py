"""The docs site: `mkdocs build --strict` passes, the API reference covers `genie_inr.__all__`, and no page
mentions an issue number or a superseded run."""

from __future__ import annotations

import importlib.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

import genie_inr

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
API = DOCS / "reference" / "api"


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> tuple[subprocess.CompletedProcess[str], Path]:
    """Build the site once, strictly, into a temporary folder (the notebooks are executed, as in CI)."""
    out = tmp_path_factory.mktemp("site")
    import torch

    # The notebooks' kernels take this worker's thread count, so two workers do not oversubscribe two cores.
    env = dict(os.environ, NO_MKDOCS_2_WARNING="1", OMP_NUM_THREADS=str(torch.get_num_threads()), MPLBACKEND="Agg")
    build = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(out)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    return build, out


def test_mkdocs_build_strict_passes_without_a_warning(site):
    build, out = site
    log = build.stdout + build.stderr
    assert build.returncode == 0, log[-4000:]
    assert not re.findall(r"^(?:WARNING|ERROR)\b.*$", log, re.M), log[-4000:]
    assert (out / "index.html").is_file()
    cli = (out / "reference" / "cli" / "index.html").read_text(encoding="utf-8")
    for command in ("fit", "mesh", "modes", "edit", "view", "study compare", "study enrichment"):
        assert f"genie-inr {command}</code>" in cli, command  # generated from the parser at build time


def api_hook():
    spec = importlib.util.spec_from_file_location("api_reference", DOCS / "hooks" / "api_reference.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_api_pages_claim_every_public_name_once():
    by_page = api_hook().names_by_page()
    listed = [name for names in by_page.values() for name in names]
    assert sorted(listed) == sorted(genie_inr.__all__)  # each name on exactly one page
    assert set(by_page) == {p.name for p in API.glob("*.md")}  # every page has its marker
    assert all(by_page.values())


def test_every_public_name_has_an_api_reference_entry(site):
    build, out = site
    rendered = "".join(p.read_text(encoding="utf-8") for p in (out / "reference" / "api").rglob("index.html"))
    missing = [name for name in genie_inr.__all__ if f'id="genie_inr.{name}"' not in rendered]
    assert not missing, missing


ISSUE_NUMBER = re.compile(
    r"\b(?:issues?|pull requests?|PRs?)\s*#?\s*\d+\b"  # issue 12, issue #12, issues 12, PR 7
    r"|(?<![\w&#/])#\d{1,5}\b"  # (#12), see #12; not &#123; or page.md#12 or a colour such as #123456
    r"|github\.com/[\w.-]+/[\w.-]+/(?:issues|pull)/\d+",
    re.I,
)
SUPERSEDED_RUN = re.compile(
    r"\b(?:third|fourth|fifth) (?:quiet |idle |loaded )?run\b"  # "On quiet cores, third run"
    r"|\b(?:second|third|fourth|fifth|final) (?:quiet|idle|loaded) run\b"
    r"|\b(?:second|third|fourth) pass\b"
    r"|\bquiet[0-9]\b"  # file names of numbered reruns
    r"|\b(?:this|that|the) session\b",
    re.I,
)


def pages() -> list[Path]:
    return [ROOT / "README.md", *sorted(DOCS.rglob("*.md")), *sorted(DOCS.rglob("*.ipynb"))]


@pytest.mark.parametrize(
    ("text", "flagged"),
    [
        ("see issue 12", True),
        ("Issue #14's acceptance", True),
        ("fixed in (#12)", True),
        ("issues 12 and 14", True),
        ("PR 7", True),
        ("https://github.com/o/r/issues/3", True),
        ("the #12 regression", True),
        ("an issue with 12 cores", False),
        ("colour #1f77b4 and #123456", False),
        ("[link](benchmarks.md#the-editor)", False),
        ("&#123; escaped", False),
        ("12 issues", False),
    ],
)
def test_issue_number_pattern(text, flagged):
    assert bool(ISSUE_NUMBER.search(text)) is flagged


def test_no_page_mentions_an_issue_number():
    hits = [f"{p.relative_to(ROOT)}: {m.group(0)!r}" for p in pages() for m in ISSUE_NUMBER.finditer(p.read_text())]
    assert not hits, hits


@pytest.mark.parametrize(
    ("text", "flagged"),
    [
        ("On quiet cores, third run", True),
        ("the second pass", True),
        ("docs/viewer/x-quiet3.json", True),
        ("at the end of the session", True),
        ("a second `bash setup.sh` finds its stamp", False),
        ("a second run finds its stamp", False),
        ("the second quiet run", True),
        ("five alternating runs", False),
    ],
)
def test_superseded_run_pattern(text, flagged):
    assert bool(SUPERSEDED_RUN.search(text)) is flagged


def test_no_page_reads_as_a_log_of_superseded_runs():
    hits = [f"{p.relative_to(ROOT)}: {m.group(0)!r}" for p in pages() for m in SUPERSEDED_RUN.finditer(p.read_text())]
    assert not hits, hits


def test_readme_links_resolve_in_a_clone():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    links = [m.group(1) for m in re.finditer(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", readme) if "://" not in m.group(1)]
    assert links
    assert [link for link in links if not (ROOT / link).exists()] == []
