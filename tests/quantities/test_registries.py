"""The registries of sampled and output quantities are the one source of names, units,
ranges and defaults: the configuration schema agrees with them, and a new output quantity
is one registry entry (validated, computed and written)."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from railslosh.quantities import inputs, outputs
from railslosh.study import analysis as study_analysis
from railslosh.study import design
from railslosh.study.methods import sobol
from railslosh.track.geometry import track_from_arrays

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())


def test_schema_output_enum_is_the_registry():
    enum = SCHEMA["properties"]["outputs"]["items"]["properties"]["quantity"]["enum"]
    assert sorted(enum) == sorted(outputs.analysable_names())


def test_schema_defaults_are_the_librarys():
    props = SCHEMA["properties"]
    analysis = {k: v["default"] for k, v in props["analysis"]["properties"].items()}
    assert analysis == study_analysis.ANALYSIS_DEFAULTS
    model = {
        k: v["default"]
        for k, v in props["model"]["properties"].items()
        if k in design.MODEL_DEFAULTS
    }
    assert model == design.MODEL_DEFAULTS


def test_one_entry_per_input_with_default_in_range():
    assert set(inputs.INPUTS) == set(inputs.PARAMETERS) | set(inputs.RUN_QUANTITIES)
    assert not set(inputs.PARAMETERS) & set(inputs.RUN_QUANTITIES)
    for spec in inputs.INPUTS.values():
        assert not spec.out_of_range(spec.default), spec.name
    assert inputs.RUN_QUANTITIES["speed_kmh"].unit == "km/h"  # km/h only at the user edge


@pytest.fixture
def toy_quantity():
    """A toy output: the mean segment damage over the static damage (one registry entry)."""
    spec = outputs.register(
        outputs.OutputSpec(
            "toy_mean_ratio",
            "1",
            "mean segment damage over the static segment damage",
            lambda c: c.segment_damage.mean(axis=-1) / c.static_segment[:, None],
        )
    )
    yield spec
    del outputs.OUTPUTS[spec.name]


def test_a_registered_quantity_is_validated_computed_and_written(toy_quantity, tmp_path):
    from railslosh.io.netcdf import write_netcdf

    station = np.arange(0.0, 600.5, 0.5)
    kappa = np.interp(station, [0, 100, 200, 400, 500, 600], [0, 0, 1 / 300, 1 / 300, 0, 0])
    track = track_from_arrays(station, kappa, None, name="toy", ds=0.5)
    prob = design.problem(
        {
            "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.8},
            "speed_kmh": {"distribution": "uniform", "low": 30, "high": 60},
        }
    )
    samples = design.sample_dataset(prob, {"method": "sobol", "n": 8, "seed": 3})
    runs = design.run_chunk(track, samples, 0, samples.sizes["run"])
    # computed: the mean over the segments of the profile, over the static damage
    assert runs["toy_mean_ratio"].attrs["long_name"].startswith("mean segment damage")
    prof = runs["damage_profile"]
    static = runs["damage_total"] / runs["damage_index"] / prof.sizes["segment"]
    np.testing.assert_allclose(runs["toy_mean_ratio"], prof.mean("segment") / static, rtol=1e-12)
    # validated: a study can ask for it, and it gets indices
    spec = {"quantity": "toy_mean_ratio", "rail": "left"}
    assert "toy_mean_ratio" in design.quantities()
    ind = study_analysis.analyse(
        runs, samples, [spec], {"num_resamples": 20, "convergence_resamples": 10}
    )
    assert np.all(np.isfinite(ind["ST"].values))
    with pytest.raises(design.StudyError, match="not one of"):
        design.output_values(runs, {"quantity": "toy_typo"})
    # written: runs.nc carries it with its attributes
    write_netcdf(runs, tmp_path / "runs.nc")
    with xr.open_dataset(tmp_path / "runs.nc") as back:
        assert back["toy_mean_ratio"].attrs["units"] == "1"
        np.testing.assert_array_equal(back["toy_mean_ratio"].values, runs["toy_mean_ratio"].values)


def test_seed_zero_gives_reproducible_intervals():
    """SALib does not seed for seed 0; the library always does."""
    rng = np.random.default_rng(0)
    prob = {"num_vars": 3, "names": ["a", "b", "c"], "bounds": [[0, 1]] * 3}
    y = rng.normal(size=64 * 5)
    a = sobol.indices(prob, y, second_order=False, num_resamples=50, seed=0)
    b = sobol.indices(prob, y, second_order=False, num_resamples=50, seed=0)
    np.testing.assert_array_equal(a["ST_conf"], b["ST_conf"])


def test_the_method_registry_is_the_schemas_source():
    """sampling.method's allowed values come from railslosh.study.methods.METHODS (the
    schema file's enum documents them and must list the same)."""
    from railslosh.study.config.checks import with_registries
    from railslosh.study.methods import METHODS

    enum = SCHEMA["properties"]["sampling"]["properties"]["method"]["enum"]
    assert enum == list(METHODS)
    live = with_registries(SCHEMA)["properties"]["sampling"]["properties"]["method"]["enum"]
    assert live == list(METHODS)


def test_the_field_defaults_are_the_librarys():
    """field's defaults: the library (FIELD_DEFAULTS) is the source, the schema says the same."""
    from railslosh.study.analysis.rail_field import FIELD_DEFAULTS

    schema = {k: v["default"] for k, v in SCHEMA["properties"]["field"]["properties"].items()}
    assert schema == FIELD_DEFAULTS
