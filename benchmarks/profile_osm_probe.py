"""The engine at variable speed on an OpenStreetMap line (smooth curvature: a slope change at
nearly every station): the Kremser Bahn of ``../shared/tracks/osm-st-poelten``, 256 runs at
speed profiles from its limits, against the constant-speed engine at the runs' mean speeds
(docs/engine.md, "Cost").  ``python benchmarks/profile_osm_probe.py [ds] [kink_rel kink_floor]``:
the optional kink criterion (engine.profile.kinked_stations) replaces the default."""

import sys
import time
from pathlib import Path

import numpy as np
from railslosh.damage.batch import damage_batch
from railslosh.engine import profile as ep
from railslosh.track.readers import load_track
from railslosh.track.speed import speed_profile

ROOT = Path(__file__).resolve().parents[1]
TRACK = ROOT.parent / "shared" / "tracks" / "osm-st-poelten" / "Sankt_Poelten.geojson"


def main(argv):
    ds = float(argv[1]) if len(argv) > 1 else 0.5
    if len(argv) > 3:
        rel, floor = float(argv[2]), float(argv[3])
        base = ep.kinked_stations
        ep.kinked_stations = lambda p, d: base(p, d, rel=rel, floor=floor)
    trk = load_track(TRACK, line_name="Kremser Bahn", ds=ds, cant="design_rule")
    lim = trk.speed_limit * 3.6
    print(trk.n_stations, trk.speed_limit_source, np.nanmin(lim), np.nanmax(lim))
    n = 256
    f = np.random.default_rng(1).uniform(0.8, 1.05, n)
    prof = speed_profile(trk, speed_factor=f, max_speed=100 / 3.6, acceleration=0.15, braking=0.35)
    print(prof.shape, prof.mean() * 3.6)
    const = dict(speed_kmh=prof.mean(axis=1) * 3.6)
    var = dict(speed_profile=prof)
    for name, kw in (("const", const), ("profile", var), ("const", const), ("profile", var)):
        t = time.perf_counter()
        damage_batch(
            trk, {"fill_level": np.full(n, 0.6)}, exponent=np.full(n, 3.5), layout="tank-car",
            references=("frozen", "damped"), **kw,
        )  # fmt: skip
        dt = time.perf_counter() - t
        ns = dt / (n * trk.n_stations * 3) * 1e9
        print(name, f"{dt:.2f} s", f"{ns:.1f} ns per sample-step")


if __name__ == "__main__":
    main(sys.argv)
