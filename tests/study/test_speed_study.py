"""A study on a real line as trains run it (issue 22): the TTOBench line St. Gallen - Wil in
../shared with its 13 speed limits and 2 stops, each run on its own speed profile (the line's
limits x a sampled speed factor in [0.8, 1.05], the train's maximum speed, traction and
braking), and the design rule's cant (the file has none).  End to end through Snakemake."""

from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from conftest import CONFIGS, ROOT, snakemake, workdir

TTO = ROOT.parent / "shared" / "tracks" / "ttobench-stgallen-wil" / "CH_StGallen_Wil.json"

pytestmark = [
    pytest.mark.slow,
    pytest.mark.skipif(not TTO.exists(), reason="../shared/tracks (TTOBench) not present"),
]


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    wd = workdir(tmp_path_factory.mktemp("ttobench"))
    cfg = yaml.safe_load((CONFIGS / "ttobench-profile.yaml").read_text())
    cfg["tracks"] = [{**cfg["tracks"][0], "file": str(TTO)}]  # (the work dir has no ../shared)
    path = wd / "ttobench.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    proc = snakemake(wd, configfile=path, timeout=900)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return wd, cfg


def test_each_run_follows_its_profile_within_the_limits(study):
    wd, cfg = study
    res = wd / "results" / cfg["study"] / "CH_StGallen_Wil"
    with xr.open_dataset(res / "runs.nc") as runs, xr.open_dataset(res / "track.nc") as trk:
        f = runs["speed_factor"].values
        mean = runs["speed_kmh"].values / 3.6  # the run's mean speed (m/s)
        peak = runs["peak_speed_kmh"].values / 3.6
        t = runs["running_time"].values
        limit = trk["speed_limit"].values  # m/s per station
        length = float(trk["station"].values[-1])
        stops = trk["stop"].values if "stop" in trk else np.array([])
    assert np.all((f >= 0.8) & (f <= 1.05))
    assert stops.size == 2 and stops[0] == 0.0  # the line starts and ends at a stop
    # the mean speed is length / running time (the time integral of the profile)
    np.testing.assert_allclose(mean * t, length, rtol=1e-9)
    vmax = cfg["fixed"]["max_speed_kmh"] / 3.6
    ceiling = np.minimum(f * np.nanmax(limit), vmax)
    assert np.all(peak <= ceiling * (1 + 1e-12))
    assert np.all(mean < peak)
    # a lower bound on the running time, by hand: at each station the speed is at most the
    # ceiling min(f x limit, v_max), sqrt(2 a s) (from rest at the first stop at traction a)
    # and sqrt(2 b (L - s)) (braking b into the last stop); with v^2 linear between stations
    # the time of a station step is 2 ds / (v_k + v_k+1), so the bound w_k >= v_k gives
    # t >= sum 2 ds / (w_k + w_k+1)
    ds = float(trk.attrs["ds"])
    s = np.arange(limit.size) * ds
    a = runs["acceleration"].values[:, None]
    b = float(cfg["fixed"]["braking"])
    w = np.minimum.reduce(
        [
            np.minimum(f[:, None] * limit[None, :], vmax),
            np.sqrt(2 * a * s[None, :]),
            np.broadcast_to(np.sqrt(2 * b * np.maximum(length - s, 0.0)), (f.size, s.size)),
        ]
    )
    bound = np.sum(2 * ds / (w[:, :-1] + w[:, 1:]), axis=1)
    assert np.all(t >= bound * (1 - 1e-12))
    assert np.all(t <= 1.25 * bound)  # and the train runs close to what the line allows


def test_the_report_states_the_speed_profile_and_the_cant_rule(study):
    wd, cfg = study
    report = (wd / "reports" / f"{cfg['study']}.md").read_text()
    assert "Speed profile" in report and "speed factor 0.8-1.05 (sampled)" in report
    assert "Cant set by the design rule" in report
    assert (wd / "reports" / cfg["study"] / "CH_StGallen_Wil-speed.png").stat().st_size > 10_000
    assert "![Speed along the line]" in report
    assert Path(wd / "results" / cfg["study"] / "CH_StGallen_Wil" / "indices.nc").exists()
