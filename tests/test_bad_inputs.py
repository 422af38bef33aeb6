"""The battery of issue 25: bad input and faults end in one clear line (or a warning, or a
right result), in the style of tests/test_config_errors.py.

Each configuration case calls ``validate_study`` on a change of tests/configs/tiny.yaml;
each command-line case calls ``railslosh.cli.main.main`` and checks the exit status, the
one line on stderr naming the flag, file or folder, and that nothing was written.
"""

from __future__ import annotations

import errno
import json
import math
import os
from pathlib import Path

import pytest
from conftest import ROOT, SCHEMA, load_config
from railslosh.cli.main import main as cli
from railslosh.errors import UserError
from railslosh.study.config import load_yaml, validate_study

PAPER = "tracks/paper-path.yaml"
U = "uniform"


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)  # track paths of the configurations are relative to the repository


def _set(cfg: dict, path: str, value) -> None:
    *parents, last = path.split(".")
    node = cfg
    for key in parents:
        node = node.setdefault(key, {})
    node[last] = value


def _refused(cfg: dict) -> str:
    with pytest.raises(UserError) as err:
        validate_study(cfg, SCHEMA)
    text = str(err.value)
    assert "\n" not in text and len(text) < 400
    return text


# --- NaN and inf in a configuration ----------------------------------------------------------

FINITE_KEYS = [
    "model.unloading_limit",
    "model.lead_in",
    "model.segment_length",
    "field.threshold",
    "track_options.ds",
    "track_options.smoothing_length",
    "analysis.conf_level",
    "paper.speed_step_kmh",
    "parameters.fill_level.low",
    "parameters.fill_level.high",
    "fixed.spring_stiffness",
]


@pytest.mark.parametrize("value", [math.nan, math.inf, -math.inf], ids=["nan", "inf", "-inf"])
@pytest.mark.parametrize("key", FINITE_KEYS)
def test_nan_and_inf_are_refused_for_every_number(key, value):
    cfg = load_config("tiny")
    _set(cfg, key, value)
    text = _refused(cfg)
    assert text.startswith(f"{key}: must be a finite number, got {value!r}"), text


@pytest.mark.parametrize("value", [math.nan, math.inf])
def test_nan_until_ci_is_refused(value):
    cfg = load_config("tiny")
    cfg["sampling"].update(until_ci=value, max_n=64)
    assert _refused(cfg).startswith("sampling.until_ci: must be a finite number")


def test_nan_inside_lists_and_track_entries_names_the_position():
    cfg = load_config("tiny")
    cfg["tracks"] = [{"file": PAPER, "irregularity": {"spectrum": "fra", "band": [3, math.nan]}}]
    cfg["fixed"] = {}
    cfg["parameters"]["irregularity_class"] = {"distribution": U, "low": 1, "high": 6}
    assert _refused(cfg).startswith("tracks[0].irregularity.band[1]: must be a finite number")


def test_nan_from_a_yaml_file_is_refused(tmp_path):
    text = (ROOT / "tests" / "configs" / "tiny.yaml").read_text()
    path = tmp_path / "nan.yaml"
    path.write_text(text + "field: {threshold: .nan}\n")
    assert _refused(load_yaml(path)).startswith("field.threshold: must be a finite number, got nan")


def test_inf_fixed_value_says_finite_not_outside_inf():
    cfg = load_config("tiny")
    cfg["fixed"] = {"spring_stiffness": math.inf}
    text = _refused(cfg)
    assert "must be a finite number" in text and "[0, inf]" not in text


# --- folders, profiles and names ---------------------------------------------------------------


@pytest.mark.parametrize("key", ["results_dir", "reports_dir"])
@pytest.mark.parametrize("value", ["", "  "])
def test_empty_output_folder_is_refused(key, value):
    cfg = load_config("tiny")
    cfg[key] = value
    assert _refused(cfg).startswith(f"{key}: empty; give a folder")


def test_store_profiles_false_is_refused_at_config_time():
    cfg = load_config("tiny")
    cfg.setdefault("model", {})["store_profiles"] = False
    text = _refused(cfg)
    assert text.startswith("model.store_profiles: false leaves the study's analysis along the rail")


@pytest.mark.parametrize("name", ["samples.nc", "design", "levels", "Logs"])
def test_track_names_of_study_files_are_refused(name):
    cfg = load_config("tiny")
    cfg["tracks"] = [{"file": PAPER, "name": name}]
    text = _refused(cfg)
    assert text.startswith(f"tracks[0]: the track name '{name}' (the entry's name)")
    assert "reserved: logs, design, levels, samples.nc" in text


