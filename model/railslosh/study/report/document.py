"""The study report (Markdown): configuration, design, index tables, figures, reading guide."""

from __future__ import annotations

import datetime as _dt
import os
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from railslosh.io.atomic import atomic_write_text
from railslosh.io.netcdf import git_revision, package_version
from railslosh.study.methods import METHODS


def _fmt(v, ci=None):
    if not np.isfinite(v):
        return "n/a"
    return f"{v:.3f}" if ci is None else f"{v:.3f} ± {ci:.3f}"


def _constant(ind: xr.Dataset) -> dict:
    """The outputs that were constant over the design (no indices): name -> value."""
    import json

    return json.loads(ind.attrs.get("constant", "{}"))


def index_table(ind: xr.Dataset) -> str:
    """The indices of every analysed output; a constant output has none (no row)."""
    params = [str(p) for p in ind["parameter"].values]
    ind = ind.sel(output=[o for o in ind["output"].values if str(o) not in _constant(ind)])
    lines = []
    if "S1" in ind:
        lines.append(
            "| output | "
            + " | ".join(f"S1 {p}" for p in params)
            + " | "
            + " | ".join(f"ST {p}" for p in params)
            + " |"
        )
        lines.append("|---" * (1 + 2 * len(params)) + "|")
        for out in ind["output"].values:
            s = ind.sel(output=out)
            cells = [
                _fmt(float(s["S1"].sel(parameter=p)), float(s["S1_conf"].sel(parameter=p)))
                for p in params
            ]
            cells += [
                _fmt(float(s["ST"].sel(parameter=p)), float(s["ST_conf"].sel(parameter=p)))
                for p in params
            ]
            lines.append(f"| {out} | " + " | ".join(cells) + " |")
    else:
        lines.append("| output | " + " | ".join(f"mu* {p}" for p in params) + " |")
        lines.append("|---" * (1 + len(params)) + "|")
        for out in ind["output"].values:
            s = ind.sel(output=out)
            lines.append(
                f"| {out} | "
                + " | ".join(
                    _fmt(
                        float(s["mu_star"].sel(parameter=p)),
                        float(s["mu_star_conf"].sel(parameter=p)),
                    )
                    for p in params
                )
                + " |"
            )
    return "\n".join(lines)


def findings(ind: xr.Dataset, threshold_ci: float = 0.05) -> list[str]:
    out = []
    if "ST" not in ind:
        return out
    constant = _constant(ind)
    for o in ind["output"].values:
        if str(o) in constant:  # no indices: no "most influential"
            continue
        s = ind.sel(output=o)
        st = s["ST"].values
        order = np.argsort(st)[::-1]
        params = [str(p) for p in ind["parameter"].values]
        top = ", ".join(f"{params[i]} (ST {st[i]:.2f})" for i in order[:2])
        s1sum = float(np.nansum(s["S1"].values))
        wide = [
            params[i]
            for i in range(len(params))
            if st[i] > 0.05 and s["ST_conf"].values[i] > threshold_ci
        ]
        if not np.isfinite(st).any():
            continue
        line = f"- **{o}**: most influential {top}; sum of S1 = {s1sum:.2f}"
        line += " (mostly additive)" if s1sum > 0.85 else " (interactions matter: ST exceeds S1)"
        if wide:
            line += f"; CI wider than {threshold_ci} for {', '.join(wide)}: increase sampling.n"
        out.append(line + ".")
    return out


