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


def test_architecture_lists_the_stages_in_import_order():
    """No module imports, when it is imported, a stage that docs/architecture.md lists below its own (a function
    may import a later stage when it runs, as robot/bench.py times the env's episode loop)."""
    import ast

    block = (ROOT / "docs" / "architecture.md").read_text().split("```")[1]
    order = [name.strip().removesuffix("/").removesuffix(".py") for line in block.splitlines()[1:]
             for name in line.split("  ")[0].split(",") if name.strip()]
    rank = {name: k for k, name in enumerate(order)}
    assert {"world", "sim", "mapping", "planning", "nn", "policy", "env", "rl", "eval", "experiments",
            "cli"} <= set(rank)
    upward = []
    for path in (ROOT / "symnav").rglob("*.py"):
        stage = path.relative_to(ROOT / "symnav").parts[0].removesuffix(".py")
        for node in ast.parse(path.read_text()).body:
            names = [node.module or ""] if isinstance(node, ast.ImportFrom) else \
                [a.name for a in node.names] if isinstance(node, ast.Import) else []
            for name in names:
                parts = [*name.split("."), ""]
                if parts[0] == "symnav" and stage in rank and rank.get(parts[1], -1) > rank[stage]:
                    upward.append(f"{path.relative_to(ROOT)} imports {name}")
    assert upward == []
