"""Convergence-controlled sampling (sampling.until_ci, docs/workflow.md): the study doubles n
from 16 until the widest ST_conf of every output on every track is below the target, or n
reaches max_n, reusing every simulated chunk; its results are those of the level it stopped at.

tests/configs/until-ci.yaml: 2 tracks, 3 parameters, 2 outputs, n = 16 -> max_n = 128 (80 to
640 runs per track), until_ci 0.5, chunks of 160 runs; the widest ST_conf is 1.40 at n = 16,
0.57 at 32, 0.45 at 64 (and 0.22 at 128), so the study stops at n = 64.
"""

import shutil
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr
from conftest import (
    CONFIGS,
    HEAVY_MODULES,
    ROOT,
    TINY_TRACKS,
    copy_study,
    dag_imports,
    load_config,
    planned_jobs,
    snakemake,
    workdir,
)

UNTIL = CONFIGS / "until-ci.yaml"
RES = "results/until-ci"


def _widest(ind: xr.Dataset) -> float:
    """The widest ST_conf of a level's indices on one track, computed here independently."""
    assert ind.attrs["refused"] == "{}"  # every output analysed
    return float(ind["ST_conf"].max())


@pytest.fixture(scope="module")
def until_ci_study(tmp_path_factory):
    wd = workdir(tmp_path_factory.mktemp("until-ci"))
    proc = snakemake(wd, configfile=UNTIL)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return wd


@pytest.mark.slow
def test_it_stops_at_the_first_n_whose_intervals_meet_the_target(until_ci_study):
    wd, cfg = until_ci_study, load_config("until-ci")
    target, per = cfg["sampling"]["until_ci"], len(cfg["parameters"]) + 2
    res = wd / RES
    levels = sorted(int(p.name) for p in (res / "levels").iterdir())
    widest = {}
    for n in levels:
        cis = []
        for t in TINY_TRACKS:
            with xr.open_dataset(res / "levels" / str(n) / t / "indices.nc") as ind:
                assert int(ind.attrs["base_samples"]) == n and ind.attrs["conf_level"] == 0.95
                cis.append(_widest(ind))
        widest[n] = max(cis)
    print("widest ST_conf per level:", widest)
    stop = levels[-1]
    assert levels == [16, 32, 64], widest  # doubled twice and stopped before max_n = 128
    assert all(widest[n] >= target for n in levels[:-1]) and widest[stop] < target, widest
    # the study's files are those of the level where it stopped
    for t in TINY_TRACKS:
        for name in ("runs.nc", "indices.nc"):
            with (
                xr.open_dataset(res / t / name) as a,
                xr.open_dataset(res / "levels" / str(stop) / t / name) as b,
            ):
                assert a.identical(b), name
        with xr.open_dataset(res / t / "runs.nc") as runs:
            assert runs.sizes["run"] == stop * per
        assert (res / t / "indices.csv").read_bytes() == (
            res / "levels" / str(stop) / t / "indices.csv"
        ).read_bytes()
        # every level's runs are the first runs of the chunks: 0000 (runs 0..159) and 0001
        chunks = sorted(p.name for p in (res / t / "chunks").glob("*.nc"))
        assert chunks == ["0000.nc", "0001.nc"], chunks
    with xr.open_dataset(res / "samples.nc") as s:
        assert s.attrs["base_samples"] == stop and s.sizes["run"] == stop * per
    decisions = [res / "levels" / str(n) / "decision.json" for n in levels]
    assert all(d.exists() for d in decisions) and not (res / "levels" / "128").exists()
    report = (wd / "reports" / "until-ci.md").read_text()
    assert "## Convergence-controlled sampling" in report
    assert (
        f"Met the target at n = {stop}: the widest 95% confidence interval of ST "
        f"(half-width ST_conf) is {widest[stop]:.4f} < until_ci = {target:g}" in report
    )
    assert f"| 32 | {widest[32]:.4f} |" in report
    assert "sampling:\n  method: sobol\n  n: 64" in report  # the configuration of n = 64


