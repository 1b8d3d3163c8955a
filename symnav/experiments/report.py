"""The report of ``symnav reproduce`` (issue: paper experiments): one self-contained HTML page.

``write_report(path, title, sections)`` renders typed ``Section``s, each with plain-text paragraphs, ``Table``s, PNG
``Image``s and a preformatted ``code`` block (the exact command, the YAML), into one HTML5 file with no external
resources: the CSS is inline and every image is a base64 ``data:`` URI, so the file can be mailed or archived alone.
Every string is HTML-escaped. Hooks for tests and styling: each section is ``<section id=SLUG class="section">``, each
table ``<table class="results">`` with a ``<thead>`` and a ``<tbody>``, each image ``<img class="figure">`` inside a
``<figure>``, and the table of contents is ``<nav id="toc">``. The file is written atomically.
"""

from __future__ import annotations

import base64
import html
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from symnav.io import atomic_write

Cell = str | float | int | None

EN_DASH = "\u2013"
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


@dataclass
class Table:
    """A table of results; str cells are shown as given, floats through ``fmt``, None (and NaN) as an en dash."""

    title: str
    columns: list[str]
    rows: list[list[Cell]]
    note: str = ""
    fmt: str = "{:.1f}"

    def __post_init__(self) -> None:
        for k, row in enumerate(self.rows):
            if len(row) != len(self.columns):
                raise ValueError(
                    f"table '{self.title}': row {k} has {len(row)} cells but there are {len(self.columns)} columns"
                )

    def markdown(self) -> str:
        """The table as GitHub Markdown: its title in bold, the header, the rows and its note (for a README)."""
        def row(cells: list[str]) -> str:
            return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

        lines = [f"**{self.title}**", "", row(self.columns), "|" + "---|" * len(self.columns)]
        lines += [row([self.format_cell(v) for v in values]) for values in self.rows]
        return "\n".join(lines + (["", self.note] if self.note else []))

    def format_cell(self, value: Cell) -> str:
        if value is None:
            return EN_DASH
        if isinstance(value, str):
            return value
        if isinstance(value, bool):
            return str(value)
        if isinstance(value, int):
            return str(value)
        if isinstance(value, float):
            return EN_DASH if math.isnan(value) else self.fmt.format(value)
        return str(value)


@dataclass
class Image:
    """A PNG figure, embedded in the page as a data URI; ``title`` is also its alt text."""

    title: str
    png: bytes
    caption: str = ""

    def __post_init__(self) -> None:
        if not bytes(self.png).startswith(PNG_SIGNATURE):
            raise ValueError(f"image '{self.title}': not PNG data (the report embeds PNG only)")

    def data_uri(self) -> str:
        return "data:image/png;base64," + base64.b64encode(bytes(self.png)).decode("ascii")


@dataclass
class Section:
    """One part of the report: ``text`` is plain text (paragraphs separated by blank lines), ``images`` are laid
    out ``columns`` to a row, ``code`` is shown verbatim in a preformatted block."""

    title: str
    text: str = ""
    tables: list[Table] = field(default_factory=list)
    images: list[Image] = field(default_factory=list)
    code: str = ""
    columns: int = 1

    def __post_init__(self) -> None:
        if self.columns < 1:
            raise ValueError(f"section '{self.title}': columns is {self.columns}, not a positive number")


CSS = """
:root { color-scheme: light; }
body { font-family: system-ui, -apple-system, "Segoe UI", Roboto, "Helvetica Neue", Arial, sans-serif;
  color: #1d2330; background: #fff; line-height: 1.5; margin: 0 auto; max-width: 60rem; padding: 1.5rem 1.25rem 4rem; }
header { border-bottom: 2px solid #d5dae3; margin-bottom: 1.5rem; }
h1 { font-size: 1.8rem; margin: 0 0 .25rem; }
.subtitle { color: #5a6375; margin: 0 0 1rem; }
h2 { font-size: 1.35rem; margin: 2.25rem 0 .75rem; padding-bottom: .2rem; border-bottom: 1px solid #e3e7ee; }
h3 { font-size: 1.05rem; margin: 1.25rem 0 .5rem; }
nav#toc { background: #f6f8fb; border: 1px solid #e3e7ee; border-radius: 6px; padding: .75rem 1.25rem; }
nav#toc h2 { font-size: 1rem; margin: 0 0 .35rem; border: 0; padding: 0; }
nav#toc ol { margin: 0; padding-left: 1.25rem; }
a { color: #1f5fbf; text-decoration: none; }
a:hover { text-decoration: underline; }
.table-wrap { overflow-x: auto; }
table.results { border-collapse: collapse; margin: .25rem 0 .5rem; font-size: .92rem; }
table.results caption { caption-side: top; text-align: left; font-weight: 600; padding-bottom: .35rem; }
table.results th, table.results td { padding: .3rem .7rem; border-bottom: 1px solid #e3e7ee; text-align: left; }
table.results thead th { background: #eef1f6; border-bottom: 2px solid #c9d0dc; }
table.results tbody tr:nth-child(even) { background: #f7f9fc; }
table.results td.num { text-align: right; font-variant-numeric: tabular-nums; }
.note { color: #5a6375; font-size: .88rem; margin: 0 0 1rem; }
figure { margin: 1rem 0 1.5rem; }
.gallery { display: grid; gap: 0 1rem; }
.gallery figure img.figure { width: 100%; }
figure img.figure { display: block; max-width: 100%; height: auto; border: 1px solid #e3e7ee; }
figcaption { color: #5a6375; font-size: .9rem; margin-top: .35rem; }
figcaption strong { color: #1d2330; }
pre.code { background: #f6f8fb; border: 1px solid #e3e7ee; border-radius: 6px; padding: .75rem 1rem;
  overflow-x: auto; font-size: .85rem; line-height: 1.4; }
"""


