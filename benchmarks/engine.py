"""Benchmark of the streaming engine against the solvers a user would otherwise use (issue 7).

    .venv/bin/python benchmarks/engine.py               # ~3-5 min on 2 cores; prints a table
    .venv/bin/python benchmarks/engine.py --isa avx2    # the kernels built for AVX2 (haswell)
    .venv/bin/python benchmarks/engine.py --quick       # smaller sizes, a smoke test (written
                                                        # to results/engine-quick.json)
    .venv/bin/python benchmarks/engine.py --profile-only  # ~2 min: the engine at variable
                                  # speed beside the constant-speed one (issue 22), merged in

``--isa native`` (the default) compiles for the host CPU, ``--isa avx2`` for AVX2 + FMA
(``NUMBA_CPU_NAME=haswell``, runs on any x86-64 machine with AVX2), ``--isa avx512`` for
``skylake-avx512`` (an AVX-512 host only); the run goes to the section of that instruction set
in ``by_isa`` of the JSON (the other sections are kept), and its keys to the top level too.

In one process and on the same inputs -- the bundled track ``tracks/paper-path.yaml`` at
ds = 0.5 m, Table 1 parameters with ``fill_level``, ``liquid_damping`` and the speed varied
per run, damage exponent varied per run in [3, 4] (the non-integer power), the paper
layout's 10 m segments -- it times

  (a) a per-run loop of ``scipy.signal.lsim`` (first-order hold, the same discretisation)
      on the continuous system (A, B, force row of C, D), plus the power-law damage in numpy;
  (b) a per-run ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-8) on 2 runs, extrapolated;
  (c) ``railslosh.engine.stream.stream`` (forces, extremes and streaming damage bins) for 4096 runs
      with the compiled kernel, and the numpy fallback on a smaller batch;
  (c'') the same runs with track irregularities (:class:`InputsBatch`: 3 inputs of 6 signals,
      the general compiled kernel);

checks that (a) and (c) give the same forces and damage, and shows how time and memory
scale with the number of runs (chunked, as the workflow runs them) and the track length.
Results go to ``benchmarks/results/engine.json`` (written atomically).
"""

from __future__ import annotations

import os

from isa_env import ISA_CPUS  # (first: sets numba's target from --isa before numba loads)
from machine import cpu_model  # noqa: E402

# The engine runs its own threads (numba).  OpenBLAS's worker threads keep spinning for
# ~0.1 s after every BLAS call (the set-up's matrix exponentials), which halves the
# engine's first call after a set-up on a 2-core machine; one BLAS thread avoids that.
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import argparse
import datetime as _dt
import json
import resource
import subprocess
import sys
import time
import tracemalloc
from functools import partial
from pathlib import Path

import numpy as np
import scipy.integrate
import scipy.signal

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from railslosh.constants import GRAVITY, KMH  # noqa: E402
from railslosh.damage.batch import SegmentPlan, axle_layout  # noqa: E402
from railslosh.engine import stream as engine  # noqa: E402
from railslosh.engine.history import history  # noqa: E402
from railslosh.engine.isa import target, target_isa  # noqa: E402
from railslosh.simulation.setup import prepare_batch  # noqa: E402
from railslosh.track.geometry import track_from_arrays  # noqa: E402
from railslosh.track.readers import load_track  # noqa: E402

RESULTS = ROOT / "benchmarks" / "results" / "engine.json"
QUICK_RESULTS = ROOT / "benchmarks" / "results" / "engine-quick.json"  # (not committed)
LAYOUT = axle_layout("paper")
SEGMENT = 10.0


# --- inputs ----------------------------------------------------------------------------------


def design(n_runs, seed=0):
    """Per-run parameters (Table 1 defaults, three varied), speeds (km/h) and exponents."""
    rng = np.random.default_rng(seed)
    params = {
        "fill_level": rng.uniform(0.2, 0.9, n_runs),
        "liquid_damping": rng.uniform(1e3, 1e4, n_runs),
    }
    speed = rng.uniform(30.0, 90.0, n_runs)
    expo = rng.uniform(3.0, 4.0, n_runs)
    return params, speed, expo


class Batch:
    """Everything the engine needs for a batch of runs on a track (the streaming workflow's
    set-up: build the system, discretise exactly, start in equilibrium)."""

    def __init__(self, track, params, speed, expo, hold="foh"):
        self.track = track
        bt = prepare_batch(track, params, speed_kmh=speed, cargo="sloshing", hold=hold)
        self.p, self.v_kmh, self.system, self.disc = bt.p, bt.v_kmh, bt.system, bt.disc
        self.v = self.v_kmh * KMH
        self.excitation, self.x0 = bt.excitation, bt.x0
        # the alternatives form the lateral acceleration themselves, as a user would
        self.v2, self.ge = self.v**2, GRAVITY / self.p["contact_arm"]
        self.expo = np.asarray(expo, dtype=float)
        self.plan = SegmentPlan(track.curvature.size, track.ds, LAYOUT, SEGMENT)
        self.bin_of_step, self.n_bins = (
            self.plan.bin_of_step,
            self.plan.n_bins,
        )  # (set-up, once per track)

    @property
    def n(self):
        return self.system.n_runs

    def stream(self, backend="auto", power="auto", info=None, bin_of_step=None):
        """engine.stream on this batch; ``bin_of_step`` all -1 times the recursion alone."""
        bos = self.bin_of_step if bin_of_step is None else bin_of_step
        return engine.stream(
            self.system,
            self.disc,
            self.x0,
            self.excitation,
            self.expo,
            1.0 / LAYOUT.n_wheels,
            bos,
            self.n_bins,
            backend=backend,
            power=power,
            info=info,
        )

    def history_forces(self):
        return history(self.system, self.disc, self.x0, self.excitation)[:, 0]

    def bins_from_forces(self, force_right):
        """The damage bins from full force histories, numpy's ** (what a user would write)."""
        W = self.system.total_weight[:, None]
        bos = self.bin_of_step
        sel = bos >= 0
        e = self.expo[:, None]
        out = np.zeros((force_right.shape[0], 2, self.n_bins))
        for rail, F in enumerate((force_right, W - force_right)):
            d = (np.maximum(F[:, sel], 0.0) / LAYOUT.n_wheels) ** e
            np.add.at(out[:, rail, :].T, bos[sel], d.T)
        return out


