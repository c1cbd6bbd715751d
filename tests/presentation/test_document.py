"""The report document renders to Markdown and to self-contained HTML."""

from __future__ import annotations

import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from siro.presentation.document import (
    Document,
    Figure,
    Paragraph,
    Section,
    Table,
    to_html,
    to_markdown,
)


def _document(tmp_path):
    figure, axis = plt.subplots()
    axis.plot([0, 1], [0, 1])
    figure.savefig(tmp_path / "line.png")
    plt.close(figure)
    return Document("Title", "sub", (Section("One", (
        Paragraph("a < b & c"),
        Table(("claim", "agreement"), (("x | y", "yes"), ("z", "no"))),
        Figure("line.png", "a line", data="data/line.nc"),
    )),))


def test_html_embeds_images_and_links_nothing_external(tmp_path):
    page = to_html(_document(tmp_path), tmp_path)
    assert "data:image/png;base64," in page
    assert not re.search(r'(src|href)="(?!data:)', page)
    assert "a &lt; b &amp; c" in page
    assert '<td class="yes">yes</td>' in page and '<td class="no">no</td>' in page


def test_markdown_links_figures_and_escapes_table_bars(tmp_path):
    text = to_markdown(_document(tmp_path))
    assert "![a line](line.png)" in text
    assert "x \\| y" in text
    assert "## 1. One" in text and "`data/line.nc`" in text
