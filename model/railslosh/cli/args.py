"""Argument types shared by the sub-commands: every number on the command line is finite.

``float`` would take ``nan``, ``inf`` and ``1e999`` as values; :func:`finite_float` refuses
them as argparse refuses a word that is not a number (usage line and one error line naming
the flag, exit status 2)."""

from __future__ import annotations

import argparse
import math


def finite_float(text: str) -> float:
    """A finite number (argparse type); NaN and +-inf are refused."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"invalid float value: {text!r}") from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(
            f"must be a finite number, got {text!r} (NaN and inf are not values)"
        )
    return value
