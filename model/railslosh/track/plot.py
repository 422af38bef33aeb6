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

    has_cant = bool(np.any(track.cant != 0.0))
    fig = Figure(figsize=(8.0, 9.0 if has_cant else 7.8), layout="constrained")
    ratios = [1.6, 1.0, 0.8] if has_cant else [1.6, 1.0]
    axes = fig.subplots(len(ratios), 1, gridspec_kw={"height_ratios": ratios})
    ax_plan, ax_curv = axes[0], axes[1]
    ax_cant = axes[2] if has_cant else None
    _plan_panel(ax_plan, track)

    s = track.station * 1e-3
    if radius:
        r = np.where(np.abs(track.radius) <= RADIUS_DISPLAY_LIMIT, track.radius, np.nan)
        ax_curv.plot(s, r, color="C1", lw=1.2)
        ax_curv.set_ylabel("signed radius R (m)\n+ = left-hand")
        ax_curv.axhline(0.0, color="k", lw=0.5)
        ax_curv.set_title(
            f"radius (blank where |R| > {RADIUS_DISPLAY_LIMIT:g} m: straights)"
            + ("" if has_cant else "; no cant on this track"),
            fontsize="small",
        )
    else:
        ax_curv.plot(s, track.curvature * 1e3, color="C1", lw=1.2)
        ax_curv.axhline(0.0, color="k", lw=0.5)
        ax_curv.set_ylabel("curvature κ (1/km)\n+ = left-hand")
        if not has_cant:
            ax_curv.set_title("no cant on this track", fontsize="small")
    ax_curv.set_xlabel("station s (km)")
    ax_curv.grid(True, alpha=0.3)
    ax_curv.set_xlim(s[0], s[-1])
    if ax_cant is not None:
        ax_cant.plot(s, track.cant * 1e3, color="C4", lw=1.2)
        ax_cant.axhline(0.0, color="k", lw=0.5)
        ax_cant.set_xlabel("station s (km)")
        ax_cant.set_ylabel("cant u (mm)\n+ = right rail higher")
        ax_cant.grid(True, alpha=0.3)
        ax_cant.set_xlim(s[0], s[-1])

    save_figure(fig, out, vector=None, dpi=dpi)
    return out


def plan_coordinates(track: Track) -> tuple[np.ndarray, np.ndarray, str, str, str]:
    """(x, y, x label, y label, title note) of the plan view in m.  A geographic track (its
    WGS84 source polyline known) is drawn north up in the local transverse Mercator plane of
    its readers (x east, y north); any other track in the frame its curvature is integrated
    in: x along the first heading, y to the left of it (not north)."""
    kind = "estimated curvature" if track.estimated else "design curvature"
    if track.lonlat is not None:
        from railslosh.track.polyline import project_lonlat

        x, y = project_lonlat(track.lonlat[:, 0], track.lonlat[:, 1])
        return (
            x,
            y,
            "east",
            "north",
            f"north up, local transverse Mercator (the source's lon/lat; {kind} from it)",
        )
    return (
        np.asarray(track.x),
        np.asarray(track.y),
        "x along the first heading",
        "y, to the left of the first heading",
        f"integrated from the {kind}; not geographic",
    )


def _plan_panel(ax, track: Track) -> None:
    x, y, xl, yl, note = plan_coordinates(track)
    km = max(np.ptp(x), np.ptp(y)) > 5000.0
    scale, unit = (1e-3, "km") if km else (1.0, "m")
    x, y = x * scale, y * scale
    ax.plot(x, y, color="C0", lw=1.5)
    ax.plot(x[0], y[0], "o", color="C2", label="start")
    ax.plot(x[-1], y[-1], "s", color="C3", label="end")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel(f"{xl} ({unit})")
    ax.set_ylabel(f"{yl} ({unit})")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0, fontsize="small")
    ax.grid(True, alpha=0.3)
    ax.set_title(f"{track.name}: plan view, {note}", fontsize="medium")
