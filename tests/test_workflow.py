"""End to end: the workflow on tiny studies in temporary working directories."""

import json
import os
import re
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import xarray as xr
import yaml
from conftest import (
    CONFIGS,
    FIGS,
    HEAVY_MODULES,
    ROOT,
    SNAKEFILE,
    TINY_TRACKS,
    copy_study,
    dag_imports,
    load_config,
    planned_jobs,
    snakemake,
    tiny_config,
    workdir,
    write_config,
)

pytestmark = pytest.mark.slow
TINY = CONFIGS / "tiny.yaml"
RES = "results/tiny"
# the default profile hides Snakemake's block of each job (quiet: rules); these show them
RULE_BLOCKS = ("--quiet", "host")


def _without_provenance(ds):
    ds = ds.copy()
    ds.attrs = {k: v for k, v in ds.attrs.items() if k not in ("history", "source")}
    return ds


def assert_same_results(a_dir, b_dir, files):
    """Bit-identical values, coordinates and attributes (creation time and git revision aside)."""
    for f in files:
        with xr.open_dataset(a_dir / f) as a, xr.open_dataset(b_dir / f) as b:
            assert _without_provenance(a).identical(_without_provenance(b)), f


def test_every_declared_output_exists(tiny_study):
    n_runs = 16 * (4 + 2)
    assert (tiny_study / RES / "samples.nc").exists()
    for t in TINY_TRACKS:
        chunks = sorted((tiny_study / RES / t / "chunks").glob("*.nc"))
        assert len(chunks) == int(np.ceil(n_runs / 40))
        for name in ("track.nc", "runs.nc", "indices.nc", "indices.csv"):
            assert (tiny_study / RES / t / name).stat().st_size > 0
        for f in FIGS:
            assert (tiny_study / "reports" / "tiny" / f"{t}-{f}.png").stat().st_size > 5000
            assert (tiny_study / "reports" / "tiny" / f"{t}-{f}.svg").exists()
        assert (tiny_study / RES / "logs" / "gather" / f"{t}.log").exists()
    report = (tiny_study / "reports" / "tiny.md").read_text()
    # two tracks are a network (docs/network.md): the summary first, a page per line
    assert report.index("## The network") < report.index("## The lines")
    for t in TINY_TRACKS:
        page = (tiny_study / "reports" / "tiny" / "lines" / f"{t}.md").read_text()
        assert f"](tiny/lines/{t}.md)" in report
        assert f"Track `{t}`" in page
        assert f"](../{t}-indices.png)" in page
        assert "log_hot_spot_ratio_right" in page
    for f in ("runs.nc", "indices.nc", "hotspots.csv", "segments.geojson", "map.png"):
        assert (tiny_study / RES / "network" / f).stat().st_size > 0
    assert "num_resamples: 50" in report and "tracks/main-line.yaml" in report
    assert not list(tiny_study.rglob(".*.tmp")), "temporary files left behind"


def test_netcdf_files_explain_themselves(tiny_study):
    with xr.open_dataset(tiny_study / RES / "samples.nc") as s:
        assert s.sizes["run"] == 96
        assert s["speed_kmh"].attrs["units"] == "km/h"
        assert s.attrs["seed"] == 5 and "problem" in s.attrs
        assert "rule sample" in s.attrs["history"]
        assert set(json.loads(s.attrs["configuration"])) == {"parameters", "sampling"}
    with xr.open_dataset(tiny_study / RES / "paper-path" / "runs.nc") as r:
        assert r["run"].values.tolist() == list(range(96))
        expect = {
            "hot_spot_ratio": "1",
            "damage_index": "1",
            "damage_total": "N^n",
            "peak_force": "N",
            "sloshing_effect_damped": "percent",
            "sloshing_effect_frozen": "percent",
            "hot_spot_station": "m",
            "fill_level": "1",
            "speed_kmh": "km/h",
            "damage_exponent": "1",
        }
        for name, unit in expect.items():
            assert r[name].attrs["units"] == unit, name
            assert r[name].attrs["long_name"]
        assert r["damage_profile"].dims == ("run", "rail", "segment")
        for key in ("title", "history", "source", "Conventions", "configuration"):
            assert key in r.attrs
        # the history names the rule, not Snakemake's temporary copy of the script
        assert r.attrs["history"].endswith(
            "created by: railslosh workflow, rule gather (track=paper-path)"
        )
        cfg = yaml.safe_load(r.attrs["configuration"])
        assert cfg["sampling"]["n"] == 16 and cfg["chunk_size"] == 40
        assert "analysis" not in cfg  # the runs do not depend on it
        assert r["hot_spot_ratio"].sel(rail="right").min() >= 1.0
    with xr.open_dataset(tiny_study / RES / "paper-path" / "indices.nc") as ind:
        assert set(ind["output"].values) == {
            "hot_spot_ratio_right",
            "log_hot_spot_ratio_right",
            "sloshing_effect_damped_right",
        }
        assert ind["ST"].dims == ("output", "parameter")
        assert ind["ST_convergence"].sizes["base_samples"] == 4
        assert json.loads(ind.attrs["configuration"])["analysis"]["num_resamples"] == 50


