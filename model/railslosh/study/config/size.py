"""The size check of a study, before the DAG is built (part of
:func:`railslosh.study.config.validate_study`; no numpy).

A study's size is its runs (the design of the largest level: ``max_n`` or ``n`` base
samples), its tracks' stations (length plus lead-in, over ``ds``) and segments.  From these,
estimates of the memory of its largest job, of its number of jobs and of its compute time
on this machine; a study above any of the limits is refused with the estimate named,
unless ``confirm_large: true`` (e.g. a cluster whose nodes have more memory than the
machine that builds the DAG).  The estimates are upper bounds of the order of magnitude
(docs/workflow.md, "Size check"), not predictions.

Track lengths are read from the files cheaply (design elements, points, x/y CSVs and
TTOBench JSON), a network's tracks by their chained ways; a GeoJSON file (whose length
depends on ``line_name``) or a file that does not parse counts with length 0 here, and its
grid is checked when it is read (:func:`railslosh.track.geometry.track_from_arrays`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path

from railslosh.memory import BYTES_PER_STATION, cores, physical_memory, size
from railslosh.study.config.sampling import levels, runs_per_base
from railslosh.study.config.tracks import has_speed_limits, track_entries

#: jobs above which Snakemake's DAG (one job per chunk and track) takes too long to build
MAX_JOBS = 100_000
#: compute time (s) of a study on this machine's cores above which it needs confirm_large
MAX_SECONDS = 7 * 24 * 3600.0
#: a study's time per run and station on one core, all jobs included (s): the default study
#: took 90.7 s on 2 cores for 1.33e9 run-stations (benchmarks/README.md), 1.4e-7 s
SECONDS_PER_STEP = 1e-7
#: bytes per run and station of a simulate job at variable speed (measured, see below)
PROFILE_BYTES = 64
#: bytes per run of the scalar outputs and design rows a gather or analysis job holds
BYTES_PER_RUN = 64 * 8


def _float(value) -> float:
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(value)
    return v


def track_length(path) -> float | None:
    """The length (m) of a track file, read cheaply; None if it cannot be told here."""
    p = Path(path)
    ext = p.suffix.lower()
    try:
        if ext in (".yaml", ".yml"):
            import yaml

            data = yaml.safe_load(p.read_text(encoding="utf-8-sig"))
            return sum(_float(el["length"]) for el in data["elements"])
        if ext == ".json":
            data = json.loads(p.read_text(encoding="utf-8-sig"))
            stops = data["stops"]
            unit = str(stops.get("unit", "m")).strip().lower() if isinstance(stops, dict) else "m"
            values = stops["values"] if isinstance(stops, dict) else stops
            return _float(values[-1]) * {"m": 1.0, "km": 1000.0}[unit]
        if ext == ".csv":
            from railslosh.io.csvtable import split_table

            _, header, _, rows = split_table(p.read_text(encoding="utf-8-sig"))
            cols = [dict(zip(header, (c.strip() for c in cells), strict=True)) for _, cells in rows]
            if "kind" in header:
                return sum(_float(r["length"]) for r in cols)
            if "station" in header:
                return _float(cols[-1]["station"]) - _float(cols[0]["station"])
            if "x" in header and "y" in header:
                xy = [(_float(r["x"]), _float(r["y"])) for r in cols]
                return sum(math.dist(a, b) for a, b in zip(xy, xy[1:], strict=False))
    except (OSError, ValueError, KeyError, TypeError, IndexError, AttributeError):
        return None
    except Exception:  # noqa: BLE001 - a YAML or CSV error: the track's job names it
        return None
    return None


def _hours(seconds: float) -> str:
    return f"{seconds / 3600:.3g} h" if seconds < 48 * 3600 else f"{seconds / 86400:.3g} days"


def study_size(cfg: Mapping) -> dict:
    """Runs, stations, steps (runs x stations), jobs and the largest job's memory (bytes)."""
    runs = levels(cfg)[-1] * runs_per_base(cfg)
    d = len(cfg["parameters"])
    ds = float(cfg["track_options"]["ds"])
    seg = float(cfg["model"]["segment_length"])
    lead_in = float(cfg["model"]["lead_in"])
    chunk = int(cfg["chunk_size"])
    entries = track_entries(cfg)
    chunks = -(-runs // chunk)
    memory = {"the design (samples.nc)": (runs * d * 8.0, "")}
    steps, longest = 0.0, (0.0, "")
    for e in entries:
        net = e.get("network")
        length = (net["length_m"] if net else track_length(e["file"])) or 0.0
        stations = (length + lead_in) / ds + 1
        segments = math.ceil(length / seg) if length else 0
        steps += runs * stations
        longest = max(longest, (stations, e["name"]))
        # gather and field hold every run's two-rail damage profile (float32 / float64)
        memory[f"the analysis of track {e['name']}"] = (
            runs * (2 * segments * 8 + BYTES_PER_RUN),
            ", or raise model.segment_length",
        )
        # a track with limits: the chunk's speed profiles and what the engine and the
        # measures at variable speed keep per run and station (the profile, its time grid,
        # the per-station speeds of the cant measures of each cargo): measured 63-65 B per
        # run and station (benchmarks/network.py, 3584 runs on 25 and 36 km at 1 m)
        profiles = min(chunk, runs) * stations * PROFILE_BYTES if has_speed_limits(e) else 0
        memory[f"a simulate job of track {e['name']}"] = (
            min(chunk, runs) * (2 * segments * 8 + BYTES_PER_RUN)
            + stations * BYTES_PER_STATION
            + profiles,
            ", lower chunk_size, or raise track_options.ds",
        )
    what, (need, hint) = max(memory.items(), key=lambda kv: kv[1][0])
    return {
        "runs": runs,
        "steps": steps,
        "stations": longest,
        "jobs": chunks * len(entries) + chunks,
        "memory": (need, what, hint),
        "seconds": steps * SECONDS_PER_STEP / cores(),
    }


def check_size(cfg: Mapping, fail: Callable[[str], None]) -> None:
    """``fail(message)`` if the study exceeds what this machine has (memory of its largest
    job, jobs of the DAG, a week of its cores), unless ``confirm_large: true``."""
    if cfg.get("confirm_large"):
        return
    s = study_size(cfg)
    runs = f"{s['runs']:.3g} runs"
    where = "sampling.max_n" if cfg["sampling"].get("until_ci") is not None else "sampling.n"
    n = levels(cfg)[-1]
    ok = "; set confirm_large: true to run it anyway (e.g. on a cluster with larger nodes)"
    have = physical_memory()
    need, what, hint = s["memory"]
    if have is not None and need > have:
        stations, track = s["stations"]
        fail(
            f"{where} = {n}: {runs} (tracks up to {stations:.3g} stations, {track}): "
            f"{what} needs ~{size(need)} of memory, more than this machine's {size(have)}"
            f"; lower {where}{hint}{ok}"
        )
    if s["jobs"] > MAX_JOBS:
        fail(
            f"{where} = {n}: {runs} in chunks of chunk_size = {cfg['chunk_size']} make "
            f"{s['jobs']:.3g} jobs, more than Snakemake's DAG takes in reasonable time "
            f"({MAX_JOBS}); lower {where} or raise chunk_size{ok}"
        )
    if s["seconds"] > MAX_SECONDS:
        stations, track = s["stations"]
        fail(
            f"{where} = {n}: {runs} x stations (up to {stations:.3g} on {track}, "
            f"track_options.ds = {cfg['track_options']['ds']:g} m, model.lead_in = "
            f"{cfg['model']['lead_in']:g} m) = {s['steps']:.3g} steps, ~{_hours(s['seconds'])} "
            f"on this machine's {cores()} cores (more than {_hours(MAX_SECONDS)}); lower "
            f"{where} or raise track_options.ds{ok}"
        )
