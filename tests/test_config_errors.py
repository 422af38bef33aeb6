"""Bad input of every kind stops with one clear line that names the key or file.

Each case checks: a non-zero exit (or a UserError), the message names the key/file and says
what is allowed, no traceback, and no half-written file.  Most configuration cases call
``validate_study`` directly (fast); a handful go through ``snakemake -n``, the CLI cases
through ``railslosh.cli.main.main`` and a few through ``python -m railslosh``.
"""

from __future__ import annotations

import copy
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from conftest import (
    CONFIGS,
    ROOT,
    SCHEMA,
    load_config,
    snakemake,
    tiny_config,
    workdir,
    write_config,
)
from railslosh.cli.main import main as cli
from railslosh.errors import UserError
from railslosh.study.config import load_yaml, n_chunks, n_runs, validate_study

BAD_TRACKS = ROOT / "tests" / "data" / "tracks" / "bad"
PAPER = "tracks/paper-path.yaml"
U = "uniform"


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)  # track paths of the configurations are relative to the repository


def _with(path: str, value):
    """A change of tiny.yaml: set the key at a dotted path ('a.b.c'); value DELETE removes it."""

    def change(cfg):
        *parents, last = path.split(".")
        node = cfg
        for key in parents:
            node = node.setdefault(key, {})
        if value is DELETE:
            node.pop(last)
        else:
            node[last] = copy.deepcopy(value)

    return change


DELETE = object()
TWO = {
    "fill_level": {"distribution": U, "low": 0.3, "high": 0.9},
    "liquid_damping": {"distribution": U, "low": 1000, "high": 5000},
}

