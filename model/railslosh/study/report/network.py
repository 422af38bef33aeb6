"""The report of a network study (more than one track): one summary page first (the sizes
for the network per run, the ranking's top curves, the map, the network indices, validity)
and a table of the lines, each linked to its own page ``<study>/lines/<track>.md`` that holds
what the per-track part of the one-track report holds (docs/network.md)."""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from railslosh.io.markdown import md_table
from railslosh.study.report.headline import signed, spread

#: the ranking's rows on the summary page, and the lines that get figures by rank
TOP_CURVES = 10
FIGURE_LINES = 5


def lines_dir(report_path) -> Path:
    """``reports/<study>/lines`` beside ``reports/<study>.md``."""
    p = Path(report_path)
    return p.parent / p.stem / "lines"


def line_page(report_path, track: str) -> Path:
    return lines_dir(report_path) / f"{track}.md"


def figure_tracks(ranking: pd.DataFrame, tracks, asked=(), k: int = FIGURE_LINES) -> list[str]:
    """The tracks that get figures: those of the ranking's first ``k`` distinct tracks (by
    P(worst on network), then q95) and those the configuration lists (``report.lines``), in
    the study's order."""
    top = []
    if ranking is not None and not ranking.empty:
        for t in ranking["track"]:
            if t not in top:
                top.append(str(t))
            if len(top) == k:
                break
    want = set(top) | set(asked)
    return [t for t in tracks if t in want]


def size_table(net: xr.Dataset) -> list[str]:
    """The network's sizes per run: extra damage vs frozen (and damped) cargo, the peak
    segment damage anywhere, track-km above the threshold, the unsafe share."""
    ok = net["valid"].values.astype(bool)
    n = int(net.sizes["run"])

    def pct(name):
        s = spread(net[name].values[ok]) if name in net else None
        if s is None:
            return "–"
        return f"{signed(s['median'])} % ({signed(s['low'])} to {signed(s['high'])} %)"

    def plain(name, unit):
        s = spread(net[name].values[ok]) if name in net else None
        if s is None:
            return "–"
        return f"{s['median']:.2f} {unit} ({s['low']:.2f} to {s['high']:.2f} {unit})"

    unsafe = net["network_unsafe"].values if "network_unsafe" in net else np.zeros(n)
    k = int(np.nansum(unsafe > 0.5))
    lift = int(np.nansum(net["network_lift_off"].values > 0.5)) if "network_lift_off" in net else 0
    thr = float(net.attrs.get("threshold", 2.0))
    rows = [
        ["extra damage of sloshing over the frozen cargo", pct("network_sloshing_effect_frozen")],
        ["extra damage over a heavily damped liquid", pct("network_sloshing_effect_damped")],
        ["damage of one passage / static (whole network)", plain("network_damage_index", "×")],
        ["peak segment damage / static, anywhere", plain("network_peak_relative_damage", "×")],
        [f"track length above {thr:g} × static damage", plain("network_km_above_threshold", "km")],
        [
            "runs over the unloading limit somewhere",
            "none" if k == 0 else f"{100 * k / n:.1f} % ({k} of {n} runs)",
        ],
        ["runs with wheel lift-off somewhere", "none" if lift == 0 else f"{lift} of {n} runs"],
    ]  # fmt: skip
    return md_table(["for the network, per run", "median (5-95 %)"], rows).splitlines()


def lines_table(per_track: Mapping[str, dict], pages: Mapping[str, str], unsafe) -> list[str]:
    """One row per line: track (linked to its page), length, curves, max q95, P(worst on
    network), unsafe share."""
    head = ["track", "length (km)", "curves", "max relative damage p95", "P(worst on network)"]
    head += ["runs over the unloading limit"]
    body = []
    for t, s in per_track.items():
        u = unsafe.get(t)
        body.append(
            [
                f"[`{t}`]({pages[t]})",
                f"{s['length_km']:.2f}",
                str(s["curves"]),
                "–" if not np.isfinite(s["max_p95"]) else f"{s['max_p95']:.2f}",
                f"{s['p_worst']:.3f}",
                "–" if u is None or u != u else ("none" if u == 0 else f"{100 * u:.1f} %"),
            ]
        )
    return md_table(head, body).splitlines()


def validity_lines(net: xr.Dataset) -> list[str]:
    ok = net["valid"].values.astype(bool)
    n = int(net.sizes["run"])
    if ok.all():
        return [f"All {n} runs have a valid damage on every track of the network."]
    return [
        f"{int((~ok).sum())} of {n} runs have no valid damage on some track (lift-off or a "
        "failed run): the network's damage measures and its worst segment leave them out; "
        "each line's page says where."
    ]


def _tracks_of_lines(per_track: Mapping[str, dict]) -> str:
    """'17 tracks of 9 lines' (a line's running tracks are tracks of their own), or
    '3 lines' where every track is a line of its own."""
    n = len(per_track)
    n_lines = len({s.get("line", t) for t, s in per_track.items()})
    return f"{n} lines" if n_lines == n else f"{n} tracks of {n_lines} lines"


def summary_page(
    *,
    study: str,
    header: str,
    net: xr.Dataset,
    indices: xr.Dataset | None,
    ranking: pd.DataFrame,
    per_track: Mapping[str, dict],
    unsafe: Mapping[str, float],
    report_path,
    map_path=None,
    n_base: int | None = None,
    indices_refused: str = "",
) -> list[str]:
    """The summary page's Markdown lines (the report's first page for a network study)."""
    from railslosh.study.analysis.network import ranking_table
    from railslosh.study.report.document import findings, index_table, refusals

    report_path = Path(report_path)
    pages = {t: os.path.relpath(line_page(report_path, t), report_path.parent) for t in per_track}
    total = sum(s["length_km"] for s in per_track.values())
    md = [
        header,
        "",
        "## The network",
        "",
        f"{_tracks_of_lines(per_track)}, {total:.1f} km of track, "
        f"{int(net.sizes['run'])} runs: run i "
        "is the same train on every line (the same design row), so each run's sums over the "
        "lines are one train's passage over the whole network (docs/network.md).",
        "",
        *size_table(net),
        "",
        f"### The network's hot spots (top {TOP_CURVES} curves)",
        "",
        "One row per curve and rail; P(worst on network) is the share of the runs whose most "
        "damaged segment of the whole network lies in that curve and rail; the relative damage "
        "is the 95 % quantile over the runs of the curve's worst segment. The full ranking: "
        "`network/hotspots.csv` beside the lines' results.",
        "",
    ]
    head, *body = ranking_table(ranking, TOP_CURVES)
    md += [md_table(head, body) if body else "No curve on any line.", ""]
    if map_path is not None:
        rel = os.path.relpath(map_path, report_path.parent)
        md += [f"![Network map: 95 % relative damage, the top hot spots]({rel})", ""]
    md += ["### Which parameters move the network's answers", ""]
    if indices is not None:
        md += [
            index_table(indices),
            "",
            *findings(indices, n=n_base),
            *refusals(indices),
            "",
        ]
    elif indices_refused:
        md += [f"No indices of the network's outputs: {indices_refused}", ""]
    md += ["### Validity", "", *validity_lines(net), "", "## The lines", ""]
    md += [*lines_table(per_track, pages, unsafe), ""]
    return md


def strip_figures(section: str, track: str) -> str:
    """A line's section without its figures (a line outside the ranking's top and
    report.lines: its tables only)."""
    keep = [ln for ln in section.splitlines() if not (ln.startswith("![") and f"{track}-" in ln)]
    text = "\n".join(keep)
    while "\n\n\n" in text:
        text = text.replace("\n\n\n", "\n\n")
    return text
