"""Peak memory of the `field` job on a large synthetic track (issue 23, item 4).

    python benchmarks/field_memory.py [--segments 50000] [--runs 2048] [--dir DIR]
        [--root REPO]   # run that checkout's workflow/scripts/field.py (e.g. an older one)
        [--block-mib M] # the field's memory budget per block (field.block_mib)

Makes (once, in DIR, default /tmp/railslosh-field-bench) a synthetic study of one track:
a Sobol design of d = 6 parameters with runs = N (d + 2), a track of ``segments`` 10 m
segments (ds = 5 m, curves every 2 km) and a runs.nc whose float32 damage profiles are a
smooth function of the parameters (ln relative damage linear in two of them, with an
interaction), written as rule gather writes it.  Then runs the field job's script
(``workflow/scripts/field.py`` of ``--root``, its ``main`` with the job's inputs) in a child
process and prints its wall time and peak resident memory (``resource.getrusage`` of the
child: ru_maxrss), as JSON.  Not a test: a measurement (docs/field.md has the numbers).
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parents[1]

CHILD = r"""
import sys, json, time, types
sys.path.insert(0, {scripts!r})
import field as job

class Params(types.SimpleNamespace):
    def get(self, key, default=None):
        return getattr(self, key, default)

d = {d!r}
smk = types.SimpleNamespace(
    params=Params(analysis={{"convergence_resamples": 100, "conf_level": 0.95, "seed": 1}},
                  field=d["field"]),
    input=types.SimpleNamespace(runs=d["runs"], samples=d["samples"], track=d["track"]),
    output=types.SimpleNamespace(nc=d["out"] + "/field.nc", csv=d["out"] + "/segments.csv"),
    log=[d["out"] + "/field.log"],
    rule="field",
    wildcards={{"track": "big"}},
    threads=1,
)
t0 = time.perf_counter()
job.main(smk)
print(json.dumps({{"wall_s": time.perf_counter() - t0}}))
"""


def make_inputs(folder: Path, n_seg: int, n_base: int, d: int = 6) -> dict:
    import numpy as np
    import xarray as xr
    from railslosh.io.netcdf import write_netcdf
    from railslosh.track.geometry import track_from_arrays
    from railslosh.track.store import write_track_netcdf
    from SALib.sample import sobol as salib_sample

    folder.mkdir(parents=True, exist_ok=True)
    paths = {k: str(folder / f"{k}.nc") for k in ("runs", "samples", "track")}
    if all(Path(p).exists() for p in paths.values()):
        return paths
    names = [f"x{i}" for i in range(d)]
    prob = {"num_vars": d, "names": names, "bounds": [[0.0, 1.0]] * d}
    X = salib_sample.sample(prob, n_base, calc_second_order=False, seed=3)
    samples = xr.Dataset({"x": (("run", "parameter"), X)}, coords={"parameter": names})
    samples.attrs.update(
        {"sampling_method": "sobol", "problem": json.dumps(prob), "second_order": 0}
    )
    write_netcdf(samples, paths["samples"])
    seg_len, ds = 10.0, 5.0
    length = seg_len * n_seg + 10.0
    knots = np.arange(0.0, length + 1.0, 250.0)
    curv = np.where((knots // 2000) % 2 == 1, 1.0 / 600.0, 0.0) * np.sign(np.sin(knots / 5e3))
    track = track_from_arrays(knots, curv, name="big", ds=ds)
    write_track_netcdf(track, paths["track"])
    start = 5.0 + seg_len * np.arange(n_seg)
    centre = start + seg_len / 2
    a = (1.0 + np.sin(centre / 1500.0)).astype(np.float32)
    b = (0.5 * np.cos(centre / 900.0)).astype(np.float32)
    n_run = len(X)
    dp = np.empty((n_run, 2, n_seg), dtype=np.float32)
    for i in range(0, n_run, 256):
        x = X[i : i + 256].astype(np.float32)
        for rail, scale in enumerate((1.0, 0.7)):
            ln = scale * (a * x[:, [0]] + b * x[:, [1]] + 0.3 * a * x[:, [0]] * x[:, [2]])
            dp[i : i + 256, rail] = np.exp(ln + np.float32(0.1) * x[:, [3]])
    static = 1.0
    total = dp.sum(axis=-1, dtype=float)
    runs = xr.Dataset(
        {
            "damage_profile": (("run", "rail", "segment"), dp),
            "damage_total": (("run", "rail"), total),
            "damage_index": (("run", "rail"), total / (static * n_seg)),
        },
        coords={
            "run": np.arange(n_run),
            "rail": ["right", "left"],
            "segment": np.arange(n_seg),
            "segment_start": ("segment", start),
            "segment_centre": ("segment", centre),
        },
        attrs={"segment_length": seg_len, "track": "big"},
    )
    for i, name in enumerate(names):
        runs[name] = ("run", X[:, i])
    write_netcdf(
        runs, paths["runs"], single_precision=("damage_profile",), bulky=("damage_profile",)
    )
    return paths


def main(argv=None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--segments", type=int, default=50_000)
    ap.add_argument("--runs", type=int, default=2048, help="runs = N (d + 2), d = 6")
    ap.add_argument("--dir", default="/tmp/railslosh-field-bench")
    ap.add_argument("--root", default=str(HERE))
    ap.add_argument("--block-mib", type=float, default=None)
    args = ap.parse_args(argv)
    n_base = args.runs // 8
    folder = Path(args.dir) / f"s{args.segments}-r{n_base * 8}"
    paths = make_inputs(folder, args.segments, n_base)
    out = folder / ("out-" + Path(args.root).name)
    out.mkdir(exist_ok=True)
    field = {"threshold": 2.0, "ci_segments": 32, "min_log_sd": 0.05}
    if args.block_mib is not None:
        field["block_mib"] = args.block_mib
    spec = {**paths, "out": str(out), "field": field}
    code = CHILD.format(scripts=str(Path(args.root) / "workflow" / "scripts"), d=spec)
    env = {**os.environ, "PYTHONPATH": str(Path(args.root) / "model")}
    t0 = time.perf_counter()
    proc = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=False
    )
    wall = time.perf_counter() - t0
    if proc.returncode:
        sys.exit(proc.stderr)
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    rss = usage.ru_maxrss * 1024
    result = {
        "segments": args.segments,
        "runs": n_base * 8,
        "root": args.root,
        "field": field,
        "job_wall_s": json.loads(proc.stdout.strip().splitlines()[-1])["wall_s"],
        "process_wall_s": wall,
        "process_cpu_s": usage.ru_utime + usage.ru_stime,
        "load_average": os.getloadavg(),
        "peak_rss_bytes": rss,
        "peak_rss_gib": rss / 2**30,
        "runs_nc_bytes": Path(paths["runs"]).stat().st_size,
        "field_nc_bytes": (out / "field.nc").stat().st_size,
    }
    print(json.dumps(result, indent=1))
    return result


if __name__ == "__main__":
    main()