@pytest.mark.slow
def test_a_level_is_the_analysis_of_the_first_runs(until_ci_study):
    """Independently of the workflow's levels: the library's analysis of the first 32 (k + 2)
    runs of the study's runs.nc (n = 64), with the design of n = 32, gives the stored indices
    of the level n = 32, and the runs of n = 32 are the first runs of n = 64."""
    from railslosh.study.analysis import analyse
    from railslosh.study.design import problem, sample_dataset

    cfg = load_config("until-ci")
    res = until_ci_study / RES
    samples = sample_dataset(problem(cfg["parameters"]), {**cfg["sampling"], "n": 32})
    t = "main-line"
    with (
        xr.open_dataset(res / t / "runs.nc") as runs,
        xr.open_dataset(res / "levels" / "32" / t / "runs.nc") as level,
    ):
        first = runs.isel(run=slice(samples.sizes["run"])).load()
        for name in ("hot_spot_ratio", "sloshing_effect_damped"):
            np.testing.assert_array_equal(first[name].values, level[name].values)
    outputs = [{"rail": "right", "transform": "none", **o} for o in cfg["outputs"]]
    ind = analyse(first, samples, outputs, cfg["analysis"])
    with xr.open_dataset(res / "levels" / "32" / t / "indices.nc") as stored:
        np.testing.assert_allclose(ind["ST_conf"].values, stored["ST_conf"].values, rtol=1e-12)
        np.testing.assert_allclose(ind["ST"].values, stored["ST"].values, rtol=1e-12)


@pytest.mark.slow
def test_a_plain_rerun_does_nothing_and_an_interrupted_one_continues(until_ci_study, tmp_path):
    proc = snakemake(until_ci_study, "-n", configfile=UNTIL)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert planned_jobs(proc) == {}, proc.stdout[-3000:]
    assert "Nothing to be done" in proc.stdout + proc.stderr
    # a run stopped before the decision of n = 64: that level is analysed from the chunks
    # it has, nothing is simulated again
    wd = copy_study(until_ci_study, tmp_path / "copy")
    shutil.rmtree(wd / RES / "levels" / "64")
    proc = snakemake(wd, "-n", configfile=UNTIL)
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = planned_jobs(proc)
    assert jobs["level_sample"] == 1 and jobs["level_indices"] == 2 and jobs["level_ci"] == 1, jobs
    assert "simulate" not in jobs and "design_chunk" not in jobs, jobs
    assert "wildcards: n=32" not in proc.stdout + proc.stderr


@pytest.mark.slow
def test_building_the_dag_of_a_stopped_study_imports_nothing_heavy(until_ci_study):
    imported = dag_imports(until_ci_study, "--configfile", str(UNTIL))
    assert "railslosh.study.config.sampling" in imported
    for heavy in HEAVY_MODULES:
        assert heavy not in imported, heavy


def test_levels_and_chunks():
    """Without until_ci one level and the chunks of the design; with it the chunks of max_n,
    a level held by the first ones."""
    from railslosh.study.config.sampling import chunk_ranges, level_chunks, levels

    plain = {"sampling": {"method": "sobol", "n": 16}, "parameters": dict.fromkeys("abcd")}
    plain["chunk_size"] = 40
    assert levels(plain) == [16]
    assert chunk_ranges(plain) == [(0, 40), (40, 80), (80, 96)]
    until = {**plain, "sampling": {"method": "sobol", "n": 16, "until_ci": 0.1, "max_n": 64}}
    assert levels(until) == [16, 32, 64]
    assert chunk_ranges(until)[-1] == (360, 384) and len(chunk_ranges(until)) == 10
    assert [level_chunks(until, n) for n in (16, 32, 64)] == [3, 5, 10]


@pytest.mark.slow
def test_the_until_ci_rules_are_lint_clean():
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "--lint", "--configfile", str(UNTIL)],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert proc.returncode == 0 and "Lints for" not in proc.stdout + proc.stderr, proc.stdout
