"""The study's Markdown report as an HTML fragment, for the landing page of
``snakemake --report`` (workflow/report/workflow.rst includes it; docs/workflow.md).

A small converter for the Markdown the report writes (no Markdown package is a
dependency): ATX headings, paragraphs, ``-`` and ``1.`` lists (nested by indentation),
pipe tables, fenced code blocks, images, and inline code, bold, italic and links.  Text
is HTML-escaped.  An image becomes what ``image(src, alt)`` returns (default: an
``<img>``), e.g. a link that opens the figure in the HTML report.
"""

from __future__ import annotations

import html
import posixpath
import re
from collections.abc import Callable
from urllib.parse import quote

_IMAGE_LINE = re.compile(r"^!\[([^\]]*)\]\(([^)\s]+)\)\s*$")
_HEADING = re.compile(r"^(#{1,6})\s+(.*?)\s*#*\s*$")
_ITEM = re.compile(r"^(\s*)([-*+]|\d+[.)])\s+(.*)$")
_RULE = re.compile(r"^\s*(?:-{3,}|\*{3,}|_{3,})\s*$")
_TABLE_SEP = re.compile(r"^\s*\|?\s*:?-{3,}:?\s*(\|\s*:?-{3,}:?\s*)*\|?\s*$")


#: a link whose text holds a code span (``[`westbahn-1`](lines/westbahn-1.md)``): split off
#: before the code spans, which would cut it apart
_CODE_LINK = re.compile(r"(?<!!)\[((?:[^\]`]|`[^`]*`)*`[^`]*`(?:[^\]`]|`[^`]*`)*)\]\(([^)\s]+)\)")


def inline(text: str) -> str:
    """Inline Markdown (code spans, images, links, bold, italic) of escaped ``text``."""
    m = _CODE_LINK.search(text)
    if m and text[: m.start()].count("`") % 2 == 0:  # (not inside a code span)
        link = f'<a href="{html.escape(m.group(2))}">{inline(m.group(1))}</a>'
        return inline(text[: m.start()]) + link + inline(text[m.end() :])
    parts = re.split(r"(`[^`]*`)", text)
    out = []
    for part in parts:
        if len(part) >= 2 and part.startswith("`") and part.endswith("`"):
            out.append(f"<code>{html.escape(part[1:-1], quote=False)}</code>")
            continue
        s = html.escape(part, quote=False)
        s = re.sub(
            r"!\[([^\]]*)\]\(([^)\s]+)\)",
            lambda m: f'<img alt="{m.group(1)}" src="{html.escape(m.group(2))}">',
            s,
        )
        s = re.sub(
            r"\[([^\]]+)\]\(([^)\s]+)\)",
            lambda m: f'<a href="{html.escape(m.group(2))}">{m.group(1)}</a>',
            s,
        )
        s = re.sub(r"\*\*(.+?)\*\*", r"<strong>\1</strong>", s)
        s = re.sub(r"(?<![\w*])\*(?!\s)(.+?)(?<!\s)\*(?![\w*])", r"<em>\1</em>", s)
        out.append(s)
    return "".join(out)


def _cells(line: str) -> list[str]:
    line = line.strip()
    if line.startswith("|"):
        line = line[1:]
    if line.endswith("|") and not line.endswith("\\|"):
        line = line[:-1]
    return [c.strip() for c in re.split(r"(?<!\\)\|", line)]


def _table(lines: list[str]) -> str:
    head, body = _cells(lines[0]), [_cells(r) for r in lines[2:]]
    rows = ["<thead><tr>" + "".join(f"<th>{inline(c)}</th>" for c in head) + "</tr></thead>"]
    rows.append(
        "<tbody>"
        + "".join("<tr>" + "".join(f"<td>{inline(c)}</td>" for c in r) + "</tr>" for r in body)
        + "</tbody>"
    )
    return "<table>" + "".join(rows) + "</table>"


