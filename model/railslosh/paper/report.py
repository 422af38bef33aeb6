"""The Markdown report and :func:`reproduce`, the entry point of the reproduction.

The prose is in ``templates/*.md`` (package data), filled with :meth:`str.format`; the
tables and the sentences that depend on the results are built here.  No Snakemake here;
see ``workflow/scripts/paper.py``.
"""

from __future__ import annotations

import logging
import os
import time
from pathlib import Path

import numpy as np

from railslosh.io.atomic import atomic_write_text
from railslosh.quantities.inputs import PARAMETERS, defaults
from railslosh.vehicle.sloshing import centroid_distance, modal_pendulum

from .beyond import FIGURE as IRREGULAR_FIGURE
from .beyond import irregular_markdown
from .figure_names import FIGURES, IN_SECTIONS
from .figures import make_figures
from .markdown import fmt, md_table, ratio_text, template
from .numbers import Headline, headline
from .physics import pendulum_frequency
from .scenarios import Reproduction, compute
from .settings import (
    DAMPINGS,
    FILL_LEVEL,
    LAWS,
    PAPER,
    REFERENCES,
    SEGMENT_LENGTH,
    SPEEDS_KMH,
    Settings,
    scenario_params,
)
from .table import Row, table_rows

log = logging.getLogger(__name__)


def inconsistencies(rep: Reproduction) -> list[str]:
    """The items (numbered Markdown lines) of the section on the paper's inconsistencies."""
    p = {**defaults(), **scenario_params()}
    point_inertia = p["sprung_mass"] * p["roll_arm"] ** 2
    text = template(
        "inconsistencies.md",
        suspension_roll_damping=4 * p["spring_damping"] * (p["spring_track"] / 2) ** 2,
        sg_split=p["track_gauge"] / (2 * p["contact_arm"]),
        rho=44284.0 / (p["tank_capacity"] * FILL_LEVEL),
        m=p["liquid_density"] * p["tank_capacity"] * FILL_LEVEL,
        body_point_inertia=point_inertia,
        body_own_inertia=p["roll_inertia"] - point_inertia,
        own_n3=PAPER["effect70_n3_heavy"] / PAPER["effect70_n3_light"],
        own_n4=PAPER["effect70_n4_heavy"] / PAPER["effect70_n4_light"],
        arithmetic=100 * (1.1**3.3 - 1),
    )
    return text.split("\n")


def _figure_block(out_md: Path, fig_dir, stem: str) -> str:
    rel = Path(os.path.relpath(Path(fig_dir), out_md.parent))
    caption = FIGURES[stem]
    return (
        f"![{caption}]({(rel / (stem + '.png')).as_posix()})\n\n"
        f"*{caption}* ([SVG]({(rel / (stem + '.svg')).as_posix()}))"
    )


def _figure_blocks(out_md: Path, fig_dir) -> str:
    """The list of figures (those shown in their own section left out)."""
    return "\n\n".join(
        _figure_block(out_md, fig_dir, stem) for stem in FIGURES if stem not in IN_SECTIONS
    )


def irregular_section(rep: Reproduction, out_md: Path, fig_dir) -> str:
    """The section on the irregular track (:mod:`.beyond`), with its figure."""
    if rep.irregular is None:
        return ""
    slosh_hz = float(
        rep.modes["undamped_frequency"].sel(model="paper", damping=DAMPINGS["medium"], mode=1)
    )
    return "\n\n" + irregular_markdown(
        rep.irregular, slosh_hz, _figure_block(out_md, fig_dir, IRREGULAR_FIGURE)
    )


