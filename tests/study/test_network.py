"""A study with several tracks read as a network (docs/network.md): the network's per-run
outputs recomputed with numpy from the tracks' runs, P(worst on network) by hand on a
synthetic two-track case, the GeoJSON of all lines read back with geopandas beside the OSM
ways, the map's labels, and the report's structure (summary first, one page per line)."""

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import xarray as xr
from conftest import FIGS
from railslosh.quantities.network import NETWORK_OUTPUTS
from railslosh.study.analysis import network as net
from railslosh.track.geometry import CURVE_THRESHOLD

SEG = 10.0
OSM = Path(__file__).resolve().parents[3] / "shared/tracks/osm-st-poelten/Sankt_Poelten.geojson"


# ----------------------------------------------------------------- a synthetic network


def synthetic_track(name, profile, static=1.0, unsafe=None, frozen_effect=10.0):
    """runs.nc of a track of len(profile[0, 0]) 10 m segments: damage_profile (run, rail,
    segment) = profile * static, the static damage ``static`` per segment."""
    profile = np.asarray(profile, dtype=float) * static
    n_run, _, n_seg = profile.shape
    start = np.arange(n_seg) * SEG
    total = profile.sum(axis=2)
    un = np.zeros((n_run, 2)) if unsafe is None else np.asarray(unsafe, dtype=float)
    return xr.Dataset(
        {
            "damage_profile": (("run", "rail", "segment"), profile),
            "damage_total": (("run", "rail"), total),
            "damage_index": (("run", "rail"), total / (static * n_seg)),
            "sloshing_effect_frozen": (("run", "rail"), np.full((n_run, 2), frozen_effect)),
            "unsafe": (("run", "rail"), un),
            "lift_off": (("run", "rail"), np.zeros((n_run, 2))),
            "speed_kmh": ("run", np.linspace(30, 70, n_run)),
            "valid": ("run", np.ones(n_run, bool)),
        },
        coords={
            "run": np.arange(n_run),
            "rail": ["right", "left"],
            "segment": np.arange(n_seg),
            "segment_start": ("segment", start),
            "segment_centre": ("segment", start + SEG / 2),
        },
        attrs={"track": name, "references": ["frozen"], "unloading_limit": 0.6},
    )


def synthetic_field(n_seg, curves, p95=None):
    """field.nc of a track with curves ``[(start, end, radius, side), ...]`` (m)."""
    s = np.arange(0.0, n_seg * SEG + 0.25, 0.5)
    k = np.zeros_like(s)
    for a, b, radius, side in curves:
        k[(s >= a) & (s < b)] = (1.0 if side == "left" else -1.0) / radius
    start = np.arange(n_seg) * SEG
    rel = np.ones((3, 2, n_seg)) if p95 is None else np.broadcast_to(p95, (3, 2, n_seg)).copy()
    return xr.Dataset(
        {
            "relative_damage_quantile": (("quantile", "rail", "segment"), rel),
            "relative_damage_mean": (("rail", "segment"), rel[1]),
            "p_hot_spot": (("rail", "segment"), np.zeros((2, n_seg))),
            "curvature": ("station", k),
        },
        coords={
            "rail": ["right", "left"],
            "segment": np.arange(n_seg),
            "segment_start": ("segment", start),
            "segment_end": ("segment", start + SEG),
            "segment_centre": ("segment", start + SEG / 2),
            "quantile": [0.05, 0.5, 0.95],
            "station": s,
        },
        attrs={"crs": "local", "refused": ""},
    )


def two_tracks():
    """Track a: 10 segments, a left curve R 300 m over 20-50 m (segments 2-4) and a right
    curve R 500 m over 70-90 m (segments 7-8); track b: 6 segments, one right curve R 200 m
    over 10-30 m (segments 1-2).  Five runs; where each run's network maximum lies is set:

    run 0: a, right rail, segment 3 (curve a1)         -> a1 right: 1
    run 1: b, left rail, segment 2 (curve b1)          -> b1 left: 1
    run 2: a segment 8 right and b segment 1 right tie -> a2 right: 1/2, b1 right: 1/2
    run 3: a, left rail, segment 5 (a straight)        -> straight left: 1
    run 4: b, right rail, segment 1                    -> b1 right: 1
    """
    a = np.ones((5, 2, 10))
    b = np.ones((5, 2, 6))
    a[0, 0, 3] = 9.0
    b[1, 1, 2] = 7.0
    a[2, 0, 8] = 6.0
    b[2, 0, 1] = 6.0
    a[3, 1, 5] = 5.0
    b[4, 0, 1] = 8.0
    # the static damage differs between the tracks: the worst is taken on the relative damage
    runs = {"a": synthetic_track("a", a, static=2.0), "b": synthetic_track("b", b, static=0.5)}
    fields = {
        "a": synthetic_field(10, [(20, 50, 300.0, "left"), (70, 90, 500.0, "right")]),
        "b": synthetic_field(6, [(10, 30, 200.0, "right")]),
    }
    return runs, fields


