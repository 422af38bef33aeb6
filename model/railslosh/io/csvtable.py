"""The line-numbered CSV tables of the text readers (tracks, measured irregularities): blank
lines skipped, ``#`` comments before the header kept (they carry metadata), the header
lower-cased, every row with its line number for the error messages."""

from __future__ import annotations

import csv
import io


def split_table(text: str) -> tuple[list[str], list[str] | None, int, list[tuple[int, list[str]]]]:
    """(comments before the header, header or None, the header's line, [(line, cells)])."""
    comments: list[str] = []
    header: list[str] | None = None
    header_line = 0
    rows: list[tuple[int, list[str]]] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            if header is None:
                comments.append(stripped[1:].strip())
            continue
        cells = next(csv.reader(io.StringIO(line)))
        if header is None:
            header, header_line = [c.strip().lower() for c in cells], lineno
        else:
            rows.append((lineno, cells))
    return comments, header, header_line, rows


#: separators of CSV files written with other locale settings (decimal commas)
OTHER_SEPARATORS = {";": "semicolon", "\t": "tab", "|": "vertical bar"}


def separator_problem(header: list[str], header_line: int) -> str | None:
    """A message if the header is one column that holds another separator (a file written
    with ``;`` and decimal commas, as spreadsheets of many locales do), else None."""
    if len(header) != 1:
        return None
    for sep, name in OTHER_SEPARATORS.items():
        if sep in header[0]:
            return (
                f"line {header_line}: the header {header[0]!r} looks {name}-separated "
                f"({sep!r}, perhaps with decimal commas); railslosh reads comma-separated CSV "
                "with decimal points (e.g. station,curvature,cant and 0.001): save it as such"
            )
    return None
