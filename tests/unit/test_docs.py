"""The documentation resolves inside the repository.

- Every "MODEL.md section N" (and "X.md section N" for any page of docs/) cited in the code,
  the docs, the README, the tests, the examples or the benchmarks names a numbered heading of
  that page.
- Every relative link in docs/ and README.md points at a file of the repository.
- No file points outside the repository for the model's description.
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DOCS = ROOT / "docs"

# where citations may stand
CITING_DIRS = ("src", "docs", "tests", "examples", "benchmarks")
CITING_SUFFIXES = {".py", ".md", ".yaml", ".yml", ".json", ".txt"}

# "MODEL.md section 4", "docs/LUMPED_MODEL.md section 5", "MODEL.md sections 1, 2, 3 and 5",
# "MODEL.md section 4's"
NUM = r"\d+(?:\.\d+)*(?!\.\d)"
CITATION = re.compile(
    rf"(?<![A-Za-z0-9_])(?:docs/)?(?P<page>[A-Z][A-Z0-9_]*\.md)(?:'s)?\s+sections?\s+"
    rf"(?P<nums>{NUM}(?:(?:\s*,\s*(?:and\s+)?|\s+and\s+){NUM})*)"
)
HEADING = re.compile(r"^#{1,6}\s+(\d+(?:\.\d+)*)\.?\s", re.M)
LINK = re.compile(r"!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+\"[^\"]*\")?\s*\)")


def _citing_files() -> list[Path]:
    files = [ROOT / "README.md"]
    for d in CITING_DIRS:
        files += [p for p in sorted((ROOT / d).rglob("*")) if p.is_file() and p.suffix in CITING_SUFFIXES]
    return [p for p in files if "__pycache__" not in p.parts]


def _flatten(text: str) -> str:
    """Join wrapped lines (docstrings, '#' comments, Markdown) so a citation reads as one line."""
    return re.sub(r"[ \t]*\n[ \t]*(?:#+[ \t]*)?", " ", text)


def _citations() -> list[tuple[str, str, str]]:
    """(file, page, section number) for every section citation in the repository."""
    out = []
    for path in _citing_files():
        for m in CITATION.finditer(_flatten(path.read_text(errors="replace"))):
            for num in re.findall(NUM, m["nums"]):
                out.append((str(path.relative_to(ROOT)), m["page"], num))
    return out


def _headings(page: str) -> set[str]:
    path = DOCS / page
    return set(HEADING.findall(path.read_text())) if path.is_file() else set()


def test_model_md_has_the_seven_sections() -> None:
    assert {"1", "2", "3", "4", "5", "6", "7"} <= _headings("MODEL.md")


def test_citations_are_found() -> None:
    # the scan itself works: the code cites MODEL.md's sections in many places
    cited = [c for c in _citations() if c[1] == "MODEL.md"]
    assert len(cited) > 50
    assert {n for _, _, n in cited} >= {"1", "2", "4", "5", "6"}


def test_every_section_citation_resolves() -> None:
    missing = [f"{where}: {page} section {num}" for where, page, num in _citations() if num not in _headings(page)]
    assert not missing, "citations of a section that docs/ does not hold:\n" + "\n".join(sorted(set(missing)))


def _markdown_files() -> list[Path]:
    return [ROOT / "README.md", *sorted(DOCS.rglob("*.md"))]


@pytest.mark.parametrize("path", _markdown_files(), ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(path: Path) -> None:
    bad = []
    for target in LINK.findall(path.read_text()):
        if re.match(r"^[a-z][a-z0-9+.-]*:", target) or target.startswith("#"):
            continue  # a URL, mailto: or an anchor on the same page
        file_part = target.split("#", 1)[0]
        resolved = (path.parent / file_part).resolve()
        if not resolved.is_relative_to(ROOT) or not resolved.exists():
            bad.append(target)
    assert not bad, f"{path.relative_to(ROOT)}: links that do not resolve inside the repository: {bad}"


def test_nothing_points_outside_the_repository() -> None:
    needles = ["../" + "shared", "shared/" + "MODEL", "shared/" + "seed", "seed/" + "000_"]
    hits = [
        str(p.relative_to(ROOT))
        for p in [*_citing_files(), *sorted((ROOT / ".ci").glob("*"))]
        if p.is_file() and any(n in p.read_text(errors="replace") for n in needles)
    ]
    assert not hits, f"files that refer outside the repository: {hits}"


# ---------------------------------------------------------------- installation

#: the optional extra each command needs beyond the default install (pyproject.toml)
EXTRA_OF_COMMAND = {
    "train": "surrogate",
    "query": "surrogate",
    "field": "surrogate",
    "evaluate": "surrogate",
    "sweep": "sweep",
}


def _bash_blocks(text: str) -> list[str]:
    return re.findall(r"```bash\n(.*?)```", text, re.S)


def test_readme_first_command_installs_what_the_tour_uses() -> None:
    blocks = _bash_blocks((ROOT / "README.md").read_text())
    install = blocks[0]
    m = re.search(r"pip install -e (?:\"|')?\.(?:\[([a-z,]+)\])?", install)
    assert m, f"the README's first command installs no chuteline: {install!r}"
    extras = set((m[1] or "").split(","))
    if "all" in extras or "dev" in extras:
        return
    used = {
        EXTRA_OF_COMMAND[c]
        for b in blocks[2:]
        for c in re.findall(r"^chuteline (\w+)", b, re.M)
        if c in EXTRA_OF_COMMAND
    }
    assert used, "the tour uses no command that needs an extra: this test lost its purpose"
    assert used <= extras, f"the README's tour needs the extras {sorted(used - extras)} its first command omits"


def test_ci_runs_the_readme_test_command_verbatim() -> None:
    second = _bash_blocks((ROOT / "README.md").read_text())[1].strip()
    assert second in (ROOT / ".ci" / "run").read_text()


# ---------------------------------------------------------------- the product speaks of itself

#: words about how the project was made, not about the software
HISTORY_WORDS = re.compile(r"\bsessions?\b|\bissues?\s+#?\d+|previous calibration|for the record", re.I)
#: pages whose wording is reviewed on their own
WORDING_REVIEWED_SEPARATELY: set[str] = set()


def test_no_project_history_in_the_product() -> None:
    files = [ROOT / "README.md"]
    for d in ("src", "docs", "examples", "benchmarks"):
        files += [p for p in sorted((ROOT / d).rglob("*")) if p.is_file() and p.suffix in CITING_SUFFIXES]
    hits = []
    for p in files:
        rel = str(p.relative_to(ROOT))
        if rel in WORDING_REVIEWED_SEPARATELY or "__pycache__" in p.parts or ".egg-info" in rel:
            continue
        for n, line in enumerate(p.read_text(errors="replace").splitlines(), start=1):
            if HISTORY_WORDS.search(line):
                hits.append(f"{rel}:{n}: {line.strip()[:100]}")
    assert not hits, "wording about how the project was made:\n" + "\n".join(hits)