def test_p_worst_on_network_by_hand():
    runs, fields = two_tracks()
    acc = net.accumulate(runs.items(), threshold=2.0)
    df = net.hot_spot_ranking(acc, fields, {"a": "Line A", "b": "Line B"})
    p = {(r.track, round(r.km_start, 3), r.rail): r.p_worst for r in df.itertuples() if r.p_worst}
    assert p == pytest.approx(
        {
            ("a", 0.02, "right"): 1 / 5,
            ("b", 0.01, "left"): 1 / 5,
            ("a", 0.07, "right"): 0.5 / 5,
            ("b", 0.01, "right"): 1.5 / 5,
            ("a", 0.05, "left"): 1 / 5,  # the straight 50-70 m of track a
        }
    )
    assert df["p_worst"].sum() == pytest.approx(1.0)
    # one row per curve and rail (3 curves x 2 rails) and the straight that held a worst
    assert len(df) == 7 and (df["kind"] == "curve").sum() == 6
    first = df.iloc[0]
    assert (first.track, first.rail, first.line, first.side) == ("b", "right", "Line B", "right")
    assert first.radius_m == pytest.approx(200.0)
    assert df["p_worst"].is_monotonic_decreasing
    straight = df[df["kind"] == "straight"].iloc[0]
    assert np.isnan(straight.radius_m) and straight.side == ""


def test_network_outputs_by_hand_on_the_synthetic_network():
    runs, fields = two_tracks()
    out = net.network_runs(net.accumulate(runs.items(), threshold=2.0))
    # run 0: track a has 2 x 20 segments at static 2.0, one of them 9 x static: damage
    # 2 * (19 + 9) = 56 against a static 40; track b 12 segments at 0.5: 6 against 6
    assert out["network_damage_total"].values[0] == pytest.approx(56 + 6)
    assert out["network_damage_index"].values[0] == pytest.approx(62 / 46)
    assert out["network_peak_relative_damage"].values == pytest.approx([9, 7, 6, 5, 8])
    # one 10 m segment above 2 x static in each run, two in run 2
    assert out["network_km_above_threshold"].values == pytest.approx([0.01, 0.01, 0.02, 0.01, 0.01])
    # +10 % on every track and rail: +10 % over the network
    assert out["network_sloshing_effect_frozen"].values == pytest.approx(np.full(5, 10.0))
    assert (out["network_unsafe"].values == 0).all()
    for name in NETWORK_OUTPUTS:
        if name in out:
            assert out[name].attrs["units"] == NETWORK_OUTPUTS[name].units
    assert "speed_kmh" in out  # the design's inputs beside the outputs


def test_unsafe_anywhere_and_withheld_damage():
    runs, _ = two_tracks()
    runs["b"]["unsafe"][3, 1] = 1.0
    runs["a"]["damage_profile"][4, 0, 0] = np.nan  # lift-off: the damage of run 4 withheld
    out = net.network_runs(net.accumulate(runs.items()))
    assert out["network_unsafe"].values.tolist() == [0, 0, 0, 1, 0]
    assert np.isnan(out["network_damage_index"].values[4])
    assert np.isfinite(out["network_damage_index"].values[:4]).all()
    assert out["valid"].values.tolist() == [True, True, True, True, False]


def test_different_designs_are_refused():
    runs, _ = two_tracks()
    from railslosh.errors import StudyError

    with pytest.raises(StudyError, match="same design rows"):
        net.accumulate([("a", runs["a"]), ("b", runs["b"].isel(run=slice(0, 3)))])


def test_figure_tracks_follow_the_ranking_and_the_config():
    from railslosh.study.report.network import figure_tracks

    df = pd.DataFrame({"track": ["c", "c", "a", "d", "b"]})
    assert figure_tracks(df, ["a", "b", "c", "d", "e"], k=2) == ["a", "c"]
    assert figure_tracks(df, ["a", "b", "c", "d", "e"], asked=["e"], k=2) == ["a", "c", "e"]