def _list(items: list[tuple[int, bool, str]]) -> str:
    """Nested lists from (indent, ordered, text) items."""
    out: list[str] = []
    stack: list[tuple[int, str]] = []  # (indent, tag)
    for indent, ordered, text in items:
        tag = "ol" if ordered else "ul"
        while stack and indent < stack[-1][0]:
            out.append(f"</li></{stack.pop()[1]}>")
        if not stack or indent > stack[-1][0]:
            stack.append((indent, tag))
            out.append(f"<{tag}><li>")
        else:
            out.append("</li><li>")
        out.append(inline(text))
    while stack:
        out.append(f"</li></{stack.pop()[1]}>")
    return "".join(out)


def default_image(src: str, alt: str) -> str:
    return f'<p><img alt="{html.escape(alt)}" src="{html.escape(src)}"></p>'


def markdown_html(text: str, image: Callable[[str, str], str] = default_image) -> str:
    """The HTML of Markdown ``text`` (block by block)."""
    lines = text.splitlines()
    out: list[str] = []
    para: list[str] = []
    i = 0

    def flush():
        if para:
            out.append("<p>" + inline(" ".join(s.strip() for s in para)) + "</p>")
            para.clear()

    while i < len(lines):
        line = lines[i]
        if not line.strip():
            flush()
            i += 1
        elif line.lstrip().startswith("```"):
            flush()
            lang = line.strip()[3:].strip()
            j = i + 1
            while j < len(lines) and not lines[j].lstrip().startswith("```"):
                j += 1
            code = html.escape("\n".join(lines[i + 1 : j]), quote=False)
            cls = f' class="language-{html.escape(lang)}"' if lang else ""
            out.append(f"<pre><code{cls}>{code}</code></pre>")
            i = j + 1
        elif m := _HEADING.match(line):
            flush()
            level = len(m.group(1))
            out.append(f"<h{level}>{inline(m.group(2))}</h{level}>")
            i += 1
        elif m := _IMAGE_LINE.match(line.strip()):
            flush()
            out.append(image(m.group(2), m.group(1)))
            i += 1
        elif "|" in line and i + 1 < len(lines) and _TABLE_SEP.match(lines[i + 1]):
            flush()
            j = i + 2
            while j < len(lines) and lines[j].strip() and "|" in lines[j]:
                j += 1
            out.append(_table(lines[i:j]))
            i = j
        elif _RULE.match(line):
            flush()
            out.append("<hr>")
            i += 1
        elif _ITEM.match(line) and not para:
            items = []
            while i < len(lines) and lines[i].strip():
                m = _ITEM.match(lines[i])
                if m:
                    ordered = m.group(2)[0].isdigit()
                    items.append((len(m.group(1).expandtabs(4)), ordered, m.group(3)))
                elif items:  # a continuation line of the item
                    indent, ordered, t = items[-1]
                    items[-1] = (indent, ordered, f"{t} {lines[i].strip()}")
                i += 1
            out.append(_list(items))
        elif line.startswith(">"):
            flush()
            quoted = []
            while i < len(lines) and lines[i].startswith(">"):
                quoted.append(lines[i][1:].lstrip())
                i += 1
            out.append(f"<blockquote>{markdown_html(chr(10).join(quoted), image)}</blockquote>")
        else:
            para.append(line)
            i += 1
    flush()
    return "\n".join(out)


def report_figure_link(base: str) -> Callable[[str, str], str]:
    """An image callback for the HTML report's landing page: a link that shows the figure
    (registered in the report as ``base/src``) in the report's viewer, or opens the PNG
    when the fragment is read on its own."""

    def image(src: str, alt: str) -> str:
        path = f"{base.rstrip('/')}/{src}" if base else src
        path = posixpath.normpath(path)  # reports/../results/<study>/network/map.png
        key = html.escape(path.replace("\\", "\\\\").replace("'", "\\'"))
        show = (
            f"if(window.app&amp;&amp;window.results&amp;&amp;results['{key}']){{app.setView("
            f"{{content:'img',contentPath:results['{key}'].data_uri,resultPath:'{key}'}});"
            "return false;}"
        )
        return (
            f'<p class="railslosh-figure">&#9656; <a href="{html.escape(quote(src))}" '
            f'onclick="{show}">Figure: {html.escape(alt)}</a></p>'
        )

    return image