def track_variant_markdown(rep: Reproduction, h: Headline) -> str:
    """The bundled track against its abrupt variant (the section's table and summary)."""
    if "abrupt" not in rep.grids:
        return "(The track has no curvature transitions; no variant computed.)"
    ab = headline(rep, "abrupt")
    damped = "damped"
    # (label, the quantity of a Headline, the paper's value)
    keys = [
        (
            f"Peak increment at {SPEEDS_KMH[0]:g} km/h, vs damped (%)",
            lambda x: x.vs[damped].peak_increment_low,
            PAPER["peak_increment_low"],
        ),
        (
            f"Peak increment at {SPEEDS_KMH[-1]:g} km/h, vs damped (%)",
            lambda x: x.vs[damped].peak_increment_high,
            PAPER["peak_increment_high"],
        ),
    ]
    for n in LAWS:
        for lvl in ("light", "heavy"):
            keys.append(
                (
                    f"Sloshing effect, 70 km/h, law {n}, {lvl}, vs damped (%)",
                    lambda x, n=n, lvl=lvl: x.vs[damped].laws[n].effect70[lvl],
                    PAPER[f"effect70_n{n}_{lvl}"],
                )
            )
    for n in LAWS:
        keys.append(
            (
                f"Heavy / light damping, law {n}, vs damped",
                lambda x, n=n: x.vs[damped].laws[n].halving,
                PAPER["halving"],
            )
        )
    for n in (4, 3):
        keys.append(
            (
                f"Max/min at 70 km/h, law {n}",
                lambda x, n=n: x.hot_spots[n].ratio70.medium,
                PAPER[f"ratio70_n{n}"],
            )
        )
    body = [[label, fmt(get(h)), fmt(get(ab)), fmt(pv)] for label, get, pv in keys]
    table = md_table(
        ["Quantity", "bundled track (clothoids)", "abrupt curvature changes", "paper"], body
    )
    between = sum(min(get(h), get(ab)) <= pv <= max(get(h), get(ab)) for _, get, pv in keys)
    lifted = (
        " (— : the inner wheels lift off, the linear model gives no number)"
        if any(not np.isfinite(get(ab)) for _, get, _ in keys)
        else ""
    )
    return (
        f"{table}\n\nThe dynamic numbers depend strongly on the transitions: for {between} of "
        f"these {len(keys)} quantities the paper's value lies between the two tracks' "
        f"values{lifted}."
    )


def _modal_table(rep: Reproduction, h: Headline, md: Headline, mp, r: float, r_d: float) -> str:
    modes = rep.modes.sel(damping=DAMPINGS["medium"])

    def mode(var, model, k):
        return float(modes[var].sel(model=model, mode=k))

    rows = [
        (
            "Frequency parameter ω²r/g of the slosh pendulum alone",
            r / r_d,
            float(mp.frequency_parameter),
        ),
        ("Sloshing mass / liquid mass", 1.0, float(mp.mass_fraction)),
        ("Pendulum length / tank radius", r_d / r, float(mp.length_ratio)),
        (
            "Pendulum alone, frequency (Hz)",
            float(pendulum_frequency(FILL_LEVEL, "paper")),
            float(pendulum_frequency(FILL_LEVEL, "modal")),
        ),
        (
            "Coupled slosh mode (Hz)",
            mode("undamped_frequency", "paper", 1),
            mode("undamped_frequency", "modal", 1),
        ),
        (
            "Coupled roll mode (Hz)",
            mode("undamped_frequency", "paper", 2),
            mode("undamped_frequency", "modal", 2),
        ),
        (
            "Slosh-mode damping ratio, medium damping",
            mode("damping_ratio", "paper", 1),
            mode("damping_ratio", "modal", 1),
        ),
        ("Free response: roll / slosh amplitude", h.roll_over_slosh, md.roll_over_slosh),
    ]
    for ref in REFERENCES:
        for key, sp in (("low", SPEEDS_KMH[0]), ("high", SPEEDS_KMH[-1])):
            rows.append(
                (
                    f"Peak increment at {sp:g} km/h, vs {ref} (%)",
                    h.vs[ref].peak_increment(key),
                    md.vs[ref].peak_increment(key),
                )
            )
    for ref in REFERENCES:
        for n in LAWS:
            for lvl in ("light", "heavy"):
                rows.append(
                    (
                        f"Sloshing effect, 70 km/h, law {n}, {lvl}, vs {ref} (%)",
                        h.vs[ref].laws[n].effect70[lvl],
                        md.vs[ref].laws[n].effect70[lvl],
                    )
                )
    for ref in REFERENCES:
        for n in LAWS:
            a, b = h.vs[ref].laws[n], md.vs[ref].laws[n]
            rows.append((f"Heavy / light damping, law {n}, vs {ref}", a.halving, b.halving))
            rows.append(
                (f"Speed exponent p, law {n}, vs {ref}", a.speed_exponent, b.speed_exponent)
            )
    for n in (4, 3):
        rows.append(
            (
                f"Max/min at 70 km/h, law {n}",
                h.hot_spots[n].ratio70.medium,
                md.hot_spots[n].ratio70.medium,
            )
        )
    body = [[q, fmt(a), fmt(b), ratio_text(b, a)] for q, a, b in rows]
    return md_table(
        ["Quantity (medium damping unless stated)", "paper pendulum", "modal", "modal / paper"],
        body,
    )