CONFIG_CASES = [
    # (change, what the message must say)
    (_with("sampling_typo", {"n": 16}), "sampling_typo: unknown key; allowed: study, results_dir"),
    (
        _with("fixed", {"fil_level": 0.5}),
        "fixed.fil_level: unknown parameter; did you mean fill_level?",
    ),
    (
        _with("fixed", {"spring_stiffness": -1}),
        "fixed.spring_stiffness: -1 N/m is outside the allowed range of spring_stiffness [0, inf]",
    ),
    (
        lambda c: c.update(parameters=TWO, fixed={"speed_kmh": 500}),
        "fixed.speed_kmh: 500 km/h is outside the allowed range of speed_kmh (0, 400] km/h",
    ),
    (
        lambda c: c.update(parameters=TWO, fixed={"damage_exponent": 12}),
        "fixed.damage_exponent: 12 is outside the allowed range of damage_exponent [1, 10]",
    ),
    (
        _with("fixed", {"fill_level": 0.5}),
        "fixed.fill_level: fill_level is also sampled under parameters",
    ),
    (_with("fixed", {"sprung_mass": "8 t"}), "fixed.sprung_mass: needs a number, got '8 t' (text)"),
    (
        _with("parameters.speed_kmh", {"distribution": U, "low": 900, "high": 1000}),
        "parameters.speed_kmh.low: 900 km/h is outside the allowed range of speed_kmh "
        "(0, 400] km/h",
    ),
    (
        _with("parameters.fill_level.high", 1.3),
        "parameters.fill_level.high: 1.3 is outside the allowed range of fill_level (0, 1)",
    ),
    (
        _with("parameters.fill_level.low", 0),
        "parameters.fill_level.low: 0 is outside the allowed range of fill_level (0, 1)",
    ),
    (
        _with("parameters.fill_lvl", {"distribution": U, "low": 0.3, "high": 0.9}),
        "parameters.fill_lvl: unknown parameter; did you mean fill_level?",
    ),
    (
        _with("parameters.fill_level.distribution", "unifrom"),
        "parameters.fill_level.distribution: 'unifrom' is not one of uniform, loguniform, normal",
    ),
    (
        _with("parameters.fill_level.high", DELETE),
        "parameters.fill_level: distribution uniform needs low, high (missing high)",
    ),
    (
        _with("parameters.fill_level.low", 0.95),
        "parameters.fill_level: needs low < high, got low = 0.95 and high = 0.9",
    ),
    (
        _with("parameters.liquid_damping", {"distribution": "loguniform", "low": 0, "high": 5000}),
        "parameters.liquid_damping.low: loguniform needs low > 0",
    ),
    (
        _with("parameters.speed_kmh", {"distribution": "normal", "mean": 50, "sd": 10}),
        "parameters.speed_kmh: normal(mean 50, sd 10) reaches outside the allowed range "
        "of speed_kmh",
    ),
    (
        _with(
            "parameters.fill_level",
            {"distribution": "triangular", "low": 0.3, "high": 0.9, "peak": 1},
        ),
        "parameters.fill_level.peak: 1 is not between low = 0.3 and high = 0.9",
    ),
    (
        _with("parameters.fill_level.mean", 0.5),
        "parameters.fill_level.mean: not used by distribution uniform (it takes low, high)",
    ),
    (
        _with("parameters.speed_kmh.unit", "m/s"),
        "parameters.speed_kmh.unit: 'm/s' is not the unit of speed_kmh (km/h)",
    ),
    (
        _with("parameters", {"fill_level": {"distribution": U, "low": 0.3, "high": 0.9}}),
        "parameters: needs at least 2 entries",
    ),
    (
        _with("parameters.fill_level", 0.5),
        "parameters.fill_level: needs a mapping, got 0.5 "
        "(a value that is not sampled goes under fixed:)",
    ),
    (_with("sampling.n", 24), "sampling.n = 24: the Sobol sequence needs a power of two"),
    (_with("sampling.n", "16"), "sampling.n: needs an integer, got '16' (text)"),
    (
        _with("sampling.method", "saltelli"),
        "sampling.method: 'saltelli' is not one of sobol, morris",
    ),
    (_with("sampling", {"seed": 1}), "sampling: missing key 'n'"),
    (
        _with("sampling", {"method": "morris", "n": 8, "second_order": True}),
        "sampling.second_order: only for method sobol",
    ),
    (_with("sampling.seed", -1), "sampling.seed: must be >= 0, got -1"),
    (_with("sampling.until_ci", 0), "sampling.until_ci: must be > 0, got 0"),
    (_with("sampling.until_ci", 1), "sampling.until_ci: must be < 1, got 1"),
    (_with("sampling.until_ci", "2%"), "sampling.until_ci: needs a number, got '2%' (text)"),
    (
        lambda c: c["sampling"].update(until_ci=0.02, max_n=100),
        "sampling.max_n = 100: must be a power of two >= sampling.n = 16",
    ),
    (
        lambda c: c["sampling"].update(until_ci=0.02, max_n=8),
        "sampling.max_n = 8: must be a power of two >= sampling.n = 16",
    ),
    (_with("sampling.max_n", 1.5), "sampling.max_n: needs an integer, got 1.5"),
    (
        _with("sampling.until_ci", 0.02),
        "sampling.until_ci: needs sampling.max_n, the largest n to reach",
    ),
    (_with("sampling.max_n", 64), "sampling.max_n: only with sampling.until_ci"),
    (
        _with("sampling", {"method": "morris", "n": 8, "until_ci": 0.02, "max_n": 64}),
        "sampling.until_ci: only for method sobol",
    ),
    (_with("analysis.conf_level", 1.5), "analysis.conf_level: must be < 1, got 1.5"),
    (_with("analysis.num_resamples", 5), "analysis.num_resamples: must be >= 10, got 5"),
    (
        _with("analysis.bootstrap", 100),
        "analysis.bootstrap: unknown key; allowed: num_resamples, convergence_resamples, "
        "conf_level, seed",
    ),
    (_with("outputs", [{"quantity": "hot_spot"}]), "outputs[0].quantity: 'hot_spot' is not one of"),
    (
        _with("outputs", [{"quantity": "peak_force", "rail": "middle"}]),
        "outputs[0].rail: 'middle' is not one of right, left",
    ),
    (_with("outputs", []), "outputs: needs at least 1 entries"),
    (
        lambda c: c.update(
            outputs=[{"quantity": "sloshing_effect_frozen"}], model={"references": ["damped"]}
        ),
        "outputs[0]: sloshing_effect_frozen needs the reference cargo 'frozen' in model.references",
    ),
    (
        _with("outputs", [{"quantity": "peak_force"}, {"quantity": "peak_force", "rail": "right"}]),
        "outputs[1]: the same output as outputs[0] (peak_force_right)",
    ),
    (_with("model.hold", "fohh"), "model.hold: 'fohh' is not one of foh, zoh"),
    (_with("model.cars", 0), "model.cars: must be >= 1, got 0"),
    (
        _with("model.segment_length", 10.3),
        "model.segment_length = 10.3 m must be a whole multiple of track_options.ds = 0.5 m",
    ),
    (_with("model.segment_length", 0), "model.segment_length: must be > 0, got 0"),
    (
        _with("track_options.ds", 10),
        "track_options.ds = 10 m: the station step must be at most 5 m",
    ),
    (_with("track_options.ds", -0.5), "track_options.ds: must be > 0, got -0.5"),
    (
        _with("track_options.ds", "3.5e-1"),
        "track_options.ds: needs a number, got '3.5e-1' (text) "
        "(YAML reads 3.5e6 as text: write 3.5e+6)",
    ),
    (_with("tracks", []), "tracks: needs at least 1 entries"),
    (
        _with("tracks", ["does/not/exist.yaml"]),
        "tracks[0]: file 'does/not/exist.yaml' does not exist",
    ),
    (
        _with("tracks", [str(BAD_TRACKS / "track.txt")]),
        "tracks[0]: '"
        + str(BAD_TRACKS / "track.txt")
        + "' has an unknown track format '.txt'; allowed:",
    ),
    (
        _with("tracks", [PAPER, PAPER]),
        "tracks[1]: two tracks named 'paper-path' "
        "(tracks/paper-path.yaml and tracks/paper-path.yaml)",
    ),
    (_with("tracks", ["tracks"]), "tracks[0]: 'tracks' is not a file"),
    (_with("tracks", [42]), "tracks[0]: needs a string or a mapping, got 42"),
    (_with("tracks", [{"name": "x"}]), "tracks[0]: missing key 'file'"),
    (
        _with("tracks", [{"file": PAPER, "irregularity": {"spectrum": "erri", "class": 4}}]),
        "tracks[0].irregularity.class: the ERRI spectra take a level (low, high), not a class",
    ),
    (
        _with("tracks", [{"file": PAPER, "irregularity": {"spectrum": "fra"}}]),
        "tracks[0].irregularity.class: give the FRA class (1-6) or sample irregularity_class",
    ),
    (
        _with("tracks", [{"file": PAPER, "irregularity": {"spectrum": "fra", "class": 4, "x": 1}}]),
        "tracks[0].irregularity.x: unknown key; allowed: spectrum, class, level, band, seed, pool",
    ),
    (
        _with("tracks", [PAPER, {"file": PAPER, "name": "paper-path", "irregularity": None}]),
        "tracks[1]: two tracks named 'paper-path' (tracks/paper-path.yaml and "
        "tracks/paper-path.yaml); rename one file, or give the entry a name",
    ),
    (
        _with("tracks", [{"file": PAPER, "name": "a b"}]),
        "tracks[0]: the track name 'a b' (the entry's name) is used in result paths",
    ),
    (
        _with("parameters.irregularity_seed", {"distribution": U, "low": 0, "high": 1}),
        "parameters.irregularity_seed: needs an irregularity section (e.g. irregularity: "
        "{spectrum: fra, class: 4}) or a track with one",
    ),
    (_with("study", "my study"), "study: 'my study' may only contain letters, digits, '_' and '-'"),
    (_with("study", "paper"), "study: 'paper' is the name of the paper reproduction's report"),
    (_with("chunk_size", 0), "chunk_size: must be >= 1, got 0"),
    (_with("chunk_size", 2.5), "chunk_size: needs an integer, got 2.5"),
    (
        _with("paper", {"enabled": True, "track": "tracks/nope.yaml"}),
        "paper.track: file 'tracks/nope.yaml' does not exist (or set paper.enabled: false)",
    ),
    (_with("paper.enabled", "yes"), "paper.enabled: needs true or false, got 'yes' (text)"),
    (_with("parameters", DELETE), "missing key 'parameters'"),
    (_with("results_dir", 5), "results_dir: needs a string, got 5"),
    (
        _with("report", {"lines": ["paper-path", "nope"]}),
        "report.lines[1]: 'nope' is not a track of the study; its tracks are: paper-path, "
        "main-line",
    ),
    (_with("report", {"figure_lines": -1}), "report.figure_lines: must be >= 0, got -1"),
    (
        _with("tracks", [PAPER, {"file": PAPER, "name": "network"}]),
        "tracks: a track named 'network' clashes with the network's results folder",
    ),
]


