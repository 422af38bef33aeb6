"""The workflow through a real SLURM scheduler (ci/slurm-up.sh starts one on localhost)."""

import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from conftest import CONFIGS, ROOT, snakemake, workdir

PROFILE = ROOT / "profiles" / "slurm-ci"
TINY = CONFIGS / "tiny.yaml"
TARGETS = ["results/tiny/paper-path/runs.nc", "results/tiny/main-line/runs.nc"]


def _slurm_reachable() -> str | None:
    if not shutil.which("sinfo"):
        return "no SLURM client (sinfo) on this machine; start a cluster with ci/slurm-up.sh"
    proc = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, timeout=20)
    states = proc.stdout.split()
    if proc.returncode != 0 or not any(
        s.rstrip("*") in ("idle", "mixed", "allocated") for s in states
    ):
        return (
            f"no SLURM scheduler reachable (sinfo: {proc.stderr.strip() or states}); "
            "run ci/slurm-up.sh"
        )
    return None


pytestmark = [
    pytest.mark.slurm,
    pytest.mark.slow,
    pytest.mark.skipif(_slurm_reachable() is not None, reason=str(_slurm_reachable())),
]


def run_slurm(wd, *targets, env=None, configfile=TINY, timeout=420):
    old = dict(os.environ)
    try:
        os.environ.update(env or {})
        return snakemake(
            wd, "--profile", str(PROFILE), *targets, configfile=configfile, timeout=timeout
        )
    finally:
        os.environ.clear()
        os.environ.update(old)


def test_study_through_slurm_matches_local(tmp_path, capsys):
    cluster, local = workdir(tmp_path / "slurm"), workdir(tmp_path / "local")
    proc = run_slurm(cluster, *TARGETS)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    submitted = set(re.findall(r"submitted with SLURM jobid (\d+)", out))
    assert submitted, out[-3000:]
    # every simulate chunk ran inside one of the submitted SLURM jobs
    chunk_logs = sorted((cluster / "results" / "tiny" / "logs" / "simulate").glob("*/*.log"))
    assert len(chunk_logs) == 6
    ran_in = {}
    for log in chunk_logs:
        m = re.search(r"running in SLURM job (\d+)", log.read_text())
        assert m, f"{log} did not run under SLURM"
        ran_in[f"{log.parent.name}/{log.stem}"] = m.group(1)
    assert set(ran_in.values()) <= submitted
    assert len(set(ran_in.values())) < len(ran_in)  # grouped: several chunks per SLURM job
    slurm_logs = list((cluster / ".snakemake" / "slurm_logs").rglob("*.log"))
    assert {p.stem for p in slurm_logs} >= set(ran_in.values())
    with capsys.disabled():
        print(
            f"\nSLURM jobs submitted: {sorted(submitted, key=int)}; "
            f"simulate chunk -> SLURM job: {ran_in}"
        )

    proc = snakemake(local, *TARGETS, configfile=TINY)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for target in TARGETS:
        with xr.open_dataset(cluster / target) as a, xr.open_dataset(local / target) as b:
            for name in a.data_vars:
                if a[name].dtype.kind == "f":
                    np.testing.assert_allclose(
                        a[name].values, b[name].values, rtol=1e-12, atol=0, err_msg=name
                    )


def test_failing_job_fails_the_run_and_points_to_its_log(tmp_path):
    proc = run_slurm(workdir(tmp_path), TARGETS[0], env={"RAILSLOSH_FAIL_CHUNK": "paper-path/0001"})
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "Error in" in out
    logs = re.findall(r"log: ([^\n]*)", out)
    assert any("slurm_logs" in line for line in logs), out[-3000:]
    chunk_log = tmp_path / "results" / "tiny" / "logs" / "simulate" / "paper-path" / "0001.log"
    assert "deliberate failure of chunk paper-path/0001" in chunk_log.read_text()
    assert not (tmp_path / "results" / "tiny" / "paper-path" / "chunks" / "0001.nc").exists()
    assert not Path(tmp_path / TARGETS[0]).exists()


OSM = ROOT.parent / "shared" / "tracks" / "osm-st-poelten" / "Sankt_Poelten.geojson"


@pytest.mark.skipif(not OSM.exists(), reason="../shared/tracks (OSM St. Poelten) not present")
def test_a_network_study_runs_through_slurm_unchanged(tmp_path):
    """tests/configs/network-3.yaml (three OSM lines as one network entry, speed profiles from
    maxspeed) through the SLURM profile: every job, the network's answers and the report."""
    import csv
    import json

    import yaml

    wd = workdir(tmp_path)
    cfg = yaml.safe_load((CONFIGS / "network-3.yaml").read_text())
    cfg["tracks"][0]["network"] = str(OSM)
    path = wd / "network.yaml"
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    proc = run_slurm(wd, configfile=path, timeout=900)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert re.search(r"submitted with SLURM jobid \d+", out), out[-3000:]
    res = wd / "results" / cfg["study"]
    logs = sorted((res / "logs" / "simulate").glob("*/*.log"))
    assert {p.parent.name for p in logs} == {"kremser-bahn", "traisentalbahn", "103-02"}
    assert all(re.search(r"running in SLURM job \d+", p.read_text()) for p in logs)
    with open(res / "network" / "lines.csv", newline="") as f:
        lines = list(csv.DictReader(f))
    assert len(lines) == 3
    with open(res / "network" / "hotspots.csv", newline="") as f:
        ranking = list(csv.DictReader(f))
    p_worst = [float(r["p_worst"]) for r in ranking]
    assert ranking and abs(sum(p_worst) - 1.0) < 1e-9  # each run's worst lies in one curve
    fc = json.loads((res / "network" / "segments.geojson").read_text())
    assert {f["properties"]["track"] for f in fc["features"]} == {r["track"] for r in lines}
    with xr.open_dataset(res / "network" / "runs.nc") as runs:
        assert runs.sizes["run"] == 8 * (2 + 2)
    report = wd / "reports" / f"{cfg['study']}.md"
    pages = sorted((wd / "reports" / cfg["study"] / "lines").glob("*.md"))
    assert report.exists() and len(pages) == 3