class InputsBatch:
    """The batch's runs with track irregularities: m inputs and nsig signals (the shape the
    kernel meets once alignment and cross-level are wired in).  Input 0 keeps the lateral
    acceleration's columns of B, Dz, E; inputs 1, 2 get perturbed, scaled copies (a second
    and third input of similar size); signals 0, 1 are curvature and cant, the others smooth
    irregularities of ~1e-3 (sums of sines, wavelengths 15-150 m); all gains but the lateral
    acceleration's own are random, of the size of those."""

    def __init__(self, batch, m, nsig, seed=0):
        import dataclasses

        from railslosh import dynamics
        from railslosh.excitation import Excitation

        rng = np.random.default_rng(seed)
        s, n, exc = batch.system, batch.n, batch.excitation

        def more(a):
            return np.concatenate(
                [a[..., :1]]
                + [
                    a[..., :1]
                    * rng.uniform(0.2, 0.6, (n, 1, 1))
                    * (1.0 + 0.1 * rng.standard_normal(a[..., :1].shape))
                    for _ in range(1, m)
                ],
                axis=-1,
            )

        self.system = dataclasses.replace(s, B=more(s.B), Dz=more(s.Dz), E=more(s.E))
        st = batch.track.station
        extra = [
            sum(
                1e-3
                * rng.uniform(0.3, 1.0)
                * np.sin(2 * np.pi * st / rng.uniform(15, 150) + rng.uniform(0, 2 * np.pi))
                for _ in range(3)
            )
            for _ in range(nsig - 2)
        ]
        signals = np.ascontiguousarray(np.stack([*exc.signals, *extra]))
        v2, ge = exc.gains[:, 0, 0], exc.gains[:, 0, 1]
        base = np.stack([v2, ge] + [0.3 * v2] * (nsig - 2), axis=1)
        gains = base[:, None, :] * rng.uniform(-1.0, 1.0, (n, m, nsig))
        gains[:, 0, :2] = exc.gains[:, 0, :]
        self.excitation = Excitation(
            tuple(f"input{j}" for j in range(m)),
            tuple(f"signal{c}" for c in range(nsig)),
            signals,
            gains,
        )
        self.disc = dynamics.discretise(self.system, batch.disc.dt, batch.disc.hold)
        self.x0 = dynamics.equilibrium(self.system, self.excitation.at(0))
        self.expo, self.bin_of_step, self.n_bins = batch.expo, batch.bin_of_step, batch.n_bins
        self.n, self.m, self.nsig = n, m, nsig

    stream = Batch.stream  # the same call on this batch's system and excitation


def long_track(length_m, ds=0.5):
    """Straight + curve pattern (straight 200 m, clothoid 60 m, arc 240 m of R 400 ... 1200 m,
    clothoid 60 m, alternating directions) repeated to ``length_m``."""
    s, k = [0.0], [0.0]
    radii = [400.0, 800.0, 600.0, 1200.0]
    i = 0
    while s[-1] < length_m:
        kap = (1.0 if i % 2 == 0 else -1.0) / radii[i % len(radii)]
        for ds_, kk in ((200.0, 0.0), (60.0, kap), (240.0, kap), (60.0, 0.0)):
            s.append(s[-1] + ds_)
            k.append(kk)
        i += 1
    s, k = np.array(s), np.array(k)
    keep = s <= length_m
    s, k = np.r_[s[keep], length_m], np.r_[k[keep], np.interp(length_m, s, k)]
    return track_from_arrays(s, k, name=f"straight+curves {length_m / 1000:g} km", ds=ds)


# --- measurement helpers --------------------------------------------------------------------


def timed(fn, repeat=1):
    """(best seconds, median seconds, last result)."""
    ts, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        ts.append(time.perf_counter() - t0)
    return min(ts), float(np.median(ts)), out


def interleaved(variants, rounds):
    """{name: [seconds per call]}: each variant called once per round, in turn."""
    ts = {k: [] for k in variants}
    for _ in range(rounds):
        for k, fn in variants.items():
            t0 = time.perf_counter()
            fn()
            ts[k].append(time.perf_counter() - t0)
    return ts


def traced_peak(fn):
    """(result, peak MiB of Python/numpy allocations during fn, by tracemalloc)."""
    tracemalloc.start()
    tracemalloc.reset_peak()
    try:
        out = fn()
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    return out, peak / 2**20


def fma_rate():
    """Measured peak of vectorised fused multiply-adds (G lane-ops/s, 1 thread): the machine's
    state at run time (a shared VM's speed varies)."""
    import numba
    from railslosh.engine.kernels import _fma, _prefer_wide_vectors

    @numba.njit(error_model="numpy")
    def chains(x, out):
        _prefer_wide_vectors()
        for i in range(x.shape[0]):
            a = x[i]
            b, c, d, e, f, g, h = a * 0.5, a * 0.25, a * 0.125, a * 0.3, a * 0.2, a * 0.1, a * 0.7
            for _ in range(8):
                a = _fma(a, 0.999, 0.001)
                b = _fma(b, 0.999, 0.001)
                c = _fma(c, 0.999, 0.001)
                d = _fma(d, 0.999, 0.001)
                e = _fma(e, 0.999, 0.001)
                f = _fma(f, 0.999, 0.001)
                g = _fma(g, 0.999, 0.001)
                h = _fma(h, 0.999, 0.001)
            out[i] = ((a + b) + (c + d)) + ((e + f) + (g + h))

    x = np.random.default_rng(0).random(4096)
    out = np.empty_like(x)
    chains(x, out)
    best, _, _ = timed(lambda: [chains(x, out) for _ in range(50)], repeat=5)
    return 64 * x.size * 50 / best / 1e9