# -------------------------------------------------------- real runs of two small tracks


@pytest.fixture(scope="module")
def real_network(tmp_path_factory):
    """Two OSM lines (../shared; skipped where absent), 2 parameters, N = 8 (32 runs)."""
    if not OSM.exists():
        pytest.skip("../shared/tracks (OSM St. Poelten) not present")
    from railslosh.study.analysis.rail_field import along_rail
    from railslosh.study.design import problem, run_chunk, sample_dataset
    from railslosh.track.readers import load_track
    from railslosh.track.store import read_track_netcdf, write_track_netcdf

    tmp = tmp_path_factory.mktemp("network")
    prob = problem(
        {
            "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.8},
            "speed_kmh": {"distribution": "uniform", "low": 30, "high": 80},
        }
    )
    samples = sample_dataset(prob, {"method": "sobol", "n": 8, "seed": 3})
    runs, fields, tracks = {}, {}, {}
    for line in ("Traisentalbahn", "Wachaubahn"):
        name = line.lower()
        write_track_netcdf(load_track(OSM, line_name=line, speed_limits="none"), tmp / f"{name}.nc")
        track = read_track_netcdf(tmp / f"{name}.nc")
        runs[name] = run_chunk(track, samples, 0, samples.sizes["run"])
        fields[name] = along_rail(
            runs[name], samples, track, analysis={"convergence_resamples": 20, "seed": 1}
        )
        tracks[name] = track
    return tmp, samples, runs, fields, tracks


def test_network_outputs_recomputed_with_numpy(real_network):
    _, samples, runs, fields, _ = real_network
    acc = net.accumulate(runs.items(), threshold=2.0)
    out = net.network_runs(acc)
    D = {t: r["damage_profile"].transpose("run", "rail", "segment").values for t, r in runs.items()}
    # the static damage of one segment from its definition: damage_total / damage_index is
    # the static damage of the rail's whole length
    static_len = {
        t: (r["damage_total"] / r["damage_index"]).transpose("run", "rail").values
        for t, r in runs.items()
    }
    total = sum(d.sum(axis=(1, 2)) for d in D.values())
    static = sum(s.sum(axis=1) for s in static_len.values())
    ok = out["valid"].values
    assert ok.all()  # no lift-off at these speeds
    assert "fill_level" in out and "overturning_acceleration" not in out  # inputs only
    np.testing.assert_allclose(out["network_damage_total"].values, total, rtol=1e-12)
    np.testing.assert_allclose(out["network_damage_index"].values, total / static, rtol=1e-12)
    rel = {t: D[t] / (static_len[t] / D[t].shape[2])[:, :, None] for t in D}
    peak = np.max(np.stack([r.max(axis=(1, 2)) for r in rel.values()]), axis=0)
    np.testing.assert_allclose(out["network_peak_relative_damage"].values, peak, rtol=1e-12)
    km = sum((r > 2.0).any(axis=1).sum(axis=1) * SEG / 1000 for r in rel.values())
    np.testing.assert_allclose(out["network_km_above_threshold"].values, km, rtol=1e-12)
    frozen = sum(
        (r["damage_total"] / (1 + r["sloshing_effect_frozen"] / 100)).sum("rail").values
        for r in runs.values()
    )
    np.testing.assert_allclose(
        out["network_sloshing_effect_frozen"].values, 100 * (total / frozen - 1), rtol=1e-10
    )
    unsafe = np.any([r["unsafe"].values.max(axis=1) > 0.5 for r in runs.values()], axis=0)
    assert out["network_unsafe"].values.tolist() == unsafe.astype(float).tolist()
    # P(worst on network): the argmax over all tracks' segments, counted per curve
    df = net.hot_spot_ranking(acc, fields)
    names = list(rel)
    best = np.argmax(np.stack([r.max(axis=(1, 2)) for r in rel.values()]), axis=0)
    expected = np.zeros(len(df))
    for i, t in enumerate(best):
        r = rel[names[t]][i]
        rail, seg = np.unravel_index(np.argmax(r), r.shape)
        centre = runs[names[t]]["segment_centre"].values[seg]
        row = np.flatnonzero(
            (df["track"] == names[t]).values
            & (df["rail"] == ["right", "left"][rail]).values
            & (df["km_start"].values * 1000 <= centre)
            & (centre < df["km_end"].values * 1000)
        )
        assert row.size == 1  # the curve (or straight) of the run's worst segment
        expected[row[0]] += 1 / len(best)
    np.testing.assert_allclose(df["p_worst"].values, expected, atol=1e-12)
    # indices of the network outputs through the study's method (Sobol)
    ind = net.network_indices(out, samples, {"num_resamples": 20})
    assert "network_damage_index" in ind["output"].values
    st = ind["ST"].sel(output="network_damage_index").values
    assert np.all(np.isfinite(st)) and st.max() > 0.5  # the speed drives the damage


