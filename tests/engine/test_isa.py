"""The engine on another instruction set than the host's: the power and the engine compiled for
AVX2 (``NUMBA_CPU_NAME=haswell``, which every x86-64 machine with AVX2 runs) and for the native
target, each in a subprocess (numba reads its target once, at import), against the per-station
reference: numpy's ** on the power, the numpy fallback on the damage sums (within the 1e-13 of
the damage by periods, docs/engine.md), and the forces of the two targets within a few units of
rounding of each other.  The AVX-512 build is compiled (not run) where the host lacks it, and its
assembly checked as the AVX2 build's: every kernel loop on packed registers, the power's
included."""

from __future__ import annotations

import json
import os
import platform
import subprocess
import sys

import numpy as np
import pytest
from railslosh.engine import backend

pytestmark = [
    pytest.mark.skipif(not backend.numba_available(), reason="numba not installed"),
    pytest.mark.skipif(platform.machine() not in ("x86_64", "AMD64"), reason="x86-64 targets"),
]

AVX2 = {"NUMBA_CPU_NAME": "haswell", "NUMBA_CPU_FEATURES": ""}
AVX512 = {"NUMBA_CPU_NAME": "skylake-avx512", "NUMBA_CPU_FEATURES": ""}
POWER_BOUND = 1e-15  # the power against numpy's ** (docs/engine.md)
DAMAGE_BOUND = 1e-13  # the damage sums against the per-station reference (docs/engine.md)

# run in the subprocess: the isa, the power on a grid, the engine's bins and extremes by both
# methods on a small batch (the tests' curved track, 2 inputs of the FRA class 4 irregularities
# and the lateral acceleration alone), written to the .npz named by argv[1]
_SCRIPT = r"""
import json, sys
import numpy as np
from railslosh.engine import isa, power, simd
from railslosh.engine import stream as engine
from railslosh.simulation.setup import prepare_batch

out = {"isa": isa.target_isa(), "bits": simd.vector_width(), "scalar": simd.scalar_conversions()}
rng = np.random.default_rng(0)
x = np.r_[0.0, 10.0 ** rng.uniform(2.0, 7.0, 4000)]
n = rng.uniform(1.0, 10.0, x.size)
arrays = {"x": x, "n": n, "pow": power.power(x, n, backend="numba")}
ds = 0.5
s = np.cumsum([0, 60, 40, 120, 40, 40, 120, 40, 60.0])
station = np.arange(0.0, s[-1] + ds / 2, ds)
kappa = np.interp(station, s, np.array([0, 0, 1, 1, 0, 0, -1, -1, 0]) / 300.0)
params = {"fill_level": np.linspace(0.2, 0.9, 70), "liquid_damping": np.linspace(1e3, 1e4, 70)}
expo = np.linspace(3.0, 4.0, 70)
bos = np.where(station > 20.0, (station // 50.0).astype(np.int64), -1)
for irr in (None, {"spectrum": "fra", "class": 4, "band": [3, 150], "seed": 7}):
    bt = prepare_batch((station, kappa, 0.05 * np.abs(kappa) * 300.0), params,
                       speed_kmh=np.linspace(30.0, 100.0, 70), irregularity=irr)
    tag = "smooth" if irr is None else "irregular"
    for method in ("station", "local", "auto"):
        info = {}
        b, fmax, fmin = engine.stream(bt.system, bt.disc, bt.x0, bt.excitation, expo, 0.25,
                                      bos, int(bos.max()) + 1, backend="numba", power=method,
                                      info=info)
        arrays[f"{tag}_{method}_bins"] = b
        arrays[f"{tag}_{method}_fmax"] = fmax
        arrays[f"{tag}_{method}_fmin"] = fmin
        out[f"{tag}_{method}"] = info["damage_power"]
    ref = engine.stream(bt.system, bt.disc, bt.x0, bt.excitation, expo, 0.25, bos,
                        int(bos.max()) + 1, backend="numpy")
    arrays[f"{tag}_ref_bins"], arrays[f"{tag}_ref_fmax"], arrays[f"{tag}_ref_fmin"] = ref
np.savez(sys.argv[1], **arrays)
print(json.dumps(out))
"""


def _run(tmp_path, env_extra, name):
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CPU")}
    env.update(env_extra)
    path = tmp_path / f"{name}.npz"
    proc = subprocess.run(
        [sys.executable, "-c", _SCRIPT, str(path)],
        env=env,
        capture_output=True,
        text=True,
        timeout=900,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout.strip().splitlines()[-1]), dict(np.load(path))


