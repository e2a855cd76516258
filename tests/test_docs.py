"""The documentation holds together: every relative link of README.md and docs/*.md resolves
(the file, and the #anchor as GitHub renders a heading), the README stays a few screens with
its two commands on the first, and the generated blocks the pages quote are the reports."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from guided_exploration.config import stage_deps

ROOT = Path(__file__).resolve().parents[1]
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
COMMANDS = (
    "make repro   # creates .venv/, installs the pinned dependencies, runs `dvc repro` (data fetch included)",
    "make test    # creates .venv/ if needed, installs, runs the test suite on the real data",
)
FENCE = re.compile(r"^(```|~~~).*?^\1[^\n]*$", re.S | re.M)
LINK = re.compile(r"(?<!!)\[(?:[^\]\[]|\[[^\]]*\])*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
INLINE_CODE = re.compile(r"`[^`\n]*`")


def _prose(text: str) -> str:
    """The page without its fenced code blocks (a `# comment` in a shell block is no heading)."""
    return FENCE.sub("", text)


def github_anchor(heading: str) -> str:
    """The id GitHub gives a heading: the rendered text lower-cased, punctuation but hyphens and
    underscores dropped, spaces made hyphens (markup such as backticks and links rendered first)."""
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", heading)
    text = text.replace("`", "").replace("*", "")
    text = text.strip().lower()
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path: Path) -> set[str]:
    seen: dict[str, int] = {}
    out = set()
    for line in _prose(path.read_text()).splitlines():
        m = re.match(r"^(#{1,6})\s+(.*?)\s*#*\s*$", line)
        if not m:
            continue
        base = github_anchor(m.group(2))
        n = seen.get(base, 0)
        out.add(base if n == 0 else f"{base}-{n}")
        seen[base] = n + 1
    return out


def links(path: Path) -> list[str]:
    prose = INLINE_CODE.sub("", _prose(path.read_text()))
    return [m.group(1) for m in LINK.finditer(prose)]


def test_the_anchor_rule_on_known_headings():
    assert github_anchor("The paper's claims, checked") == "the-papers-claims-checked"
    assert github_anchor("What `make repro` produces, and where") == "what-make-repro-produces-and-where"
    assert github_anchor("Exp 2 classifier study: classifiers that learn (stage `classifiers`)") == (
        "exp-2-classifier-study-classifiers-that-learn-stage-classifiers"
    )
    assert github_anchor("Parquet schemas (`data/processed/<dataset>/`)") == "parquet-schemas-dataprocesseddataset"


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_every_relative_link_resolves(page):
    assert links(page) or page.name != "README.md", "the README links to nothing"
    broken = []
    for target in links(page):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target):  # http:, https:, mailto: ...
            continue
        file, _, anchor = target.partition("#")
        dest = (page.parent / file).resolve() if file else page
        if not dest.exists():
            broken.append(f"{target}: no file {dest.relative_to(ROOT) if dest.is_relative_to(ROOT) else dest}")
            continue
        if anchor and dest.suffix == ".md" and anchor not in anchors(dest):
            broken.append(f"{target}: no heading #{anchor} in {dest.relative_to(ROOT)}")
    assert not broken, "\n".join(broken)


def test_a_broken_link_is_caught(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("# Title\n\n[ok](#title) [bad](#nothing) [gone](missing.md)\n\n```\n[in code](nowhere.md)\n```\n")
    assert links(page) == ["#title", "#nothing", "missing.md"]
    assert anchors(page) == {"title"}


def test_the_readme_is_a_few_screens_with_the_two_commands_first():
    lines = (ROOT / "README.md").read_text().splitlines()
    assert len(lines) <= 250, f"README.md has {len(lines)} lines (at most 250)"
    first = lines[:40]
    for command in COMMANDS:
        assert command in first, f"not in the README's first 40 lines: {command}"


def test_every_docs_page_is_linked_from_the_readme():
    linked = {t.partition("#")[0] for t in links(ROOT / "README.md")}
    pages = {f"docs/{p.name}" for p in (ROOT / "docs").glob("*.md")}
    assert pages <= linked, sorted(pages - linked)


def test_the_beyond_page_quotes_the_generated_beyond_tables():
    """docs/beyond.md's tables are reports/exp2/beyond.md as stage beyond wrote it."""
    page = (ROOT / "docs" / "beyond.md").read_text()
    block = re.search(r"<!-- beyond:begin -->\n(.*?)<!-- beyond:end -->", page, re.S)
    assert block, "docs/beyond.md has no beyond block"
    assert block.group(1) == (ROOT / "reports" / "exp2" / "beyond.md").read_text()


def test_every_module_path_the_project_names_exists():
    """A path into the package named in the docs, the config or the code (``src/guided_exploration/...``)
    points at a module or package that exists."""
    pattern = re.compile(r"(?:src/)?guided_exploration/[A-Za-z0-9_/]+(?:\.py)?")
    sources = [ROOT / "README.md", *stage_deps.pipeline_files(ROOT), ROOT / "Makefile"]
    sources += [*(ROOT / "docs").glob("*.md")]
    sources += [*(ROOT / "conf").rglob("*.yaml"), *(ROOT / "src").rglob("*.py"), *(ROOT / "stages").glob("*.py")]
    missing = set()
    for path in sources:
        for found in pattern.findall(path.read_text()):
            target = ROOT / "src" / found.removeprefix("src/").rstrip("/")
            if not target.exists():
                missing.add(f"{path.relative_to(ROOT)}: {found}")
    assert not missing, sorted(missing)