def test_network_geojson_read_back_beside_the_osm_ways(real_network, tmp_path):
    _, _, runs, fields, tracks = real_network
    import geopandas as gpd
    from shapely.geometry import LineString, Point

    path = tmp_path / "segments.geojson"
    fc = net.network_geojson(fields, {t: t.capitalize() for t in fields}, path=path)
    assert "crs" not in fc and "skipped" not in fc
    gdf = gpd.read_file(path)
    assert gdf.crs.to_epsg() == 4326
    n_seg = sum(2 * f.sizes["segment"] for f in fields.values())
    assert len(gdf) == n_seg
    for col, kind in (("line", str), ("track", str), ("rail", str)):
        assert gdf[col].map(type).eq(kind).all()
    assert gdf["km"].dtype.kind == "f" and gdf["relative_damage_p95"].dtype.kind == "f"
    assert set(gdf["line"]) == {"Traisentalbahn", "Wachaubahn"}
    assert (gdf["km"] * 1000).round(6).eq((gdf["station_centre"]).round(6)).all()
    radius = gdf["curve_radius_m"]
    assert radius.notna().any() and radius.isna().any() and (radius.dropna() > 0).all()
    for t, track in tracks.items():
        lon, lat = track.lonlat[:, 0], track.lonlat[:, 1]
        metric = (
            f"+proj=tmerc +lat_0={np.mean(lat)} +lon_0={np.mean(lon)} +k=1 +ellps=WGS84 +units=m"
        )
        way = gpd.GeoSeries([LineString(np.c_[lon, lat])], crs=4326).to_crs(metric).iloc[0]
        mine = gdf[gdf["track"] == t].to_crs(metric)
        assert len(mine) == 2 * fields[t].sizes["segment"]
        # every segment's curve radius is the one of the curve holding its centre
        k = np.interp(mine["station_centre"], track.station, np.abs(track.curvature))
        straight = mine["curve_radius_m"].isna().values
        assert (k[~straight] > 0).all() and (k[straight] <= CURVE_THRESHOLD + 1e-12).mean() > 0.5
        for rail in ("right", "left"):
            pts = [Point(c) for g in mine[mine["rail"] == rail].geometry for c in g.coords]
            d = np.array([way.distance(p) for p in pts[::5]])
            assert d.max() < 1.0 and abs(np.median(d) - 0.745) < 0.01, (t, rail, d.max())


def test_network_map_labels_do_not_overlap(real_network, tmp_path, monkeypatch):
    _, _, runs, fields, _ = real_network
    import matplotlib.pyplot as plt
    from railslosh.study.report import network_map

    kept = []
    monkeypatch.setattr(network_map, "save_figure", lambda fig, path: kept.append(fig))
    acc = net.accumulate(runs.items())
    df = net.hot_spot_ranking(acc, fields, {t: t for t in fields})
    drawn = network_map.plot_network_map(fields, df, tmp_path / "map.png", k=10)
    assert drawn == list(fields)
    (fig,) = kept
    ax = fig.axes[0]
    r = fig.canvas.get_renderer()
    anns = [t for t in ax.texts if " km " in t.get_text()]
    assert len(anns) >= 5
    boxes = [a.get_window_extent(r) for a in anns]
    frame = ax.patch.get_window_extent(r)
    for i, b in enumerate(boxes):
        assert frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1
        for c in boxes[i + 1 :]:
            assert not b.overlaps(c)
    assert any("OpenStreetMap" in t.get_text() for t in ax.texts)
    assert abs(ax.get_aspect() - 1 / np.cos(np.deg2rad(48.1))) < 0.01  # equal-aspect there
    plt.close(fig)


# ----------------------------------------------------------------- the report's structure