@pytest.mark.parametrize(
    "change, message",
    CONFIG_CASES,
    ids=[m.split(":")[0] + f"-{i}" for i, (_, m) in enumerate(CONFIG_CASES)],
)
def test_bad_configuration_value(change, message):
    cfg = load_config("tiny")
    change(cfg)
    with pytest.raises(UserError) as err:
        validate_study(cfg, SCHEMA)
    text = str(err.value)
    assert message in text
    assert "\n" not in text and len(text) < 400


@pytest.mark.parametrize("name", ["line(v2)+x", "logs", ".hidden"])
def test_track_names_must_be_safe_for_paths_and_wildcards(tmp_path, name):
    track = tmp_path / f"{name}.yaml"
    track.write_text((ROOT / PAPER).read_text())
    cfg = tiny_config(tracks=[str(track)])
    with pytest.raises(UserError, match=r"tracks\[0\]: the track name .* is used in result paths"):
        validate_study(cfg, SCHEMA)


def test_not_a_mapping():
    with pytest.raises(UserError, match="must be a mapping of keys, got a list"):
        validate_study(["study"], SCHEMA)


def test_good_configurations_resolve_with_the_defaults():
    for name in ("tiny", "morris", "two-params", "until-ci"):
        cfg = validate_study(load_config(name), SCHEMA)
        assert cfg["model"]["segment_length"] == 10.0 and cfg["results_dir"] == "results"
        assert all("rail" in o and "transform" in o for o in cfg["outputs"])
    default = validate_study(load_yaml(ROOT / "config.yaml"), SCHEMA)
    assert default["paper"]["speed_step_kmh"] == 5


