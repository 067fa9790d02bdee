"""The report kit: Markdown by markdown-it-py below the report's headings, escaped text,
cell styles, and a page that opens with its answer."""

from __future__ import annotations

import math

from armswing.evaluation import report_kit as kit
from armswing.evaluation.report_kit import Markup, Section


def test_markdown_moves_headings_down_and_escapes_raw_html() -> None:
    out = kit.markdown_html(
        "## Title\n\ntext with `code` and **bold** <script>x</script>\n\n- a\n- b\n"
    )
    assert out == (
        "<h4>Title</h4>\n<p>text with <code>code</code> and <strong>bold</strong> "
        "&lt;script&gt;x&lt;/script&gt;</p>\n<ul>\n<li>a</li>\n<li>b</li>\n</ul>\n"
    )
    assert kit.markdown_html("##### deep") == "<h6>deep</h6>\n"  # at most h6
    fenced = kit.markdown_html("```\na < b\n```\n")
    assert fenced == "<pre><code>a &lt; b\n</code></pre>\n"


def test_a_table_escapes_its_text_formats_its_numbers_and_styles_its_cells() -> None:
    html = kit.table_html(
        ("a <b>", Markup("<code>c</code>")),
        [("x & y", 1.23456789), ("NO", math.nan), ("fell", "n/a: NAS fell")],
        caption="the <caption>",
        table_id="t1",
        answer=True,
        digits=3,
    )
    assert html.startswith('<table id="t1" class="answer"><caption>the &lt;caption&gt;</caption>')
    assert "<th>a &lt;b&gt;</th><th><code>c</code></th>" in html
    assert "<td>x &amp; y</td><td>1.23</td>" in html
    assert '<td class="no">NO</td><td>n/a</td>' in html
    assert '<td class="failed">fell</td><td class="failed">n/a: NAS fell</td>' in html
    assert kit.cell_class("+0.3 % (seeds: [-2.0, +1.7] %) no clear difference") == "unclear"
    assert kit.cell_text(7) == "7" and kit.cell_text(0.1 + 0.2, 2) == "0.3"


def test_the_page_opens_with_its_answer_then_its_sections_in_order() -> None:
    page = kit.render_page(
        title="t's",
        heading="A's report",
        answer=kit.table_html(("q",), [("1",)], table_id="answer-table"),
        sections=[Section("First", Markup("<p>one</p>"), "s1"), Section("", Markup("<p>2</p>"))],
        banner="synthetic",
    )
    assert page.startswith("<!DOCTYPE html>")
    assert "<h1>A's report</h1>" in page  # quotes need no escaping in text
    head, body = page.split("</head>")
    assert kit.css() in head
    assert body.index('<section id="answer"') < body.index("<table") < body.index('id="s1"')
    assert body.index("<h2>First</h2>") < body.index("<p>2</p>") < body.index("<footer>")
    assert '<p class="banner">synthetic</p>' in body