def test_latin1_configuration_names_file_line_and_column(tmp_path):
    path = tmp_path / "latin.yaml"
    path.write_bytes("study: tiny\n# Zürich\n".encode("latin-1"))
    with pytest.raises(UserError) as err:
        load_yaml(path)
    assert str(err.value) == (
        f"{path}:2:4: not UTF-8 text (byte 0xfc; a Latin-1 or Windows-1252 file?): "
        "save the configuration as UTF-8"
    )


# --- command line: NaN and inf on every number flag ----------------------------------------------

NAN_FLAGS = [
    (["simulate", "--track", PAPER, "--speed-kmh", "nan"], "--speed-kmh/--speed"),
    (["simulate", "--track", PAPER, "--speed-kmh", "50", "--ds", "inf"], "--ds"),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--damage-exponent", "nan"],
        "--damage-exponent",
    ),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--segment-length=-inf"],
        "--segment-length",
    ),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--irregularity-band", "3", "nan"],
        "--irregularity-band",
    ),
    (["free-response", "--out", "x.nc", "--duration", "inf"], "--duration"),
    (["free-response", "--out", "x.nc", "--dt", "nan"], "--dt"),
    (["free-response", "--out", "x.nc", "--initial-slosh-rate", "nan"], "--initial-slosh-rate"),
    (["track", "info", PAPER, "--ds", "nan"], "--ds"),
    (["track", "info", PAPER, "--smoothing-length", "inf"], "--smoothing-length"),
]


