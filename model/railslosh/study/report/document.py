"""The study report (Markdown, from templates/): the answer in sizes first, each track's
input, hot spots and validity, the indices as an appendix, the configuration."""

from __future__ import annotations

import datetime as _dt
import math
import os
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from railslosh.io.atomic import atomic_write_text
from railslosh.io.markdown import md_table, template
from railslosh.io.netcdf import git_revision, package_version
from railslosh.study.methods import METHODS, method_of_indices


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
    keys = method_of_indices(ind).REPORTED
    names = {"mu_star": "mu*"}
    head = ["output"] + [f"{names.get(k, k)} {p}" for k, _ in keys for p in params]
    body = []
    for out in ind["output"].values:
        s = ind.sel(output=out)
        body.append(
            [str(out)]
            + [
                _fmt(float(s[k].sel(parameter=p)), float(s[c].sel(parameter=p)))
                for k, c in keys
                for p in params
            ]
        )
    return md_table(head, body)


def n_for_ci(n: int, width: float, target: float) -> int:
    """The base samples that bring a CI half-width ``width`` at ``n`` down to ``target``
    (the width falls as 1/sqrt(n)), as the next power of two."""
    need = n * (width / target) ** 2
    return 1 << max(1, math.ceil(math.log2(max(need, 2))))


def findings(ind: xr.Dataset, threshold_ci: float = 0.05, n: int | None = None) -> list[str]:
    """One line per output: its two most influential parameters, additivity, and where a CI
    is wider than ``threshold_ci`` what N would narrow it (from the base samples ``n``)."""
    out = []
    if "ST" not in ind:
        return out
    constant = _constant(ind)
    for o in ind["output"].values:
        if str(o) in constant:  # no indices: no "most influential"
            continue
        s = ind.sel(output=o)
        st = s["ST"].values
        if not np.isfinite(st).any():
            continue
        order = np.argsort(st)[::-1]
        params = [str(p) for p in ind["parameter"].values]
        top = ", ".join(f"{params[i]} (ST {st[i]:.2f})" for i in order[:2])
        s1sum = float(np.nansum(s["S1"].values))
        conf = s["ST_conf"].values
        wide = [i for i in range(len(params)) if st[i] > 0.05 and conf[i] > threshold_ci]
        line = f"- **{o}**: most influential {top}; sum of S1 = {s1sum:.2f}"
        line += " (mostly additive)" if s1sum > 0.85 else " (interactions matter: ST exceeds S1)"
        if wide:
            worst = max(float(conf[i]) for i in wide)
            line += f"; CI wider than ±{threshold_ci} for {', '.join(params[i] for i in wide)}"
            if n:
                line += (
                    f" (±{worst:.2f} at N = {n}: about N = {n_for_ci(n, worst, threshold_ci)} "
                    f"would reach ±{threshold_ci}, or let `sampling.until_ci: {threshold_ci}` "
                    "double N until it does)"
                )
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
    body = [
        [str(o), f"{float(ind['skewness'].sel(output=o)):.2f}"]
        + [
            f"{float(ind['pawn_median'].sel(output=o, parameter=p)):.3f} / "
            f"{float(ind['ST'].sel(output=o, parameter=p)):.3f}"
            for p in params
        ]
        for o in skewed
    ]
    return (
        f"Outputs with |skewness| above {ind.attrs.get('skewness_threshold', 1.0):g}: a variance "
        "driven by a tail can mislead the Sobol indices, so the moment-independent PAWN index "
        "(median Kolmogorov-Smirnov distance, SALib, same runs) stands beside ST:\n\n"
        + md_table(["output", "skewness"] + [f"PAWN / ST {p}" for p in params], body)
    )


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