def test_results_do_not_depend_on_chunk_size(tiny_study, tmp_path):
    cfg = write_config(tmp_path, tiny_config(chunk_size=96))
    proc = snakemake(tmp_path, f"{RES}/paper-path/runs.nc", configfile=cfg)
    assert proc.returncode == 0, proc.stderr[-3000:]
    with (
        xr.open_dataset(tiny_study / RES / "paper-path" / "runs.nc") as a,
        xr.open_dataset(tmp_path / RES / "paper-path" / "runs.nc") as b,
    ):
        for name in a.data_vars:
            if a[name].dtype.kind == "f":
                np.testing.assert_allclose(
                    a[name].values, b[name].values, rtol=1e-12, atol=0, err_msg=name
                )


def test_a_missing_chunk_is_rebuilt_with_what_depends_on_it(tiny_study, tmp_path):
    wd = copy_study(tiny_study, tmp_path / "study")
    (wd / RES / "paper-path" / "chunks" / "0001.nc").unlink()
    proc = snakemake(wd, "-n")  # every result file is a target of `all`
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert planned_jobs(proc) == {
        "simulate": 1,
        "gather": 1,
        "indices": 1,
        "field": 1,
        "figures": 1,
        "network": 1,
        "report": 1,
        "conclusions": 1,
        "all": 1,
    }


def test_every_result_file_missing_is_rebuilt(tiny_study, tmp_path):
    wd = copy_study(tiny_study, tmp_path / "study")
    for f in ("samples.nc", "main-line/indices.csv", "main-line/track.nc"):
        (wd / RES / f).unlink()
    (wd / "reports" / "tiny" / "paper-path-scatter.svg").unlink()
    jobs = planned_jobs(snakemake(wd, "-n"))
    assert jobs["sample"] == 1 and jobs["prepare_track"] == 1 and jobs["figures"] == 2, jobs


def test_changing_num_resamples_reruns_only_the_analysis(tiny_study, tmp_path):
    cfg = tiny_config(analysis={"num_resamples": 60})
    proc = snakemake(tiny_study, "-n", configfile=write_config(tmp_path, cfg))
    assert proc.returncode == 0, proc.stderr[-3000:]
    # the analysis: the indices, the indices along the rail, their figures and the report
    assert planned_jobs(proc) == {
        "indices": 2,
        "field": 2,
        "figures": 2,
        "network": 1,
        "report": 1,
        "conclusions": 1,
        "all": 1,
    }
    # and the unchanged study plans nothing
    assert planned_jobs(snakemake(tiny_study, "-n")) == {}


