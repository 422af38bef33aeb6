"""Track figure: plan view, curvature (or signed radius) and cant against station.

The counterpart of the paper's Figures 4 (path) and 5 (radius).  Matplotlib is
imported only when a figure is drawn, and a ``Figure`` object is used directly
(Agg / vector canvases, no pyplot state, no display needed).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railslosh.errors import UserError
from railslosh.io.atomic import check_folder
from railslosh.io.figures import save_figure
from railslosh.track.geometry import Track

#: Output formats by file extension.
PLOT_FORMATS = ("png", "svg", "pdf")
#: In the signed-radius panel, radii with |R| above this (m) are left blank
#: (straights, transition ends).
RADIUS_DISPLAY_LIMIT = 5000.0


def plot_track(track: Track, out, *, radius: bool = False, dpi: int = 150) -> Path:
    """Draw ``track`` to ``out`` (.png, .svg or .pdf), written atomically; returns the path."""
    out = Path(out)
    fmt = out.suffix.lower().lstrip(".")
    if fmt not in PLOT_FORMATS:
        raise UserError(
            f"{out}: unknown figure format {out.suffix or '(no extension)'!r}; allowed: "
            + ", ".join("." + f for f in PLOT_FORMATS)
        )
    check_folder(out)  # before the drawing: OutputError naming the folder
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 9.0), layout="constrained")
    ax_plan, ax_curv, ax_cant = fig.subplots(3, 1, gridspec_kw={"height_ratios": [1.6, 1.0, 0.8]})
    km = track.length > 5000.0
    scale, unit = (1e-3, "km") if km else (1.0, "m")
    x, y = track.x * scale, track.y * scale
    ax_plan.plot(x, y, color="C0", lw=1.5)
    ax_plan.plot(x[0], y[0], "o", color="C2", label="start")
    ax_plan.plot(x[-1], y[-1], "s", color="C3", label="end")
    ax_plan.set_aspect("equal", adjustable="datalim")
    ax_plan.set_xlabel(f"x ({unit}), start direction")
    ax_plan.set_ylabel(f"y ({unit}), + = left")
    ax_plan.legend(loc="best", fontsize="small")
    ax_plan.grid(True, alpha=0.3)
    kind = "estimated curvature" if track.estimated else "design curvature"
    ax_plan.set_title(f"{track.name}: plan view, integrated from {kind}")

    s = track.station * 1e-3
    if radius:
        r = np.where(np.abs(track.radius) <= RADIUS_DISPLAY_LIMIT, track.radius, np.nan)
        ax_curv.plot(s, r, color="C1", lw=1.2)
        ax_curv.set_ylabel("signed radius R (m)\n+ = left-hand")
        ax_curv.axhline(0.0, color="k", lw=0.5)
        ax_curv.set_title(
            f"radius (blank where |R| > {RADIUS_DISPLAY_LIMIT:g} m: straights)", fontsize="small"
        )
    else:
        ax_curv.plot(s, track.curvature * 1e3, color="C1", lw=1.2)
        ax_curv.axhline(0.0, color="k", lw=0.5)
        ax_curv.set_ylabel("curvature κ (1/km)\n+ = left-hand")
    ax_curv.set_xlabel("station s (km)")
    ax_curv.grid(True, alpha=0.3)

    ax_cant.plot(s, track.cant * 1e3, color="C4", lw=1.2)
    ax_cant.axhline(0.0, color="k", lw=0.5)
    ax_cant.set_xlabel("station s (km)")
    ax_cant.set_ylabel("cant u (mm)\n+ = right rail higher")
    ax_cant.grid(True, alpha=0.3)
    for ax in (ax_curv, ax_cant):
        ax.set_xlim(s[0], s[-1])

    save_figure(fig, out, vector=None, dpi=dpi)
    return out
