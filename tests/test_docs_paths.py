"""The README and docs/ cite only files that exist, and keep their lines readable."""

import re
from pathlib import Path

import pytest

from conftest import ROOT

DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
TOP = ("platform", "components", "conf", "sweeps", "bench", "tests", "docker", "docs", "hrl_platform")
PATH = re.compile(rf"^(?:\.\./)?(?:{'|'.join(TOP)})/[\w./*-]*$")
LINKED_FILE = re.compile(r"^[\w-]+\.\w+$")  # a file beside the doc, as a link or image target


def cited_paths(text: str) -> set[str]:
    """Repository paths in code spans, code blocks and link targets: `bench/results/x.json`, [x](../bench/y.png), a glob
    `bench/results/local_budget_*/`; `file.py:function` and `file.py::test` cite the file. A bare file name
    (`table.md`, an output's name) counts only as a link target."""
    blocks = re.findall(r"(?ms)^```[^\n]*\n(.*?)^```", text)  # commands: their paths count too
    inline = re.sub(r"(?ms)^```.*?^```", "", text)
    spans = [token for span in [*blocks, *re.findall(r"`([^`]+)`", inline)] for token in span.split()]
    links = re.findall(r"\]\(([^)\s]+)\)", text)
    found = set()
    for token, linked in [*((t, False) for t in spans), *((t, True) for t in links)]:
        token = re.split(r"::?(?=[A-Za-z_])", token.lstrip("(").rstrip(".,;:)'\""))[0]
        if "<" in token or "$" in token or token.startswith("http"):
            continue
        if PATH.match(token) or (linked and LINKED_FILE.match(token)):
            found.add(token)
    return found


def exists(path: str, doc: Path) -> bool:
    bases = [doc.parent, ROOT] if doc.parent != ROOT else [ROOT]
    return any(list(base.glob(path.rstrip("/"))) if "*" in path else (base / path).exists() for base in bases)


@pytest.mark.parametrize("doc", DOCS, ids=lambda doc: doc.name)
def test_every_cited_file_exists(doc):
    missing = sorted(path for path in cited_paths(doc.read_text()) if not exists(path, doc))
    assert not missing, f"{doc.relative_to(ROOT)} cites files that do not exist: {missing}"


@pytest.mark.parametrize("doc", DOCS, ids=lambda doc: doc.name)
def test_no_line_is_longer_than_120_characters(doc):
    long = [number for number, line in enumerate(doc.read_text().splitlines(), 1) if len(line) > 120]
    assert not long, f"{doc.relative_to(ROOT)}: lines longer than 120 characters: {long}"


def test_the_path_parser_finds_what_a_doc_cites():
    text = "`bench/results/a.json`, [plot](../bench/b.png), `x.py:main`, `tests/t.py::test_x`, `runs/<k>/`"
    assert cited_paths(text) == {"bench/results/a.json", "../bench/b.png", "tests/t.py"}
    assert not exists("bench/results/no_such_file.json", ROOT / "README.md")


def test_the_readme_is_a_guide():
    assert len((ROOT / "README.md").read_text().splitlines()) <= 150
