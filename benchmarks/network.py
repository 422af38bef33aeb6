"""A whole OpenStreetMap network as one study, timed (issue 23): results/network.json.

    .venv/bin/python benchmarks/network.py                 # the study + its scaling, ~25 min
    .venv/bin/python benchmarks/network.py --only main     # the n = 512 study alone

The study: every main and branch line of at least 2 km of the St. Poelten export in
``../shared/tracks/osm-st-poelten/`` (the benchmark stops with a message where it is absent),
as one ``tracks:`` entry ``{network: ..., select: {...}}``, at ``sampling.n = 512`` with the
default study's parameters (those of ``config.yaml``; the irregularity factors left out: the
network's tracks are smooth, and the factors would only add runs with zero indices), the
default model, field and analysis settings, ``snakemake --cores 2`` to the report.

Measured, per study (``main``; ``half_lines``: every other line; ``half_n``: n = 256):

* ``wall_s``: the whole ``snakemake`` run, cold numba cache as a fresh install leaves it;
* ``peak_rss_gib``: the largest peak resident set of any process of the run (the jobs'
  Python processes and Snakemake itself; ``getrusage(RUSAGE_CHILDREN).ru_maxrss``), and
  ``peak_rss_by_rule_gib`` sampled per job process every 0.2 s (psutil);
* ``engine_s``: the engine-only time, the simulate jobs' run-station-cargo steps (from their
  logs) at the engine benchmark's ns per sample-step (``engine.json``, 2 threads) -- at
  variable speed its ``engine_ns_per_sample_step_profile``; ``wall_over_engine``;
* ``job_seconds``: the job bodies' time per rule (their logs' "done in"), and
  ``overhead_core_s_per_track``: the core-seconds of every job but the engine's own time,
  per track (2 x wall - engine time on 2 cores, over the tracks);
* ``scaling``: wall(main) / wall(half_lines) and wall(main) / wall(half_n) (target <= 2.2).
"""

from __future__ import annotations

import argparse
import json
import re
import resource
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))
from machine import cpu_info  # noqa: E402
from overhead import job_costs  # noqa: E402
from study import clear_numba_cache, engine_steps  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
SHARED = ROOT.parent / "shared" / "tracks" / "osm-st-poelten" / "Sankt_Poelten.geojson"
RESULTS = ROOT / "benchmarks" / "results"
STUDY = "network"
CHUNK = 1024
#: every main and branch line of at least 2 km (sidings, yards, crossovers and spurs left out)
SELECT = {"usage": ["main", "branch"], "min_length_m": 2000}


def study_config(n: int, lines: list[str] | None, network: Path, ds: float | None = None) -> dict:
    base = yaml.safe_load((ROOT / "config.yaml").read_text())
    params = {k: v for k, v in base["parameters"].items() if not k.startswith("irregularity_")}
    select = dict(SELECT)
    if lines is not None:
        select["lines"] = lines
    cfg = {k: v for k, v in base.items() if k not in ("tracks", "paper", "study", "parameters")}
    cfg.update(
        {
            "study": STUDY,
            "tracks": [{"network": str(network), "select": select, "cant": "design_rule"}],
            "parameters": params,
            "sampling": {**base["sampling"], "n": n},
            "paper": {"enabled": False},
            # runs per simulate job: a job at variable speed holds ~64 B per run and station
            # (measured), so 1024 runs keep the longest track's job (36 km at 1 m) near 2.3 GB
            "chunk_size": CHUNK,
        }
    )
    if ds is not None:
        cfg["track_options"] = {**(cfg.get("track_options") or {}), "ds": ds}
    return cfg


class RssMonitor(threading.Thread):
    """The peak RSS of every descendant process, by the rule its command line names."""

    def __init__(self, pid: int, period: float = 0.2):
        super().__init__(daemon=True)
        self.pid, self.period, self.peak, self.stop = pid, period, {}, threading.Event()

    def run(self):
        import psutil

        root = psutil.Process(self.pid)
        while not self.stop.is_set():
            try:
                procs = [root, *root.children(recursive=True)]
            except psutil.Error:
                break
            for p in procs:
                try:
                    rss, cmd = p.memory_info().rss, " ".join(p.cmdline())
                except psutil.Error:
                    continue
                rule = _rule_of(cmd)
                self.peak[rule] = max(self.peak.get(rule, 0), rss)
            self.stop.wait(self.period)


def _rule_of(cmd: str) -> str:
    for part in cmd.split():
        if not part.endswith(".py"):
            continue
        stem = Path(part).stem
        if stem.startswith("tmp") and "." in stem:  # Snakemake's wrapper: tmpXXXX.<rule>.py
            return stem.split(".", 1)[1]
        if "/scripts/" in part:
            return stem
    return "snakemake" if "snakemake" in cmd else "other"


