"""Matplotlib helpers: a non-interactive backend and atomic figure files."""

from __future__ import annotations

import warnings
from contextlib import contextmanager
from contextvars import ContextVar
from pathlib import Path

from railslosh.io.atomic import atomic_path, make_folder

_VECTOR: ContextVar[str | None] = ContextVar("railslosh_vector_copy", default="svg")
_DEFAULT = object()


@contextmanager
def vector_copies(fmt: str | None):
    """Within the block, :func:`save_figure` writes a vector copy in ``fmt`` (``"svg"``, the
    default outside any block) or none (``None``) beside each figure that does not ask
    otherwise (the study's ``figures.svg``: drawing the SVGs costs ~20 % of a figures job)."""
    token = _VECTOR.set(fmt)
    try:
        yield
    finally:
        _VECTOR.reset(token)


def pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path, *, vector=_DEFAULT, dpi: int = 130) -> list[Path]:
    """Save ``fig`` to ``path`` (format from its suffix) and, if ``vector``, a vector copy
    beside it with that suffix (default: that of :func:`vector_copies`, SVG outside it);
    each written atomically."""
    if vector is _DEFAULT:
        vector = _VECTOR.get()
    plt = pyplot()
    path = Path(path)
    make_folder(path)
    targets = [path]
    if vector and path.suffix.lstrip(".") != vector:
        targets.append(path.with_suffix("." + vector))
    import matplotlib
    from matplotlib.layout_engine import ConstrainedLayoutEngine

    tight = "tight"
    if isinstance(fig.get_layout_engine(), ConstrainedLayoutEngine):
        # lay the figure out and find its tight bounding box once, at the dpi of the PNG, for
        # every file: without a layout engine and with the box given, savefig draws once (not
        # a layout, a draw and a bounding box more per file)
        fig.set_dpi(dpi)
        fig.get_layout_engine().execute(fig)
        with warnings.catch_warnings():  # a colorbar keeps a placeholder engine
            warnings.simplefilter("ignore")
            fig.set_layout_engine(None)
        if fig.get_layout_engine() is not None:
            fig.set_layout_engine("none")
        box = fig.get_tightbbox(fig._get_renderer())  # (the layout has placed every artist)
        tight = box.padded(matplotlib.rcParams["savefig.pad_inches"])
    for target in targets:
        # byte-identical files from run to run (some are committed): no date, fixed SVG ids
        meta = {"Software": "railslosh"} if target.suffix == ".png" else None
        if target.suffix == ".svg":
            meta = {"Date": None}
        with (
            atomic_path(target) as tmp,
            matplotlib.rc_context({"svg.hashsalt": f"railslosh-{target.stem}"}),
        ):
            fig.savefig(tmp, dpi=dpi, bbox_inches=tight, metadata=meta)
    plt.close(fig)
    return targets
