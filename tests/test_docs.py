"""Every document the code cites is in the repository, with the section it names."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
CITATION = re.compile(r'(docs/\w+\.md),?\s+((?:"[^"]+"(?:,?\s+(?:and\s+)?)?)+)')


def headings(path: Path) -> list[str]:
    return [line.lstrip("#").strip() for line in path.read_text().splitlines() if line.startswith("#")]


def sources() -> list[Path]:
    return sorted([*(ROOT / "symnav").rglob("*.py"), *(ROOT / "tests").rglob("*.py")])


def test_every_cited_section_exists_in_the_cited_document():
    missing = []
    for source in sources():
        text = " ".join(source.read_text().split())
        for document, names in CITATION.findall(text):
            titles = headings(ROOT / document) if (ROOT / document).is_file() else []
            for name in re.findall(r'"([^"]+)"', names):
                if not any(title == name or title.startswith(f"{name} (") for title in titles):
                    missing.append(f"{source.relative_to(ROOT)}: {document}, {name!r}")
    assert missing == []


def test_the_code_cites_no_document_outside_the_repository():
    stale = [str(p.relative_to(ROOT)) for p in sources() if p.name != "test_docs.py" and
             re.search(r"design doc|(?<!docs/)reference\.md|\.\./shared", p.read_text(), re.IGNORECASE)]
    assert stale == []