def fake_network(n_tracks, n_runs=64, seed=0):
    """The summary page's inputs of a network of ``n_tracks`` fake lines."""
    rng = np.random.default_rng(seed)
    tracks = [f"line-{i:02d}" for i in range(n_tracks)]
    runs = xr.Dataset(
        {
            "network_sloshing_effect_frozen": ("run", rng.uniform(1, 10, n_runs)),
            "network_sloshing_effect_damped": ("run", rng.uniform(1, 5, n_runs)),
            "network_damage_index": ("run", rng.uniform(1, 2, n_runs)),
            "network_peak_relative_damage": ("run", rng.uniform(3, 9, n_runs)),
            "network_km_above_threshold": ("run", rng.uniform(0, 30, n_runs)),
            "network_unsafe": ("run", (rng.uniform(size=n_runs) < 0.1).astype(float)),
            "network_lift_off": ("run", np.zeros(n_runs)),
            "valid": ("run", np.ones(n_runs, bool)),
        },
        attrs={"threshold": 2.0},
    )
    ranking = pd.DataFrame(
        {
            "line": [t.upper() for t in tracks for _ in range(3)],
            "track": [t for t in tracks for _ in range(3)],
            "kind": "curve",
            "km": rng.uniform(0, 20, 3 * n_tracks),
            "radius_m": rng.uniform(200, 900, 3 * n_tracks),
            "side": "left",
            "rail": "right",
            "relative_damage_p95": rng.uniform(2, 12, 3 * n_tracks),
            "p_worst": rng.dirichlet(np.ones(3 * n_tracks)),
        }
    ).sort_values("p_worst", ascending=False)
    per_track = {
        t: {"length_km": 10.0, "curves": 3, "max_p95": 5.0, "p_worst": 1 / n_tracks} for t in tracks
    }
    return tracks, runs, ranking, per_track


@pytest.mark.parametrize("n_tracks", [2, 40])
def test_summary_page_reads_the_same_for_2_and_40_lines(n_tracks, tmp_path):
    from railslosh.study.report.network import line_page, summary_page

    tracks, runs, ranking, per_track = fake_network(n_tracks)
    report = tmp_path / "reports" / "study.md"
    md = summary_page(
        study="s",
        header="# Sensitivity study `s`",
        net=runs,
        indices=None,
        ranking=ranking,
        per_track=per_track,
        unsafe=dict.fromkeys(tracks, 0.0),
        report_path=report,
        map_path=tmp_path / "results" / "network" / "map.png",
    )
    text = "\n".join(md)
    # the summary comes first: sizes, ranking, map, indices, validity, then the lines
    order = [
        "## The network",
        "for the network, per run",
        "hot spots (top 10 curves)",
        "![Network map",
        "### Which parameters",
        "### Validity",
        "## The lines",
    ]
    at = [text.index(s) for s in order]
    assert at == sorted(at)
    ranked = text.split("hot spots (top 10 curves)")[1].split("![Network map")[0]
    assert ranked.count("\n| ") == 1 + min(10, 3 * n_tracks)  # header + at most 10 curves
    # everything but the table of the lines has the same length whatever the network's size
    head = text.split("## The lines")[0]
    assert len(head.splitlines()) < 60
    lines = text.split("## The lines")[1]
    assert lines.count("](lines/") == 0 and lines.count("](study/lines/") == n_tracks
    for t in tracks:
        assert f"[`{t}`](study/lines/{t}.md)" in lines
        assert line_page(report, t) == tmp_path / "reports" / "study" / "lines" / f"{t}.md"
    assert "](../results/network/map.png)" in text


