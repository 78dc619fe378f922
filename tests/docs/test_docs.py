"""The documentation stays true to the code: docs/spec.md is the generator's output, every
relative link points to a file, every ``docs/<name>.md §Section`` citation names a heading,
and docs/mcap.md's channel table is ``signals.CHANNELS``."""

from __future__ import annotations

import importlib.util
import re
import sys
from pathlib import Path

import diffobs.core.signals as signals
import pytest
from diffobs.core.sim.observers import OBSERVERS

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"
README = ROOT / "README.md"
README_MAX_CHARS = 12_000

# Where code and docs may cite a section; generated and installed trees are not ours.
SKIPPED_DIRS = {".git", ".venv", "runs", "build", "node_modules", "__pycache__", ".hypothesis"}
CITING_SUFFIXES = {".py", ".md", ".yaml", ".mjs", ".html", ".toml", ".json"}

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")
FENCE = re.compile(r"^(```|~~~).*?^\1", re.M | re.S)
CITATION = re.compile(r"§")
CITED_DOC = re.compile(r"([\w-]+\.md)(?:\]\([^)]*\))?\s*$")


def markdown_files() -> list[Path]:
    return [README, *sorted(DOCS.glob("*.md"))]


def without_code_blocks(text: str) -> str:
    return FENCE.sub("", text)


def headings(path: Path) -> list[str]:
    """The titles of a Markdown file's headings, backticks removed, longest first."""
    text = without_code_blocks(path.read_text(encoding="utf-8"))
    titles = [
        line.lstrip("#").strip().replace("`", "")
        for line in text.splitlines()
        if re.match(r"#{1,6} ", line)
    ]
    return sorted(titles, key=len, reverse=True)


def load_generator():
    spec = importlib.util.spec_from_file_location("gen_spec", DOCS / "gen_spec.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def test_spec_md_is_the_generators_output():
    expected = load_generator().render()
    current = (DOCS / "spec.md").read_text(encoding="utf-8")
    assert current == expected, "docs/spec.md is stale: run python docs/gen_spec.py --write"


@pytest.mark.parametrize("path", markdown_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_point_to_files(path):
    text = without_code_blocks(path.read_text(encoding="utf-8"))
    missing = []
    for target in LINK.findall(text):
        if re.match(r"[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue  # a URL, or an anchor in the same page
        file = target.split("#", 1)[0]
        if not (path.parent / file).exists():
            missing.append(target)
    assert not missing, f"{path.relative_to(ROOT)} links to missing files: {missing}"


def citing_files() -> list[Path]:
    out = []
    for path in ROOT.rglob("*"):
        parts = set(path.relative_to(ROOT).parts)
        if parts & SKIPPED_DIRS or any(p.endswith(".egg-info") for p in parts):
            continue
        if path.is_file() and (path.suffix in CITING_SUFFIXES or path.name == "Makefile"):
            out.append(path)
    return sorted(out)


def test_section_citations_name_headings():
    """``docs/design.md §Plant`` (in code) and ``design.md §Plant`` or a bare
    ``§Plant`` (in docs, meaning the page itself) must start with one of that page's
    headings, so a renamed section cannot leave its citations behind."""
    titles = {path.name: headings(path) for path in DOCS.glob("*.md")}
    stale = []
    for path in citing_files():
        text = path.read_text(encoding="utf-8", errors="replace")
        if path.suffix == ".md":
            text = without_code_blocks(text)
        for match in CITATION.finditer(text):
            cited = CITED_DOC.search(text[max(0, match.start() - 120) : match.start()])
            if cited is not None and cited.group(1) in titles:
                page = cited.group(1)
            elif path.parent == DOCS and path.suffix == ".md" and text[match.end()].isalpha():
                page = path.name  # a bare §Name in a page cites the page itself
            else:
                continue  # not a citation of docs/ (another document's §2, say)
            if page == "README.md":
                continue
            rest = text[match.end() : match.end() + 200]
            if not any(rest.startswith(title) for title in titles[page]):
                line = text.count("\n", 0, match.start()) + 1
                stale.append(f"{path.relative_to(ROOT)}:{line}: {page} §{rest[:30]!r}")
    assert not stale, "citations of sections that do not exist:\n" + "\n".join(stale)


def test_design_md_headings_are_unique():
    titles = headings(DOCS / "design.md")
    assert len(titles) == len(set(titles)), titles


def _channel_rows(section: str) -> dict[str, list[str]]:
    """``topic → [field, ...]`` from the table under ``## section`` of docs/mcap.md."""
    text = (DOCS / "mcap.md").read_text(encoding="utf-8")
    body = text.split(f"\n## {section}\n", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in body.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) >= 2 and re.fullmatch(r"`/[^`]+`", cells[0]):
            rows[cells[0].strip("`")] = re.findall(r"`([^`]+)`", cells[1])
    return rows


def test_mcap_md_channels_are_the_contract():
    expected = {topic: [f for f, _ in fields] for topic, fields in signals.CHANNELS.items()}
    assert _channel_rows("Channels") == expected


@pytest.mark.parametrize("kind", sorted(OBSERVERS))
def test_mcap_md_names_each_observers_fields(kind):
    """docs/mcap.md lists, for each observer that leaves fields out, what its channels carry."""
    text = " ".join((DOCS / "mcap.md").read_text(encoding="utf-8").split())
    absent = OBSERVERS[kind].absent
    phrases = []
    for topic in signals.CHANNELS:
        if topic == signals.SMOOTHED_TOPIC:  # a Kalman filter's alone, every field
            continue
        fields = [f for f, _ in signals.channel_fields(topic, absent)]
        if len(fields) < len(signals.CHANNELS[topic]):
            phrases.append(f"`{topic}` is " + ", ".join(f"`{f}`" for f in fields))
    if phrases:
        phrase = f"`{kind}`: " + "; ".join(phrases)
        assert phrase in text, phrase


def test_readme_is_short():
    length = len(README.read_text(encoding="utf-8"))
    assert length <= README_MAX_CHARS, f"README.md has {length} characters"