def slugify(text: str) -> str:
    """A lower-case id made of ``[a-z0-9-]`` (``section`` when nothing is left)."""
    slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return slug or "section"


def _unique_slugs(titles: list[str]) -> list[str]:
    seen: set[str] = set()
    slugs = []
    for title in titles:
        base = slug = slugify(title)
        k = 2
        while slug in seen or slug == "toc":
            slug = f"{base}-{k}"
            k += 1
        seen.add(slug)
        slugs.append(slug)
    return slugs


def _esc(text: str) -> str:
    return html.escape(str(text), quote=True)


def _paragraphs(text: str, css_class: str = "") -> list[str]:
    attr = f' class="{css_class}"' if css_class else ""
    paras = [p.strip() for p in re.split(r"\n\s*\n", text) if p.strip()]
    return [f"<p{attr}>{_esc(p)}</p>" for p in paras]


def _render_table(table: Table, table_id: str) -> list[str]:
    out = ['<div class="table-wrap">', f'<table class="results" id="{table_id}">']
    if table.title:
        out.append(f"<caption>{_esc(table.title)}</caption>")
    out.append("<thead><tr>" + "".join(f'<th scope="col">{_esc(c)}</th>' for c in table.columns) + "</tr></thead>")
    out.append("<tbody>")
    for row in table.rows:
        cells = []
        for value in row:
            numeric = isinstance(value, int | float) and not isinstance(value, bool)
            cls = ' class="num"' if numeric else ""
            cells.append(f"<td{cls}>{_esc(table.format_cell(value))}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    out.append("</tbody>")
    out.append("</table>")
    out.append("</div>")
    if table.note:
        out += _paragraphs(table.note, "note")
    return out


def _render_image(image: Image, image_id: str) -> list[str]:
    out = [
        f'<figure id="{image_id}">',
        f'<img class="figure" src="{image.data_uri()}" alt="{_esc(image.title)}">',
    ]
    caption = f"<strong>{_esc(image.title)}</strong>"
    if image.caption:
        caption += " " + _esc(image.caption)
    out.append(f"<figcaption>{caption}</figcaption>")
    out.append("</figure>")
    return out


def render_report(title: str, sections: list[Section], subtitle: str = "") -> str:
    """The report as an HTML5 string (what ``write_report`` writes)."""
    slugs = _unique_slugs([s.title for s in sections])
    out = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        '<meta name="viewport" content="width=device-width, initial-scale=1">',
        f"<title>{_esc(title)}</title>",
        f"<style>{CSS}</style>",
        "</head>",
        "<body>",
        "<header>",
        f"<h1>{_esc(title)}</h1>",
    ]
    if subtitle:
        out.append(f'<p class="subtitle">{_esc(subtitle)}</p>')
    out.append("</header>")
    if sections:
        out.append('<nav id="toc"><h2>Contents</h2><ol>')
        out += [f'<li><a href="#{slug}">{_esc(s.title)}</a></li>' for s, slug in zip(sections, slugs, strict=True)]
        out.append("</ol></nav>")
    out.append("<main>")
    for section, slug in zip(sections, slugs, strict=True):
        out.append(f'<section id="{slug}" class="section">')
        out.append(f"<h2>{_esc(section.title)}</h2>")
        out += _paragraphs(section.text)
        for k, table in enumerate(section.tables, start=1):
            out += _render_table(table, f"{slug}-table-{k}")
        if section.images:
            grid = f"grid-template-columns: repeat({section.columns}, minmax(0, 1fr))"
            out.append(f'<div class="gallery" style="{grid}">')
            for k, image in enumerate(section.images, start=1):
                out += _render_image(image, f"{slug}-figure-{k}")
            out.append("</div>")
        if section.code:
            out.append(f'<pre class="code"><code>{_esc(section.code.rstrip())}</code></pre>')
        out.append("</section>")
    out += ["</main>", "</body>", "</html>", ""]
    return "\n".join(out)


def write_report(path: str | Path, title: str, sections: list[Section], subtitle: str = "") -> Path:
    """Write the report to ``path`` (an ``.html`` file; its folder is created) atomically; return the path.

    The file is made world-readable (0644) like any page meant to be shared, not left at the temporary file's 0600.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    data = render_report(title, sections, subtitle).encode("utf-8")

    def write(tmp: Path) -> None:
        tmp.write_bytes(data)
        tmp.chmod(0o644)

    return atomic_write(path, write)