def test_configfile_replaces_config_yaml_and_studies_live_side_by_side(tiny_study, tmp_path):
    wd = copy_study(tiny_study, tmp_path / "study")  # config.yaml there is the tiny study
    before = {p: p.stat().st_mtime_ns for p in (wd / RES).rglob("*.nc")}
    two = CONFIGS / "two-params.yaml"
    proc = snakemake(wd, configfile=two)
    assert proc.returncode == 0, proc.stderr[-3000:]
    with xr.open_dataset(wd / "results" / "two-params" / "samples.nc") as s:
        # not merged into config.yaml's four parameters
        assert json.loads(s.attrs["problem"])["names"] == ["fill_level", "speed_kmh"]
        assert s.sizes["run"] == 16 * (2 + 2)
    with xr.open_dataset(wd / "results" / "two-params" / "paper-path" / "runs.nc") as r:
        assert (r["damage_exponent"].values == 3).all()  # fixed
        assert not (wd / "results" / "two-params" / "main-line").exists()
    assert (wd / "reports" / "two-params.md").exists()
    assert {p: p.stat().st_mtime_ns for p in (wd / RES).rglob("*.nc")} == before
    # switching back and forth plans nothing
    assert planned_jobs(snakemake(wd, "-n", configfile=TINY)) == {}
    assert planned_jobs(snakemake(wd, "-n", configfile=two)) == {}


def test_default_profile_is_loaded_and_reruns_incomplete_jobs(tiny_study, tmp_path):
    import base64

    wd = copy_study(tiny_study, tmp_path / "study")
    chunk = f"{RES}/main-line/chunks/0002.nc"
    # what a kill -9 can leave: the output is there, Snakemake never marked it complete
    marker = wd / ".snakemake" / "incomplete" / base64.urlsafe_b64encode(chunk.encode()).decode()
    marker.parent.mkdir(parents=True, exist_ok=True)
    marker.write_text('{"external_jobid": null}')
    proc = snakemake(wd, "-n")
    assert "workflow specific profile" in proc.stderr and "profiles/default" in proc.stderr
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert planned_jobs(proc)["simulate"] == 1
    proc = snakemake(wd, "-n", "--workflow-profile", "none")
    assert proc.returncode != 0 and "IncompleteFilesException" in proc.stdout + proc.stderr


