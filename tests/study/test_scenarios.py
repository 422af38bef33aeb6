"""Track scenarios: a study's track entries with irregularities of their own, the pairs the
report sets side by side, and what the irregularity factors do on smooth and irregular track."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
import yaml
from conftest import ROOT, SCHEMA, tiny_config
from railslosh.study.config import (
    scenario_pairs,
    track_entries,
    track_irregularities,
    track_names,
    validate_study,
)
from railslosh.study.config import tracks as config_tracks
from railslosh.study.report.scenarios import side_by_side

PAPER, MAIN = "tracks/paper-path.yaml", "tracks/main-line.yaml"
ERRI = {"spectrum": "erri", "level": "low"}


@pytest.fixture(autouse=True)
def _in_repo_root(monkeypatch):
    monkeypatch.chdir(ROOT)


def test_the_irregularity_defaults_are_the_schemas():
    schema = yaml.safe_load(SCHEMA.read_text())
    props = schema["properties"]["irregularity"]["properties"]
    assert config_tracks.IRREGULARITY_DEFAULTS == {
        k: props[k]["default"] for k in ("band", "seed", "pool")
    }


def test_entries_names_and_irregularities():
    study_irr = {"spectrum": "fra", "class": 5, "band": [3, 150], "seed": 1, "pool": 8}
    cfg = tiny_config(
        tracks=[
            PAPER,  # the study's irregularity
            {"file": PAPER, "irregularity": ERRI},  # its own: named after it
            {"file": MAIN, "irregularity": None},  # smooth in an irregular study
            {"file": MAIN, "name": "rough-main", "irregularity": {"spectrum": "fra", "class": 4}},
        ],
        irregularity=study_irr,
    )
    cfg = validate_study(cfg, SCHEMA)
    names = ["paper-path", "paper-path-erri-low", "main-line", "rough-main"]
    assert list(track_names(cfg)) == names
    irr = track_irregularities(cfg)
    assert irr["paper-path"] == study_irr
    assert irr["paper-path-erri-low"] == {**config_tracks.IRREGULARITY_DEFAULTS, **ERRI}
    assert irr["main-line"] is None
    assert irr["rough-main"]["class"] == 4 and irr["rough-main"]["pool"] == 8
    assert [e["file"] for e in track_entries(cfg)] == [PAPER, PAPER, MAIN, MAIN]
    # pairs: a smooth track and an irregular one on the same file
    assert scenario_pairs(cfg) == [("main-line", "rough-main")]


def test_pairs_of_the_default_study():
    cfg = validate_study(yaml.safe_load((ROOT / "config.yaml").read_text()), SCHEMA)
    pairs = scenario_pairs(cfg)
    assert [a for a, _ in pairs] == ["paper-path", "mountain-freight", "main-line"]
    assert all(track_irregularities(cfg)[b]["spectrum"] == "erri" for _, b in pairs)


def _indices(st_ld, factors=()):
    params = ["liquid_damping", "speed_kmh", *factors]
    outputs = ["a", "b"]
    st = np.array([[st_ld[0], 0.5, *[0.1] * len(factors)], [st_ld[1], 0.4, *[0.2] * len(factors)]])
    data = {k: (("output", "parameter"), st / (2 if k == "S1" else 1)) for k in ("S1", "ST")}
    data |= {f"{k}_conf": (("output", "parameter"), np.full_like(st, 0.01)) for k in ("S1", "ST")}
    return xr.Dataset(data, coords={"output": outputs, "parameter": params})


def test_side_by_side_table_takes_each_tracks_own_indices():
    ind = {"s": _indices([0.0, 0.02]), "r": _indices([0.3, 0.12], ["irregularity_seed"])}
    lines = side_by_side([("s", "r")], ind, {"r": "ERRI low"})
    assert lines[0] == "**`s`: smooth, and `r` (ERRI low)**"
    assert lines[2].startswith("| output | ST smooth | ST irregular | S1 smooth | S1 irregular |")
    assert "ST realisation" in lines[2]
    assert lines[4] == (
        "| a | 0.000 ± 0.010 | 0.300 ± 0.010 | 0.000 ± 0.010 | 0.150 ± 0.010 | 0.100 ± 0.010 |"
    )
    assert lines[5].startswith("| b | 0.020 ± 0.010 | 0.120 ± 0.010 |")


def _runner_case():
    from railslosh.study.design import problem, sample_dataset
    from railslosh.track.geometry import track_from_arrays

    station = np.arange(0.0, 600.5, 0.5)
    kappa = np.interp(station, [0, 100, 160, 400, 460, 600], [0, 0, 1 / 400, 1 / 400, 0, 0])
    track = track_from_arrays(station, kappa, None, name="c", ds=0.5)
    spec = {
        "speed_kmh": {"distribution": "uniform", "low": 40, "high": 70},
        "irregularity_seed": {"distribution": "uniform", "low": 0, "high": 1},
        "irregularity_scale": {"distribution": "uniform", "low": 0.5, "high": 1},
    }
    return track, sample_dataset(problem(spec), {"n": 4, "seed": 3})


def test_irregularity_factors_are_inert_on_smooth_track():
    """Without an irregularity the factors change nothing: every run equals the run of the
    same speed on a design without them."""
    from railslosh.study.design.runner import run_chunk

    track, samples = _runner_case()
    runs = run_chunk(track, samples, 0, samples.sizes["run"], model={"layout": "tank-car"})
    plain = run_chunk(
        track,
        samples[["speed_kmh"]],
        0,
        samples.sizes["run"],
        model={"layout": "tank-car"},
    )
    for name in ("damage_total", "peak_force", "unloading_ratio"):
        np.testing.assert_array_equal(runs[name].values, plain[name].values)


def test_a_study_averages_the_irregularity_over_the_layouts_wheels():
    """The runner's irregular runs are those of the same realisation averaged over the
    tank-car's four wheelsets (excitation.irregular.from_spectrum with the layout's offsets)."""
    from railslosh.damage.batch import damage_batch
    from railslosh.damage.layout import axle_layout
    from railslosh.excitation import irregular
    from railslosh.study.design.runner import run_chunk

    track, samples = _runner_case()
    spec = {"spectrum": "erri", "level": "high", "band": [3, 150], "seed": 4, "pool": 2}
    runs = run_chunk(
        track, samples, 0, samples.sizes["run"], model={"layout": "tank-car"}, irregularity=spec
    )
    u = samples["irregularity_seed"].values
    i = int(np.flatnonzero(u >= 0.5)[0])  # a run of the pool's second realisation
    offsets = axle_layout("tank-car").offsets
    for off, same in ((offsets, True), (None, False)):
        one = {k: v for k, v in spec.items() if k != "pool"} | {"seed": 5}
        irr = irregular.from_spectrum(track, one, offsets=off)
        alone = damage_batch(
            irregular.attach(track, irr),
            {"irregularity_scale": samples["irregularity_scale"].values[[i]]},
            speed_kmh=samples["speed_kmh"].values[[i]],
            exponent=3.5,
            layout="tank-car",
        )
        got = runs["peak_force"].isel(run=i).values
        want = alone["peak_force"].isel(run=0).values
        assert np.allclose(got, want, rtol=1e-12, atol=0) == same