@pytest.mark.parametrize("argv, flag", NAN_FLAGS, ids=[f for _, f in NAN_FLAGS])
def test_nan_and_inf_flags_are_refused(tmp_path, monkeypatch, capsys, argv, flag):
    monkeypatch.chdir(tmp_path)
    argv = [str(ROOT / a) if a == PAPER else a for a in argv]
    with pytest.raises(SystemExit) as exc:
        cli(argv)
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert f"argument {flag}: must be a finite number, got" in err and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["generate", "--spectrum", "fra", "--class", "4", "--length", "inf", "--seed", "1"],
            "--length must be finite, got 'inf'",
        ),
        (
            ["generate", "--spectrum", "fra", "--class", "nan", "--length", "100", "--seed", "1"],
            "--class must be finite, got 'nan'",
        ),
    ],
)
def test_nan_irregularity_flags_are_refused(tmp_path, capsys, argv, message):
    assert cli(["irregularity", *argv, "--out", str(tmp_path / "x.csv")]) == 2
    err = capsys.readouterr().err.strip()
    assert message in err and "\n" not in err and list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "assignment, message",
    [
        ("spring_stiffness=inf", "parameter 'spring_stiffness' = inf must be finite, in [0, inf]"),
        ("fill_level=nan", "parameter 'fill_level' = nan must be finite, in (0, 1)"),
        (
            "speed_kmh=80",
            "--set speed_kmh: speed_kmh is a run quantity, not a vehicle parameter; give it "
            "with --speed-kmh",
        ),
        ("damage_exponent=3", "give it with --damage-exponent"),
    ],
)
def test_set_names_the_right_thing(capsys, assignment, message):
    assert cli(["simulate", "--track", PAPER, "--speed-kmh", "50", "--set", assignment]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("railslosh: error: ") and "\n" not in err and message in err


# --- track files ----------------------------------------------------------------------------------


def test_semicolon_csv_with_decimal_commas_names_the_separator(tmp_path, capsys):
    path = tmp_path / "semi.csv"
    path.write_text("station;curvature;cant\n0;0;0\n100;0,002;0,05\n")
    assert cli(["track", "info", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err == (
        f"railslosh: error: {path}: line 1: the header 'station;curvature;cant' looks "
        "semicolon-separated (';', perhaps with decimal commas); railslosh reads "
        "comma-separated CSV with decimal points (e.g. station,curvature,cant and 0.001): "
        "save it as such"
    )


def test_semicolon_irregularity_csv_names_the_separator(tmp_path):
    from railslosh.excitation.irregularity.measured import read_irregularity_csv

    path = tmp_path / "irr.csv"
    path.write_text("station;cross_level;alignment\n0;0,001;0\n1;0;0\n2;0;0\n")
    with pytest.raises(UserError, match=r"line 1: the header .* looks semicolon-separated"):
        read_irregularity_csv(path)


def test_elements_that_round_are_chained_end_to_start(tmp_path):
    # 100 + 299.2 = 399.2, but 2899.2 - 2500 = 399.19999999999982: each start is the
    # previous element's end, not its own end minus its length
    from railslosh.track.readers import load_track

    path = tmp_path / "round.yaml"
    path.write_text(
        "elements:\n"
        "  - {kind: straight, length: 100}\n"
        "  - {kind: transition, length: 299.2, radius_start: inf, radius_end: 2500}\n"
        "  - {kind: arc, length: 2500, radius: 2500}\n"
    )
    track = load_track(path, ds=0.4)
    assert track.length == pytest.approx(2899.2, abs=1e-9)
    k = dict(zip(track.station.round(6), track.curvature, strict=True))
    assert k[100.0] == 0.0 and k[399.2] == pytest.approx(1 / 2500, rel=1e-12)
    assert k[249.6] == pytest.approx(0.5 / 2500, rel=1e-9)  # half-way along the transition


def _ttobench(tmp_path, unit: str, stop: float, radius: float):
    data = {
        "metadata": {"id": "T"},
        "stops": {"unit": unit, "values": [0.0, stop]},
        "curvatures": {
            "units": {"position": unit, "radius at start": unit, "radius at end": unit},
            "values": [[0.0, "infinity", "infinity"], [stop / 2, radius, radius]],
        },
    }
    path = tmp_path / f"t-{unit}.json"
    path.write_text(json.dumps(data))
    return path


def test_ttobench_in_km_is_read_in_metres(tmp_path):
    from railslosh.track.readers import load_track

    km = load_track(_ttobench(tmp_path, "km", 2.0, 0.5), ds=1.0)
    m = load_track(_ttobench(tmp_path, "m", 2000.0, 500.0), ds=1.0)
    assert km.length == pytest.approx(2000.0) and km.min_radius == pytest.approx(500.0)
    assert km.n_stations == m.n_stations
    # a positive TTOBench radius is a right-hand curve: curvature -1/500 1/m past 1000 m
    assert km.curvature[-1] == pytest.approx(-1 / 500)


def test_ttobench_in_miles_is_refused(tmp_path, capsys):
    path = _ttobench(tmp_path, "mi", 2.0, 0.5)
    assert cli(["track", "info", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "curvatures.units.position: unit 'mi' is not a length unit railslosh reads" in err
    assert "allowed: m, km" in err and "\n" not in err


# --- read-only, missing and full output folders ---------------------------------------------------
# Tests run as root (root ignores permission bits): a read-only or full file system is the
# OSError the writer gets from the system (EROFS / ENOSPC when the temporary file is made or
# written), raised there by a stand-in; a missing folder is real (a path under a file).


def _irregularity_csv(tmp_path):
    path = tmp_path / "in" / "irr.csv"
    path.parent.mkdir()
    argv = ["irregularity", "generate", "--spectrum", "fra", "--class", "4", "--length", "300"]
    assert cli([*argv, "--seed", "1", "--out", str(path)]) == 0
    return path


def _field_dir(tmp_path, monkeypatch):
    """A track's results folder whose field.nc the map command reads; the GeoJSON of its
    segments is built by a stand-in (a real field.nc needs a study) and written by the
    real writer."""
    import xarray as xr
    from railslosh.io.geojson import write_geojson
    from railslosh.study.analysis import rail_field

    folder = tmp_path / "in" / "track"
    folder.mkdir(parents=True)
    xr.Dataset(attrs={"crs": "EPSG:4326"}).to_netcdf(folder / "field.nc")
    fc = {"type": "FeatureCollection", "features": []}
    monkeypatch.setattr(
        rail_field, "geojson", lambda field, path, origin=None: write_geojson(fc, path) and fc
    )
    return folder


WRITERS = {
    "track convert": lambda t, m: ["track", "convert", str(ROOT / PAPER), "--out", "{out}.csv"],
    "track plot": lambda t, m: ["track", "plot", str(ROOT / PAPER), "--out", "{out}.png"],
    "irregularity generate": lambda t, m: [
        *("irregularity", "generate", "--spectrum", "erri", "--level", "low"),
        *("--length", "300", "--seed", "2", "--out", "{out}.csv"),
    ],
    "irregularity psd": lambda t, m: [
        *("irregularity", "psd", str(_irregularity_csv(t))),
        *("--segment-length", "64", "--out", "{out}.png"),
    ],
    "map": lambda t, m: ["map", str(_field_dir(t, m)), "--out", "{out}.geojson"],
    "free-response": lambda t, m: [
        *("free-response", "--duration", "1", "--dt", "0.01", "--out", "{out}.nc")
    ],
}


def _out_files(tmp_path):
    return sorted(p.name for p in tmp_path.rglob("*") if "in" not in p.relative_to(tmp_path).parts)


@pytest.mark.parametrize("command", list(WRITERS))
def test_output_under_a_file_names_the_folder(tmp_path, monkeypatch, capsys, command):
    argv = WRITERS[command](tmp_path, monkeypatch)
    (tmp_path / "file").write_text("not a folder")
    out = tmp_path / "file" / "sub" / "out"
    capsys.readouterr()
    assert cli([a.replace("{out}", str(out)) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("railslosh: error: ") and "\n" not in err, err
    assert f"{tmp_path / 'file'}" in err, err
    assert "Not a directory: a part of the folder's path is a file" in err or (
        f"{tmp_path / 'file'} is a file, not a directory" in err  # simulate's early check
    )
    assert _out_files(tmp_path) == ["file"]


@pytest.mark.parametrize("command", list(WRITERS))
@pytest.mark.parametrize(
    "code, reason", [(errno.EROFS, "Read-only file system"), (errno.ENOSPC, "No space left")]
)
def test_read_only_or_full_folder_names_the_folder(
    tmp_path, monkeypatch, capsys, command, code, reason
):
    import tempfile

    from railslosh.io import atomic

    argv = WRITERS[command](tmp_path, monkeypatch)
    real = tempfile.mkstemp

    def refuse(*args, dir=None, **kw):
        if "in" not in Path(dir).relative_to(tmp_path).parts:
            raise OSError(code, os.strerror(code), dir)
        return real(*args, dir=dir, **kw)

    monkeypatch.setattr(atomic.tempfile, "mkstemp", refuse)
    folder = tmp_path / "out"
    folder.mkdir()  # there, but read-only or full
    capsys.readouterr()
    assert cli([a.replace("{out}", str(folder / "result")) for a in argv]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"railslosh: error: {folder}: cannot write result.") and "\n" not in err
    assert reason in err, err
    assert not [p for p in folder.rglob("*") if p.is_file()]


def test_a_full_disk_during_a_netcdf_write_says_so(tmp_path, monkeypatch):
    """netCDF/HDF5 report a full disk as 'NetCDF: HDF error': the write helper names it."""
    import shutil

    import xarray as xr
    from railslosh.errors import OutputError
    from railslosh.io.netcdf import write_netcdf

    def fill_up(self, path, **kw):
        Path(path).write_bytes(b"\x89HDF" + bytes(4096))  # a part of the file, then full
        raise RuntimeError("NetCDF: HDF error")

    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(xr.Dataset, "to_netcdf", fill_up)
    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage._replace(free=4096))
    ds = xr.Dataset({"x": ("run", list(range(100_000)))})
    with pytest.raises(OutputError) as err:
        write_netcdf(ds, tmp_path / "runs.nc")
    assert str(err.value) == (
        f"{tmp_path}: cannot write runs.nc there (No space left on device: 4.0 KiB free, "
        "the data are 781.2 KiB; the netCDF library said: NetCDF: HDF error)"
    )
    assert list(tmp_path.iterdir()) == []  # no temporary file left behind


def test_an_hdf_error_with_room_on_the_disk_is_not_called_a_full_disk(tmp_path, monkeypatch):
    import xarray as xr
    from railslosh.io.netcdf import write_netcdf

    def broken(self, path, **kw):
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    with pytest.raises(RuntimeError, match="HDF error"):
        write_netcdf(xr.Dataset({"x": ("run", [1.0])}), tmp_path / "a.nc")
    assert list(tmp_path.iterdir()) == []


# --- the size check before the DAG ---------------------------------------------------------------


def test_a_huge_n_is_refused_with_its_memory_estimate():
    cfg = load_config("tiny")
    cfg["sampling"]["n"] = 2**30  # 6.4e9 runs: the design alone is 190 GiB
    text = _refused(cfg)
    assert text.startswith("sampling.n = 1073741824: 6.44e+09 runs (tracks up to 1.62e+04 stations")
    assert "TiB of memory, more than this machine's" in text
    assert text.endswith(
        "set confirm_large: true to run it anyway (e.g. on a cluster with larger nodes)"
    )


def test_a_huge_max_n_is_refused():
    cfg = load_config("tiny")
    cfg["sampling"].update(until_ci=0.02, max_n=2**34)
    assert _refused(cfg).startswith("sampling.max_n = 17179869184: 1.03e+11 runs")


def test_confirm_large_lets_a_large_study_through():
    cfg = load_config("tiny")
    cfg["sampling"]["n"] = 2**30
    cfg["confirm_large"] = True
    assert validate_study(cfg, SCHEMA)["confirm_large"] is True


def test_memory_estimate_of_a_simulate_job(monkeypatch):
    from railslosh.study.config import size as config_size

    cfg = load_config("tiny")
    # main-line: (8000 m + 100 m lead-in) / 0.01 m + 1 = 810001 stations; at constant speed
    cfg["track_options"] = {"ds": 0.01, "speed_limits": "none"}
    monkeypatch.setattr(config_size, "physical_memory", lambda: 100 * 2**20)
    text = _refused(cfg)
    # 40 runs x (2 x 800 segments x 8 B + 512 B) + 8.1e5 stations x 256 B = 198.3 MiB
    assert "a simulate job of track main-line needs ~198.3 MiB of memory, more than this " in text
    assert (
        "machine's 100.0 MiB; lower sampling.n, lower chunk_size, or raise track_options.ds" in text
    )


def test_too_many_jobs_are_refused():
    cfg = load_config("tiny")
    cfg["sampling"]["n"] = 2**14  # 98304 runs in chunks of 1: 3 x 98304 jobs
    cfg["chunk_size"] = 1
    text = _refused(cfg)
    assert text.startswith("sampling.n = 16384: 9.83e+04 runs in chunks of chunk_size = 1 make ")
    assert "2.95e+05 jobs, more than Snakemake's DAG takes in reasonable time (100000)" in text


def test_more_than_a_week_of_this_machine_is_refused(monkeypatch):
    from railslosh.study.config import size as config_size

    cfg = load_config("tiny")
    monkeypatch.setattr(config_size, "cores", lambda: 1)
    monkeypatch.setattr(config_size, "SECONDS_PER_STEP", 1.0)  # a slow machine: 1 s a step
    text = _refused(cfg)
    # 96 runs x (8000 m + 100 m lead-in) / 0.5 m + 1 stations on main-line, and paper-path
    assert text.startswith("sampling.n = 16: 96 runs x stations (up to 1.62e+04 on main-line,")
    assert "track_options.ds = 0.5 m, model.lead_in = 100 m)" in text and "days on this" in text


def test_a_lead_in_beyond_10_km_is_refused():
    cfg = load_config("tiny")
    cfg["model"] = {"lead_in": 1e9}
    assert _refused(cfg) == "model.lead_in: must be <= 10000, got 1000000000.0"


def test_the_schema_and_the_library_agree_on_the_longest_lead_in():
    import yaml
    from railslosh.simulation.lead_in import MAX_LEAD_IN, check_lead_in

    schema = yaml.safe_load(SCHEMA.read_text())
    assert schema["properties"]["model"]["properties"]["lead_in"]["maximum"] == MAX_LEAD_IN
    for bad in (1e9, math.nan, -1.0):
        with pytest.raises(
            UserError, match=r"lead_in = .* m: must be a finite length in \[0, 10000\]"
        ):
            check_lead_in(bad)


def test_free_response_of_a_huge_duration_is_refused_before_allocating(tmp_path, capsys):
    out = tmp_path / "fr.nc"
    assert cli(["free-response", "--duration", "1e7", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(
        "railslosh: error: duration 1e+07 s at dt 0.001 s (1e+10 time steps) needs ~"
    )
    assert "GiB of memory, more than this machine's" in err and err.endswith("or raise --dt")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("command", ["info", "convert"])
def test_a_grid_too_fine_for_the_memory_is_refused(tmp_path, capsys, command):
    argv = ["track", command, str(ROOT / "tracks" / "main-line.yaml"), "--ds", "1e-6"]
    assert cli(argv + (["--out", str(tmp_path / "x.csv")] if command == "convert" else [])) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(
        "railslosh: error: track 'main-line': ds = 1e-06 m on its 8000 m (8e+09 stations) needs ~"
    )
    assert err.endswith("raise ds (track_options.ds, --ds)") and list(tmp_path.iterdir()) == []


def test_snakemake_refuses_a_huge_n_before_the_dag(tmp_path):
    from conftest import snakemake, tiny_config, write_config

    cfg = tiny_config(sampling={"method": "sobol", "n": 2**30, "seed": 5})
    proc = snakemake(tmp_path, "-n", configfile=write_config(tmp_path, cfg), timeout=120)
    lines = [x for x in proc.stderr.splitlines() if x.startswith("railslosh: configuration error")]
    assert proc.returncode != 0 and len(lines) == 1, proc.stderr[-2000:]
    assert "sampling.n = 1073741824: 6.44e+09 runs" in lines[0]
    assert "Traceback" not in proc.stdout + proc.stderr and not (tmp_path / "results").exists()


# --- track plausibility warnings ---------------------------------------------------------------


def _info_warnings(capsys, argv):
    assert cli(["track", "info", *argv]) == 0
    captured = capsys.readouterr()
    assert "length:" in captured.out  # the info is printed: a warning, not a refusal
    return [line for line in captured.err.splitlines() if line]


def test_a_tight_radius_is_a_warning(tmp_path, capsys):
    path = tmp_path / "tight.yaml"
    path.write_text(
        "elements:\n  - {kind: straight, length: 100}\n  - {kind: arc, length: 5, radius: 0.1}\n"
        "  - {kind: straight, length: 100}\n"
    )
    (line,) = _info_warnings(capsys, [str(path), "--ds", "0.1"])
    assert line.startswith(f"warning: {path}: radius 0.1 m at station 100")
    assert "is below 50 m (" in line and "is the unit right (m, not km; curvature in 1/m)?" in line


def test_cant_on_a_straight_is_a_warning(tmp_path, capsys):
    path = tmp_path / "cant.yaml"
    path.write_text("elements:\n  - {kind: straight, length: 200, cant: 0.2}\n")
    (line,) = _info_warnings(capsys, [str(path)])
    assert line.startswith(
        f"warning: {path}: cant +0.2 m at station 0 m on a straight (401 stations"
    )


def test_a_path_that_doubles_back_is_a_warning(tmp_path, capsys):
    path = tmp_path / "back.csv"
    xs = [*range(0, 501, 50), *range(450, -1, -50)]  # east 500 m, then back west on itself
    ys = [0.0] * 11 + [5.0] * 10
    path.write_text("x,y\n" + "".join(f"{x},{y}\n" for x, y in zip(xs, ys, strict=True)))
    lines = _info_warnings(capsys, [str(path)])
    assert lines[0].startswith(f"warning: {path}: the path doubles back on itself at line 12")
    assert "(station 500.0 m, a turn of 174 degrees; 1 such points)" in lines[0]


def test_a_grid_coarser_than_the_elements_is_a_warning(tmp_path, capsys):
    path = tmp_path / "short.yaml"
    path.write_text(
        "elements:\n  - {kind: straight, length: 60}\n"
        "  - {kind: transition, length: 40, radius_start: inf, radius_end: 300, cant_start: 0,"
        " cant_end: 0.1}\n  - {kind: arc, length: 55, radius: 300, cant: 0.1}\n"
    )
    (line,) = _info_warnings(capsys, [str(path), "--ds", "50"])
    assert line == (
        f"warning: {path}: ds = 50 m is coarser than the shortest element (40 m, element 2 "
        "at station 60 m): the grid misses its shape; use ds <= 20 m"
    )


def test_the_bundled_tracks_give_no_warning(capsys):
    for path in sorted((ROOT / "tracks").iterdir()):
        assert _info_warnings(capsys, [str(path)]) == [], path


def test_the_study_logs_a_tracks_warnings(tmp_path):
    from conftest import snakemake, tiny_config, workdir, write_config

    wd = workdir(tmp_path)
    track = wd / "canted.yaml"
    track.write_text("elements:\n  - {kind: straight, length: 300, cant: 0.05}\n")
    cfg = write_config(wd, tiny_config(tracks=[str(track)], paper={"enabled": False}))
    proc = snakemake(wd, "results/tiny/canted/track.nc", configfile=cfg, timeout=300)
    assert proc.returncode == 0, proc.stderr[-3000:]
    log = (wd / "results" / "tiny" / "logs" / "prepare_track" / "canted.log").read_text()
    assert (
        f"prepare_track canted: warning: {track}: cant +0.05 m at station 0 m on a straight" in log
    )


# --- outputs with no variance -----------------------------------------------------------------


def test_a_constant_output_is_reported_as_constant_without_indices():
    import numpy as np
    import xarray as xr
    from railslosh.study.analysis import analyse
    from railslosh.study.analysis.stopping import widest_ci
    from railslosh.study.design import problem, sample_dataset
    from railslosh.study.report.document import findings, index_table, refusals

    spec = {
        "fill_level": {"distribution": U, "low": 0.3, "high": 0.9},
        "speed_kmh": {"distribution": U, "low": 30, "high": 70},
    }
    samples = sample_dataset(problem(spec), {"n": 64, "seed": 3})
    v, f = samples["speed_kmh"].values, samples["fill_level"].values
    n = v.size
    runs = xr.Dataset(
        {
            "peak_force": (("run", "rail"), np.stack([v + 0.1 * f, v], 1)),  # speed dominates
            "lift_off": (("run", "rail"), np.zeros((n, 2))),  # a flag that never fires
            **{k: ("run", samples[k].values) for k in spec},
        },
        coords={"rail": ["right", "left"], "run": np.arange(n)},
    )
    outs = [{"quantity": "peak_force"}, {"quantity": "lift_off"}]
    ind = analyse(runs, samples, outs, {"num_resamples": 20, "convergence_resamples": 10})
    assert json.loads(ind.attrs["constant"]) == {"lift_off_right": 0.0}
    assert np.all(np.isnan(ind["ST"].sel(output="lift_off_right")))  # no indices, not 0
    # y = v + 0.1 f: ST of speed = var(v) / var(y) ~ 1 (v uniform on 40 km/h, f on 0.6)
    assert float(ind["ST"].sel(output="peak_force_right", parameter="speed_kmh")) > 0.95
    table = index_table(ind)
    rows = table.splitlines()[2:]
    assert len(rows) == 1 and rows[0].startswith("| peak_force_right |")  # no lift_off row
    lines = findings(ind)
    assert len(lines) == 1 and lines[0].startswith("- **peak_force_right**: most influential speed")
    assert refusals(ind) == [
        "- **lift_off_right** is constant: 0 in every run of the design, so it has no variance "
        "to apportion and no indices (a flag that never fires, a share that is always 0)"
    ]
    assert widest_ci({"t": ind})["output"] == "peak_force_right"  # until_ci skips it


def test_a_single_analysed_output_gets_the_right_indices():
    """With one output left (the constant one set aside), the design's Y is one column: the
    estimators standardised it in place through a view, prefix by prefix, and the full
    design's ST of speed came out 0.096 instead of ~1 (y = v + 0.1 f)."""
    import numpy as np
    import xarray as xr
    from railslosh.study.analysis import analyse
    from railslosh.study.design import problem, sample_dataset
    from railslosh.study.methods import estimators as est

    spec = {
        "fill_level": {"distribution": U, "low": 0.3, "high": 0.9},
        "speed_kmh": {"distribution": U, "low": 30, "high": 70},
    }
    samples = sample_dataset(problem(spec), {"n": 64, "seed": 3})
    v, f = samples["speed_kmh"].values, samples["fill_level"].values
    y = v + 0.1 * f
    Y = y[:, None].copy()
    est.zero_variance(Y)
    assert np.array_equal(Y[:, 0], y)  # its argument is left as it was
    runs = xr.Dataset(
        {"peak_force": (("run", "rail"), np.stack([y, y], 1))},
        coords={"rail": ["right", "left"], "run": np.arange(v.size)},
    )
    ind = analyse(runs, samples, [{"quantity": "peak_force"}], {"num_resamples": 20})
    # var(v) = 40^2 / 12 = 133 (km/h)^2, var(0.1 f) = 0.01 * 0.6^2 / 12 = 3e-4: ST(fill) = 2.3e-6
    st = ind["ST"].sel(output="peak_force_right")
    assert float(st.sel(parameter="speed_kmh")) == pytest.approx(1.0, abs=0.01)
    assert float(st.sel(parameter="fill_level")) < 1e-4


def test_track_warnings_show_even_with_python_warnings_ignored(tmp_path):
    import subprocess
    import sys

    path = tmp_path / "cant.yaml"
    path.write_text("elements:\n  - {kind: straight, length: 200, cant: 0.2}\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT / "model"), "PYTHONWARNINGS": "ignore"}
    proc = subprocess.run(
        [sys.executable, "-W", "ignore", "-m", "railslosh", "track", "info", str(path)],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert proc.returncode == 0 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"warning: {path}: cant +0.2 m at station 0 m on a straight (401 stations with cant and "
        "no curvature): cant belongs to curves and their transitions"
    ]


# --- through Snakemake: the configuration's own checks, one line -------------------------------


def _one_config_error(proc, wd) -> str:
    lines = [x for x in proc.stderr.splitlines() if x.startswith("railslosh: configuration error")]
    assert proc.returncode != 0 and len(lines) == 1, proc.stderr[-2000:]
    assert "Traceback" not in proc.stdout + proc.stderr and not (wd / "results").exists()
    return lines[0]


def test_snakemake_latin1_config_yaml_names_line_and_column(tmp_path):
    from conftest import CONFIGS, snakemake, workdir

    wd = workdir(tmp_path)
    text = "# Zürich\n" + (CONFIGS / "tiny.yaml").read_text()
    (wd / "config.yaml").write_bytes(text.encode("latin-1"))
    line = _one_config_error(snakemake(wd, "-n", timeout=120), wd)
    assert line.endswith("config.yaml:1:4: not UTF-8 text (byte 0xfc; a Latin-1 or Windows-1252 "
                         "file?): save the configuration as UTF-8")  # fmt: skip


def test_snakemake_nan_from_the_command_line(tmp_path):
    from conftest import snakemake, tiny_config, write_config

    cfg = write_config(tmp_path, tiny_config())
    proc = snakemake(tmp_path, "-n", "--config", "chunk_size=nan", configfile=cfg, timeout=120)
    line = _one_config_error(proc, tmp_path)
    assert line.endswith(
        "chunk_size: must be a finite number, got nan (NaN and inf are not values)"
    )


def test_the_new_dag_time_checks_import_no_numpy():
    import subprocess
    import sys

    code = (
        "import sys, railslosh.study.config, railslosh.study.config.size, "
        "railslosh.study.config.values, railslosh.memory; print('numpy' in sys.modules)"
    )
    env = {**os.environ, "PYTHONPATH": str(ROOT / "model")}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert out.stdout.strip() == "False", out.stderr


def test_an_fra_class_that_is_not_a_number_is_one_line(capsys):
    argv = ["simulate", "--track", PAPER, "--speed-kmh", "50", "--irregularity", "fra:x"]
    assert cli(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err == "railslosh: error: --irregularity 'fra:x': the FRA class is a number 1-6 (fra:4)"


def test_sizes_in_words():
    from railslosh.memory import size

    assert [size(n) for n in (5, 2048, 3 * 2**30, 2**50, 1e300)] == [
        "5 B",
        "2.0 KiB",
        "3.0 GiB",
        "1.0 PiB",
        "8.88e+284 PiB",
    ]


def test_a_full_disk_in_a_job_is_one_log_line(tmp_path, monkeypatch, capsys):
    """A job (gather, say) writes through write_netcdf: the full disk is the job's one error
    line (job_log), exit status 1, no traceback, no temporary file."""
    import shutil

    import xarray as xr
    from railslosh.io.logs import job_log
    from railslosh.io.netcdf import write_netcdf

    def full(self, path, **kw):
        raise RuntimeError("NetCDF: HDF error")

    usage = shutil.disk_usage(tmp_path)
    monkeypatch.setattr(xr.Dataset, "to_netcdf", full)
    monkeypatch.setattr(shutil, "disk_usage", lambda p: usage._replace(free=0))
    out = tmp_path / "results" / "runs.nc"
    with pytest.raises(SystemExit) as exc, job_log(str(tmp_path / "gather.log"), "gather t"):
        write_netcdf(xr.Dataset({"x": ("run", [1.0, 2.0])}), out)
    assert exc.value.code == 1
    log = (tmp_path / "gather.log").read_text()
    assert "Traceback" not in log and len(log.strip().splitlines()) == 1
    assert log.strip().endswith(
        f"gather t: error: {out.parent}: cannot write runs.nc there (No space left on device: "
        "0 B free, the data are 16 B; the netCDF library said: NetCDF: HDF error)"
    )
    assert list(out.parent.iterdir()) == []