def test_report_of_a_real_network(real_network, tmp_path):
    """write_report on two real lines: the summary page first, the line pages exist and
    every link of the summary and of the pages resolves to a file."""
    import re

    from railslosh.study.analysis.network import analyse_network, lines_csv, ranking_csv
    from railslosh.study.report.document import write_report
    from railslosh.track.store import write_track_netcdf

    tmpd, samples, runs, fields, tracks = real_network
    res_dir = tmp_path / "results"
    rep = tmp_path / "reports"
    paths = {"runs": [], "indices": [], "field": [], "track": []}
    from railslosh.study.analysis import analyse

    outputs = [{"quantity": "hot_spot_ratio"}, {"quantity": "sloshing_effect_frozen"}]
    for t in tracks:
        d = res_dir / t
        d.mkdir(parents=True)
        runs[t].to_netcdf(d / "runs.nc")
        analyse(runs[t], samples, outputs, {"num_resamples": 20}).to_netcdf(d / "indices.nc")
        fields[t].to_netcdf(d / "field.nc")
        write_track_netcdf(tracks[t], d / "track.nc")
        for k, f in (("runs", "runs"), ("indices", "indices"), ("field", "field")):
            paths[k].append(d / f"{f}.nc")
        paths["track"].append(d / "track.nc")
    res = analyse_network(runs.items(), fields, samples, analysis={"num_resamples": 20})
    nd = res_dir / "network"
    nd.mkdir()
    res["runs"].to_netcdf(nd / "runs.nc")
    res["indices"].to_netcdf(nd / "indices.nc")
    ranking_csv(res["ranking"], nd / "hotspots.csv")
    lines_csv(res["summary"], {}, nd / "lines.csv")
    (nd / "map.png").write_bytes(b"")
    figdir = rep / "study"
    figdir.mkdir(parents=True)
    shown = [list(tracks)[0]]
    for t in shown:
        for fig in FIGS:
            (figdir / f"{t}-{fig}.png").write_bytes(b"")
    config = {
        "study": "study",
        "sampling": {"method": "sobol", "n": 8},
        "analysis": {"conf_level": 0.95},
        "parameters": {},
    }
    report = rep / "study.md"
    write_report(
        report,
        config=config,
        tracks={t: str(OSM) for t in tracks},
        runs_paths=paths["runs"],
        indices_paths=paths["indices"],
        field_paths=paths["field"],
        track_paths=paths["track"],
        figure_dir=figdir,
        network={
            k: nd / f
            for k, f in (
                ("runs", "runs.nc"),
                ("indices", "indices.nc"),
                ("hotspots", "hotspots.csv"),
                ("lines", "lines.csv"),
                ("map", "map.png"),
            )
        },  # fmt: skip
        figure_tracks=shown,
    )
    text = report.read_text()
    assert text.index("## The network") < text.index("## The lines") < text.index("## Config")
    assert "## Track `" not in text  # the lines' sections are on their own pages
    pages = [line_md for line_md in (rep / "study" / "lines").glob("*.md")]
    assert sorted(p.stem for p in pages) == sorted(tracks)

    def links(md, where):
        for target in re.findall(r"\]\(([^)#]+)\)", md):
            if "://" in target:
                continue
            assert (where.parent / target).resolve().exists(), (where, target)

    links(text, report)
    for p in pages:
        body = p.read_text()
        links(body, p)
        assert body.startswith("[Back to the network summary](../../study.md)")
        assert "## Track `" in body and "Sensitivity indices of" in body
        if p.stem in shown:
            assert "-map-damage.png)" in body
        else:
            assert "![" not in body and "tables only" in body


def test_the_ranking_carries_each_curves_extra_damage_over_frozen_cargo():
    """Per curve and rail, the 5 %, 50 % and 95 % quantiles over the valid runs of the
    runs.nc's ``element_sloshing_effect_frozen`` (run, rail, element); NaN where the stored
    elements are not the field's."""
    from railslosh.track.curves import track_elements

    runs, fields = two_tracks()
    rng = np.random.default_rng(3)
    effect = {}
    for name in ("a", "b"):
        el = track_elements(fields[name]["station"].values, fields[name]["curvature"].values)
        eff = rng.normal(5.0, 2.0, (5, 2, len(el)))
        effect[name] = eff
        runs[name] = (
            runs[name]
            .assign(element_sloshing_effect_frozen=(("run", "rail", "element"), eff))
            .assign_coords(element_start=("element", el["start"].values))
        )
    # track b's elements stored with another start: not the field's, so no column
    runs["b"] = runs["b"].assign_coords(element_start=runs["b"]["element_start"] + 0.5)
    acc = net.accumulate(runs.items(), threshold=2.0)
    df = net.hot_spot_ranking(acc, fields)
    el_a = track_elements(fields["a"]["station"].values, fields["a"]["curvature"].values)
    for r in df[df["track"] == "a"].itertuples():
        e = int(np.flatnonzero(np.isclose(el_a["start"].values / 1000.0, r.km_start))[0])
        j = ["right", "left"].index(r.rail)
        q05, q50, q95 = np.quantile(effect["a"][:, j, e], [0.05, 0.5, 0.95])
        assert r.extra_over_frozen_median == pytest.approx(q50)
        assert r.extra_over_frozen_p05 == pytest.approx(q05)
        assert r.extra_over_frozen_p95 == pytest.approx(q95)
    assert df[df["track"] == "b"]["extra_over_frozen_median"].isna().all()
    table = net.ranking_table(df)
    assert table[0][-1].startswith("extra over frozen")
    row_a = next(r for r in table[1:] if r[2] == "`a`")
    assert row_a[-1].endswith("%)") and " to " in row_a[-1]