def test_kill_minus_9_then_a_plain_rerun_gives_identical_results(tiny_study, tmp_path):
    # the tiny study on one of its tracks: the same files as the tiny study's for that track
    cfg = write_config(tmp_path / "killed", tiny_config(tracks=["tracks/paper-path.yaml"]))
    wd = cfg.parent
    cmd = [
        sys.executable,
        "-m",
        "snakemake",
        "-s",
        str(SNAKEFILE),
        "--cores",
        "2",
        "--configfile",
        str(cfg),
    ]
    proc = subprocess.Popen(
        cmd, cwd=wd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    logs = wd / RES / "logs" / "simulate"
    t0 = time.monotonic()
    try:
        while not list(logs.glob("*/*.log")) and time.monotonic() - t0 < 120:
            time.sleep(0.01)  # until a simulate job has started
        time.sleep(0.3)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # Snakemake and its jobs
        proc.wait()
    assert len(list((wd / RES).glob("*/chunks/*.nc"))) < 3
    locked = list((wd / ".snakemake" / "locks").glob("*.lock"))
    rerun = snakemake(wd, configfile=cfg)  # a plain rerun: the stale lock is removed
    assert rerun.returncode == 0, rerun.stderr[-3000:]
    if locked:
        assert "removed the stale lock of an interrupted run" in rerun.stderr
    files = [f"{RES}/samples.nc"] + [f"{RES}/paper-path/{f}" for f in ("runs.nc", "indices.nc")]
    assert_same_results(tiny_study, wd, files)
    assert not list(wd.rglob(".*.tmp")), "temporary files left behind"


def test_a_lock_of_a_running_snakemake_is_kept(tiny_study, tmp_path):
    """Only a lock whose process is gone is stale: while the recorded process runs, the lock
    files stay and a run is refused in one line; once it is gone, the next run removes them
    and says so.  The record here is the single shared one of earlier versions
    (.snakemake/railslosh-run.json); the per-run records are tested in tests/test_locks.py."""
    import socket

    wd = copy_study(tiny_study, tmp_path / "study")
    locks = wd / ".snakemake" / "locks"
    locks.mkdir(parents=True, exist_ok=True)
    for kind in ("input", "output"):
        (locks / f"0.{kind}.lock").write_text(f"{RES}/samples.nc\n")
    record = wd / ".snakemake" / "railslosh-run.json"
    record.write_text(json.dumps({"host": socket.gethostname(), "pid": os.getpid()}))  # alive
    proc = snakemake(wd)
    assert proc.returncode == 1 and "removed the stale lock" not in proc.stderr
    assert "railslosh: refused: another Snakemake run holds a lock" in proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert len(list(locks.glob("*.lock"))) == 2 and record.exists()
    record.write_text(json.dumps({"host": socket.gethostname(), "pid": 2**22 + 12345}))  # gone
    proc = snakemake(wd)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "removed the stale lock of an interrupted run" in proc.stderr
    assert not list(locks.glob("*.lock")) and not record.exists()


def test_corrupt_chunk_is_named_deleted_and_rebuilt(tiny_study, tmp_path):
    wd = copy_study(tiny_study, tmp_path / "study")
    chunk = wd / RES / "paper-path" / "chunks" / "0001.nc"
    os.truncate(chunk, 100_000)
    proc = snakemake(wd)
    assert proc.returncode != 0
    assert f"{RES}/paper-path/chunks/0001.nc is unreadable (truncated or corrupt" in proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert not chunk.exists() and not (wd / RES / "paper-path" / "runs.nc").exists()
    proc = snakemake(wd)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert_same_results(
        tiny_study, wd, [f"{RES}/paper-path/chunks/0001.nc", f"{RES}/paper-path/runs.nc"]
    )


def test_truncated_result_files_are_named_and_rebuilt_by_a_plain_rerun(tiny_study, tmp_path):
    """No job reads segments.csv, the figures, indices.csv or the report: a damaged one is
    found when a plain run starts (one line each) and its job reruns."""
    from railslosh.io.check import problem

    wd = copy_study(tiny_study, tmp_path / "study")
    damaged = [
        f"{RES}/main-line/segments.csv",
        f"{RES}/main-line/indices.csv",
        "reports/tiny/paper-path-indices.png",
        "reports/tiny/paper-path-map-damage.svg",
        "reports/tiny.md",
    ]
    for f in damaged:
        os.truncate(wd / f, (wd / f).stat().st_size // 2)
    proc = snakemake(wd, "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("railslosh:")]
    assert len(lines) == len(damaged), lines
    for f in damaged:
        assert any(ln.startswith(f"railslosh: {f} is invalid (") for ln in lines), f
    jobs = planned_jobs(proc)
    assert jobs["indices"] == 1 and jobs["field"] == 1 and jobs["figures"] == 2, jobs
    assert jobs["report"] == 1 and "simulate" not in jobs and "gather" not in jobs, jobs
    proc = snakemake(wd)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for f in damaged:
        last = ("## Configuration", "```\n") if f.endswith(".md") else (None, None)
        assert problem(wd / f, last_section=last[0], ends_with=last[1]) is None, f
    assert planned_jobs(snakemake(wd, "-n")) == {}


def test_a_script_runs_by_hand_through_mock_snakemake(tiny_study, tmp_path):
    wd = copy_study(tiny_study, tmp_path / "study")
    (wd / RES / "main-line" / "runs.nc").unlink()
    proc = subprocess.run(
        [
            sys.executable,
            str(ROOT / "workflow" / "scripts" / "gather.py"),
            "--configfile",
            str(TINY),
            "track=main-line",
        ],
        cwd=wd,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "gather main-line: 96 runs from 3 chunks" in proc.stderr
    assert_same_results(tiny_study, wd, [f"{RES}/main-line/runs.nc"])
    with xr.open_dataset(wd / RES / "main-line" / "runs.nc") as r:
        assert "rule gather (track=main-line)" in r.attrs["history"]


def test_building_the_dag_imports_nothing_heavy(tiny_study):
    imported = dag_imports(tiny_study)
    assert "railslosh.study.config" in imported
    for heavy in HEAVY_MODULES:
        assert heavy not in imported, heavy


@pytest.mark.parametrize(
    "change, message",
    [
        ({"chunk_size": 0}, "chunk_size: must be >= 1"),
        ({"sampling": {"n": 24}}, "sampling.n = 24"),
        (
            {"sampling": {"n": 16, "until_ci": 0.02, "max_n": 48}},
            "sampling.max_n = 48: must be a power of two >= sampling.n = 16",
        ),
        (
            {
                "parameters": {
                    "fill_level": {"distribution": "uniform", "low": 0.3, "high": 1.3},
                    "speed_kmh": {"distribution": "uniform", "low": 30, "high": 70},
                }
            },
            "parameters.fill_level.high: 1.3 is outside the allowed range of fill_level (0, 1)",
        ),
        (
            {"tracks": ["does/not/exist.yaml"]},
            "tracks[0]: file 'does/not/exist.yaml' does not exist",
        ),
        ({"sampling_typo": {"n": 16}}, "sampling_typo: unknown key; allowed: study, results_dir"),
    ],
)
def test_bad_config_stops_before_any_job(tmp_path, change, message):
    proc = snakemake(tmp_path, "-n", configfile=write_config(tmp_path, tiny_config(**change)))
    assert proc.returncode != 0
    assert f"railslosh: configuration error: {message}" in proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()


def test_lint_and_format_clean():
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "--lint"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert "Lints for" not in proc.stdout + proc.stderr, proc.stdout[-3000:]
    fmt = subprocess.run(
        [sys.executable, "-m", "snakefmt", "--check", "Snakefile", "workflow/rules"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert fmt.returncode == 0, fmt.stderr[-3000:]


def test_snakemake_report_works(tiny_study, tmp_path):
    proc = snakemake(tiny_study, "--report", str(tmp_path / "report.html"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    html = (tmp_path / "report.html").read_text(errors="replace")
    assert len(html) > 100_000 and "Sensitivity indices" in html


def test_morris_screening_study(tmp_path):
    proc = snakemake(workdir(tmp_path), configfile=CONFIGS / "morris.yaml")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert load_config("morris")["study"] == "morris"
    with xr.open_dataset(tmp_path / "results" / "morris" / "paper-path" / "indices.nc") as ind:
        assert ind.attrs["method"] == "morris"
        mu = ind["mu_star"].sel(output="log_hot_spot_ratio_right")
        assert str(mu.idxmax().values) == "speed_kmh"  # speed dominates, as in the Sobol study
    assert "mu* speed_kmh" in (tmp_path / "reports" / "morris.md").read_text()


def test_along_the_rail_field_maps_and_geojson(tiny_study, tmp_path):
    """field.nc (indices of ln relative segment damage, hot spots), segments.csv (a local
    track has no GeoJSON), the maps, the report's hot-spot table, and `railslosh map` on the
    study's folder (georeferenced with --origin)."""
    from railslosh.cli.main import main as cli

    folder = tiny_study / RES / "paper-path"
    with xr.open_dataset(folder / "field.nc") as f:
        assert f.attrs["refused"] == "" and f.attrs["crs"] == "local"
        assert f["ST"].dims == ("rail", "segment", "parameter")
        np.testing.assert_allclose(f["p_hot_spot"].sum("segment"), 1.0, rtol=1e-12)
        n_seg = f.sizes["segment"]
    # a track in local metres: no GeoJSON, its segments with local x/y in segments.csv
    assert not (folder / "segments.geojson").exists()
    lines = (folder / "segments.csv").read_text().splitlines()
    assert lines[0].startswith("# x, y: m (local plan") and len(lines) == 2 + 2 * n_seg
    for fig in ("map-damage", "map-dominant", "along-track", "validity"):
        assert (tiny_study / "reports" / "tiny" / f"paper-path-{fig}.png").stat().st_size > 5000
    report = (tiny_study / "reports" / "tiny" / "lines" / "paper-path.md").read_text()
    assert "### Hot spots by curve" in report and "P(hot spot)" in report
    assert "### Validity" in report
    out = tmp_path / "map.geojson"
    assert cli(["map", str(folder), "--out", str(out)]) == 2  # local: needs --origin
    assert not out.exists()
    args = ["map", str(folder), "--out", str(out), "--origin", "9.3767,47.4245,30"]
    assert cli([*args, "--png", str(tmp_path / "m.png")]) == 0
    fc = json.loads(out.read_text())
    assert "crs" not in fc and len(fc["features"]) == 2 * n_seg
    lon, lat = np.asarray(fc["features"][0]["geometry"]["coordinates"][0])
    assert abs(lon - 9.3767) < 1e-4 and abs(lat - 47.4245) < 1e-4  # the start, 0.745 m aside
    assert cli(["map", str(tmp_path), "--out", str(out)]) == 2  # no field.nc there


def test_a_geographic_track_gets_its_geojson_from_its_field_job(tmp_path):
    """A track with an origin is geographic: its field job (rule field_geojson) also writes
    segments.geojson, one job per track (no job of its own); the local track's job (rule
    field) writes none.  The GeoJSON is the field's: a Feature per segment and rail, in
    lon/lat from the origin, its properties those of field.nc."""
    cfg = tiny_config(
        study="geo",
        tracks=[
            {"file": "tracks/paper-path.yaml", "name": "geo", "origin": ORIGIN},
            "tracks/main-line.yaml",
        ],
        figures={"svg": False},
    )
    wd = workdir(tmp_path)
    path = write_config(wd, cfg)
    dry = snakemake(wd, "-n", configfile=path)
    assert dry.returncode == 0, dry.stderr[-3000:]
    jobs = planned_jobs(dry)
    assert jobs["field"] == 1 and jobs["field_geojson"] == 1 and "geojson" not in jobs, jobs
    proc = snakemake(wd, configfile=path)
    assert proc.returncode == 0, proc.stderr[-3000:]
    folder = wd / "results" / "geo"
    assert not (folder / "main-line" / "segments.geojson").exists()
    fc = json.loads((folder / "geo" / "segments.geojson").read_text())
    with xr.open_dataset(folder / "geo" / "field.nc") as f:
        n_seg = f.sizes["segment"]
        p95 = f["relative_damage_quantile"].sel(quantile=0.95, rail="right").values
    assert "crs" not in fc and len(fc["features"]) == 2 * n_seg
    right = [ft for ft in fc["features"] if ft["properties"]["rail"] == "right"]
    got = [ft["properties"]["relative_damage_p95"] for ft in right]
    np.testing.assert_allclose(got, p95, rtol=1e-12)
    lon, lat = np.asarray(right[0]["geometry"]["coordinates"][0])
    assert abs(lon - ORIGIN["lon"]) < 1e-4 and abs(lat - ORIGIN["lat"]) < 1e-4
    assert "field_geojson geo: wrote" in (folder / "logs" / "field" / "geo.log").read_text()


ORIGIN = {"lon": 15.62, "lat": 48.2, "bearing_deg": 30.0}


def test_raising_n_reuses_every_chunk_and_runs_only_the_new_ones(tiny_study, tmp_path):
    """The Sobol design of 2N starts with the design of N: doubling sampling.n plans only the
    new chunks (and what follows them), and the reused chunks hold the same runs."""
    from railslosh.study.design import design, problem

    cfg = tiny_config(sampling={"method": "sobol", "n": 32, "seed": 5})
    prob = problem(cfg["parameters"])
    small = design(prob, {"method": "sobol", "n": 16, "seed": 5})
    big = design(prob, {"method": "sobol", "n": 32, "seed": 5})
    np.testing.assert_array_equal(big[: small.shape[0]], small)
    proc = snakemake(tiny_study, "-n", *RULE_BLOCKS, configfile=write_config(tmp_path, cfg))
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = planned_jobs(proc)
    # 96 runs in chunks of 40 were 0000..0002 (0002 was partial); 192 runs are 0000..0004
    assert jobs["simulate"] == 2 * 3 and jobs["design_chunk"] == 3 and jobs["sample"] == 1, jobs
    assert "prepare_track" not in jobs
    outputs = [
        ln for ln in (proc.stdout + proc.stderr).splitlines() if ln.strip().startswith("output:")
    ]
    planned = {c for ln in outputs for c in re.findall(r"chunks/(\d{4})\.nc", ln)}
    assert planned >= {"0002", "0003", "0004"} and not planned & {"0000", "0001"}, planned


@pytest.mark.slow
def test_a_study_on_irregular_track(tmp_path):
    """tests/configs/irregular.yaml: FRA irregularities on the main line with the track class
    and the realisation sampled.  The liquid damping, without influence on smooth clothoids
    (ST < 0.01 in the default study), now drives the wheel unloading; and a run's realisation
    does not depend on the chunking (the same runs.nc with another chunk size)."""
    wd = workdir(tmp_path / "a")
    cfg = CONFIGS / "irregular.yaml"
    proc = snakemake(wd, configfile=cfg)
    assert proc.returncode == 0, proc.stderr[-3000:]
    res = wd / "results" / "irregular" / "main-line-fra"
    with xr.open_dataset(res / "indices.nc") as ind:
        st = ind["ST"].sel(output="unloading_ratio_left")
        assert float(st.sel(parameter="liquid_damping")) > 0.05
        assert float(st.sel(parameter="irregularity_seed")) > 0.05  # the random track itself
    # the same design on the smooth file: the irregularity factors change nothing, so their
    # total indices vanish exactly (f(A_B^i) = f(A) run by run)
    with xr.open_dataset(res.parent / "main-line" / "indices.nc") as ind:
        for p in ("irregularity_class", "irregularity_seed"):
            assert np.all(ind["ST"].sel(parameter=p).values == 0.0)
    report = (wd / "reports" / "irregular.md").read_text()
    assert "## Smooth and irregular track: how much the liquid matters" in report
    assert "**`main-line`: smooth, and `main-line-fra` (FRA" in report
    assert (wd / "reports" / "irregular" / "scenarios-liquid_damping.png").is_file()
    other = write_config(tmp_path / "b", {**yaml.safe_load(cfg.read_text()), "chunk_size": 40})
    f = "results/irregular/main-line-fra/runs.nc"
    proc = snakemake(other.parent, f, configfile=other)  # the irregular track's runs alone
    assert proc.returncode == 0, proc.stderr[-3000:]
    with xr.open_dataset(wd / f) as a, xr.open_dataset(other.parent / f) as b:
        drop = ("history", "source", "configuration")  # the chunk size is in the provenance
        a.attrs = {k: v for k, v in a.attrs.items() if k not in drop}
        b.attrs = {k: v for k, v in b.attrs.items() if k not in drop}
        assert a.identical(b)


def test_svg_copies_only_with_figures_svg(tmp_path):
    """figures.svg (default false): the dry run of a fresh study plans PNGs only; with it,
    an SVG beside each PNG (tiny.yaml, whose outputs the tests above check).  Two tracks
    are a network: the figures of a line in report.lines are planned before the network's
    ranking exists (docs/network.md)."""
    for svg in (False, True):
        wd = workdir(tmp_path / str(svg))
        cfg = tiny_config(figures={"svg": svg}, report={"lines": ["paper-path"]})
        proc = snakemake(wd, "-n", *RULE_BLOCKS, configfile=write_config(wd, cfg))
        assert proc.returncode == 0, proc.stderr[-3000:]
        out = proc.stdout + proc.stderr
        assert "paper-path-indices.png" in out
        assert ("paper-path-indices.svg" in out) is svg


def _answer_section(report: str) -> str:
    """The section with the table of the tracks' sizes: "The answer" of a one-track study,
    "The lines" of a network's summary page (docs/network.md)."""
    start = report.index("## The answer" if "## The answer" in report else "## The lines")
    end = report.find("\n## ", start + 5)
    return report[start : end if end >= 0 else len(report)]


def test_report_leads_with_the_sizes_computed_here_from_runs_nc(tiny_study):
    """The report's first section gives, per track, the extra damage over frozen cargo
    (median and 5-95 % of the valid runs, on the rail with the larger median), the peak
    segment damage over static (median, 95 %) and the share of runs over the unloading
    limit: recomputed here with numpy from runs.nc alone and found in that section."""
    import re

    answer = _answer_section((tiny_study / "reports" / "tiny.md").read_text())
    assert answer.index("## The ") < answer.index("| track |")
    number = r"([+-]?[0-9.]+(?:e[+-]?[0-9]+)?)"
    for track in ("paper-path", "main-line"):
        with xr.open_dataset(tiny_study / RES / track / "runs.nc") as runs:
            runs = runs.load()
        ok = runs["valid"].values.astype(bool)
        row = next(line for line in answer.splitlines() if line.startswith(f"| `{track}` |"))
        cells = [c.strip() for c in row.strip("|").split("|")]
        # extra damage vs frozen: the rail with the larger median
        eff = runs["sloshing_effect_frozen"].values[ok]  # (run, rail), percent
        rails = [str(r) for r in runs["rail"].values]
        j = int(np.argmax(np.median(eff, axis=0)))
        lo, med, hi = np.percentile(eff[:, j], [5, 50, 95])
        m = re.fullmatch(rf"{number} % \({number} to {number} %\), (right|left) rail", cells[1])
        assert m, cells[1]
        assert m.group(4) == rails[j]
        for got, want in zip(map(float, m.groups()[:3]), (med, lo, hi), strict=True):
            # printed to 0.1 above 1 %, to 0.01 above 0.01 %, to 2 digits below
            a = abs(want)
            tol = 0.0501 if a >= 0.95 else 0.00501 if a >= 0.0095 else 0.051 * a
            assert abs(got - want) <= tol, (got, want)
        # peak segment damage over static: static = damage_total / (damage_index n_seg)
        d = runs["damage_profile"].transpose("run", "rail", "segment").values.astype(float)
        static = runs["damage_total"].values / (runs["damage_index"].values * d.shape[2])
        peak = (d.max(axis=2) / static)[ok]
        k = int(np.argmax(np.median(peak, axis=0)))
        m = re.fullmatch(rf"median {number} ×, 95 % {number} × \((right|left) rail\)", cells[3])
        assert m, cells[3]
        assert m.group(3) == rails[k]
        np.testing.assert_allclose(
            [float(m.group(1)), float(m.group(2))],
            [np.median(peak[:, k]), np.percentile(peak[:, k], 95)],
            atol=0.006,
        )
        # the share of runs over the unloading limit (either rail)
        unsafe = (runs["unsafe"].fillna(0).values > 0).any(axis=1)
        share = cells[4]
        if not unsafe.any():
            assert share == "none"
        else:
            assert f"{unsafe.sum()} of {unsafe.size} runs" in share


def test_a_network_draws_figures_only_for_the_lines_that_matter(tiny_study, tmp_path):
    """Two tracks are a network: with report.figure_lines: 1 only the first line of
    network/lines.csv (by P(worst on network)) gets its figures job; the other line's page
    has its tables only (docs/network.md)."""
    import csv

    wd = copy_study(tiny_study, tmp_path / "study")
    for f in (wd / "reports" / "tiny").glob("*-*.*"):
        f.unlink()  # no figures yet
    cfg = write_config(wd, tiny_config(report={"figure_lines": 1}), name="one.yaml")
    jobs = planned_jobs(snakemake(wd, "-n", configfile=cfg))
    assert jobs.get("figures") == 1 and jobs.get("report") == 1, jobs
    with open(wd / RES / "network" / "lines.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    first = max(rows, key=lambda r: float(r["p_worst"]))["track"]
    other = next(t for t in TINY_TRACKS if t != first)
    proc = snakemake(wd, configfile=cfg)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert (wd / "reports" / "tiny" / f"{first}-indices.png").is_file()
    assert not list((wd / "reports" / "tiny").glob(f"{other}-*.png"))
    page = (wd / "reports" / "tiny" / "lines" / f"{other}.md").read_text()
    assert "![" not in page and "tables only" in page
    assert (
        f"](../{first}-map-damage.png)"
        in (wd / "reports" / "tiny" / "lines" / f"{first}.md").read_text()
    )