@pytest.fixture(scope="module")
def builds(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("isa")
    return {"avx2": _run(tmp, AVX2, "avx2"), "native": _run(tmp, {}, "native")}


def _host_has_avx2():
    import llvmlite.binding as ll

    f = ll.get_host_cpu_features().flatten()
    return "+avx2" in f and "+fma" in f


@pytest.mark.slow  # builds the kernels for two targets in subprocesses
@pytest.mark.parametrize("build", ["avx2", "native"])
def test_power_and_damage_on_each_target(builds, build):
    if build == "avx2" and not _host_has_avx2():
        pytest.skip("the host cannot run AVX2 code")
    info, a = builds[build]
    if build == "avx2":
        assert info["isa"] == "avx2" and info["bits"] == 256
    assert info["scalar"] == {"block": 0, "block_u": 0}, "a kernel loop runs (partly) scalar"
    x, n = a["x"], a["n"]
    with np.errstate(divide="ignore"):
        ref = x**n
    assert a["pow"][0] == 0.0
    np.testing.assert_allclose(a["pow"][1:], ref[1:], rtol=POWER_BOUND, atol=0)
    for tag in ("smooth", "irregular"):
        for method in ("station", "local", "auto"):
            bins = a[f"{tag}_{method}_bins"]
            np.testing.assert_allclose(bins, a[f"{tag}_ref_bins"], rtol=DAMAGE_BOUND, atol=0)
            for ext in ("fmax", "fmin"):  # the same recursion as the numpy fallback's
                np.testing.assert_allclose(
                    a[f"{tag}_{method}_{ext}"], a[f"{tag}_ref_{ext}"], rtol=4 * 2.0**-52, atol=0
                )
        assert info[f"{tag}_station"] == "station" and info[f"{tag}_local"] == "local"


@pytest.mark.slow  # builds the kernels for two targets in subprocesses
def test_forces_of_the_two_targets_agree_to_rounding(builds):
    """The recursion has no fused multiply-add, so the two builds' extremes agree to the last
    bit in practice; asserted to 4 units of rounding (two compilations may contract
    differently)."""
    if not _host_has_avx2():
        pytest.skip("the host cannot run AVX2 code")
    (_, a2), (_, an) = builds["avx2"], builds["native"]
    for tag in ("smooth", "irregular"):
        for ext in ("fmax", "fmin"):
            np.testing.assert_allclose(
                a2[f"{tag}_station_{ext}"], an[f"{tag}_station_{ext}"], rtol=4 * 2.0**-52, atol=0
            )
        np.testing.assert_allclose(
            a2[f"{tag}_station_bins"], an[f"{tag}_station_bins"], rtol=DAMAGE_BOUND, atol=0
        )


@pytest.mark.slow  # compiles the kernels for skylake-avx512
def test_avx512_build_is_packed(tmp_path):
    """Compiled for skylake-avx512 (run only where the host has it): 512-bit vectors, the power's
    exponent by the packed int64 conversion (vcvtqq2pd), no scalar conversion in any loop."""
    code = (
        "import json; from railslosh.engine import isa, simd; "
        "asm = simd.kernel_asm(); "
        "print(json.dumps({'isa': isa.target_isa(), 'bits': simd.vector_width(), "
        "'scalar': simd.scalar_conversions(), "
        "'cvtqq2pd': all('vcvtqq2pd' in a for a in asm.values())}))"
    )
    env = {k: v for k, v in os.environ.items() if not k.startswith("NUMBA_CPU")}
    env.update(AVX512)
    proc = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    info = json.loads(proc.stdout.strip().splitlines()[-1])
    assert info == {
        "isa": "avx512",
        "bits": 512,
        "scalar": {"block": 0, "block_u": 0},
        "cvtqq2pd": True,
    }


def test_target_isa_from_numba_settings():
    """The instruction set read from numba's target: explicit features first, else the
    features LLVM implies for the named CPU."""
    from railslosh.engine import isa

    assert isa._from_features("+avx,+avx2,+fma,-avx512f,-avx512dq") == "avx2"
    assert isa._from_features("+avx2,+fma,+avx512f,+avx512dq") == "avx512"
    assert isa._from_features("+avx2,+fma,+avx512f,-avx512dq") == "avx2"  # no DQ: int64 cvt
    assert isa._from_features("+sse4.2,-avx2") == "other"
    assert "haswell" in isa._AVX2_CPUS and "skylake-avx512" in isa._AVX512_CPUS
    assert isa.target_isa() in isa.ISAS


def test_damage_method_table():
    """power="auto": a power per station on every instruction set (docs/engine.md, "Which
    method": by periods, faster on AVX2, makes a run's damage depend on its block's other
    runs); the numpy fallback always has a power per station."""
    from railslosh.engine import stream as engine

    assert engine.damage_method("avx2") == "station"
    assert engine.damage_method("avx512") == "station"
    assert engine.damage_method("other") == "station"
    assert set(engine.DAMAGE_METHOD.values()) <= set(engine.POWERS) - {"auto"}
