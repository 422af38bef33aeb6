"""The engine at variable speed on an OpenStreetMap line (smooth curvature: a slope change at
nearly every station): the Kremser Bahn of ``../shared/tracks/osm-st-poelten``, 256 runs at
speed profiles from its limits, against the constant-speed engine at the runs' mean speeds
(docs/engine.md, "Cost").  ``python benchmarks/profile_osm_probe.py [ds] [kink_rel kink_floor]``:
the optional kink criterion (engine.profile.kinked_stations) replaces the default.

``python benchmarks/profile_osm_probe.py --kink-error [n_runs]`` (~5 min, numpy reference):
the right-wheel force of the first runs under several kink criteria against the same input
(signals interpolated linearly, v^2 linear) at ds / 4 and dt / 4 with every kink corrected,
at the coarse time samples (docs/engine.md, "The kink criterion")."""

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


def kremser_case(ds, n, path=TRACK):
    """The probe's line and runs: the Kremser Bahn (design-rule cant), n speed factors
    U[0.8, 1.05] (seed 1) and the speed profiles from its maxspeed x those, max 100 km/h,
    a 0.15, b 0.35 m/s^2."""
    trk = load_track(path, line_name="Kremser Bahn", ds=ds, cant="design_rule")
    f = np.random.default_rng(1).uniform(0.8, 1.05, n)
    prof = speed_profile(trk, speed_factor=f, max_speed=100 / 3.6, acceleration=0.15, braking=0.35)
    return trk, f, prof


CRITERIA = ((0.0, 1e-9), (0.01, 1e-4), (0.05, 1e-4), (0.1, 1e-4), (0.25, 1e-3), (1e9, 1e9))


def kink_error(n_runs=2, ds=0.5):
    from dataclasses import replace

    from railslosh import dynamics
    from railslosh.simulation import profile as sp
    from railslosh.simulation.setup import prepare_batch

    trk, f, prof = kremser_case(ds, n_runs)
    bp = prepare_batch(trk, {"fill_level": np.full(n_runs, 0.6)}, speed_profile=prof)
    pr, n = bp.profile, bp.system.n_runs
    system, disc = sp.take(bp.system, pr.idx, n), sp.take(bp.disc, pr.idx, n)
    x0, pexc, g = bp.x0[pr.idx], pr.excitation, pr.grid
    base = ep.kinked_stations
    K = pexc.signals.shape[1]
    xf = np.arange(4 * (K - 1) + 1) / 4.0
    sig = np.stack(
        [
            np.interp(xf, np.arange(K), s)
            if mode == 0
            else s[np.minimum(np.arange(xf.size) // 4, K - 1)]
            for s, mode in zip(pexc.signals, pexc.mode, strict=True)
        ]
    )
    vf = np.sqrt(np.stack([np.interp(xf, np.arange(K), v * v) for v in g.speed]))
    gf = ep.ProfileGrid(vf, ds / 4, g.running_time, 4 * g.n_steps, g.dt / 4)
    ep.kinked_stations = lambda p, d: base(p, d, rel=0.0, floor=1e-9)
    ref = ep.history_profile(
        system, dynamics.discretise(system, gf.dt, "foh"), x0, replace(pexc, signals=sig), gf
    )["force_right"][:, ::4]
    rng = np.nanmax(ref, axis=1) - np.nanmin(ref, axis=1)
    print("speed factors", f, "force ranges kN", rng / 1e3)
    for rel, floor in CRITERIA:
        ep.kinked_stations = lambda p, d, rel=rel, floor=floor: base(p, d, rel=rel, floor=floor)
        F = ep.history_profile(system, disc, x0, pexc, g)["force_right"][:, : ref.shape[1]]
        e = np.nanmax(np.abs(F - ref), axis=1) / rng
        print(f"rel {rel:g} floor {floor:g}: {ep.kinked_stations(pexc, ds).sum()} kinked, error", e)
    ep.kinked_stations = base


def main(argv):
    if len(argv) > 1 and argv[1] == "--kink-error":
        return kink_error(int(argv[2]) if len(argv) > 2 else 2)
    ds = float(argv[1]) if len(argv) > 1 else 0.5
    if len(argv) > 3:
        rel, floor = float(argv[2]), float(argv[3])
        base = ep.kinked_stations
        ep.kinked_stations = lambda p, d: base(p, d, rel=rel, floor=floor)
    n = 256
    trk, f, prof = kremser_case(ds, n)
    lim = trk.speed_limit * 3.6
    print(trk.n_stations, trk.speed_limit_source, np.nanmin(lim), np.nanmax(lim))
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