# --- the contenders -------------------------------------------------------------------------


def lsim_forces(batch, runs):
    """Per-run scipy.signal.lsim (interp=True: first-order hold) of the force output."""
    s, t = batch.system, batch.track
    out = np.empty((len(runs), t.curvature.size))
    for i, r in enumerate(runs):
        ss = scipy.signal.StateSpace(s.A[r], s.B[r], s.Cz[r, 0:1], s.Dz[r, 0:1])
        T = t.station / batch.v[r]
        a = batch.v2[r] * t.curvature - batch.ge[r] * t.cant
        _, y, _ = scipy.signal.lsim(ss, a, T, X0=batch.x0[r], interp=True)
        out[i] = y + 0.5 * s.total_weight[r]
    return out


def solve_ivp_forces(batch, runs):
    """Per-run scipy.integrate.solve_ivp (DOP853, rtol 1e-8) with the piecewise-linear input."""
    s, t = batch.system, batch.track
    out = np.empty((len(runs), t.curvature.size))
    for i, r in enumerate(runs):
        A, Bv = s.A[r], s.B[r, :, 0]
        T = t.station / batch.v[r]
        a = batch.v2[r] * t.curvature - batch.ge[r] * t.cant

        def rhs(time_, x, A=A, Bv=Bv, T=T, a=a):
            return A @ x + Bv * np.interp(time_, T, a)

        sol = scipy.integrate.solve_ivp(
            rhs, (T[0], T[-1]), batch.x0[r], method="DOP853", t_eval=T, rtol=1e-8, atol=1e-12
        )
        x = sol.y.T
        out[i] = x @ s.Cz[r, 0] + s.Dz[r, 0, 0] * a + 0.5 * s.total_weight[r]
    return out


def rel_err(a, b):
    """Norm-wise relative difference per run (max |a - b| / max |b|), worst run."""
    return float(np.max(np.max(np.abs(a - b), axis=-1) / np.max(np.abs(b), axis=-1)))