def test_design_sizes_agree_with_the_library():
    from railslosh.study.design import n_chunks as core_chunks
    from railslosh.study.design import n_runs_of, problem

    for sampling in (
        {"method": "sobol", "n": 16},
        {"method": "sobol", "n": 16, "second_order": True},
        {"method": "morris", "n": 8},
    ):
        cfg = validate_study(tiny_config(sampling=sampling, chunk_size=7), SCHEMA)
        runs = n_runs_of(problem(cfg["parameters"]), cfg["sampling"])
        assert n_runs(cfg) == runs and n_chunks(cfg) == core_chunks(runs, 7)


# --- YAML files -----------------------------------------------------------------------------


@pytest.mark.parametrize(
    "text, message",
    [
        (
            "study: tiny\nparameters: {fill_level: {low: 0.3, high: 0.9}\ntracks: []\n",
            "bad.yaml:3:1: YAML syntax error: while parsing a flow mapping, expected ',' or '}'",
        ),
        (
            "study: a\nchunk_size: 40\nstudy: b\n",
            "bad.yaml:3: key 'study' appears twice (also on line 1)",
        ),
        ("- tracks/paper-path.yaml\n", "bad.yaml: a study configuration is a mapping of keys"),
        ("study: a\n\tchunk_size: 4\n", "bad.yaml:2:1: YAML syntax error"),
    ],
)
def test_bad_yaml_names_file_and_line(tmp_path, text, message):
    (tmp_path / "bad.yaml").write_text(text)
    with pytest.raises(UserError) as err:
        load_yaml(tmp_path / "bad.yaml")
    assert message in str(err.value) and "\n" not in str(err.value)


def test_missing_yaml_file(tmp_path):
    with pytest.raises(UserError, match="nope.yaml: no such configuration file"):
        load_yaml(tmp_path / "nope.yaml")


# --- through Snakemake: one line on stderr, non-zero, before any job ----------------------------


def _assert_config_error(proc, wd, message):
    err = proc.stderr
    assert proc.returncode != 0
    lines = [line for line in err.splitlines() if line.startswith("railslosh: configuration error")]
    assert len(lines) == 1 and message in lines[0], err[-3000:]
    assert "Traceback" not in proc.stdout + err
    assert not (wd / "results").exists() and not (wd / "reports").exists()


def test_snakemake_unknown_top_level_key(tmp_path):
    cfg = write_config(tmp_path, tiny_config(sampling_typo={"n": 16}))
    proc = snakemake(tmp_path, "-n", configfile=cfg)
    _assert_config_error(
        proc,
        tmp_path,
        "sampling_typo: unknown key; allowed: study, results_dir, "
        "reports_dir, tracks, track_options, parameters, fixed, model",
    )
    assert "additionalProperties" not in proc.stderr  # not the whole schema


def test_snakemake_yaml_syntax_error_in_config_yaml(tmp_path):
    wd = workdir(tmp_path)
    (wd / "config.yaml").write_text(
        (CONFIGS / "tiny.yaml").read_text().replace("seed: 5}", "seed: 5")
    )
    proc = snakemake(wd, "-n")
    _assert_config_error(proc, wd, "config.yaml:14:")