def validity_text(runs: xr.Dataset) -> str:
    """What share of the runs failed, lost a wheel's contact or exceeded the unloading limit
    (only what happened is listed)."""
    from railslosh.study.design.validity import summary

    s = summary(runs)
    n = max(s["runs"], 1)
    limit = runs.attrs.get("unloading_limit", 0.6)
    parts = []
    if s["failed"]:
        parts.append(f"{s['failed']} failed (unstable or out of range)")
    if s["invalid"] - s["failed"]:
        parts.append(f"{s['invalid'] - s['failed']} lost a wheel's contact (lift-off)")
    for q, what in (("unsafe", f"wheel unloading above dQ/Q0 = {limit:g}"),):
        for rail in ("right", "left"):
            k = f"{q}_{rail}"
            if s.get(k):
                parts.append(f"{what} on the {rail} rail in {100 * s[k] / n:.2f} %")
    if not parts:
        return (
            f"All {s['runs']} runs computed, no wheel lifted off, none exceeded the "
            f"wheel-unloading limit dQ/Q0 = {limit:g}."
        )
    return (
        f"Of {s['runs']} runs: " + "; ".join(parts) + ". Runs with lift-off keep their forces "
        "and safety measures; their damage measures are withheld (docs/model.md, 'Validity')."
    )


def aggregate_text(field: xr.Dataset | None) -> str:
    """The aggregated total indices of the whole right rail's profile (docs/field.md)."""
    from railslosh.study.analysis.rail_field import refusal

    if field is None:
        return ""
    why = refusal(field)
    if why:
        return f"No indices along the rail: {why}"
    agg = field["ST_agg"].sel(rail="right")
    params = [str(p) for p in field["parameter"].values]
    top = sorted(zip(agg.values, params, strict=True), reverse=True)[:3]
    masked = int(field["indices_masked"].sum()) if "indices_masked" in field else 0
    return (
        "Along the rail: the aggregated total indices of the ln relative segment damage over "
        "the whole right rail (variance-weighted, docs/field.md): "
        + ", ".join(f"{p} {v:.2f}" for v, p in top)
        + f". {masked} of {2 * field.sizes['segment']} rail segments vary too little for "
        "indices of their own (masked; docs/field.md, 'Where indices mean something')."
    )


def geojson_text(field: xr.Dataset | None, name: str) -> str:
    if field is None:
        return ""
    if field.attrs.get("crs", "local") != "local":
        return (
            "GeoJSON of the segments (RFC 7946, WGS84 lon/lat, both rails; GIS software "
            "opens it as is): `segments.geojson` beside `runs.nc`."
        )
    return (
        "The track is in local metres (integrated from its curvature), so it has no GeoJSON: "
        "`segments.csv` beside `runs.nc` holds the segments with their local x/y; "
        f"`railslosh map <results>/{name} --origin LON,LAT,BEARING --out map.geojson` places "
        "it on the Earth."
    )


def scenarios_section(pair_list, indices_paths, labels, figure, report_path) -> list[str]:
    """The smooth tracks beside their irregular scenarios: the liquid damping's indices (a
    table, and the bar figure drawn to ``figure`` if it is given)."""
    from railslosh.study.report.scenarios import PARAMETER, plot_side_by_side, side_by_side

    if not pair_list:
        return []
    indices = {}
    for name in {n for pair in pair_list for n in pair}:
        indices[name] = _load(_by_track(indices_paths, name))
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


def _by_track(paths, name):
    return next((p for p in paths if Path(p).parent.name == name), None)


def _load(path, drop=()):
    if path is None:
        return None
    with xr.open_dataset(path) as ds:
        return ds.drop_vars(list(drop), errors="ignore").load()


def track_section(name, file, runs, field, track, headline, *, labels, config, rel) -> str:
    """One track's section: its input, headline, hot spots by curve, maps and validity."""
    from railslosh.study.analysis.rail_field import hot_spot_table, refusal
    from railslosh.study.report.headline import track_lines
    from railslosh.study.report.inputs import input_text

    why = refusal(field) if field is not None else "no field"
    return template(
        __package__,
        "track.md",
        name=name,
        input=input_text(
            file,
            track,
            labels.get(name),
            config.get("parameters", {}),
            config.get("fixed", {}),
            config.get("model", {}),
        ),
        headline="\n".join(track_lines(runs, headline)),
        hot_spots=hot_spot_table(field, k=10) if not why else f"No hot spots: {why}.",
        geojson=geojson_text(field, name),
        validity=validity_text(runs),
        rel=rel,
    )


def appendix_section(name, ind, field, *, n_base, rel) -> str:
    """One track's indices: the table, the findings, PAWN and the along-rail aggregate."""
    return template(
        __package__,
        "appendix_track.md",
        name=name,
        index_table=index_table(ind),
        findings="\n".join([*findings(ind, n=n_base), *refusals(ind)]),
        pawn=pawn_table(ind),
        aggregate=aggregate_text(field),
        rel=rel,
    )