# --- main ----------------------------------------------------------------------------------


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument(
        "--quick", action="store_true", help="small sizes (smoke test, not for the record)"
    )
    ap.add_argument("--runs", type=int, default=4096, help="batch of the engine measurement (c)")
    ap.add_argument(
        "--repeat", type=int, default=9, help="repetitions of (c); best and median reported"
    )
    ap.add_argument(
        "--isa",
        choices=("native", *ISA_CPUS),
        default="native",
        help="instruction set to compile the kernels for (native: the host's)",
    )
    ap.add_argument("--out", type=Path, default=None, help="default results/engine.json")
    ap.add_argument(
        "--profile-only",
        action="store_true",
        help="only the variable-speed engine beside the constant-speed one (~1-2 min)",
    )
    args = ap.parse_args(argv)
    if args.profile_only:
        return profile_main(args)
    quick = args.quick
    if args.out is None:  # a smoke test does not overwrite the record
        args.out = QUICK_RESULTS if quick else RESULTS
    isa, numba_cpu, _ = target()
    if args.isa == "avx512" and not _host_has("avx512f"):
        print("--isa avx512: this CPU has no AVX-512 (compile-only checks: tests/engine)")
        return 2
    t_start = time.perf_counter()

    import numba

    threads = numba.get_num_threads()
    cores = os.cpu_count()
    track = load_track(ROOT / "tracks" / "paper-path.yaml", ds=0.5)
    K = track.curvature.size
    n_runs = 512 if quick else args.runs
    params, speed, expo = design(n_runs)
    print(
        f"railslosh engine benchmark -- {cpu_model()}, {cores} cores, numba {numba.__version__} "
        f"({threads} threads, layer {numba.config.THREADING_LAYER}), numpy {np.__version__}"
    )
    print(
        f"track {track.name!r}: {K} stations (ds = {track.ds} m, {track.station[-1]:.0f} m); "
        f"OPENBLAS_CORETYPE={os.environ.get('OPENBLAS_CORETYPE', '(unset)')}, "
        f"OPENBLAS_NUM_THREADS={os.environ.get('OPENBLAS_NUM_THREADS')}"
    )
    rate = fma_rate()
    print(f"machine state: {rate:.1f} G FMA lane-ops/s on one core (vectorised peak probe)\n")

    t0 = time.perf_counter()
    batch = Batch(track, params, speed, expo)
    setup_s = time.perf_counter() - t0

    # (c) the engine, compiled kernel, with the damage method of this instruction set
    # (engine.damage_method, power="auto"); warm up (compile or load the cache) first
    chosen = engine.damage_method()
    batch.stream("numba")
    (bins_c, fmax_c, fmin_c), mem_c = traced_peak(lambda: batch.stream("numba"))
    steps_c = batch.n * K

    # (c'') the same runs with track irregularities: 3 inputs of 6 signals (the general kernel);
    # an FRA class 4 irregular track (2 inputs, 5 signals) for the choice of the damage method
    inp = InputsBatch(batch, 3, 6)
    n_fra = 256 if quick else 1024
    p_f, s_f, e_f = _take(design(n_runs), n_fra)
    fra_irr = {"spectrum": "fra", "class": 4, "band": [3, 150], "seed": 7}
    fra = prepare_batch(track, p_f, speed_kmh=s_f, cargo="sloshing", irregularity=fra_irr)
    fra_args = (fra.system, fra.disc, fra.x0, fra.excitation, e_f, 1.0 / LAYOUT.n_wheels)

    def fra_stream(power):
        return engine.stream(
            *fra_args, batch.bin_of_step, batch.n_bins, backend="numba", power=power
        )

    # (c*) every variant in turn, once per round (the machine's drift and its neighbours' load
    # slow all of them alike): both damage methods, and no damage at all (no counted station:
    # the recursion alone, the floor), for both cases; the FRA track by both methods; and
    # scipy's lsim on 2 runs (the speed-up measured side by side)
    none = np.full(K, -1, dtype=np.int64)
    variants = {}
    for label, b_ in (("", batch), ("_inputs", inp)):
        variants[f"station{label}"] = partial(b_.stream, "numba", power="station")
        variants[f"local{label}"] = partial(b_.stream, "numba", power="local")
        variants[f"no_damage{label}"] = partial(b_.stream, "numba", bin_of_step=none)
    variants["station_fra4"] = partial(fra_stream, "station")
    variants["local_fra4"] = partial(fra_stream, "local")
    n_lsim = 1 if quick else 2
    variants["lsim"] = partial(lsim_forces, batch, np.arange(n_lsim))
    steps = {k: steps_c for k in variants}
    steps.update(station_fra4=n_fra * K, local_fra4=n_fra * K, lsim=n_lsim * K)
    for fn in variants.values():
        fn()
    rounds = 3 if quick else args.repeat
    ts = interleaved(variants, rounds)
    ns = {k: np.asarray(t) / steps[k] * 1e9 for k, t in ts.items()}
    split = {}
    for k, v in ns.items():
        if k == "lsim":
            continue
        key = "engine_ns_per_sample_step_" + k
        split[key], split[key + "_median"] = float(v.min()), float(np.median(v))
    ns_c, ns_c_med = float(ns[chosen].min()), float(np.median(ns[chosen]))
    ns_i = float(ns[chosen + "_inputs"].min())
    ns_i_med = float(np.median(ns[chosen + "_inputs"]))

    def per_round(a, b):  # the median over rounds of the ratio of two variants' times
        return float(np.median(np.asarray(ts[a]) / np.asarray(ts[b])))

    ratio_i = per_round(chosen + "_inputs", chosen)
    ratios = {
        "engine_over_no_damage": per_round(chosen, "no_damage"),
        "engine_over_no_damage_inputs": per_round(chosen + "_inputs", "no_damage_inputs"),
        "local_over_station": per_round("local", "station"),
        "local_over_station_inputs": per_round("local_inputs", "station_inputs"),
        "local_over_station_fra4": per_round("local_fra4", "station_fra4"),
    }
    noise = {
        k: float(np.subtract(*np.percentile(v, [75, 25])) / np.median(v)) for k, v in ns.items()
    }
    ns_lsim_rounds = float(np.median(ns["lsim"]))
    shares, info = {}, {}
    for label, b_ in (("smooth", batch), ("inputs", inp)):
        b_.stream("numba", power="local", info=info)
        shares[label] = info["fallback"] / info["periods"]
    method = f"{chosen} (power='auto' on {target_isa()}: engine.stream.DAMAGE_METHOD)"
    info = {}
    engine.stream(
        *fra_args, batch.bin_of_step, batch.n_bins, backend="numba", power="local", info=info
    )
    shares["fra4"] = info["fallback"] / info["periods"]
    from railslosh.engine import simd as _simd

    vector_bits, has_avx512 = _simd.vector_width(), _simd.cpu_has_avx512()
    scalar_conv = _simd.scalar_conversions()
    compiled_only = {} if has_avx512 else {"avx512": compile_probe("avx512")}
    if has_avx512 and vector_bits < 512:
        print(
            f"WARNING: the CPU has AVX-512 but the kernel uses {vector_bits}-bit vectors "
            "(the 512-bit request did not take): expect ~1.4x slower"
        )

    # (c') numpy fallback on a smaller batch (the same runs first)
    n_np = 64 if quick else 256
    sub_np = Batch(track, *(_take(design(n_runs), n_np)))
    best_np, _, (bins_np, _, _) = timed(lambda: sub_np.stream("numpy"), repeat=1)
    ns_np = best_np / (n_np * K) * 1e9

    # (a) lsim loop on a subset, the same runs as the first ones of (c)
    n_a = 4 if quick else 16
    runs_a = np.arange(n_a)
    t0 = time.perf_counter()
    F_a = lsim_forces(batch, runs_a)
    sub = Batch(track, *(_take(design(n_runs), n_a)))
    bins_a = sub.bins_from_forces(F_a)
    time_a = time.perf_counter() - t0
    ns_a = time_a / (n_a * K) * 1e9

    # (b) solve_ivp on 2 runs, extrapolated
    n_b = 1 if quick else 2
    t0 = time.perf_counter()
    F_b = solve_ivp_forces(batch, np.arange(n_b))
    bins_b = Batch(track, *(_take(design(n_runs), n_b))).bins_from_forces(F_b)
    time_b = time.perf_counter() - t0
    ns_b = time_b / (n_b * K) * 1e9

    # agreement: (a) vs the engine's forces (reference path history) and damage bins
    F_c = sub.history_forces()
    err_forces_a = rel_err(F_a, F_c)
    err_bins_a = float(
        np.max(np.abs(bins_a - bins_c[:n_a]) / np.maximum(np.abs(bins_c[:n_a]), 1e-300))
    )
    err_fmax_a = float(np.max(np.abs(F_a.max(1) - fmax_c[:n_a, 0]) / fmax_c[:n_a, 0]))
    err_forces_b = rel_err(F_b, F_c[:n_b])
    err_bins_b = float(np.max(np.abs(bins_b - bins_c[:n_b]) / np.abs(bins_c[:n_b])))
    err_np = float(
        np.max(np.abs(bins_np - bins_c[:n_np]) / np.maximum(np.abs(bins_c[:n_np]), 1e-300))
    )
    ok = err_forces_a < 1e-9
    bins_st = batch.stream("numba", power="station")[0]  # the per-station reference
    err_method = float(np.max(np.abs(bins_c - bins_st) / np.maximum(np.abs(bins_st), 1e-300)))

    rows = [
        (
            "(a) scipy.signal.lsim loop + numpy damage",
            n_lsim,
            ns_lsim_rounds,
            f"median of the rounds (alone, {n_a} runs: {ns_a:.0f})",
        ),
        ("(b) solve_ivp DOP853 rtol 1e-8 + damage", n_b, ns_b, f"extrapolated from {n_b} run(s)"),
        (
            f"(c) engine.stream, numba kernel ({chosen})",
            batch.n,
            ns_c_med,
            f"median of {rounds}, best {ns_c:.2f}; noise (IQR/median) {noise[chosen]:.0%}",
        ),
        ("(c') engine.stream, numpy fallback", n_np, ns_np, "measured"),
        *(
            (
                f"    (c) {name}",
                batch.n,
                split[f"engine_ns_per_sample_step_{key}_median"],
                f"median; noise {noise[key]:.0%}",
            )
            for name, key in (
                ("a power per station", "station"),
                ("the damage power by periods (local)", "local"),
                ("without damage (the recursion)", "no_damage"),
            )
        ),
        (
            f"(c'') engine.stream, 3 inputs, 6 sigs ({chosen})",
            inp.n,
            ns_i_med,
            f"best {ns_i:.2f}; {ratio_i:.2f} x (c) (median of the rounds' ratios)",
        ),
        *(
            (
                f"    (c'') {name}",
                inp.n,
                split[f"engine_ns_per_sample_step_{key}_inputs_median"],
                f"median; noise {noise[key + '_inputs']:.0%}",
            )
            for name, key in (
                ("a power per station", "station"),
                ("the damage power by periods (local)", "local"),
                ("without damage (the recursion)", "no_damage"),
            )
        ),
        *(
            (
                f"    FRA class 4 track, {name}",
                n_fra,
                split[f"engine_ns_per_sample_step_{key}_fra4_median"],
                f"median; noise {noise[key + '_fra4']:.0%}",
            )
            for name, key in (("a power per station", "station"), ("by periods", "local"))
        ),
    ]
    print(f"{'method':44s} {'runs':>6s} {'ns/sample-step':>15s} {'x engine':>10s}  note")
    for name, n, ns, note in rows:
        print(f"{name:44s} {n:6d} {ns:15.2f} {ns / ns_c_med:10.1f}  {note}")
    print(
        f"\ndamage power: {method} (docs/engine.md); with local, rail-periods with a power per "
        "station: " + ", ".join(f"{k} {100 * v:.2f} %" for k, v in shares.items())
    )
    print(
        f"(c) {batch.n} runs x {K} steps = {steps_c:.3g} sample-steps in "
        f"{ns_c * steps_c * 1e-6:.1f} ms (median {ns_c_med * steps_c * 1e-6:.1f} ms), {threads} "
        "threads; set-up (build_system + discretise + "
        f"equilibrium, not the engine) {setup_s * 1e3:.0f} ms; kernel vectors {vector_bits} bits "
        f"(CPU {'has' if has_avx512 else 'lacks'} AVX-512), built for {isa} ({numba_cpu}); "
        f"scalar conversions in the kernels {scalar_conv}; damage method {chosen}, its bins "
        f"vs a power per station {err_method:.1e}"
    )
    print(
        "ratios (median over rounds): "
        + ", ".join(f"{k} {v:.2f}" for k, v in ratios.items())
        + f"; lsim vs engine {ns_lsim_rounds / ns_c_med:.0f} x; compiled only: {compiled_only}"
    )
    print(
        f"    peak memory of the call: {mem_c:.1f} MiB (tracemalloc: numpy/Python allocations); "
        f"output bins {bins_c.nbytes / 2**20:.1f} MiB; a full force history would be "
        f"{steps_c * 8 / 2**20:.0f} MiB"
    )
    print(
        f"agreement: lsim vs engine forces {err_forces_a:.2e} "
        f"(max |dF| / max |F|, worst of {n_a} runs; "
        f"criterion 1e-9: {'OK' if ok else 'FAILED'}), damage bins {err_bins_a:.2e}, peak force "
        f"{err_fmax_a:.2e}"
    )
    print(
        f"           solve_ivp vs engine forces {err_forces_b:.2e} (rtol 1e-8), "
        f"bins {err_bins_b:.2e}; "
        f"numpy vs numba bins {err_np:.2e}"
    )

    # --- a whole study chunk (run_chunk: all cargoes, measures included) -------------------
    n_chunk = batch.n
    chunk_s, stages = chunk_stages(track, *design(n_chunk), repeat=2 if quick else 5)
    chunk_steps = 3 * n_chunk * K  # run-station-cargoes: the sloshing cargo and two references
    chunk_ns = chunk_s / chunk_steps * 1e9
    setup_share = stages["setup"] / chunk_s
    print(
        f"\nwhole chunk (study.design.run_chunk, {n_chunk} runs x 3 cargoes, measures and Dataset "
        f"included; best of {2 if quick else 5}): {chunk_s:.3f} s = {chunk_ns:.2f} ns per "
        f"run-station-cargo, {chunk_s / stages['engine']:.2f} x its engine time"
    )
    print(
        "    " + ", ".join(f"{k} {v:.3f} s ({100 * v / chunk_s:.0f} %)" for k, v in stages.items())
    )

    # --- scaling ---------------------------------------------------------------------------
    chunk = 4096
    run_sizes = [100, 1000] if quick else [100, 1000, 10_000, 100_000]
    print(
        f"\nscaling with the number of runs (paper-path, {K} stations; chunks of {chunk} runs "
        "as the workflow does; engine = stream calls only, total = + set-up)"
    )
    print(f"{'runs':>8s} {'engine s':>9s} {'ns/sample-step':>15s} {'total s':>8s} {'peak MiB':>9s}")
    scal_runs = []
    for n in run_sizes:
        eng, tot, peak = chunked(track, n, chunk)
        ns = eng / (n * K) * 1e9
        scal_runs.append(
            {"runs": n, "engine_s": eng, "ns_per_sample_step": ns, "total_s": tot, "peak_mib": peak}
        )
        print(f"{n:8d} {eng:9.3f} {ns:15.2f} {tot:8.2f} {peak:9.1f}")

    lengths = [1000, 3000] if quick else [1000, 3000, 10_000, 30_000]
    n_len = 256 if quick else 1024
    print(f"\nscaling with the track length ({n_len} runs, straight + curves, ds = 0.5 m)")
    print(
        f"{'km':>6s} {'stations':>9s} {'engine s':>9s} {'ns/sample-step':>15s} {'peak MiB':>9s} "
        f"{'history MiB':>12s}"
    )
    scal_len = []
    p_, s_, e_ = design(n_len, seed=1)
    for L in lengths:
        trk = long_track(L)
        b = Batch(trk, p_, s_, e_)
        b.stream("numba")
        eng, _, _ = timed(lambda b=b: b.stream("numba"), repeat=3)
        _, peak = traced_peak(lambda b=b: b.stream("numba"))
        Kl = trk.curvature.size
        ns = eng / (n_len * Kl) * 1e9
        hist = n_len * Kl * 3 * 8 / 2**20
        scal_len.append(
            {
                "km": L / 1000,
                "stations": Kl,
                "engine_s": eng,
                "ns_per_sample_step": ns,
                "peak_mib": peak,
                "history_mib": hist,
            }
        )
        print(f"{L / 1000:6g} {Kl:9d} {eng:9.3f} {ns:15.2f} {peak:9.1f} {hist:12.0f}")

    maxrss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    wall = time.perf_counter() - t_start
    print(
        f"\nprocess peak RSS (getrusage ru_maxrss, everything incl. numba/LLVM): {maxrss:.0f} MiB; "
        f"benchmark wall time {wall:.0f} s"
    )

    result = {
        "isa": isa,
        "isa_requested": args.isa,
        "numba_cpu_name": numba_cpu,
        "timed_on_this_machine": True,
        "statistic": (
            f"engine_ns_per_sample_step* are the best of {rounds} interleaved rounds, *_median "
            "their median; ratios and speed-ups the median over rounds (of the ratios)"
        ),
        "engine_ns_per_sample_step": ns_c,
        "engine_ns_per_sample_step_median": ns_c_med,
        "engine_ns_per_sample_step_inputs": ns_i,
        "engine_ns_per_sample_step_inputs_median": ns_i_med,
        "engine_inputs_vs_main": ratio_i,
        "inputs_case": {"inputs": inp.m, "signals": inp.nsig, "runs": inp.n},
        **split,
        **ratios,
        "noise_iqr_over_median": noise,
        "rounds": rounds,
        "damage_method": chosen,
        "damage_method_table": dict(engine.DAMAGE_METHOD),
        "damage_power_method": method,
        "damage_power_fallback_share": shares,
        "damage_power_fallback_fra4_runs": n_fra,
        "lsim_ns_per_sample_step": ns_a,
        "solve_ivp_ns_per_sample_step": ns_b,
        "solve_ivp_extrapolated_from_runs": n_b,
        "numpy_ns_per_sample_step": ns_np,
        "numpy_runs": n_np,
        "lsim_runs": n_a,
        "lsim_ns_per_sample_step_rounds": ns_lsim_rounds,
        "lsim_runs_per_round": n_lsim,
        "speedup_vs_lsim": ns_lsim_rounds / ns_c_med,
        "speedup_vs_lsim_alone": ns_a / ns_c,
        "speedup_vs_solve_ivp": ns_b / ns_c,
        "speedup_vs_numpy": ns_np / ns_c,
        "cores": cores,
        "threads": threads,
        "runs": batch.n,
        "steps": K,
        "sample_steps": steps_c,
        "track": track.name,
        "cpu": cpu_model(),
        "fma_probe_g_lane_ops_per_s": rate,
        "kernel_vector_bits": vector_bits,
        "kernel_scalar_conversions": scalar_conv,
        "compiled_only": compiled_only,
        "cpu_has_avx512": has_avx512,
        "numba_version": numba.__version__,
        "numpy_version": np.__version__,
        "openblas_coretype": os.environ.get("OPENBLAS_CORETYPE"),
        "openblas_num_threads": os.environ.get("OPENBLAS_NUM_THREADS"),
        "engine_peak_mib_tracemalloc": mem_c,
        "process_peak_rss_mib": maxrss,
        "agreement": {
            "lsim_forces": err_forces_a,
            "lsim_bins": err_bins_a,
            "lsim_peak_force": err_fmax_a,
            "solve_ivp_forces": err_forces_b,
            "solve_ivp_bins": err_bins_b,
            "numpy_bins": err_np,
            "method_vs_station_bins": err_method,
            "lsim_forces_within_1e-9": ok,
        },
        "scaling_runs": scal_runs,
        "scaling_length": scal_len,
        "chunk_ns_per_sample_step": chunk_ns,
        "chunk_runs": n_chunk,
        "chunk_s": chunk_s,
        "chunk_over_engine": chunk_s / stages["engine"],
        "issue26_targets": issue26_targets(ratios, ns_lsim_rounds / ns_c_med, chunk_s, stages),
        "setup_share": setup_share,
        "stage_breakdown": stages,
        "quick": quick,
        "date": _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        "wall_s": wall,
    }
    # the engine at variable speed beside the constant-speed one (issue 22)
    result.update(profile_comparison(256 if quick else 2048, 3 if quick else 5))
    record = json.loads(args.out.read_text()) if args.out.exists() else {}
    by_isa = record.setdefault("by_isa", {})
    if "avx512" not in by_isa and record.get("cpu_has_avx512") and not quick:
        # the run this format replaced (top-level keys): an AVX-512 Xeon's, kept as its section
        old = {
            k: v
            for k, v in record.items()
            if k not in ("by_isa", "targets") and not k.startswith("study")
        }
        old.update(isa="avx512", timed_on_this_machine=False)
        by_isa["avx512"] = old
    for other in by_isa.values():
        if other is not by_isa.get(isa):
            other["timed_on_this_machine"] = False
    by_isa[isa] = result
    record.update(result)  # the latest full run's keys at the top level, as before
    result = record
    args.out.parent.mkdir(parents=True, exist_ok=True)
    tmp = args.out.with_suffix(args.out.suffix + ".tmp")
    tmp.write_text(json.dumps(result, indent=2) + "\n")
    os.replace(tmp, args.out)
    print(f"wrote {args.out.relative_to(ROOT) if args.out.is_relative_to(ROOT) else args.out}")
    return 0 if ok else 1


