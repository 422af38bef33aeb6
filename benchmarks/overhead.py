"""The per-track overhead of a study: core-seconds per track of every rule but simulate.

    python benchmarks/overhead.py [--config benchmarks/configs/overhead.yaml] [--keep DIR]
        [--out benchmarks/results/overhead.json] [--label NAME]

Runs ``snakemake --cores 2`` on the study (6 short tracks, N = 16) in a fresh working
directory and reads every job's last log line (``railslosh.io.logs.job_log``: the body's
seconds and the whole process's CPU seconds since it started, Python's start-up and imports
included, and its peak resident memory), and the CPU seconds of the whole run (Snakemake itself and
every job: ``resource.getrusage`` of the children).  Writes, under ``--label`` in ``--out`` (other
labels kept, so a before/after pair sits side by side): the wall time, the jobs per rule,
per rule the process CPU seconds and the body seconds summed over its jobs, the per-track
overhead (the CPU seconds of every rule except simulate and design_chunk, over the tracks)
and the largest peak memory of any job.  Not a test: a measurement (docs/performance.md).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from machine import cpu_model

ROOT = Path(__file__).resolve().parents[1]
LINE = re.compile(r"done in ([0-9.]+) s \(process ([0-9.]+) s CPU, peak ([0-9.]+) MiB\)")
ENGINE = {"simulate", "design_chunk"}


def job_costs(logs: Path) -> dict:
    """Per rule: jobs, process CPU seconds, body seconds, the largest peak MiB."""
    out: dict[str, dict] = {}
    for log in sorted(logs.rglob("*.log")):
        rel = log.relative_to(logs)
        rule = rel.parts[0] if len(rel.parts) > 1 else rel.stem
        rule = {"design": "design_chunk"}.get(rule, rule)
        for line in log.read_text(errors="replace").splitlines():
            m = LINE.search(line)
            if m:
                r = out.setdefault(rule, {"jobs": 0, "cpu_s": 0.0, "body_s": 0.0, "peak_mib": 0})
                r["jobs"] += 1
                r["body_s"] += float(m.group(1))
                r["cpu_s"] += float(m.group(2))
                r["peak_mib"] = max(r["peak_mib"], float(m.group(3)))
    return {
        k: {**v, "cpu_s": round(v["cpu_s"], 2), "body_s": round(v["body_s"], 2)}
        for k, v in sorted(out.items())
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--config", type=Path, default=ROOT / "benchmarks/configs/overhead.yaml")
    ap.add_argument("--out", type=Path, default=ROOT / "benchmarks/results/overhead.json")
    ap.add_argument("--label", default="current")
    ap.add_argument("--keep", type=Path, help="copy the study's results/ there")
    ap.add_argument("--root", type=Path, default=ROOT, help="the checkout whose Snakefile runs")
    args = ap.parse_args(argv)
    snakemake = Path(sys.executable).with_name("snakemake")
    with tempfile.TemporaryDirectory(prefix="railslosh-overhead-") as tmp:
        wd = Path(tmp)
        (wd / "tracks").symlink_to(ROOT / "tracks", target_is_directory=True)
        (wd / "study.yaml").write_text(args.config.read_text())
        cmd = [str(snakemake), "--cores", "2", "--snakefile", str(args.root / "Snakefile")]
        cmd += ["--directory", str(wd), "--configfile", "study.yaml"]
        print("$", " ".join(cmd))
        load0 = os.getloadavg()
        t0 = time.perf_counter()
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        proc = subprocess.run(cmd, cwd=wd, capture_output=True, text=True, env=os.environ)
        wall = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        total_cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        if proc.returncode != 0:
            sys.stderr.write(proc.stderr[-3000:])
            return 1
        study = next((wd / "results").iterdir())
        costs = job_costs(study / "logs")
        tracks = len([p for p in study.iterdir() if (p / "track.nc").exists()])
        if args.keep:
            shutil.rmtree(args.keep, ignore_errors=True)
            shutil.copytree(study, args.keep)
    analysis = {k: v for k, v in costs.items() if k not in ENGINE}
    res = {
        "config": str(
            args.config.relative_to(ROOT) if args.config.is_relative_to(ROOT) else args.config
        ),
        "tracks": tracks,
        "wall_s": round(wall, 1),
        "load_average_before": load0,
        "load_average_after": os.getloadavg(),
        "cpu": cpu_model(),
        "rules": costs,
        "total_cpu_s": round(total_cpu, 1),
        "snakemake_cpu_s": round(total_cpu - sum(v["cpu_s"] for v in costs.values()), 1),
        "jobs": sum(v["jobs"] for v in costs.values()),
        "engine_cpu_s": round(sum(costs[k]["cpu_s"] for k in ENGINE if k in costs), 1),
        "analysis_cpu_s": round(sum(v["cpu_s"] for v in analysis.values()), 1),
        "per_track_overhead_cpu_s": round(
            sum(
                v["cpu_s"]
                for k, v in analysis.items()
                if k not in {"sample", "report", "conclusions"}
            )
            / max(tracks, 1),
            2,
        ),
        "peak_job_mib": max((v["peak_mib"] for v in costs.values()), default=0),
    }
    all_res = json.loads(args.out.read_text()) if args.out.exists() else {}
    all_res[args.label] = res
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(all_res, indent=2) + "\n")
    print(json.dumps(res, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
