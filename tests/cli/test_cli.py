"""The railslosh command line: results, and one clear line with exit 2 for bad input."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from railslosh.cli.main import main

ROOT = Path(__file__).resolve().parents[2]
TRACK = ROOT / "tracks" / "paper-path.yaml"


@pytest.mark.parametrize(
    "argv, name",
    [
        (["modes", "--set", "fill_level=1.5"], "fill_level"),
        (["modes", "--set", "fill_level=0"], "fill_level"),
        (["modes", "--set", "sprung_mass=-8000"], "sprung_mass"),
        (["modes", "--set", "liquid_damping=-1"], "liquid_damping"),
        (["modes", "--set", "spring_stiffness=abc"], "spring_stiffness"),
        (["modes", "--set", "tank_radiuss=1.5"], "tank_radiuss"),
        (["modes", "--set", "fill_level"], "NAME=VALUE"),
        (["free-response", "--set", "roll_inertia=0", "--out", "x.nc"], "roll_inertia"),
        (
            ["simulate", "--track", str(TRACK), "--speed-kmh", "50", "--set", "fill_level=2"],
            "fill_level",
        ),
        (["simulate", "--track", str(TRACK), "--speed-kmh", "-5"], "speed_kmh"),
        (
            ["simulate", "--track", str(TRACK), "--speed-kmh", "50", "--damage-exponent", "11"],
            "damage_exponent",
        ),
        (["simulate", "--track", "no/such/track.yaml", "--speed-kmh", "50"], "no/such/track.yaml"),
        (
            [
                "simulate",
                "--track",
                str(TRACK),
                "--speed-kmh",
                "50",
                "--set",
                "spring_stiffness=1e4",
            ],
            "unstable",
        ),
    ],
)
def test_bad_values_exit_2_naming_the_parameter(argv, name, capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("railslosh: error:")
    assert name in err[0]
    assert not list(tmp_path.iterdir())  # nothing half-written


def test_no_traceback_from_the_console_script():
    proc = subprocess.run(
        [sys.executable, "-m", "railslosh", "modes", "--set", "fill_level=7"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr
    assert "fill_level" in proc.stderr and "(0, 1)" in proc.stderr


def test_simulate_writes_self_describing_netcdf(tmp_path, capsys):
    out = tmp_path / "run.nc"
    assert (
        main(
            [
                "simulate",
                "--track",
                str(TRACK),
                "--speed-kmh",
                "70",
                "--damage-exponent",
                "4",
                "--summary",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    table = capsys.readouterr().out
    assert "hot_spot_ratio" in table and "right" in table
    with xr.open_dataset(out) as ds:
        for name in (
            "force_right",
            "force_left",
            "roll",
            "slosh",
            "lateral_acceleration",
            "damage_profile",
            "hot_spot_ratio",
            "damage_index",
        ):
            assert name in ds and ds[name].attrs.get("units") and ds[name].attrs.get("long_name")
        assert ds["station"].attrs["units"] == "m"
        for key in ("title", "history", "source", "Conventions"):
            assert key in ds.attrs
        W = float(ds["total_weight"])
        assert np.allclose(ds["force_right"] + ds["force_left"], W, rtol=1e-12)


def test_free_response_and_modes(tmp_path, capsys):
    out = tmp_path / "fr.nc"
    assert (
        main(
            [
                "free-response",
                "--initial-slosh-rate",
                "0.1",
                "--duration",
                "2",
                "--dt",
                "0.0005",
                "--out",
                str(out),
            ]
        )
        == 0
    )
    with xr.open_dataset(out) as ds:
        assert ds["slosh"].dims == ("time",)
        # phi'(0) = 0.1 rad/s: the slosh angle starts growing at that rate
        dt = float(ds["time"][1] - ds["time"][0])
        assert float(ds["slosh"][1]) / dt == pytest.approx(0.1, rel=0.02)
    assert main(["modes"]) == 0
    text = capsys.readouterr().out
    assert "sloshing" in text and "frozen" in text


def test_written_files_are_readable_like_ordinary_files(tmp_path):
    import os
    import stat

    out = tmp_path / "run.nc"
    assert main(["simulate", "--track", str(TRACK), "--speed-kmh", "50", "--out", str(out)]) == 0
    umask = os.umask(0)
    os.umask(umask)
    assert stat.S_IMODE(out.stat().st_mode) == 0o666 & ~umask
    assert [p.name for p in tmp_path.iterdir()] == ["run.nc"]  # no temporary file left


def test_lift_off_warns_withholds_damage_and_exits_3(capsys):
    """At 200 km/h on the paper path the wheels lift off: a warning per rail naming the
    station, NaN damage measures, the safety measures, and the documented exit status 3."""
    from railslosh.cli.main import EXIT_INVALID, main

    code = main(
        [
            "simulate",
            "--track",
            str(TRACK),
            "--speed-kmh",
            "200",
            "--damage-exponent",
            "3.5",
            "--summary",
        ]
    )
    out, err = capsys.readouterr()
    assert code == EXIT_INVALID == 3
    lines = err.strip().splitlines()
    assert len(lines) == 2 and all(
        line.startswith("warning: wheel lift-off on the") for line in lines
    )
    assert "hot_spot_ratio [1]                 nan" in out
    assert "lift_off [1]                         1" in out
    # a valid run exits 0 with no warning
    assert (
        main(
            [
                "simulate",
                "--track",
                str(TRACK),
                "--speed-kmh",
                "50",
                "--damage-exponent",
                "3",
                "--summary",
            ]
        )
        == 0
    )
    assert capsys.readouterr().err == ""


@pytest.mark.parametrize(
    "spec, message",
    [
        ("fra:9", "FRA class 9 is outside [1, 6]"),
        ("fra", "give SPECTRUM:LEVEL"),
        ("nope.csv", "nope.csv: no such file"),
        ("abc:1", "abc"),
    ],
)
def test_bad_irregularity_options_exit_2(spec, message, capsys):
    from railslosh.cli.main import main

    assert (
        main(["simulate", "--track", str(TRACK), "--speed-kmh", "40", "--irregularity", spec]) == 2
    )
    err = capsys.readouterr().err
    assert err.startswith("railslosh: error: ") and message in err and err.count("\n") == 1


def test_irregularity_from_the_command_line_changes_the_forces(tmp_path, capsys):
    """--irregularity fra:6 --irregularity-seed 7 attaches a realisation that the forces feel."""
    import xarray as xr
    from railslosh.cli.main import main

    base = ["simulate", "--track", str(TRACK), "--speed-kmh", "40", "--ds", "0.25"]
    assert main([*base, "--out", str(tmp_path / "smooth.nc")]) == 0
    assert main(
        [
            *base,
            "--irregularity",
            "fra:6",
            "--irregularity-seed",
            "7",
            "--out",
            str(tmp_path / "irr.nc"),
        ]
    ) in (0, 3)
    capsys.readouterr()
    with xr.open_dataset(tmp_path / "smooth.nc") as a, xr.open_dataset(tmp_path / "irr.nc") as b:
        d = np.abs(b["force_right"].values - a["force_right"].values)
        assert d.max() > 100.0  # N: the irregularity is felt


def test_the_tank_car_layout_feels_the_irregularity_through_its_wheelbase(tmp_path, capsys):
    """--layout tank-car averages the realisation over the four wheelsets: the forces equal
    those of the python API with the layout's offsets, and differ from the unfiltered ones."""
    from railslosh.damage.layout import axle_layout
    from railslosh.excitation import irregular
    from railslosh.simulation.response import simulate
    from railslosh.simulation.setup import as_track

    out = tmp_path / "irr.nc"
    args = ["simulate", "--track", str(TRACK), "--speed-kmh", "40", "--layout", "tank-car"]
    assert (
        main([*args, "--irregularity", "erri:low", "--irregularity-seed", "3", "--out", str(out)])
        == 0
    )
    capsys.readouterr()
    track = as_track(TRACK, 0.5)
    spec = {"spectrum": "erri", "level": "low", "seed": 3}
    with xr.open_dataset(out) as got:
        for offsets, same in ((axle_layout("tank-car").offsets, True), (None, False)):
            irr = irregular.from_spectrum(track, spec, offsets=offsets)
            want = simulate(irregular.attach(track, irr), speed_kmh=40)["force_right"].values
            assert np.allclose(got["force_right"].values, want, rtol=1e-12, atol=0) == same
