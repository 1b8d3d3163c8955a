"""The self-contained HTML report of ``symnav reproduce``: its markup, and how a real browser renders it."""

from __future__ import annotations

import base64
import io
import re
from html.parser import HTMLParser

import imageio.v3 as iio
import numpy as np
import pytest
from browser_helpers import not_blank
from matplotlib.figure import Figure

from symnav.experiments.report import EN_DASH, Image, Section, Table, render_report, write_report


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80, bbox_inches="tight")
    return buf.getvalue()


def line_plot_png() -> bytes:
    fig = Figure(figsize=(6, 3.5))
    ax = fig.add_subplot()
    t = np.arange(0, 1001, 25)
    for k, (name, rate) in enumerate([("fbe", 0.004), ("s-ans", 0.006), ("frontier", 0.005)]):
        ax.plot(t, (70 + 10 * k) * (1 - np.exp(-rate * t)), label=name)
    ax.set_xlabel("step")
    ax.set_ylabel("area seen (m2)")
    ax.legend()
    return _png(fig)


def map_png() -> bytes:
    fig = Figure(figsize=(4, 4))
    ax = fig.add_subplot()
    yy, xx = np.mgrid[0:64, 0:64]
    ax.imshow(np.sin(xx / 6.0) * np.cos(yy / 9.0), origin="lower", cmap="viridis")
    ax.set_title("map")
    return _png(fig)


def benchmark_sections() -> tuple[str, list[Section]]:
    """A tiny synthetic benchmark: two tables, two matplotlib figures, a command and some awkward characters."""
    areas = Table(
        title="Area seen at T=1000 (m2) <mean & std>",
        columns=["split", "policy", "mean", "std", "episodes"],
        rows=[
            ["mp3d/test", "fbe", 71.94, 1.83, 250],
            ["mp3d/test", "s-ans", 88.26, None, 250],
            ["procedural-small/test", "frontier", 101.9, 1.1, 250],
        ],
        note="Five seeds; <std> is the sample standard deviation & ddof = 1.",
    )
    speed = Table(
        title="Speed",
        columns=["benchmark", "steps/s"],
        rows=[["simulator", 812.345], ["mapper", "n/a"]],
        fmt="{:.0f}",
    )
    sections = [
        Section(
            title="Results <S-ANS & baselines>",
            text="The learned policies against the baselines.\n\nA second paragraph with <b>not bold</b> & more.",
            tables=[areas],
            images=[Image("Map of the agent", map_png(), caption="The map <as seen> & the path.")],
        ),
        Section(
            title="Speed",
            tables=[speed],
            images=[Image("Area seen over time", line_plot_png(), caption="Mean over episodes."),
                    Image("Map again", map_png())],
            columns=2,
            code="symnav reproduce --out runs/paper\nmapper:\n  map_size: 961  # <default> & more",
        ),
    ]
    return 'Paper <experiments> & "reproduction"', sections


class _Collector(HTMLParser):
    """Tags with their attributes, and the text inside <th>/<td>."""

    def __init__(self) -> None:
        super().__init__()
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.tables: list[dict] = []
        self._part: str | None = None
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append((tag, a))
        if tag == "table":
            self.tables.append({"class": a.get("class"), "head": [], "body": []})
        elif tag in ("thead", "tbody"):
            self._part = tag
        elif tag == "tr" and self._part == "tbody":
            self.tables[-1]["body"].append([])
        elif tag in ("th", "td"):
            self._cell = []

    def handle_endtag(self, tag):
        if tag in ("th", "td") and self._cell is not None:
            text = "".join(self._cell)
            if self._part == "thead":
                self.tables[-1]["head"].append(text)
            else:
                self.tables[-1]["body"][-1].append(text)
            self._cell = None
        elif tag in ("thead", "tbody"):
            self._part = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


