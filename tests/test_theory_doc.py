"""docs/theory.md is what docstrings, comments and docs cite for equations and reference values: every citation
must name a section that exists, and nothing may point at a theory file outside the repository."""
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
THEORY = ROOT / "docs" / "theory.md"


def _sections():
    return [m.group(1).strip() for m in re.finditer(r"^#{2,4} (.+)$", THEORY.read_text(encoding="utf-8"), re.M)]


def _cited_files():
    for sub in ("homog", "meanfield", "studies", "benchmarks", "tests", "docs"):
        yield from (p for p in (ROOT / sub).rglob("*") if p.suffix in (".py", ".md", ".toml"))
    yield ROOT / "README.md"


def test_every_section_citation_names_an_existing_section():
    # longest heading first, so "Rigid isoviscous" is not read as a shorter heading that is its prefix
    sections = sorted(_sections(), key=len, reverse=True)
    assert {"Reciprocity", "Asymptotes", "Stripes", "Percolation", "Conventions"} <= set(sections)
    bad, n = [], 0
    for path in _cited_files():
        for line_no, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            for m in re.finditer(r"docs/theory\.md,? §", line):
                n += 1
                rest = line[m.end():]
                if not any(rest.startswith(s) for s in sections):
                    bad.append(f"{path.relative_to(ROOT)}:{line_no}: §{rest[:40]}")
    assert n >= 20, n  # the code cites the theory by section in some 30 places; a regex gone wrong finds none
    assert not bad, bad


def test_markdown_anchors_into_the_theory_exist():
    # GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens
    anchors = {re.sub(r"[^\w\- ]", "", s.lower()).replace(" ", "-") for s in _sections()}
    bad = []
    for path in _cited_files():
        for a in re.findall(r"theory\.md#([\w\-]+)", path.read_text(encoding="utf-8")):
            if a not in anchors:
                bad.append(f"{path.relative_to(ROOT)}: #{a}")
    assert not bad, bad


def test_no_citation_of_the_external_theory_file():
    hits = [f"{p.relative_to(ROOT)}" for p in _cited_files()
            if p != Path(__file__) and "THEORY.md" in p.read_text(encoding="utf-8")]
    assert not hits, hits