def test_snakemake_repeated_key_in_configfile(tmp_path):
    cfg = workdir(tmp_path) / "study.yaml"
    tiny = (CONFIGS / "tiny.yaml").read_text()
    lines = tiny.splitlines()
    first = 1 + next(i for i, line in enumerate(lines) if line.startswith("chunk_size:"))
    cfg.write_text(tiny + "chunk_size: 8\n")
    proc = snakemake(tmp_path, "-n", configfile=cfg)
    again = len(lines) + 1
    _assert_config_error(
        proc, tmp_path, f"study.yaml:{again}: key 'chunk_size' appears twice (also on line {first})"
    )


def test_snakemake_without_any_configuration(tmp_path):
    proc = snakemake(workdir(tmp_path), "-n")
    _assert_config_error(proc, tmp_path, "no --configfile given and no config.yaml in")


def test_snakemake_bad_value_from_the_command_line(tmp_path):
    cfg = write_config(tmp_path, tiny_config())
    proc = snakemake(tmp_path, "-n", "--config", "chunk_size=0", configfile=cfg)
    _assert_config_error(proc, tmp_path, "chunk_size: must be >= 1, got 0")


def test_snakemake_missing_configfile_is_snakemakes_error(tmp_path):
    # Snakemake reads --configfile files before the workflow runs: its own error (documented)
    proc = snakemake(workdir(tmp_path), "-n", configfile=tmp_path / "nope.yaml")
    assert proc.returncode != 0 and "nope.yaml" in proc.stdout + proc.stderr
    assert not (tmp_path / "results").exists()


def test_yaml_syntax_error_in_a_configfile(tmp_path):
    # Snakemake parses --configfile files itself, before the workflow: its message has no line;
    # the checker of docs/workflow.md names file and line
    bad = workdir(tmp_path) / "study.yaml"
    bad.write_text((CONFIGS / "tiny.yaml").read_text().replace("seed: 5}", "seed: 5"))
    proc = snakemake(tmp_path, "-n", configfile=bad)
    assert proc.returncode != 0 and "not valid JSON or YAML" in proc.stdout + proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr and not (tmp_path / "results").exists()
    env = {**os.environ, "PYTHONPATH": str(ROOT / "model")}
    check = subprocess.run(
        [sys.executable, "-m", "railslosh.study.config", str(bad)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=60,
        env=env,
    )
    assert check.returncode == 1 and "Traceback" not in check.stderr
    assert check.stderr.startswith(f"railslosh: configuration error: {bad}:14:9: YAML syntax error")


@pytest.mark.slow  # runs a job
def test_snakemake_bad_track_file_fails_its_first_job_with_one_line(tmp_path):
    wd = workdir(tmp_path)
    bad = BAD_TRACKS / "zero_radius.yaml"
    cfg = write_config(wd, tiny_config(tracks=[str(bad)]))
    proc = snakemake(wd, f"results/tiny/{bad.stem}/track.nc", configfile=cfg)
    assert proc.returncode != 0
    assert f"prepare_track zero_radius: error: {bad}" in proc.stderr
    assert "Traceback" not in proc.stdout + proc.stderr
    assert not (wd / "results" / "tiny" / bad.stem / "track.nc").exists()
    assert not list(wd.rglob(".*.tmp"))


# --- track files -----------------------------------------------------------------------------


@pytest.mark.parametrize("path", sorted(BAD_TRACKS.iterdir()), ids=lambda p: p.name)
def test_bad_track_file(path, capsys):
    assert cli(["track", "info", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith(f"railslosh: error: {path}") and "\n" not in err


# --- command line ------------------------------------------------------------------------------


CLI_CASES = [
    (["simulate", "--track", PAPER, "--speed-kmh", "-5"], "speed_kmh must lie in (0, 400] km/h"),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "1e9"],
        "speed_kmh must lie in (0, 400] km/h, got 1e+09",
    ),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--damage-exponent", "20"],
        "damage_exponent must be in [1, 10]",
    ),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--ds", "-1"],
        "ds must be a positive number",
    ),
    (
        [
            "simulate",
            "--track",
            PAPER,
            "--speed-kmh",
            "50",
            "--damage-exponent",
            "3",
            "--segment-length",
            "10.3",
        ],
        "segment_length = 10.3 m must be a whole multiple",
    ),
    (
        [
            "simulate",
            "--track",
            PAPER,
            "--speed-kmh",
            "50",
            "--damage-exponent",
            "3",
            "--cars",
            "0",
        ],
        "cars = 0",
    ),
    (["simulate", "--track", "nope.yaml", "--speed-kmh", "50"], "nope.yaml: no such track file"),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--summary"],
        "--summary needs --damage-exponent",
    ),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--set", "fill_level=nan"],
        "parameter 'fill_level' = nan must be finite, in (0, 1)",
    ),
    (["modes", "--set", "fill_level=2"], "parameter 'fill_level' = 2 is outside the allowed range"),
    (["modes", "--set", "bogus=1"], "unknown parameter 'bogus'; known parameters: contact_arm"),
    (["modes", "--set", "fill_level"], "--set expects NAME=VALUE"),
    (
        ["free-response", "--out", "{tmp}/fr.nc", "--duration", "-1"],
        "duration and dt must be positive",
    ),
    (["free-response", "--out", "{tmp}", "--duration", "1"], "--out {tmp}: is a directory"),
    (["free-response", "--out", "{tmp}/file/fr.nc"], "{tmp}/file is a file, not a directory"),
    (
        ["simulate", "--track", PAPER, "--speed-kmh", "50", "--out", "{tmp}"],
        "--out {tmp}: is a directory",
    ),
    (["track", "convert", PAPER, "--out", "{tmp}/x.txt"], "the output name must end in .csv"),
    (["track", "plot", PAPER, "--out", "{tmp}/x.xyz"], "unknown figure format '.xyz'"),
]