def test_report_html_is_escaped_self_contained_and_embeds_the_pngs(tmp_path):
    title, sections = benchmark_sections()
    path = write_report(tmp_path / "sub" / "report.html", title, sections, subtitle="Synthetic <benchmark>")
    assert path == tmp_path / "sub" / "report.html"
    page = path.read_text(encoding="utf-8")
    assert page == render_report(title, sections, subtitle="Synthetic <benchmark>")
    assert page.startswith("<!DOCTYPE html>")
    assert [p.name for p in path.parent.iterdir()] == ["report.html"]  # no temporary file left behind
    assert path.stat().st_mode & 0o777 == 0o644

    # Everything escaped: the raw characters of titles, text, notes, captions and code never appear as markup.
    assert "<title>Paper &lt;experiments&gt; &amp; &quot;reproduction&quot;</title>" in page
    assert "Results &lt;S-ANS &amp; baselines&gt;" in page
    assert "&lt;b&gt;not bold&lt;/b&gt; &amp; more." in page
    assert "<b>" not in page and "<experiments>" not in page and "<default>" not in page
    assert "Synthetic &lt;benchmark&gt;" in page
    assert "map_size: 961  # &lt;default&gt; &amp; more" in page
    assert page.count("<p>") == 2  # the two blank-line separated paragraphs

    # No external resources at all.
    low = page.lower()
    for needle in ('src="http', "src='http", "<link", "<script", "url(", "@import", "//fonts."):
        assert needle not in low, needle
    assert not re.search(r'(src|href)="(?!data:|#)', page)

    parsed = _Collector()
    parsed.feed(page)
    ids = [a["id"] for _, a in parsed.tags if "id" in a]
    assert len(ids) == len(set(ids))
    section_ids = [a["id"] for tag, a in parsed.tags if tag == "section"]
    assert section_ids == ["results-s-ans-baselines", "speed"]
    toc = [a["href"] for tag, a in parsed.tags if tag == "a"]
    assert toc == [f"#{s}" for s in section_ids]

    # Tables: class "results", header cells and rows as given; floats through fmt, None as an en dash.
    assert [t["class"] for t in parsed.tables] == ["results", "results"]
    areas, speed = parsed.tables
    assert areas["head"] == sections[0].tables[0].columns
    assert areas["body"] == [
        ["mp3d/test", "fbe", "71.9", "1.8", "250"],
        ["mp3d/test", "s-ans", "88.3", EN_DASH, "250"],
        ["procedural-small/test", "frontier", "101.9", "1.1", "250"],
    ]
    assert speed["head"] == ["benchmark", "steps/s"]
    assert speed["body"] == [["simulator", "812"], ["mapper", "n/a"]]
    assert page.count("<thead>") == 2 and page.count("<tbody>") == 2

    # Images: data URIs that decode to exactly the PNG bytes given, with the title as alt text.
    imgs = [a for tag, a in parsed.tags if tag == "img"]
    given = [im for s in sections for im in s.images]
    assert len(imgs) == len(given) == 3
    for img, image in zip(imgs, given, strict=True):
        prefix = "data:image/png;base64,"
        assert img["src"].startswith(prefix)
        assert base64.b64decode(img["src"][len(prefix) :], validate=True) == image.png
        assert img["alt"] == image.title


def test_table_as_markdown_escapes_bars_and_keeps_the_note():
    table = Table("Area <m2>", ["policy", "a|b"], [["s-ans", 71.94], ["fbe", None]], note="mean ± std")
    assert table.markdown().splitlines() == [
        "**Area <m2>**", "", "| policy | a\\|b |", "|---|---|", "| s-ans | 71.9 |", f"| fbe | {EN_DASH} |", "",
        "mean ± std",
    ]


def test_report_rejects_ragged_rows_and_non_png():
    with pytest.raises(ValueError, match="row 1 has 1 cells"):
        Table("t", ["a", "b"], [[1, 2], [3]])
    with pytest.raises(ValueError, match="not PNG"):
        Image("x", b"GIF89a...")
    with pytest.raises(ValueError, match="columns is 0"):
        Section("s", columns=0)


def test_report_renders_in_headless_chromium(tmp_path, chromium_driver):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    title, sections = benchmark_sections()
    path = write_report(tmp_path / "report.html", title, sections, subtitle="Synthetic benchmark")
    driver = chromium_driver
    driver.get(path.resolve().as_uri())
    assert driver.title == title  # the escaped <title> reads back as the original text

    # Every table renders with its header cells and its rows.
    tables = [t for s in sections for t in s.tables]
    dom_tables = driver.find_elements(By.CSS_SELECTOR, "table.results")
    assert len(dom_tables) == len(tables)
    for el, table in zip(dom_tables, tables, strict=True):
        heads = el.find_elements(By.CSS_SELECTOR, "thead th")
        assert [h.text for h in heads] == table.columns
        rows = el.find_elements(By.CSS_SELECTOR, "tbody tr")
        assert len(rows) == len(table.rows)
        for row, given in zip(rows, table.rows, strict=True):
            assert len(row.find_elements(By.TAG_NAME, "td")) == len(given)
        assert el.size["width"] > 0 and el.size["height"] > 0
    assert [s.get_attribute("id") for s in driver.find_elements(By.CSS_SELECTOR, "section")] == [
        "results-s-ans-baselines",
        "speed",
    ]

    # Every image is decoded by the browser, at the PNG's own size.
    WebDriverWait(driver, 60).until(
        lambda d: d.execute_script("return Array.from(document.images).every(i => i.complete)")
    )
    states = driver.execute_script(
        "return Array.from(document.images).map(i => [i.complete, i.naturalWidth, i.naturalHeight]);"
    )
    images = [im for s in sections for im in s.images]
    assert len(states) == len(images)
    for (complete, width, height), image in zip(states, images, strict=True):
        png_h, png_w = iio.imread(image.png).shape[:2]
        assert complete and width > 0 and (width, height) == (png_w, png_h)

    # A section of two columns shows its two figures side by side, each within half the page.
    first, second = driver.find_elements(By.CSS_SELECTOR, "section#speed figure")
    assert first.location["y"] == second.location["y"] and second.location["x"] > first.location["x"]
    assert first.size["width"] + second.size["width"] <= driver.find_element(By.TAG_NAME, "main").size["width"]

    # Nothing was fetched from anywhere but the page itself and its data URIs.
    fetched = driver.execute_script("return performance.getEntriesByType('resource').map(e => e.name);")
    assert all(name.startswith("data:") for name in fetched), fetched

    # The page is not blank: text, zebra rows and a colour map give many colours and plenty of non-white pixels.
    not_blank(driver.get_screenshot_as_png(), min_colours=200, min_ink=0.02)
    for el in driver.find_elements(By.CSS_SELECTOR, "img.figure"):
        driver.execute_script("arguments[0].scrollIntoView();", el)
        not_blank(el.screenshot_as_png, min_colours=50, min_ink=0.05)