ELAPSED = re.compile(r"Elapsed time: (\d+):(\d+):([0-9.]+)")


def existing_study(wd: Path, cfg: dict) -> dict:
    """The numbers of a run already done in ``wd`` (``--existing``): its wall time from
    Snakemake's last "Elapsed time" line (the process's own peak is then not known)."""
    m = ELAPSED.findall((wd / "snakemake.log").read_text())[-1]
    wall = int(m[0]) * 3600 + int(m[1]) * 60 + float(m[2])
    return _numbers(wd, cfg, wall, cold=True, peak=None, by_rule={})


def run_study(wd: Path, cfg: dict, cores: int = 2) -> dict:
    (wd / "config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    snakemake = Path(sys.executable).with_name("snakemake")
    cmd = [str(snakemake), "--cores", str(cores), "--snakefile", str(ROOT / "Snakefile")]
    cmd += ["--directory", str(wd), "--configfile", str(wd / "config.yaml")]
    cleared = clear_numba_cache()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen(
        cmd, cwd=wd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
    )
    mon = RssMonitor(proc.pid)
    mon.start()
    out, _ = proc.communicate()
    wall = time.perf_counter() - t0
    mon.stop.set()
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    (wd / "snakemake.log").write_text(out)
    if proc.returncode != 0:
        sys.stderr.write(out[-4000:])
        raise SystemExit(f"the study failed (exit {proc.returncode}); log: {wd / 'snakemake.log'}")
    peak = round(max(after.ru_maxrss, before.ru_maxrss) / 2**20, 3)
    by_rule = {k: round(v / 2**30, 3) for k, v in sorted(mon.peak.items())}
    return _numbers(wd, cfg, wall, cold=cleared > 0, peak=peak, by_rule=by_rule)


def _numbers(wd: Path, cfg: dict, wall: float, *, cold: bool, peak, by_rule) -> dict:
    logs = wd / "results" / STUDY / "logs"
    costs = job_costs(logs)
    tracks = sorted(
        p.parent.name
        for p in (wd / "results" / STUDY).glob("*/runs.nc")
        if p.parent.name != "network"
    )
    km = 0.0
    import xarray as xr

    for t in tracks:
        with xr.open_dataset(wd / "results" / STUDY / t / "track.nc") as ds:
            km += float(ds["station"].values[-1]) / 1e3
    with xr.open_dataset(wd / "results" / STUDY / tracks[0] / "runs.nc") as ds:
        runs = int(ds.sizes["run"])
    return {
        "wall_s": round(wall, 1),
        "cold_numba_cache": cold,
        "tracks": len(tracks),
        "track_names": tracks,
        "km": round(km, 2),
        "runs": runs,
        "n": cfg["sampling"]["n"],
        "engine_steps": engine_steps(logs),
        "job_seconds": {k: round(c["body_s"], 2) for k, c in sorted(costs.items())},
        "peak_rss_gib": peak,
        "job_peak_gib_by_rule": job_peaks(costs),
        "peak_rss_by_rule_gib": by_rule,
    }


def job_peaks(costs: dict) -> dict[str, float]:
    """The largest peak resident memory (GiB) of a job of each rule, from the job logs' last
    line (``done in X s (process Y s CPU, peak Z MiB)``, imports included:
    :func:`overhead.job_costs`)."""
    return {k: round(c["peak_mib"] / 1024, 3) for k, c in sorted(costs.items())}


def summarise(res: dict, ns_per_step: float, cores: int = 2) -> dict:
    engine_s = res["engine_steps"] * ns_per_step * 1e-9  # the benchmark's ns are on 2 threads
    res["engine_s"] = round(engine_s, 1)
    res["wall_over_engine"] = round(res["wall_s"] / engine_s, 2) if engine_s else None
    over = cores * res["wall_s"] - cores * engine_s
    res["overhead_core_s_per_track"] = round(over / max(res["tracks"], 1), 1)
    bodies = sum(v for k, v in res["job_seconds"].items() if k != "simulate")
    res["analysis_job_core_s_per_track"] = round(bodies / max(res["tracks"], 1), 1)
    return res


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", choices=("main", "half_lines", "half_n"), action="append")
    ap.add_argument("--network", type=Path, default=SHARED)
    ap.add_argument("--n", type=int, default=512)
    ap.add_argument("--ds", type=float, help="station step (m; default the config's)")
    ap.add_argument("--keep", type=Path, help="run the studies in this folder (kept)")
    ap.add_argument(
        "--existing", action="store_true", help="summarise the runs already in --keep's folder"
    )
    args = ap.parse_args(argv)
    if not args.network.exists():
        print(f"{args.network}: not found (the St. Poelten export of ../shared)", file=sys.stderr)
        return 2
    engine = json.loads((RESULTS / "engine.json").read_text())
    ns_design = engine.get("engine_ns_per_sample_step_profile", engine["engine_ns_per_sample_step"])
    # the engine's cost on this network's own kind of track (smooth OSM curvature, maxspeed
    # profiles), measured here, side by side with the design track's figure of engine.json
    ns = network_engine_ns(args.network, args.ds or 1.0)
    print(f"engine on the network's Kremser Bahn: {ns:.1f} ns per sample-step", flush=True)
    out_path = RESULTS / "network.json"
    out = json.loads(out_path.read_text()) if out_path.exists() else {}
    cases = args.only or ["main", "half_lines", "half_n"]
    with tempfile.TemporaryDirectory(prefix="railslosh-network-") as tmp:
        base = args.keep or Path(tmp)
        lines = None
        for case in cases:
            wd = base / case
            wd.mkdir(parents=True, exist_ok=True)
            n = args.n // 2 if case == "half_n" else args.n
            if case == "half_lines":
                lines = _half(args.network)
            cfg = study_config(n, lines if case == "half_lines" else None, args.network, args.ds)
            print(
                f"{case}: n = {n}, lines = {lines if case == 'half_lines' else 'all'}", flush=True
            )
            ran = existing_study(wd, cfg) if args.existing else run_study(wd, cfg)
            res = summarise(ran, ns)
            from railslosh.study.config import track_lines

            res["lines"] = list(dict.fromkeys(track_lines(cfg).values()))
            out[case] = res
            print(json.dumps({k: v for k, v in res.items() if k != "track_names"}, indent=1))
    if "main" in out:
        m = out["main"]
        scaling = {}
        for case, key in (("half_lines", "lines_doubled"), ("half_n", "n_doubled")):
            if case in out:
                scaling[key] = round(m["wall_s"] / out[case]["wall_s"], 2)
        out["scaling"] = {**scaling, "target": 2.2}
        out["targets"] = {
            "wall_s": {"value": m["wall_s"], "target": 600, "met": m["wall_s"] <= 600},
            "peak_rss_gib_of_every_job": {
                "value": max(m["job_peak_gib_by_rule"].values()),
                "target": 3,
                "met": max(m["job_peak_gib_by_rule"].values()) <= 3,
            },
            "wall_over_engine": {
                "value": m["wall_over_engine"],
                "target": 3,
                "met": (m["wall_over_engine"] or 99) <= 3,
            },
        }
    out["cpu"] = cpu_info()
    out["engine_ns_per_sample_step_used"] = ns
    out["engine_ns_per_sample_step_used_note"] = (
        "measured by network_engine_ns: 256 runs on the network's Kremser Bahn at its maxspeed "
        "profiles, best of 2, 2 threads, before the studies"
    )
    out["engine_ns_per_sample_step_design_track"] = ns_design
    out["date"] = time.strftime("%Y-%m-%dT%H:%M:%S+00:00", time.gmtime())
    out_path.write_text(json.dumps(out, indent=2) + "\n")
    print(f"wrote {out_path}")
    return 0


def network_engine_ns(network: Path, ds: float, n: int = 256) -> float:
    """ns per run-station-cargo step of ``damage_batch`` (2 threads) on the network's Kremser
    Bahn (``profile_osm_probe.kremser_case``; tank-car, frozen and damped references): the
    engine-only cost of the network's kind of track, best of 2."""
    import numpy as np
    from profile_osm_probe import kremser_case
    from railslosh.damage.batch import damage_batch

    trk, _, prof = kremser_case(ds, n, network)
    kw = dict(exponent=np.full(n, 3.5), layout="tank-car", references=("frozen", "damped"))
    p = {"fill_level": np.random.default_rng(2).uniform(0.3, 0.95, n)}
    best = np.inf
    for _ in range(3):  # the first compiles
        t = time.perf_counter()
        damage_batch(trk, p, speed_profile=prof, **kw)
        best = min(best, time.perf_counter() - t)
    return round(best / (n * trk.n_stations * 3) * 1e9, 1)


def _half(network: Path) -> list[str]:
    """About half the network's track-km in about half its lines: the lines by length,
    longest first, each to the half with fewer km so far; the half that holds the longest."""
    from railslosh.track.network import read_network

    km: dict[str, float] = {}
    for t in read_network(network, SELECT).tracks:
        km[t.line] = km.get(t.line, 0.0) + t.length_m / 1e3
    halves: tuple[list, list] = ([], [])
    for line in sorted(km, key=lambda k: -km[k]):
        sums = [sum(km[x] for x in h) for h in halves]
        halves[sums.index(min(sums))].append(line)
    return halves[0]


def _lines(network: Path) -> list[str]:
    """The lines the study's selection keeps, in the expansion's order."""
    from railslosh.track.network import read_network

    net = read_network(network, SELECT)
    return list(dict.fromkeys(t.line for t in net.tracks))


if __name__ == "__main__":
    raise SystemExit(main())