def limits_profile(track, n_runs, seed=1, acceleration=0.3, braking=0.5):
    """Speed profiles (N, K) m/s of a train leaving a stop at s = 0 on ``track`` with limit
    steps (100, 80, 120, 70 km/h from 0, 25, 45, 75 % of the line), times a per-run speed
    factor in [0.8, 1.05], shaped by traction and braking (a forward and a backward pass on
    v^2, which is linear in s between stations)."""
    rng = np.random.default_rng(seed)
    s = track.station
    frac = s / s[-1]
    lim = np.select([frac < 0.25, frac < 0.45, frac < 0.75], [100.0, 80.0, 120.0], 70.0) * KMH
    out = np.empty((n_runs, s.size))
    ds = track.ds
    for i, f in enumerate(rng.uniform(0.8, 1.05, n_runs)):
        v2 = (f * lim) ** 2
        v2[0] = 0.0
        for k in range(1, s.size):
            v2[k] = min(v2[k], v2[k - 1] + 2 * acceleration * ds)
        for k in range(s.size - 2, -1, -1):
            v2[k] = min(v2[k], v2[k + 1] + 2 * braking * ds)
        out[i] = np.sqrt(v2)
    return out


def profile_comparison(n_runs, rounds, seed=0):
    """The engine at variable speed (``engine_ns_per_sample_step_profile``) beside the
    constant-speed engine on the same runs at their mean speeds, timed interleaved in one
    process: main-line (8 km, ds 0.5 m, cant: 3 inputs), the sloshing cargo, paper layout."""
    from railslosh.simulation import profile as sp

    track = load_track(ROOT / "tracks" / "main-line.yaml", ds=0.5)
    K = track.n_stations
    params, _, expo = design(n_runs, seed)
    prof = limits_profile(track, n_runs)
    plan = SegmentPlan(K, track.ds, LAYOUT, SEGMENT)
    t0 = time.perf_counter()
    bp = prepare_batch(track, params, speed_profile=prof, cargo="sloshing")
    setup_profile = time.perf_counter() - t0
    t0 = time.perf_counter()
    bc = prepare_batch(track, params, speed_kmh=bp.v_kmh, cargo="sloshing")
    setup_constant = time.perf_counter() - t0
    args = (expo, 1.0, plan.bin_of_step, plan.n_bins)
    kw = dict(backend="numba", targets=plan.bin_targets, n_out=plan.n_segments)
    variants = {
        "constant": lambda: sp.stream_batch(bc, *args, **kw),
        "profile": lambda: sp.stream_batch(bp, *args, **kw),
    }
    for fn in variants.values():  # compile or load the cache
        fn()
    ts = interleaved(variants, rounds)
    steps = float(np.sum(bp.profile.grid.n_steps + 1))
    ratio = [p / c for p, c in zip(ts["profile"], ts["constant"], strict=True)]
    ns = {k: 1e9 * np.array(v) / (n_runs * K) for k, v in ts.items()}
    return {
        "engine_ns_per_sample_step_profile": float(ns["profile"].min()),
        "engine_ns_per_sample_step_profile_median": float(np.median(ns["profile"])),
        "engine_ns_per_sample_step_profile_constant": float(ns["constant"].min()),
        "engine_ns_per_sample_step_profile_constant_median": float(np.median(ns["constant"])),
        "engine_ns_per_time_step_profile_median": float(np.median(ts["profile"]) * 1e9 / steps),
        "profile_over_constant": float(np.median(ratio)),
        "profile_case": (
            f"main-line {track.length / 1000:g} km, ds {track.ds} m, {K} stations, {n_runs} runs "
            f"(Table 1, fill_level and liquid_damping varied), sloshing cargo with the cant's roll "
            f"({len(bp.excitation.inputs)} inputs), paper layout; profile: from a stop, limits "
            "100/80/120/70 km/h times a speed factor in [0.8, 1.05], traction 0.3 and braking "
            "0.5 m/s^2 (forward/backward pass); the constant-speed engine on the same runs at "
            f"their mean speeds; {rounds} interleaved rounds (best and median); a sample-step "
            "is one run x one station, a time step one run x one time sample of its grid "
            f"(here {steps / (n_runs * K):.2f} time samples per station); target ratio <= 1.5"
        ),
        "profile_time_samples_per_station": steps / (n_runs * K),
        "profile_setup_s": setup_profile,
        "profile_setup_constant_s": setup_constant,
    }


