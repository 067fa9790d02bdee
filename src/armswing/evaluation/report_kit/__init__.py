"""The report kit: one page template, one style sheet, tables, figures and Markdown for
every HTML report of armswing (``compare``, ``series-report``, ``sweep-report``).

A report is :func:`render_page`: a title, the **answer** (the section every report opens
with: its answer table first), then its other sections, in the Jinja2 template
``templates/page.html.j2`` with the style sheet ``templates/report.css``. The pieces
(:func:`table_html`, :func:`figure_html`, :func:`video_html`) are the macros of
``templates/parts.html.j2``; Markdown (the interpretation notes) is rendered by
markdown-it-py (CommonMark, raw HTML escaped, headings moved below the report's own).
Every text is escaped by Jinja2's autoescape; HTML already built is passed as
:class:`markupsafe.Markup`.
"""

from __future__ import annotations

import base64
import functools
import html
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import jinja2
from markdown_it import MarkdownIt
from markupsafe import Markup, escape

from armswing import __version__
from armswing.evaluation.intervals import NO_CLEAR_DIFFERENCE
from armswing.experiment.status import LABELS

if TYPE_CHECKING:
    from armswing.evaluation.tables import Table

TEMPLATES = Path(__file__).resolve().parent / "templates"
"""The template, the macros and the style sheet (shipped with the package)."""

Cell = str | float | int | Markup

FAILED_TEXTS = frozenset(label for status, label in LABELS.items() if status != "ok")
"""Cells that are a failed run's status (shown instead of its numbers)."""


@dataclass(frozen=True)
class Section:
    """One section of a page: its ``<h2>`` (empty: none), its HTML body, its anchor."""

    heading: str
    body: Markup
    id: str = ""


@functools.cache
def _environment() -> jinja2.Environment:
    return jinja2.Environment(
        loader=jinja2.FileSystemLoader(TEMPLATES),
        autoescape=True,
        undefined=jinja2.StrictUndefined,
        keep_trailing_newline=True,
    )


@functools.cache
def css() -> str:
    """The style sheet of every report."""
    return (TEMPLATES / "report.css").read_text(encoding="utf-8")


def _parts() -> object:
    return _environment().get_template("parts.html.j2").module


def text_html(text: str | Markup) -> Markup:
    """Text as HTML content: ``&``, ``<`` and ``>`` escaped (quotes need no escape outside
    an attribute, so the page's source reads as its text); Markup as it is."""
    if isinstance(text, Markup):
        return text
    return Markup(html.escape(str(text), quote=False))


def cell_text(cell: Cell, digits: int = 4) -> str | Markup:
    """A cell as text: a number with ``digits`` significant digits (``n/a`` if not finite)."""
    if isinstance(cell, str):  # Markup is a str: kept as it is
        return cell
    if isinstance(cell, int) and not isinstance(cell, bool):
        return str(cell)
    return f"{cell:.{digits}g}" if math.isfinite(cell) else "n/a"


def cell_class(text: str) -> str:
    """The style of a cell: ``no`` (a claim not reproduced), ``failed`` (a failed run's
    status, or a change not computed from one), ``unclear`` (no clear difference)."""
    plain = str(text).strip()
    if plain == "NO":
        return "no"
    if plain in FAILED_TEXTS or plain.startswith("n/a:") or plain.endswith(" failed"):
        return "failed"
    if plain.endswith(NO_CLEAR_DIFFERENCE):
        return "unclear"
    return ""


def table_html(
    columns: Sequence[str | Markup],
    rows: Iterable[Sequence[Cell]],
    *,
    caption: str = "",
    table_id: str = "",
    notes: Sequence[str] = (),
    answer: bool = False,
    digits: int = 4,
    classify: Callable[[str], str] = cell_class,
) -> Markup:
    """A table: ``columns`` and ``rows`` (text, numbers or Markup), a caption, notes under
    it; ``answer`` marks a report's answer table (class ``answer``)."""
    cells = [
        [(text_html(text), classify(text)) for text in (cell_text(c, digits) for c in row)]
        for row in rows
    ]
    return Markup(
        _parts().table(  # type: ignore[attr-defined]
            [text_html(c) for c in columns],
            cells,
            text_html(caption),
            table_id,
            tuple(text_html(n) for n in notes),
            "answer" if answer else "",
        )
    )


