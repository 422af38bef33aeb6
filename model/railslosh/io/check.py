"""Is a result file whole?  Cheap checks of the files a study ends with (no job reads them,
so a damaged one would otherwise stay): GeoJSON and JSON parse, a PNG ends with its IEND
chunk, an SVG with ``</svg>``, a CSV has rows of one width (``#`` lines are comments) and a
final newline, a Markdown report is UTF-8, ends with a newline, closes its code blocks and
holds its last section.

Only the standard library: the workflow runs these while it builds the DAG.  The files are
written atomically (:mod:`railslosh.io.atomic`), so a file that fails here was damaged
afterwards (a copy cut short, a full disk during a copy, an editor), not by a job."""

from __future__ import annotations

import csv
import io
import json
from pathlib import Path

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
PNG_END = b"\x00\x00\x00\x00IEND\xaeB`\x82"  # the IEND chunk: length 0, type, CRC

#: the suffixes :func:`problem` checks
CHECKED = (".geojson", ".json", ".png", ".svg", ".csv", ".md")


def _text(path: Path) -> str:
    return path.read_bytes().decode("utf-8")


def _png(path: Path) -> str | None:
    with open(path, "rb") as fh:
        head = fh.read(len(PNG_SIGNATURE))
        if head != PNG_SIGNATURE:
            return "not a PNG file (no PNG signature)"
        fh.seek(0, 2)
        if fh.tell() < len(PNG_SIGNATURE) + 25 + len(PNG_END):
            return "truncated (shorter than a PNG header)"
        fh.seek(-len(PNG_END), 2)
        if fh.read() != PNG_END:
            return "truncated (no PNG end chunk)"
    return None


def _svg(path: Path) -> str | None:
    with open(path, "rb") as fh:
        fh.seek(0, 2)
        fh.seek(max(0, fh.tell() - 64))
        tail = fh.read()
    if not tail.rstrip().endswith(b"</svg>"):
        return "truncated (no closing </svg>)"
    return None


def _json(path: Path, *, geojson: bool) -> str | None:
    try:
        data = json.loads(_text(path))
    except UnicodeDecodeError:
        return "not UTF-8 text"
    except ValueError as exc:
        return f"not valid JSON ({str(exc).split(':')[0]})"
    if geojson and not (isinstance(data, dict) and "type" in data):
        return "not a GeoJSON object (no 'type')"
    return None


def _csv(path: Path) -> str | None:
    try:
        text = _text(path)
    except UnicodeDecodeError:
        return "not UTF-8 text"
    if not text.endswith("\n"):
        return "truncated (no final newline)"
    # lines starting with '#' are comments (segments.csv names its coordinates in one)
    lines = text.splitlines(keepends=True)
    body = [line for line in lines if not line.startswith("#")]
    rows = [r for r in csv.reader(io.StringIO("".join(body))) if r]
    if not rows:
        return None if len(body) < len(lines) else "empty"
    width = len(rows[0])
    for i, row in enumerate(rows[1:], start=2):
        if len(row) != width:
            return f"line {i} has {len(row)} fields, the header {width}"
    return None


def _markdown(path: Path, last_section: str | None, ends_with: str | None) -> str | None:
    try:
        text = _text(path)
    except UnicodeDecodeError:
        return "not UTF-8 text (cut inside a character?)"
    if not text.strip():
        return "empty"
    if not text.endswith("\n"):
        return "truncated (no final newline)"
    fences = sum(1 for line in text.splitlines() if line.lstrip().startswith("```"))
    if fences % 2:
        return "truncated (a code block is not closed)"
    if last_section and last_section not in text:
        return f"truncated (no '{last_section}' section)"
    if ends_with and not text.endswith(ends_with):
        return f"truncated (does not end with {ends_with.strip()!r})"
    return None


def problem(path, *, last_section: str | None = None, ends_with: str | None = None) -> str | None:
    """Why ``path`` is not a whole file of its kind (by suffix), or None if it is (or is of
    a kind not checked).  Markdown: ``last_section``, a heading the file must hold, and
    ``ends_with``, the text it ends with (a study report: its configuration, a YAML block)."""
    path = Path(path)
    suffix = path.suffix.lower()
    try:
        if suffix == ".png":
            return _png(path)
        if suffix == ".svg":
            return _svg(path)
        if suffix in (".geojson", ".json"):
            return _json(path, geojson=suffix == ".geojson")
        if suffix == ".csv":
            return _csv(path)
        if suffix == ".md":
            return _markdown(path, last_section, ends_with)
    except OSError as exc:
        return f"unreadable ({exc.strerror or exc})"
    return None