def profile_main(args):
    """``--profile-only``: the variable-speed measurement alone, merged into the record."""
    import numba

    isa, numba_cpu, _ = target()
    n_runs = 256 if args.quick else 2048
    rounds = 3 if args.quick else 5
    t0 = time.perf_counter()
    res = profile_comparison(n_runs, rounds)
    res.update(
        profile_cpu=cpu_model(),
        profile_isa=isa,
        profile_numba_cpu_name=numba_cpu,
        profile_threads=numba.get_num_threads(),
        profile_load_average=os.getloadavg()[0],
        profile_date=_dt.datetime.now(_dt.UTC).isoformat(timespec="seconds"),
        profile_wall_s=time.perf_counter() - t0,
    )
    for k, v in res.items():
        print(f"{k}: {v}")
    out = QUICK_RESULTS if args.quick else (args.out or RESULTS)
    record = json.loads(out.read_text()) if out.exists() else {}
    record.update(res)
    record.setdefault("by_isa", {}).setdefault(isa, {}).update(res)
    tmp = out.with_suffix(out.suffix + ".tmp")
    tmp.write_text(json.dumps(record, indent=2) + "\n")
    os.replace(tmp, out)
    print(f"wrote {out}")
    return 0


def issue26_targets(ratios, speedup, chunk_s, stages):
    """Issue 26's targets with the measured values, and what bounds each where it is missed."""
    chunk = chunk_s / stages["engine"]
    return {
        "engine_over_no_damage": {
            "value": ratios["engine_over_no_damage"],
            "target": 1.8,
            "met": ratios["engine_over_no_damage"] <= 1.8,
            "bound": "the damage's share of the kernel's lane operations on this vector width "
            "(docs/engine.md, 'The power on AVX2 and AVX-512')",
        },
        "speedup_vs_lsim": {
            "value": speedup,
            "target": 1500,
            "met": speedup >= 1500,
            "bound": "engine_ns_per_sample_step_median (lsim timed in the same rounds)",
        },
        "chunk_over_engine": {
            "value": chunk,
            "target": 1.3,
            "met": chunk <= 1.3,
            "bound": "the set-up (matrix exponentials, parameters: stage_breakdown['setup']), "
            "measures and the Dataset",
        },
    }


