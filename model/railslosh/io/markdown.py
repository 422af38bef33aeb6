"""Markdown for the reports: number formatting and tables (the study's and the paper's)."""

from __future__ import annotations

from importlib.resources import files

import numpy as np


def fmt(x: float | None, unit: str = "") -> str:
    """A number with 3 significant digits (no exponent for ordinary magnitudes)."""
    if x is None or not np.isfinite(x):
        return "—"
    a = abs(x)
    if a >= 1000:
        s = f"{x:,.0f}".replace(",", " ")
    elif a >= 100:
        s = f"{x:.0f}"
    elif a >= 10:
        s = f"{x:.1f}"
    elif a >= 1:
        s = f"{x:.2f}"
    elif a >= 0.01:
        s = f"{x:.3f}"
    elif a == 0:
        s = "0"
    elif a >= 1e-4:
        s = f"{x:.2g}"
    else:
        s = f"{x:.2e}"
    return s + (f" {unit}" if unit else "")


def ratio_text(a, b) -> str:
    """``fmt(a / b)``, or a dash if either is missing or not finite or ``b`` is 0."""
    if a is not None and b not in (None, 0) and np.isfinite(a) and np.isfinite(b):
        return fmt(a / b)
    return "—"


def md_table(header: list[str], body: list[list[str]]) -> str:
    """A pipe table: the header, its rule, one line per row (``|`` in a cell escaped)."""
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(c.replace("|", "\\|") for c in r) + " |" for r in body]
    return "\n".join(lines)


def template(package: str, name: str, /, **values) -> str:
    """``templates/<name>`` of ``package`` (package data) filled with
    ``str.format(**values)``.  The final newline of the file is dropped: a template is a
    block of lines that the report joins with its neighbours."""
    text = files(package).joinpath("templates", name).read_text(encoding="utf-8")
    return text.removesuffix("\n").format(**values)
