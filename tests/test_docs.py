"""Every document that the code, the README and docs/ cite is in the repository, with the section it names; the
reference (README, docs/, docstrings) carries no history; the API reference builds."""

import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
# a document and its sections: docs/X.md and a heading in quotes (or a NOTES.md beside results, results/NAME/NOTES.md)
CITATION = re.compile(r'((?:docs/\w+|results/[\w-]+/NOTES)\.md),?\s+((?:"[^"]+"(?:,?\s+(?:and\s+)?)?)+)')
# the same in Markdown: the document may be a link ([docs/X.md](docs/X.md)) or a page beside the citing one (X.md)
MD_CITATION = re.compile(r'\[?((?:docs/)?\w+\.md|results/[\w-]+/NOTES\.md)\]?(?:\([^)\s]*\))?,?\s+'
                         r'((?:"[^"]+"(?:,?\s+(?:and\s+)?)?)+)')


def headings(path: Path) -> list[str]:
    return [line.lstrip("#").strip() for line in path.read_text().splitlines() if line.startswith("#")]


def sources() -> list[Path]:
    """The package, the tests, the scripts and the examples (their shell scripts too)."""
    scripts = [p for folder in ("scripts", "examples") for p in (ROOT / folder).iterdir() if p.suffix in (".py", ".sh")]
    return sorted([*(ROOT / "symnav").rglob("*.py"), *(ROOT / "tests").rglob("*.py"), *scripts])


def missing_sections(source: Path, citation: re.Pattern) -> list[str]:
    """The sections that ``source`` cites and its documents (from the root, or beside ``source``) lack."""
    missing = []
    for document, names in citation.findall(" ".join(source.read_text().split())):
        path = ROOT / document if (ROOT / document).is_file() else source.parent / document
        titles = headings(path) if path.is_file() else []
        for name in re.findall(r'"([^"]+)"', names):
            if not any(title == name or title.startswith(f"{name} (") for title in titles):
                missing.append(f"{source.relative_to(ROOT)}: {document}, {name!r}")
    return missing


def test_every_cited_section_exists_in_the_cited_document():
    assert [m for source in sources() for m in missing_sections(source, CITATION)] == []


def test_every_section_the_readme_and_the_docs_cite_exists():
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    assert [m for page in pages for m in missing_sections(page, MD_CITATION)] == []


def test_the_code_cites_no_document_outside_the_repository():
    stale = [str(p.relative_to(ROOT)) for p in sources() if p.name != "test_docs.py" and
             re.search(r"design doc|(?<!docs/)reference\.md|\.\./shared", p.read_text(), re.IGNORECASE)]
    assert stale == []


def symnav_imports() -> dict[str, set[str]]:
    """Every module's imports of symnav modules, at the top, inside functions or under ``TYPE_CHECKING``; ``from
    package import module`` imports both."""
    import ast

    paths = list((ROOT / "symnav").rglob("*.py"))
    modules = {".".join(p.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__") for p in paths}
    imports = {}
    for path in paths:
        module = ".".join(path.relative_to(ROOT).with_suffix("").parts).removesuffix(".__init__")
        names = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom):
                assert node.level == 0, f"{module} imports relatively; name the module in full"
                names.add(node.module or "")
                names.update(f"{node.module}.{a.name}" for a in node.names if f"{node.module}.{a.name}" in modules)
            elif isinstance(node, ast.Import):
                names.update(a.name for a in node.names)
        imports[module] = {name for name in names if name.split(".")[0] == "symnav"}
    return imports


def test_architecture_lists_the_stages_in_import_order():
    """No module imports a stage that docs/architecture.md lists below its own, inside a function or not."""
    block = (ROOT / "docs" / "architecture.md").read_text().split("```")[1]
    order = [name.strip().removesuffix("/").removesuffix(".py") for line in block.splitlines()[1:]
             for name in line.split("  ")[0].split(",") if name.strip()]
    rank = {name: k for k, name in enumerate(order)}
    assert {"world", "sim", "mapping", "planning", "nn", "policy", "env", "rl", "eval", "experiments",
            "cli"} <= set(rank)
    upward = []
    for module, names in symnav_imports().items():
        stage = [*module.split("."), ""][1]
        for name in names:
            parts = [*name.split("."), ""]
            if stage in rank and rank.get(parts[1], -1) > rank[stage]:
                upward.append(f"{module} imports {name}")
    assert upward == []


def test_no_modules_import_each_other_in_a_circle():
    """Counting imports inside functions and under ``TYPE_CHECKING`` (a package's ``__init__`` is its name)."""
    import networkx as nx

    graph = nx.DiGraph([(module, name) for module, names in symnav_imports().items() for name in names])
    assert sorted(sorted(cycle) for cycle in nx.simple_cycles(graph)) == []


HISTORY = {
    "a date": re.compile(r"\b\d{4}-\d{2}-\d{2}\b"),
    "a hex hash": re.compile(r"\b(?=[0-9a-f]*[a-f])(?=[0-9a-f]*\d)[0-9a-f]{7,40}\b"),
    "an issue number": re.compile(r"\bissues? #?\d+", re.IGNORECASE),
    "a session number": re.compile(r"\bsessions?[- ]\d+", re.IGNORECASE),
}


def reference_texts() -> list[tuple[str, str]]:
    """The README, docs/ and every docstring of the package, the scripts and the examples: what a user reads as
    reference (history goes to CHANGELOG.md or a NOTES.md beside its results)."""
    import ast

    texts = [(str(p.relative_to(ROOT)), p.read_text()) for p in [ROOT / "README.md", *sorted(ROOT.glob("docs/*.md"))]]
    for path in sorted([*(ROOT / "symnav").rglob("*.py"), *(ROOT / "scripts").glob("*.py"),
                        *(ROOT / "examples").glob("*.py")]):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
                doc = ast.get_docstring(node, clean=False)
                if doc:
                    texts.append((f"{path.relative_to(ROOT)}:{getattr(node, 'lineno', 1)}", doc))
    return texts


def test_the_readme_the_docs_and_the_docstrings_carry_no_history():
    found = [f"{where}: {what} {match.group(0)!r}" for where, text in reference_texts()
             for what, pattern in HISTORY.items() for match in pattern.finditer(text)]
    assert found == []


def test_the_history_test_finds_what_it_looks_for():
    text = "measured on 2026-12-18 at commit 4a3c8f4 (issue 16, session 12; see d6a0d9d0...)"
    assert [what for what, pattern in HISTORY.items() if pattern.search(text)] == list(HISTORY)
    assert not any(p.search("2,000,000 steps over 1000000 cells, 90.3 +- 0.8%") for p in HISTORY.values())


def test_the_api_reference_builds_without_warnings_and_names_every_public_name(tmp_path):
    import importlib
    import shutil
    import subprocess
    import sys

    if shutil.which("mkdocs", path=str(Path(sys.executable).parent)) is None:
        pytest.skip("mkdocs is not installed (pip install -e '.[dev]')")
    done = subprocess.run([str(Path(sys.executable).parent / "mkdocs"), "build", "--strict", "--quiet",
                           "--site-dir", str(tmp_path / "site")], cwd=ROOT, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    page = (tmp_path / "site" / "api" / "index.html").read_text()
    missing = []
    for module in ("symnav", "symnav.policy", "symnav.env", "symnav.robot", "symnav.world"):
        for name in importlib.import_module(module).__all__:
            if f'id="{module}.{name}"' not in page and not re.search(rf'id="symnav\.[\w.]*\.{name}"', page):
                missing.append(f"{module}.{name}")
    assert missing == []