def _tank_car_table(h: Headline, tc: Headline) -> str:
    rows = []
    for n in (4, 3):
        a, b = h.hot_spots[n], tc.hot_spots[n]
        rows.append((f"Max/min at {SPEEDS_KMH[0]:g} km/h, law {n}", a.ratio30, b.ratio30))
        rows.append((f"Max/min at 70 km/h, law {n}", a.ratio70.medium, b.ratio70.medium))
    rows.append(("ratio₄ / ratio₃^(4/3) at 70 km/h", h.ratio_consistency, tc.ratio_consistency))
    for n in LAWS:
        a, b = h.vs["damped"].laws[n], tc.vs["damped"].laws[n]
        rows.append(
            (
                f"Sloshing effect, 70 km/h, law {n}, medium, vs damped (%)",
                a.effect70.medium,
                b.effect70.medium,
            )
        )
    body = [[q, fmt(a), fmt(b), ratio_text(b, a)] for q, a, b in rows]
    return md_table(
        [
            "Quantity (paper pendulum, medium damping)",
            "paper layout",
            "tank-car",
            "tank-car / paper",
        ],
        body,
    )


def beyond_markdown(rep: Reproduction, h: Headline) -> str:
    """The section "Beyond the paper": the modal sloshing model, the tank-car layout."""
    mp = modal_pendulum(FILL_LEVEL)
    md = headline(rep, "modal", model="modal")
    tc = headline(rep, "tank-car")
    r = PARAMETERS["tank_radius"].default
    r_d = float(centroid_distance(FILL_LEVEL, r))
    frequency_ratio = float(pendulum_frequency(FILL_LEVEL, "modal")) / float(
        pendulum_frequency(FILL_LEVEL, "paper")
    )
    return template(
        "beyond.md",
        modal_table=_modal_table(rep, h, md, mp, r, r_d),
        mass_percent=100 * float(mp.mass_fraction),
        arm_ratio=float(mp.length_ratio) / (r_d / r),
        frequency_ratio=frequency_ratio,
        moment=float(mp.mass_fraction * mp.length_ratio) / (r_d / r),
        tank_car_table=_tank_car_table(h, tc),
        drop4=100 * (1 - tc.hot_spots[4].ratio70.medium / h.hot_spots[4].ratio70.medium),
        drop3=100 * (1 - tc.hot_spots[3].ratio70.medium / h.hot_spots[3].ratio70.medium),
    )


def render_markdown(rep: Reproduction, rows: list[Row], out_md, fig_dir) -> str:
    """The whole report; figures are linked relative to ``out_md``."""
    out_md = Path(out_md)
    s = rep.settings
    h = headline(rep)
    sw = s.sweep_speeds()
    body = [[r.quantity, r.paper_text, r.ours_text, fmt(r.ratio), r.note] for r in rows]
    text = template(
        "report.md",
        track=rep.track.name,
        length=rep.track.length,
        ds=rep.track.ds,
        speeds=", ".join(f"{v:g}" for v in SPEEDS_KMH),
        sweep_min=sw.min(),
        sweep_max=sw.max(),
        speed_step=s.speed_step_kmh,
        segment_length=SEGMENT_LENGTH,
        coarse=" **Coarse setting.**" if s.coarse else "",
        damped_damping=PARAMETERS["damped_liquid_damping"].default,
        figures=_figure_blocks(out_md, fig_dir),
        table=md_table(["Quantity", "Paper", "This project", "Ratio", "Why they differ"], body),
        track_variant=track_variant_markdown(rep, h),
        inconsistencies="\n".join(inconsistencies(rep)),
        beyond=beyond_markdown(rep, h),
        irregular=irregular_section(rep, out_md, fig_dir),
    )
    return text + "\n\n"  # the report has always ended with a blank line


def reproduce(
    track_path, out_md, fig_dir, *, speed_step_kmh: float = 5, coarse: bool = False
) -> Reproduction:
    """Compute every scenario, write the figures to ``fig_dir`` and the table to ``out_md``."""
    t0 = time.perf_counter()
    rep = compute(track_path, Settings.make(speed_step_kmh, coarse))
    t1 = time.perf_counter()
    make_figures(rep, fig_dir)
    rep.timings["figures"] = time.perf_counter() - t1
    rows = table_rows(rep)
    atomic_write_text(Path(out_md), render_markdown(rep, rows, out_md, fig_dir))
    rep.timings["total"] = time.perf_counter() - t0
    rep.rows = rows
    log.info(
        "figures %.2f s, total %.2f s; %d table rows -> %s",
        rep.timings["figures"],
        rep.timings["total"],
        len(rows),
        out_md,
    )
    return rep