def write_report(
    path,
    *,
    config: dict,
    tracks: dict,
    runs_paths,
    indices_paths,
    figure_dir,
    field_paths=(),
    track_paths=(),
    scenarios=(),
    scenario_labels=None,
    scenario_figure=None,
    sections=(),
    network: dict | None = None,
    figure_tracks=None,
) -> None:
    """The study report (templates/report.md, track.md, appendix*.md): the answer first (the
    sizes per track, :mod:`railslosh.study.report.headline`), then each track's input, hot
    spots and validity, the smooth-beside-irregular comparison, the sensitivity indices as
    an appendix and the configuration.  ``sections``: Markdown lines put before the
    appendix (e.g. where the doubling of sampling.until_ci stopped,
    :func:`railslosh.study.analysis.stopping.stopping_lines`).

    ``network`` (a study of more than one track: the paths ``runs``, ``indices``,
    ``hotspots``, ``lines`` and ``map`` of rule network): the report opens with the network's
    summary page and gives each track its own page, ``<study>/lines/<track>.md``
    (:mod:`railslosh.study.report.network`).  ``figure_tracks``: the tracks whose sections
    show figures (default all); the others get their tables only."""
    from railslosh.study.report.headline import (
        peak_relative_damage,
        summary_table,
        track_headline,
    )
    from railslosh.study.report.network import strip_figures

    path = Path(path)
    rel = os.path.relpath(figure_dir, path.parent)
    labels = scenario_labels or {}
    method = METHODS[config["sampling"]["method"]]
    heads, blocks, appendix = {}, [], []
    first = None
    for name in tracks:
        rp = _by_track(runs_paths, name)
        runs = _load(rp, drop=("damage_profile",))
        ind = _load(_by_track(indices_paths, name))
        field = _load(_by_track(field_paths, name))
        if "peak_relative_damage" in field:  # each run's peak, kept by the field job
            peak = field["peak_relative_damage"]
        else:  # (a field.nc of before: the peak from the profiles, read lazily)
            with xr.open_dataset(rp) as lazy:
                peak = peak_relative_damage(lazy)
                peak = None if peak is None else peak.load()
        track = _load(_by_track(track_paths, name))
        first = first or runs
        names = [str(p) for p in ind["parameter"].values]
        heads[name] = track_headline(runs, field, names, peak=peak)
        page_rel = rel
        if network is not None and len(tracks) > 1:
            page_rel = os.path.relpath(figure_dir, _lines_dir(path))
        block = track_section(
            name, tracks[name], runs, field, track, heads[name],
            labels=labels, config=config, rel=page_rel,
        )  # fmt: skip
        if figure_tracks is not None and name not in figure_tracks:
            block = strip_figures(block, name)
        blocks.append(block)
        n_base = int(config["sampling"]["n"])
        app = appendix_section(name, ind, field, n_base=n_base, rel=page_rel)
        if figure_tracks is not None and name not in figure_tracks:
            app = strip_figures(app, name)
        appendix.append(app)
    if network is not None and len(tracks) > 1:
        _write_network_report(
            path, config=config, tracks=tracks, network=network, blocks=blocks,
            appendix=appendix, method=method, scenarios=scenarios, indices_paths=indices_paths,
            labels=labels, scenario_figure=scenario_figure, sections=sections,
            heads=heads, figure_tracks=figure_tracks,
        )  # fmt: skip
        return
    n = len(tracks)
    md = [
        template(
            __package__,
            "report.md",
            study=config["study"],
            generated=_dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d %H:%M UTC"),
            version=package_version(),
            revision=git_revision(),
            tracks_phrase="One track" if n == 1 else f"{n} tracks",
            n_runs=first.sizes["run"] if first is not None else 0,
            method=method.NAME.capitalize(),
            n_parameters=len(config.get("parameters", {})),
            n_base=config["sampling"]["n"],
            summary="\n".join(summary_table(heads)),
            segment_length=float(first.attrs.get("segment_length", 10.0)) if first else 10.0,
            unloading_limit=float(first.attrs.get("unloading_limit", 0.6)) if first else 0.6,
        ),
        "",
        *[b + "\n" for b in blocks],
    ]
    md += scenarios_section(list(scenarios), indices_paths, labels, scenario_figure, path)
    md += list(sections)
    md += _method_appendix(method, config)
    md += [*[a + "\n" for a in appendix], *_configuration(config)]
    atomic_write_text(path, "\n".join(md))