def kit_table(table: Table, answer: bool = False) -> Markup:
    """A :class:`armswing.evaluation.tables.Table` (its title the caption, its key the id)."""
    return table_html(
        table.columns,
        table.rows,
        caption=table.title,
        table_id=table.key,
        notes=table.notes,
        answer=answer,
        digits=table.digits,
    )


def figure_html(
    src: str,
    caption: str,
    *,
    alt: str = "",
    figure_id: str = "",
    link: str = "",
    link_text: str = "SVG",
    wide: bool = False,
) -> Markup:
    """A figure: an image (a path relative to the page, or a data URI), its caption and a
    link (to the SVG, say)."""
    return Markup(
        _parts().figure(  # type: ignore[attr-defined]
            src,
            text_html(caption),
            alt or caption,
            figure_id,
            link,
            link_text,
            "wide" if wide else "",
        )
    )


def video_html(src: str, caption: str) -> Markup:
    """A video (a path relative to the page) with its caption."""
    return Markup(_parts().video(src, text_html(caption)))  # type: ignore[attr-defined]


def data_uri(path: Path, mime: str) -> str:
    """The file at ``path`` as a ``data:`` URI (a page that carries its images)."""
    return f"data:{mime};base64," + base64.b64encode(Path(path).read_bytes()).decode("ascii")


@functools.cache
def _markdown() -> MarkdownIt:
    return MarkdownIt("commonmark", {"html": False})


def markdown_html(text: str, heading_offset: int = 2) -> Markup:
    """Markdown as HTML (CommonMark by markdown-it-py; raw HTML in it is escaped), its
    headings moved ``heading_offset`` levels down (at most ``<h6>``), below the report's."""
    md = _markdown()
    tokens = md.parse(text)
    for token in tokens:
        if token.type in ("heading_open", "heading_close"):
            level = min(int(token.tag[1]) + heading_offset, 6)
            token.tag = f"h{level}"
    return Markup(md.renderer.render(tokens, md.options, {}))


def markdown_inline(text: str) -> Markup:
    """One line of Markdown (``code``, **bold**) as inline HTML."""
    return Markup(_markdown().renderInline(text))


def join(parts: Iterable[str | Markup]) -> Markup:
    """HTML pieces one after the other (plain text among them escaped)."""
    return Markup("\n").join(text_html(p) for p in parts if p)


def paragraph(text: str | Markup, css_class: str = "") -> Markup:
    """A ``<p>`` of text (escaped) or Markup."""
    attr = Markup(' class="{}"').format(css_class) if css_class else Markup("")
    return Markup("<p{}>{}</p>").format(attr, text_html(text))


def bullets(items: Iterable[str | Markup], css_class: str = "") -> Markup:
    """A ``<ul>`` of text (escaped) or Markup items."""
    attr = Markup(' class="{}"').format(css_class) if css_class else Markup("")
    inner = Markup("").join(Markup("<li>{}</li>").format(text_html(i)) for i in items)
    return Markup("<ul{}>{}</ul>").format(attr, inner)


def heading(level: int, text: str | Markup, anchor: str = "") -> Markup:
    """``<hN>`` of text (escaped) or Markup, with an ``id`` when ``anchor`` is given."""
    attr = Markup(' id="{}"').format(anchor) if anchor else Markup("")
    return Markup("<h{0}{1}>{2}</h{0}>").format(level, attr, text_html(text))


def render_page(
    *,
    title: str,
    heading: str,
    answer: Markup,
    sections: Sequence[Section] = (),
    answer_heading: str = "The answer",
    banner: str | Markup = "",
    footer: str | Markup = "",
) -> str:
    """A whole report page: ``heading``, an optional ``banner``, the answer section (which
    should open with the report's answer table), then ``sections``, then the footer."""
    return (
        _environment()
        .get_template("page.html.j2")
        .render(
            title=title,
            heading=text_html(heading),
            banner=text_html(banner),
            answer_heading=text_html(answer_heading),
            answer=answer,
            sections=[Section(text_html(x.heading), x.body, x.id) for x in sections],
            footer=text_html(footer),
            version=__version__,
            css=Markup(css()),
        )
    )


__all__ = [
    "TEMPLATES",
    "Markup",
    "Section",
    "bullets",
    "cell_class",
    "cell_text",
    "css",
    "data_uri",
    "escape",
    "figure_html",
    "heading",
    "join",
    "kit_table",
    "markdown_html",
    "markdown_inline",
    "paragraph",
    "render_page",
    "table_html",
    "text_html",
    "video_html",
]