def _host_has(feature):
    import llvmlite.binding as ll

    return f"+{feature}" in ll.get_host_cpu_features().flatten()


def compile_probe(isa):
    """The kernels compiled (not run) for another instruction set, in a subprocess: vector
    bits and scalar conversions of their assembly (railslosh.engine.simd)."""
    code = (
        "import json; from railslosh.engine import isa, simd; "
        "print(json.dumps({'isa': isa.target_isa(), 'cpu': isa.target()[1], "
        "'kernel_vector_bits': simd.vector_width(), "
        "'kernel_scalar_conversions': simd.scalar_conversions()}))"
    )
    env = dict(os.environ, NUMBA_CPU_NAME=ISA_CPUS[isa], NUMBA_CPU_FEATURES="")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True)
    if proc.returncode:
        return {"error": proc.stderr.strip().splitlines()[-1:]}
    return json.loads(proc.stdout.strip().splitlines()[-1])


def _take(d, n):
    params, speed, expo = d
    return {k: v[:n] for k, v in params.items()}, speed[:n], expo[:n]


def chunked(track, n_runs, chunk):
    """A study of n_runs in chunks (set-up + stream per chunk, per-run summaries kept):
    (engine seconds, total seconds, peak MiB by tracemalloc)."""
    params, speed, expo = design(n_runs, seed=2)
    eng = 0.0
    total = np.empty((n_runs, 2))
    tracemalloc.start()
    tracemalloc.reset_peak()
    t0 = time.perf_counter()
    for lo in range(0, n_runs, chunk):
        hi = min(lo + chunk, n_runs)
        b = Batch(track, {k: v[lo:hi] for k, v in params.items()}, speed[lo:hi], expo[lo:hi])
        t1 = time.perf_counter()
        bins, fmax, _ = b.stream("numba")
        eng += time.perf_counter() - t1
        total[lo:hi] = bins.sum(axis=-1)
        del b, bins
    tot = time.perf_counter() - t0
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return eng, tot, peak / 2**20


