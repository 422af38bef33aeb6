"""Markdown helpers of the paper's report: the prose templates (package data); number
formatting and tables are :mod:`railslosh.io.markdown`'s."""

from __future__ import annotations

from railslosh.io.markdown import fmt, md_table, ratio_text
from railslosh.io.markdown import template as _template

__all__ = ["fmt", "md_table", "ratio_text", "template"]


def template(name: str, **values) -> str:
    """The paper report's ``templates/<name>`` filled (:func:`railslosh.io.markdown.template`)."""
    return _template(__package__, name, **values)