def pawn_table(ind: xr.Dataset) -> str:
    """PAWN (moment-independent) beside ST for the outputs skewed past the threshold."""
    if "pawn_median" not in ind:
        return ""
    skewed = [
        o for o in ind["output"].values if np.isfinite(ind["pawn_median"].sel(output=o)).all()
    ]
    if not skewed:
        return ""
    params = [str(p) for p in ind["parameter"].values]
    lines = [
        f"Outputs with |skewness| above {ind.attrs.get('skewness_threshold', 1.0):g}: a variance "
        "driven by a tail can mislead the Sobol indices, so the moment-independent PAWN index "
        "(median Kolmogorov-Smirnov distance, SALib, same runs) stands beside ST:",
        "",
        "| output | skewness | " + " | ".join(f"PAWN / ST {p}" for p in params) + " |",
        "|---" * (2 + len(params)) + "|",
    ]
    for o in skewed:
        s = ind.sel(output=o)
        cells = [
            f"{float(s['pawn_median'].sel(parameter=p)):.3f} / "
            f"{float(s['ST'].sel(parameter=p)):.3f}"
            for p in params
        ]
        lines.append(f"| {o} | {float(s['skewness']):.2f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def refusals(ind: xr.Dataset) -> list[str]:
    import json

    constant = _constant(ind)
    return [
        f"- **{o}** is constant: {constant[o]:g} in every run of the design, so it has no "
        "variance to apportion and no indices (a flag that never fires, a share that is "
        "always 0)"
        if o in constant
        else f"- **{o}** not analysed: {msg}"
        for o, msg in json.loads(ind.attrs.get("refused", "{}")).items()
    ]


def validity_text(runs: xr.Dataset, name: str, rel: str) -> list[str]:
    from railslosh.study.design.validity import summary

    s = summary(runs)
    n = max(s["runs"], 1)
    parts = [
        f"{s['failed']} failed (unstable or out of range)",
        f"{s['invalid'] - s['failed']} with wheel lift-off",
    ]
    for q, what in (("lift_off", "lift-off"), ("unsafe", "unloading above the limit")):
        for rail in ("right", "left"):
            k = f"{q}_{rail}"
            if k in s:
                parts.append(f"{what} on the {rail} rail {100 * s[k] / n:.2f} %")
    limit = runs.attrs.get("unloading_limit", 0.6)
    return [
        "### Validity",
        "",
        f"Of {s['runs']} runs: " + "; ".join(parts) + f" (unloading limit dQ/Q0 = {limit:g}). "
        "Runs with lift-off keep their forces and safety measures; their damage measures are "
        "withheld (docs/model.md, 'Validity'). Zero unsafe runs is a valid result.",
        "",
        f"![Validity]({rel}/{name}-validity.png)",
        "",
    ]


def along_the_rail(field: xr.Dataset | None, name: str, rel: str) -> list[str]:
    """The track's maps, indices along the rail and top hot spots."""
    from railslosh.study.analysis.rail_field import hot_spot_table, refusal

    if field is None:
        return []
    md = ["### Along the rail", ""]
    why = refusal(field)
    if why:
        return md + [f"No indices along the rail: {why}", ""]
    agg = field["ST_agg"].sel(rail="right")
    params = [str(p) for p in field["parameter"].values]
    top = sorted(zip(agg.values, params, strict=True), reverse=True)[:3]
    md += [
        "Indices of the ln relative segment damage (damage over the static wheel load's on the "
        "same segment) for every segment; the aggregated total indices over the whole right "
        "rail (variance-weighted, docs/field.md): "
        + ", ".join(f"{p} {v:.2f}" for v, p in top)
        + ". The hot spots by curve (or straight), both rails: P(hot spot) is the "
        "probability that the rail's most damaged segment lies in the element, the relative "
        "damage (over static) is that of the element's worst segment, p50 and p95 over runs:",
        "",
        hot_spot_table(field, k=10),
        "",
        f"![Map: 95 % relative damage]({rel}/{name}-map-damage.png)",
        "",
        f"![Map: dominant parameter]({rel}/{name}-map-dominant.png)",
        "",
        f"![Along the rail]({rel}/{name}-along-track.png)",
        "",
        (
            "GeoJSON of the segments (RFC 7946, WGS84 lon/lat, both rails; GIS software "
            "opens it as is): `segments.geojson` beside `runs.nc`."
            if field.attrs.get("crs", "local") != "local"
            else "The track is in local metres (integrated from its curvature), so it has no "
            "GeoJSON: `segments.csv` beside `runs.nc` holds the segments with their local "
            f"x/y; `railslosh map <results>/{name} --origin LON,LAT,BEARING --out "
            "map.geojson` places it on the Earth."
        ),
        "",
    ]
    return md


def scenarios_section(pair_list, indices_paths, labels, figure, report_path) -> list[str]:
    """The smooth tracks beside their irregular scenarios: the liquid damping's indices (a
    table, and the bar figure drawn to ``figure`` if it is given)."""
    from railslosh.study.report.scenarios import PARAMETER, plot_side_by_side, side_by_side

    if not pair_list:
        return []
    indices = {}
    for name in {n for pair in pair_list for n in pair}:
        sp = next(p for p in indices_paths if Path(p).parent.name == name)
        with xr.open_dataset(sp) as ind:
            indices[name] = ind.load()
    table = side_by_side(pair_list, indices, labels)
    if not table:
        return []
    if figure:
        plot_side_by_side(pair_list, indices, figure)
        figure = os.path.relpath(figure, Path(report_path).parent)
    return [
        "## Smooth and irregular track: how much the liquid matters",
        "",
        "On the smooth design geometry the clothoid transitions hardly excite the slosh mode; "
        "track irregularities (docs/irregularities.md) excite it over a broad band. The same "
        f"design on the same track file, smooth and irregular: the indices of {PARAMETER} "
        "(the liquid's damping) side by side, with the total indices of the irregularity "
        "factors on the irregular track (the realisation's, `irregularity_seed`, is the share "
        "of the output's variance that comes from the random track itself; the amplitude's, "
        "`irregularity_scale`, that from how rough the track is). On the smooth track those "
        "factors have no effect and their indices are zero. Indices ± their 95 % bootstrap "
        "CI.",
        "",
        *table,
        "",
        *([f"![Liquid damping, smooth and irregular]({figure})", ""] if figure else []),
    ]


def write_report(
    path,
    *,
    config: dict,
    tracks: dict,
    runs_paths,
    indices_paths,
    figure_dir,
    field_paths=(),
    scenarios=(),
    scenario_labels=None,
    scenario_figure=None,
    sections=(),
) -> None:
    """``sections``: Markdown lines put before the tracks' sections (e.g. where the doubling
    of sampling.until_ci stopped, :func:`railslosh.study.analysis.stopping.stopping_lines`)."""
    path = Path(path)
    rel = os.path.relpath(figure_dir, path.parent)
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
    md = [
        f"# Sensitivity study `{config['study']}`",
        "",
        f"Generated {now} by railslosh {package_version()} (git {git_revision()}) "
        "from the configuration below. Do not edit: rerun `snakemake` to regenerate.",
        "",
    ]
    method = METHODS[config["sampling"]["method"]]
    md += [
        "## What was computed",
        "",
        "For every track, a SALib design of the sampled parameters was run through the 2-DOF "
        "tank-car model (docs/model.md); the wheel forces were judged by the power law of "
        f"docs/damage.md; the indices below are {method.TITLE} of "
        "each output with bootstrap confidence intervals "
        f"({config['analysis']['conf_level']:.0%}). "
        + (
            "S1 is the share of the output's variance explained by a parameter alone, ST "
            "includes all its interactions."
            if method.NAME == "sobol"
            else "mu_star is the mean absolute elementary effect of a parameter, sigma the "
            "spread of its effects (interactions and non-linearity)."
        ),
        "",
    ]
    md += [
        "**Which to trust for the hot-spot ratio.** The max/min damage ratio is strongly "
        "right-skewed (it is (F_max/F_min)^n, so a few fast, high-exponent runs dominate its "
        "variance). Variance-based indices of a skewed output describe its tail. The indices of "
        "`log_hot_spot_ratio_*` describe the typical multiplicative influence and are the ones "
        "to read first; the raw ratio's indices tell which parameters drive the extreme cases.",
        "",
        *sections,
    ]
    md += scenarios_section(
        list(scenarios), indices_paths, scenario_labels or {}, scenario_figure, path
    )
    for name in tracks:
        rp = next(p for p in runs_paths if Path(p).parent.name == name)
        sp = next(p for p in indices_paths if Path(p).parent.name == name)
        with xr.open_dataset(rp) as runs, xr.open_dataset(sp) as ind:
            runs = runs.drop_vars(["damage_profile"], errors="ignore").load()
            ind.load()
        fp = next((p for p in field_paths if Path(p).parent.name == name), None)
        field = None
        if fp is not None:
            with xr.open_dataset(fp) as f:
                field = f.load()
        n = runs.sizes["run"]
        valid = runs["valid"].values if "valid" in runs else runs["stable"].values
        invalid = int((~valid.astype(bool)).sum())
        hsr = runs["hot_spot_ratio"].sel(rail="right").values
        spread = (
            f"Right-rail hot-spot ratio of the valid runs: median {np.nanmedian(hsr):.3g}, "
            f"5-95 % range {np.nanpercentile(hsr, 5):.3g}-{np.nanpercentile(hsr, 95):.3g}, "
            f"max {np.nanmax(hsr):.3g}."
            if np.isfinite(hsr).any()
            else "No valid run has a hot-spot ratio."
        )
        irr = (scenario_labels or {}).get(name)
        md += [
            f"## Track `{name}` ({tracks[name]}{', ' + irr if irr else ''})",
            "",
            f"{n} runs, {invalid} not valid. {spread}",
            "",
            index_table(ind),
            "",
            *findings(ind),
            *refusals(ind),
            "",
            pawn_table(ind),
            "",
            f"![Sobol indices]({rel}/{name}-indices.png)",
            "",
            f"![Convergence]({rel}/{name}-convergence.png)",
            "",
            f"![Scatter]({rel}/{name}-scatter.png)",
            "",
            f"![Damage profiles]({rel}/{name}-profiles.png)",
            "",
            *validity_text(runs, name, rel),
            *along_the_rail(field, name, rel),
        ]
    md += [
        "## Configuration",
        "",
        "```yaml",
        yaml.safe_dump(config, sort_keys=False).rstrip(),
        "```",
        "",
    ]
    atomic_write_text(path, "\n".join(md))