def chunk_stages(track, params, speed, expo, repeat=5):
    """A whole study chunk (``railslosh.study.design.runner.run_chunk``: set-up, engine, segment
    sums, measures of the sloshing and both reference cargoes, the Dataset) timed by stage
    with wrappers around the stage functions; the repetition with the shortest total.

    Returns (total seconds, {setup, engine, segments, measures, other} seconds)."""
    import dataclasses

    import xarray as xr
    from railslosh.damage import batch as dbatch
    from railslosh.quantities import outputs
    from railslosh.study.design.runner import run_chunk

    n = speed.size
    samples = xr.Dataset(
        {
            **{k: ("run", v) for k, v in params.items()},
            "speed_kmh": ("run", speed),
            "damage_exponent": ("run", expo),
        },
        coords={"run": np.arange(n)},
    )
    spent = {}

    def timed_stage(stage, fn):
        def wrapper(*a, **k):
            t0 = time.perf_counter()
            try:
                return fn(*a, **k)
            finally:
                spent[stage] = spent.get(stage, 0.0) + time.perf_counter() - t0

        return wrapper

    saved = (
        dbatch.prepare_batch,
        dbatch.stream,
        dict(outputs.OUTPUTS),
    )
    dbatch.prepare_batch = timed_stage("setup", saved[0])
    dbatch.stream = timed_stage("engine", saved[1])
    for name, spec in saved[2].items():  # every measure, the sloshing cargo's and the
        if spec.kind == "measure":  # references' (computed when a comparison asks)
            outputs.OUTPUTS[name] = dataclasses.replace(
                spec, compute=timed_stage("measures", spec.compute)
            )
    try:
        run_chunk(track, samples, 0, min(n, 64))  # warm-up (compiled kernel, caches)
        best = None
        for _ in range(repeat):
            spent.clear()
            t0 = time.perf_counter()
            run_chunk(track, samples, 0, n)
            total = time.perf_counter() - t0
            if best is None or total < best[0]:
                best = (total, dict(spent))
    finally:
        dbatch.prepare_batch, dbatch.stream = saved[:2]
        outputs.OUTPUTS.clear()
        outputs.OUTPUTS.update(saved[2])
    total, spent = best
    # (the segment sums are in the engine's kernel since 2026-12-15: no pass of their own, the
    # key kept for comparison with the earlier results)
    stages = {k: spent.get(k, 0.0) for k in ("setup", "engine", "segments", "measures")}
    stages["other"] = total - sum(stages.values())
    return total, stages


if __name__ == "__main__":
    sys.exit(main())
