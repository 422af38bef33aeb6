"""Markdown helpers of the paper's report: the prose templates (package data); number
formatting and tables are :mod:`railslosh.io.markdown`'s."""

from __future__ import annotations

from importlib.resources import files

from railslosh.io.markdown import fmt, md_table, ratio_text

__all__ = ["fmt", "md_table", "ratio_text", "template"]


def template(name: str, **values) -> str:
    """``templates/<name>`` (package data) filled with ``str.format(**values)``.

    The final newline of the file is dropped: a template is a block of lines that the
    report joins with its neighbours.
    """
    text = files(__package__).joinpath("templates", name).read_text(encoding="utf-8")
    return text.removesuffix("\n").format(**values)
