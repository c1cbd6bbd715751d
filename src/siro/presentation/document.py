"""A small document model rendered to Markdown and to self-contained HTML.

A report is a list of sections of blocks (paragraphs, tables, figures); the same
content is written as ``report.md`` (figures linked) and ``report.html`` (figures and
animations embedded as base64, so the page opens offline).
"""

from __future__ import annotations

import base64
import html
import pathlib
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Paragraph:
    text: str


@dataclass(frozen=True)
class Table:
    headers: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""


@dataclass(frozen=True)
class Figure:
    """An image (PNG or GIF) stored beside the report; ``path`` is relative to it."""

    path: str
    caption: str
    data: str = ""  # the netCDF file holding the figure's data, relative to the report


Block = Paragraph | Table | Figure


@dataclass(frozen=True)
class Section:
    title: str
    blocks: tuple[Block, ...] = field(default_factory=tuple)


@dataclass(frozen=True)
class Document:
    title: str
    subtitle: str
    sections: tuple[Section, ...]


def _md_cell(text: str) -> str:
    return text.replace("|", "\\|").replace("\n", " ")


def to_markdown(document: Document) -> str:
    """Markdown with figures as relative links."""
    lines = [f"# {document.title}", "", document.subtitle, ""]
    for number, section in enumerate(document.sections, start=1):
        lines += [f"## {number}. {section.title}", ""]
        for block in section.blocks:
            if isinstance(block, Paragraph):
                lines += [block.text, ""]
            elif isinstance(block, Table):
                if block.caption:
                    lines += [f"*{block.caption}*", ""]
                lines.append("| " + " | ".join(_md_cell(h) for h in block.headers) + " |")
                lines.append("|" + "---|" * len(block.headers))
                lines += ["| " + " | ".join(_md_cell(c) for c in row) + " |" for row in block.rows]
                lines.append("")
            else:
                lines += [f"![{block.caption}]({block.path})", "", f"*{block.caption}*"
                          + (f" Data: `{block.data}`." if block.data else ""), ""]
    return "\n".join(lines)


_STYLE = """
body { font-family: system-ui, sans-serif; max-width: 1100px; margin: 2em auto; padding: 0 1em;
       color: #222; line-height: 1.45; }
h1 { margin-bottom: 0.2em; } .subtitle { color: #555; margin-top: 0; }
table { border-collapse: collapse; margin: 1em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.3em 0.6em; vertical-align: top; text-align: left; }
th { background: #f2f2f2; } td.yes { background: #e6f4e6; } td.no { background: #fbe4e4; }
td.partly { background: #fff4d6; }
figure { margin: 1.5em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption { color: #444; font-size: 0.9em; } code { background: #f5f5f5; padding: 0 0.2em; }
"""

_MIME = {".png": "image/png", ".gif": "image/gif"}


def _html_cell(text: str, header: bool = False) -> str:
    tag = "th" if header else "td"
    css = f' class="{text}"' if text in ("yes", "no", "partly") and not header else ""
    return f"<{tag}{css}>{html.escape(text)}</{tag}>"


def to_html(document: Document, base: pathlib.Path) -> str:
    """A single HTML page; images under ``base`` are embedded as data URIs."""
    parts = [
        "<!DOCTYPE html>", '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{html.escape(document.title)}</title><style>{_STYLE}</style></head><body>",
        f"<h1>{html.escape(document.title)}</h1>", f'<p class="subtitle">{html.escape(document.subtitle)}</p>',
    ]
    for number, section in enumerate(document.sections, start=1):
        parts.append(f"<h2>{number}. {html.escape(section.title)}</h2>")
        for block in section.blocks:
            if isinstance(block, Paragraph):
                parts.append(f"<p>{html.escape(block.text)}</p>")
            elif isinstance(block, Table):
                caption = f"<caption>{html.escape(block.caption)}</caption>" if block.caption else ""
                head = "".join(_html_cell(h, header=True) for h in block.headers)
                body = "".join("<tr>" + "".join(_html_cell(c) for c in row) + "</tr>" for row in block.rows)
                parts.append(f"<table>{caption}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>")
            else:
                image = base / block.path
                encoded = base64.b64encode(image.read_bytes()).decode("ascii")
                note = f" Data: <code>{html.escape(block.data)}</code>." if block.data else ""
                parts.append(
                    f'<figure><img alt="{html.escape(block.caption)}" '
                    f'src="data:{_MIME[image.suffix.lower()]};base64,{encoded}">'
                    f"<figcaption>{html.escape(block.caption)}{note}</figcaption></figure>"
                )
    parts.append("</body></html>")
    return "\n".join(parts)