def _lines_dir(path) -> Path:
    from railslosh.study.report.network import lines_dir

    return lines_dir(path)


def _configuration(config) -> list[str]:
    return [
        "## Configuration",
        "",
        "```yaml",
        yaml.safe_dump(config, sort_keys=False).rstrip(),
        "```",
        "",
    ]


def _method_appendix(method, config) -> list[str]:
    reading = (
        "S1 is the share of the output's variance explained by a parameter alone, ST "
        "includes all its interactions."
        if method.NAME == "sobol"
        else "mu_star is the mean absolute elementary effect of a parameter, sigma the "
        "spread of its effects (interactions and non-linearity)."
    )
    return [
        template(
            __package__,
            "appendix.md",
            method_title=method.TITLE,
            conf_level=float(config["analysis"]["conf_level"]),
            method_reading=reading,
        ),
        "",
    ]


def _write_network_report(
    path, *, config, tracks, network, blocks, appendix, method, scenarios, indices_paths,
    labels, scenario_figure, sections, heads, figure_tracks,
) -> None:  # fmt: skip
    """A network study's report: the summary page (reports/<study>.md) and one page per
    line (reports/<study>/lines/<track>.md) with its section and its indices."""
    import pandas as pd

    from railslosh.study.report.headline import summary_table
    from railslosh.study.report.network import line_page, summary_page

    net = _load(network["runs"])
    ind = _load(network["indices"])
    refused = ""
    if ind is not None and "output" not in ind.dims:  # no indices (the reason is in it)
        ind, refused = None, str(ind.attrs.get("refused", ""))
    ranking = pd.read_csv(network["hotspots"], keep_default_na=True)
    ranking["side"] = ranking["side"].fillna("")
    lines = pd.read_csv(network["lines"]).set_index("track")
    per_track = {
        t: {
            "length_km": float(lines.loc[t, "length_km"]),
            "curves": int(lines.loc[t, "curves"]),
            "max_p95": float(lines.loc[t, "max_p95"]),
            "p_worst": float(lines.loc[t, "p_worst"]),
            "line": str(lines.loc[t, "line"]) if "line" in lines else t,
        }
        for t in tracks
    }
    unsafe = {t: float(lines.loc[t, "unsafe_share"]) for t in tracks}
    header = "\n".join(
        [
            f"# Sensitivity study `{config['study']}`",
            "",
            f"Generated {_dt.datetime.now(_dt.UTC).strftime('%Y-%m-%d %H:%M UTC')} by "
            f"railslosh {package_version()} (git {git_revision()}) from the configuration at "
            "the end of this report. Do not edit: rerun `snakemake` to regenerate.",
        ]
    )
    md = summary_page(
        study=config["study"],
        header=header,
        net=net,
        indices=ind,
        ranking=ranking,
        per_track=per_track,
        unsafe=unsafe,
        report_path=path,
        map_path=network.get("map"),
        n_base=int(config["sampling"]["n"]),
        indices_refused=refused,
    )
    md += [
        "Each line's own sizes (the one-track report's answer, per line; extra damage on the "
        "rail with the larger median):",
        "",
        *summary_table(heads),
        "",
    ]
    md += scenarios_section(list(scenarios), indices_paths, labels, scenario_figure, path)
    md += list(sections)
    md += [*_method_appendix(method, config), *_configuration(config)]
    atomic_write_text(path, "\n".join(md))
    back = os.path.relpath(path, _lines_dir(path))
    for name, block, app in zip(tracks, blocks, appendix, strict=True):
        page = line_page(path, name)
        page.parent.mkdir(parents=True, exist_ok=True)
        shown = figure_tracks is None or name in figure_tracks
        note = "" if shown else (
            "Figures are drawn only for the lines in the network ranking's top and those "
            "`report.lines` lists; this line has its tables only.\n\n"
        )  # fmt: skip
        text = (
            f"[Back to the network summary]({back})\n\n{note}{block}\n\n"
            f"## Sensitivity indices of `{name}`\n\n{app}\n"
        )
        atomic_write_text(page, text)
