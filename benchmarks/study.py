"""The default study end to end, timed (issue 15): ``study_wall_s`` and where the time goes.

    .venv/bin/python benchmarks/study.py            # ~2.5 min on 2 cores
    .venv/bin/python benchmarks/study.py --warm     # keep the numba cache as it is

Runs ``snakemake --cores 2`` on the repository's ``config.yaml`` in a fresh working directory
(its ``tracks`` a link to the repository's; ``results/`` and ``reports/`` empty, so the paper
reproduction runs too) -- with the numba cache as a fresh install leaves it (empty; ``--warm``
keeps it) -- and adds to ``benchmarks/results/engine.json`` (its other keys kept):

* ``study_wall_s``, ``study_jobs``, ``study_cold_cache``;
* ``study_job_seconds``: per rule, the sum of the job bodies' times (from the job logs'
  "done in" lines), and ``study_job_seconds_total``;
* ``targets``: each of issue 15's targets with the value measured, whether it is met, and
  what bounds it (from this file and the engine benchmark's keys).
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from overhead import job_costs

ROOT = Path(__file__).resolve().parents[1]
RESULTS = ROOT / "benchmarks" / "results" / "engine.json"
STEPS = re.compile(r"\((\d+) runs x (\d+) stations x (\d+) cargos\)")


def engine_steps(logs: Path) -> int:
    """Run-station-cargo steps of the study's simulate jobs (from their logs)."""
    total = 0
    for log in logs.rglob("*.log"):
        for m in STEPS.finditer(log.read_text(errors="replace")):
            total += int(m.group(1)) * int(m.group(2)) * int(m.group(3))
    return total


def clear_numba_cache() -> int:
    n = 0
    for suffix in ("*.nbi", "*.nbc"):
        for f in (ROOT / "model").rglob(suffix):
            f.unlink()
            n += 1
    return n


def job_seconds(logs: Path) -> dict[str, float]:
    """Per rule, the sum of its jobs' body seconds (:func:`overhead.job_costs`)."""
    return {k: round(c["body_s"], 2) for k, c in sorted(job_costs(logs).items())}


def targets(res: dict) -> dict:
    eng = res.get("engine_ns_per_sample_step", float("nan"))
    floor = res.get("engine_ns_per_sample_step_no_damage", float("nan"))
    chunk = res.get("chunk_over_engine", float("nan"))
    lsim = res.get("speedup_vs_lsim", float("nan"))
    wall = res["study_wall_s"]
    body = res["study_job_seconds_total"]
    cores = res.get("cores", 2)
    secs = res.get("study_job_seconds", {})
    steps = res.get("study_engine_steps", 0)
    # the engine's own share: its steps at the kernel's rate (ns per step on `cores` threads);
    # the default study runs on speed profiles (since 2026-12-18): the variable-speed rate
    prof = res.get("engine_ns_per_sample_step_profile")
    rate = prof if prof else eng
    engine_wall = steps * rate * 1e-9
    by_time = sorted(secs.items(), key=lambda kv: -kv[1])
    rules = ", ".join(f"{k} {v:.0f}" for k, v in by_time if v >= 1)
    return {
        "engine_ns_per_sample_step": {
            "value": eng,
            "target": 1.2,
            "met": eng <= 1.2,
            "bound": f"the recursion alone (no damage) costs {floor:.2f} ns; the damage power "
            "by periods (opt-in, docs/engine.md) only cuts the damage part",
        },
        "chunk_over_engine": {
            "value": chunk,
            "target": 1.3,
            "met": chunk <= 1.3,
            "bound": "the set-up (matrix exponentials, parameters: "
            f"{100 * res.get('setup_share', float('nan')):.0f} % of the chunk), measures and "
            "Dataset assembly (stage_breakdown)",
        },
        "speedup_vs_lsim": {
            "value": lsim,
            "target": 2500,
            "met": lsim >= 2500,
            "bound": "follows from engine_ns_per_sample_step (lsim itself is the same)",
        },
        "study_wall_s": {
            "value": wall,
            "target": 40,
            "met": wall <= 40,
            "bound": f"{res['study_jobs']} jobs whose bodies take {body:.0f} core-s ({rules}; "
            f"study_job_seconds), i.e. {body / cores:.0f} s on {cores} cores if nothing else "
            f"ran; of it the engine's {steps:.2e} run-station-cargo steps are {engine_wall:.0f} s "
            f"at {rate:.2f} ns (variable speed, main-line: engine_ns_per_sample_step_profile); "
            f"the rest of {cores} x {wall:.0f} core-seconds is Snakemake, the "
            "jobs' start-up (~1 s each) and waiting for the other core",
        },
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--warm", action="store_true", help="keep the numba cache")
    ap.add_argument("--out", type=Path, default=RESULTS)
    ap.add_argument("--log", type=Path, help="also write Snakemake's output there")
    args = ap.parse_args(argv)
    cleared = 0 if args.warm else clear_numba_cache()
    snakemake = Path(sys.executable).with_name("snakemake")
    with tempfile.TemporaryDirectory(prefix="railslosh-study-") as tmp:
        wd = Path(tmp)
        (wd / "tracks").symlink_to(ROOT / "tracks", target_is_directory=True)
        (wd / "config.yaml").write_text((ROOT / "config.yaml").read_text())
        cmd = [str(snakemake), "--cores", "2", "--snakefile", str(ROOT / "Snakefile")]
        cmd += ["--directory", str(wd)]
        print("$", " ".join(cmd), f"(numba cache: {'warm' if args.warm else 'cleared'})")
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, cwd=wd, capture_output=True, text=True, env=os.environ)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            sys.stderr.write(proc.stderr[-3000:])
            return 1
        out = proc.stdout + proc.stderr
        jobs = len(re.findall(r"^(?:local)?rule (?!all:)\w+:", out, re.M))
        if not jobs:  # the default profile's quiet output: "98 of 98 steps (100%) done"
            done = re.findall(r"^(\d+) of \d+ steps \(100%\) done", out, re.M)
            jobs = int(done[-1]) - 1 if done else 0  # (less the target rule `all`)
        secs = job_seconds(wd / "results" / "default" / "logs")
        steps = engine_steps(wd / "results" / "default" / "logs")
        paper = (wd / "results" / "paper" / "paper.log").exists()
        if paper:
            secs["paper"] = job_seconds(wd / "results" / "paper").get("paper", 0.0)
        if args.log:
            args.log.write_text(proc.stdout + proc.stderr)
    res = json.loads(args.out.read_text()) if args.out.exists() else {}
    if args.warm and res.get("study_cold_cache"):  # keep the cold run (the target's case)
        res.update(
            {
                "study_wall_s_warm": round(wall, 1),
                "study_job_seconds_warm": secs,
            }
        )
    else:
        res.update(
            {
                "study_wall_s": round(wall, 1),
                "study_jobs": jobs,
                "study_cold_cache": not args.warm and cleared > 0,
                "study_with_paper": paper,
                "study_job_seconds": secs,
                "study_job_seconds_total": round(sum(secs.values()), 1),
                "study_engine_steps": steps,
            }
        )
    res["targets"] = targets(res)
    tmp = args.out.with_suffix(".json.tmp")
    tmp.write_text(json.dumps(res, indent=2) + "\n")
    tmp.replace(args.out)
    print(f"default study: {wall:.1f} s wall, {jobs} jobs; job bodies {secs}")
    for name, t in res["targets"].items():
        print(f"  {name}: {t['value']:.3g} (target {t['target']}; met: {t['met']}) - {t['bound']}")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
