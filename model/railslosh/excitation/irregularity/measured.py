"""Measured (or generated) irregularity files: ``station,cross_level,alignment`` CSV in m.

Format (docs/irregularities.md):

- UTF-8 text; blank lines and lines starting with ``#`` are skipped (comments before the
  header are kept as the description, ``# key: value`` lines as metadata);
- a header line naming the columns; ``station``, ``cross_level`` and ``alignment`` are
  required (any order, case-insensitive); other columns (gauge, profile, ...) are ignored;
- one row per station, all values finite numbers in m, stations strictly increasing.

Every problem is a :class:`railslosh.errors.TrackError` of one line naming the file and the
line (and column) at fault.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railslosh.errors import TrackError
from railslosh.excitation.irregularity.realisation import IrregularityProfile
from railslosh.io.csvtable import separator_problem, split_table

COLUMNS = ("station", "cross_level", "alignment")
#: Relative tolerance (of the step) with which a grid may reach past the file's ends.
_EDGE_TOL = 1e-9


def _cell(path: Path, lineno: int, column: str, text: str) -> float:
    where = f"{path}: line {lineno}, column {column!r}"
    word = text.strip()
    if not word:
        raise TrackError(f"{where}: empty value; a number in m is required")
    try:
        value = float(word)
    except ValueError:
        raise TrackError(f"{where}: {word!r} is not a number") from None
    if math.isnan(value):
        raise TrackError(f"{where}: value is NaN; a finite number in m is required")
    if math.isinf(value):
        raise TrackError(f"{where}: value is infinite; a finite number in m is required")
    return value


def read_irregularity_csv(path) -> IrregularityProfile:
    """Read a ``station,cross_level,alignment`` CSV as it is (no resampling)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise TrackError(f"{path}: no such file") from None
    except IsADirectoryError:
        raise TrackError(f"{path}: is a directory, not a CSV file") from None
    except UnicodeDecodeError:
        raise TrackError(f"{path}: not a UTF-8 text file") from None
    except OSError as exc:
        raise TrackError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    comments, header, header_line, rows = split_table(text)
    if header is None:
        raise TrackError(f"{path}: no header line; expected {','.join(COLUMNS)}")
    wrong = separator_problem(header, header_line)
    if wrong:
        raise TrackError(f"{path}: {wrong}")
    dup = [c for c in header if header.count(c) > 1]
    if dup:
        raise TrackError(f"{path}: line {header_line}: column {dup[0]!r} appears twice")
    missing = [c for c in COLUMNS if c not in header]
    if missing:
        raise TrackError(
            f"{path}: line {header_line}: column {missing[0]!r} missing; the header must name "
            f"{', '.join(COLUMNS)} (found: {', '.join(header)})"
        )
    if len(rows) < 2:
        raise TrackError(f"{path}: {len(rows)} data row(s) after the header; at least 2 are needed")
    index = {c: header.index(c) for c in COLUMNS}
    data = {c: np.empty(len(rows)) for c in COLUMNS}
    lines = np.empty(len(rows), dtype=int)
    for i, (lineno, cells) in enumerate(rows):
        if len(cells) != len(header):
            raise TrackError(
                f"{path}: line {lineno}: {len(cells)} values for {len(header)} columns "
                f"({', '.join(header)})"
            )
        lines[i] = lineno
        for c in COLUMNS:
            data[c][i] = _cell(path, lineno, c, cells[index[c]])
    steps = np.diff(data["station"])
    bad = np.flatnonzero(steps <= 0)
    if bad.size:
        i = int(bad[0]) + 1
        raise TrackError(
            f"{path}: line {lines[i]}, column 'station': {data['station'][i]:g} m "
            "does not increase "
            f"on the previous station {data['station'][i - 1]:g} m (line {lines[i - 1]})"
        )
    meta = {"source": str(path), "description": " ".join(c for c in comments if c)}
    for c in comments:
        key, sep, value = c.partition(":")
        if sep and key.strip() and " " not in key.strip():
            meta.setdefault(key.strip().lower(), value.strip())
    return IrregularityProfile(data["station"], data["cross_level"], data["alignment"], meta)


def resample(
    profile: IrregularityProfile, stations, *, where: str = "profile"
) -> IrregularityProfile:
    """Linear interpolation onto ``stations`` (m, increasing), which the profile must cover."""
    grid = np.asarray(stations, dtype=float)
    if grid.ndim != 1 or grid.size == 0 or not np.all(np.isfinite(grid)):
        raise TrackError(f"{where}: the station grid must be a non-empty list of finite stations")
    if grid.size > 1 and np.any(np.diff(grid) <= 0):
        raise TrackError(f"{where}: the station grid must increase")
    s = profile.station
    tol = _EDGE_TOL * max(float(np.min(np.diff(s))), 1e-300)
    if grid[0] < s[0] - tol or grid[-1] > s[-1] + tol:
        raise TrackError(
            f"{where}: covers stations {s[0]:g}-{s[-1]:g} m, but the grid needs "
            f"{grid[0]:g}-{grid[-1]:g} m"
        )
    g = np.clip(grid, s[0], s[-1])
    return IrregularityProfile(
        grid.copy(),
        np.interp(g, s, profile.cross_level),
        np.interp(g, s, profile.alignment),
        dict(profile.meta),
    )


def load_irregularity(path, stations=None) -> IrregularityProfile:
    """Read a CSV and, if ``stations`` is given, resample it onto them (errors name the file)."""
    profile = read_irregularity_csv(path)
    if stations is None:
        return profile
    return resample(profile, stations, where=str(path))


def write_irregularity_csv(path, station, cross_level, alignment, *, comments=()) -> Path:
    """Write the three columns with full precision (``repr``), atomically.

    ``comments`` are written as ``# ...`` lines before the header; reading the file back
    gives the same arrays bit for bit."""
    from railslosh.io.atomic import atomic_write_text

    path = Path(path)
    cols = [np.asarray(a, dtype=float).ravel() for a in (station, cross_level, alignment)]
    if len({c.size for c in cols}) != 1:
        raise TrackError(f"{path}: station, cross_level and alignment differ in length")
    for name, c in zip(COLUMNS, cols, strict=True):
        if not np.all(np.isfinite(c)):
            raise TrackError(f"{path}: {name} has a NaN or infinite value; nothing written")
    if cols[0].size < 2 or np.any(np.diff(cols[0]) <= 0):
        raise TrackError(f"{path}: stations must increase and there must be at least 2")
    head = [f"# {' '.join(str(c).split())}" for c in comments]
    head.append(",".join(COLUMNS))
    body = "\n".join(
        f"{s!r},{c!r},{a!r}" for s, c, a in zip(*(c.tolist() for c in cols), strict=True)
    )
    atomic_write_text(path, "\n".join(head) + "\n" + body + "\n", make_parents=False)
    return path