@pytest.mark.parametrize(
    "argv, message", CLI_CASES, ids=lambda a: " ".join(a)[:40] if isinstance(a, list) else ""
)
def test_bad_command_line(tmp_path, capsys, argv, message):
    (tmp_path / "file").write_text("not a folder")
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    assert cli(argv) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("railslosh: error: ") and "\n" not in err
    assert message.replace("{tmp}", str(tmp_path)) in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]  # nothing written


def test_bad_command_line_argument_is_argparses_usage_error(capsys):
    with pytest.raises(SystemExit) as exc:
        cli(["simulate", "--track", PAPER, "--speed-kmh", "abc"])
    assert exc.value.code == 2
    assert "argument --speed-kmh/--speed: invalid float value: 'abc'" in capsys.readouterr().err


@pytest.mark.parametrize(
    "argv, message",
    [
        (
            ["simulate", "--track", PAPER, "--speed-kmh", "50", "--out", "."],
            "--out .: is a directory",
        ),
        (["modes", "--set", "fill_level=2"], "'fill_level' = 2 is outside the allowed range"),
    ],
)
def test_bad_command_line_through_python_m_railslosh(argv, message):
    env = {**os.environ, "PYTHONPATH": str(ROOT / "model")}
    proc = subprocess.run(
        [sys.executable, "-m", "railslosh", *argv],
        capture_output=True,
        text=True,
        timeout=120,
        env=env,
    )
    assert proc.returncode == 2 and message in proc.stderr
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


def test_out_prints_what_was_written(tmp_path, capsys):
    out = tmp_path / "fr.nc"
    assert cli(["free-response", "--out", str(out), "--duration", "1", "--dt", "0.01"]) == 0
    assert capsys.readouterr().out.strip() == f"wrote {out}" and out.exists()


# --- faults ------------------------------------------------------------------------------------


def test_unreadable_netcdf_is_deleted_and_named(tmp_path):
    sys.path.insert(0, str(ROOT / "workflow" / "scripts"))
    try:
        from _helpers import Unreadable, read_netcdf, unreadable_error
    finally:
        sys.path.pop(0)
    import xarray as xr

    path = tmp_path / "0001.nc"
    xr.Dataset({"x": ("run", list(range(20000)))}).to_netcdf(path)
    os.truncate(path, 1000)
    with pytest.raises(Unreadable) as exc:
        read_netcdf(path)
    assert not path.exists()
    message = str(unreadable_error([exc.value]))
    assert (
        message.startswith(f"{path} is unreadable (truncated or corrupt")
        and "rerun snakemake" in message
    )
    (tmp_path / "zero.nc").write_bytes(b"")
    with pytest.raises(Unreadable):
        read_netcdf(tmp_path / "zero.nc")


def test_the_configurations_in_tests_configs_are_yaml_a_user_can_pass():
    for path in sorted(CONFIGS.glob("*.yaml")):
        cfg = validate_study(yaml.safe_load(path.read_text()), SCHEMA)
        assert cfg["study"] == Path(path).stem
