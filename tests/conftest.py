"""Shared helpers and fixtures of the workflow tests (test_workflow, test_slurm,
test_config_errors): running Snakemake on a study in a temporary working directory.

A study's working directory gets a ``tracks`` link to the repository's tracks, so that the
configurations of tests/configs/ (track paths relative to the repository root, as a user
runs them: ``snakemake --configfile tests/configs/tiny.yaml``) work there unchanged.
"""

from __future__ import annotations

import copy
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEFILE = ROOT / "Snakefile"
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"
CONFIGS = ROOT / "tests" / "configs"
TINY_TRACKS = ["paper-path", "main-line"]
FIGS = [
    "indices",
    "convergence",
    "scatter",
    "profiles",
    "validity",
    "speed",
    "map-damage",
    "map-dominant",
    "along-track",
]


def load_config(name: str = "tiny") -> dict:
    """A configuration of tests/configs/ as a dict."""
    return yaml.safe_load((CONFIGS / f"{name}.yaml").read_text())


def tiny_config(**over) -> dict:
    """tests/configs/tiny.yaml with top-level keys replaced."""
    cfg = copy.deepcopy(load_config("tiny"))
    cfg.update(copy.deepcopy(over))
    return cfg


def workdir(path: Path) -> Path:
    """A study's working directory: ``tracks`` links to the repository's tracks."""
    path.mkdir(parents=True, exist_ok=True)
    if not (path / "tracks").exists():
        (path / "tracks").symlink_to(ROOT / "tracks", target_is_directory=True)
    return path


def write_config(wd: Path, cfg: dict, name: str = "study.yaml") -> Path:
    """Write ``cfg`` into the working directory (made if needed); return its path."""
    workdir(wd)
    path = wd / name
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    return path


def snakemake(wd: Path, *args, configfile=None, timeout=600, env=None, **popen):
    """Run Snakemake in ``wd`` (2 cores) with the repository's Snakefile; ``configfile``
    is passed as --configfile (without it the study is ``wd/config.yaml``)."""
    extra = ["--configfile", str(configfile)] if configfile else []
    environ = {**os.environ, "PYTHONWARNINGS": "ignore", **(env or {})}
    return subprocess.run(
        # --configfile takes several files: it goes last, after any targets
        [sys.executable, "-m", "snakemake", "-s", str(SNAKEFILE), "--cores", "2", *args, *extra],
        cwd=wd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=environ,
        **popen,
    )


#: what building the DAG must not import (the DAG is parsed for every run and every cluster job)
HEAVY_MODULES = (
    "xarray",
    "netCDF4",
    "matplotlib",
    "numba",
    "SALib",
    "railslosh.study.design",
    "railslosh.study.analysis",
)


def dag_imports(wd: Path, *args) -> set[str]:
    """The modules a dry run (``snakemake -n``) in ``wd`` imports (``python -X importtime``)."""
    proc = subprocess.run(
        [sys.executable, "-X", "importtime", "-m", "snakemake", "-s", str(SNAKEFILE)]
        + ["-n", "--quiet", *args],
        cwd=wd,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return {
        line.rsplit("|", 1)[1].strip()
        for line in proc.stderr.splitlines()
        if "import time:" in line
    }


def planned_jobs(proc) -> dict[str, int]:
    """The job counts of a dry run (Snakemake's 'Job stats' table); {} if nothing to do."""
    text = proc.stdout + proc.stderr
    if "Job stats:" not in text:
        return {}
    table = text.split("Job stats:", 1)[1].split("\n\n", 1)[0]
    return {k: int(v) for k, v in re.findall(r"^(\w+)\s+(\d+)$", table, flags=re.M) if k != "total"}


def copy_study(src: Path, dest: Path) -> Path:
    """A copy of a study's working directory (results, reports, Snakemake's metadata, mtimes)."""
    shutil.copytree(src, dest, symlinks=True)
    return dest


@pytest.fixture(scope="session")
def tiny_study(tmp_path_factory):
    """The tiny study (tests/configs/tiny.yaml), run once; tests must not change it (copy it)."""
    wd = workdir(tmp_path_factory.mktemp("tiny"))
    shutil.copy(CONFIGS / "tiny.yaml", wd / "config.yaml")  # also the study of a plain run
    proc = snakemake(wd)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return wd


#: the test files that take longest (about 5 to 1 minutes on one worker, CI 2026-12-18), run
#: first: pytest-xdist's ``--dist loadfile`` hands the files to the workers in the order of
#: the collected items, so a long file collected late would end the run on one worker alone
LONGEST_FIRST = (
    "tests/test_workflow.py",
    "tests/test_slurm.py",
    "tests/engine/test_isa.py",  # (2.5 min with a cold numba cache: it compiles for AVX2)
    "tests/engine/test_local_power.py",
    "tests/test_until_ci.py",
    "tests/study/test_html_report.py",
    "tests/test_extensions.py",
    "tests/test_locks.py",
    "tests/test_config_errors.py",
)


def pytest_collection_modifyitems(session, config, items):
    """The longest files first, every other item in its collected order (a stable sort)."""
    rank = {name: i for i, name in enumerate(LONGEST_FIRST)}

    def key(item):
        try:
            rel = Path(str(item.fspath)).resolve().relative_to(ROOT).as_posix()
        except ValueError:
            return len(rank)
        return rank.get(rel, len(rank))

    items.sort(key=key)
