"""Adding things is one file and one registry entry each (docs/architecture.md): a copy of the
package gets a toy track format, a toy excitation channel and a toy sensitivity method --
each one new module and one line in its registry, nothing else -- and a tiny study run by
Snakemake on that copy reads the toy track, feels the toy channel and is analysed by the toy
method, end to end."""

import os
import shutil
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr
import yaml
from conftest import ROOT

pytestmark = pytest.mark.slow

TOY_FORMAT = '''\
"""Toy track format: a text file of 'length_m radius_m' (one line): a straight of 100 m,
then an arc of that radius to the end; no cant."""

import numpy as np

from railslosh.track.geometry import track_from_arrays


def read(path, *, ds, **_):
    length, radius = (float(v) for v in path.read_text().split())
    s = np.arange(0.0, length + ds / 2, ds)
    k = np.where(s < 100.0, 0.0, 1.0 / radius)
    return track_from_arrays(s, k, name=path.stem, ds=ds)
'''

TOY_CHANNEL = '''\
"""Toy excitation channel: a steady side wind, a lateral acceleration of 0.3 m/s^2 on every
station (one signal of ones, one gain per run)."""

import numpy as np

NAME = "toywind"
INPUTS = ("lateral_acceleration",)
SIGNALS = ("toy_ones",)
WIND = 0.3  # m/s^2


def signals(track):
    return {"toy_ones": np.ones(np.asarray(track.curvature).size)}


def gains(p, v):
    return {("lateral_acceleration", "toy_ones"): np.full(np.shape(v), WIND)}
'''

TOY_METHOD = '''\
"""Toy sensitivity method: plain Monte Carlo, the indices the squared correlation of each
parameter with the output."""

from typing import TYPE_CHECKING

from railslosh.errors import StudyError

if TYPE_CHECKING:
    import numpy as np

NAME = "toy"
TITLE = "squared correlations (toy)"
NESTED = False
REPORTED = (("r2", "r2_conf"),)


def check(sampling):
    if int(sampling["n"]) < 8:
        raise StudyError("sampling.n: the toy method needs at least 8 runs")


def runs_per_base(d, sampling):
    return 1


def covering_n(rows, per_base):
    return None


def n_runs(prob, sampling):
    return int(sampling["n"])


def sample(prob, sampling) -> "np.ndarray":
    import numpy as np

    rng = np.random.default_rng(int(sampling.get("seed", 0)))
    lo, hi = np.array(prob["bounds"], dtype=float).T
    return lo + (hi - lo) * rng.random((int(sampling["n"]), prob["num_vars"]))


def analyse(prob, X, ys, names, n_base, second_order, analysis):
    import numpy as np

    r2 = np.array([[np.corrcoef(X[:, j], ys[n])[0, 1] ** 2 for j in range(X.shape[1])]
                   for n in names])
    conf = np.zeros_like(r2)
    data = {
        "r2": (("output", "parameter"), r2, {"long_name": "squared correlation", "units": "1"}),
        "r2_conf": (("output", "parameter"), conf, {"long_name": "no CI", "units": "1"}),
    }
    return data, {}, {"num_resamples": 0, "conf_level": 0.0, "seed": 0}
'''


def _register(path, anchor, line):
    """Insert ``line`` after the first line of ``path`` that contains ``anchor``."""
    text = path.read_text().splitlines(keepends=True)
    i = next(k for k, t in enumerate(text) if anchor in t)
    text.insert(i + 1, line)
    path.write_text("".join(text))


@pytest.fixture(scope="module")
def extended(tmp_path_factory):
    """A copy of the repository's package and workflow with the three toys registered."""
    root = tmp_path_factory.mktemp("extended")
    ignore = shutil.ignore_patterns("__pycache__", "*.egg-info")
    for part in ("model", "workflow", "profiles"):
        shutil.copytree(ROOT / part, root / part, ignore=ignore)
    shutil.copy(ROOT / "Snakefile", root / "Snakefile")
    pkg = root / "model" / "railslosh"
    # the track format: one module, one Format entry
    (pkg / "track" / "toyformat.py").write_text(TOY_FORMAT)
    _register(
        pkg / "track" / "formats.py",
        "    for f in (",
        '        Format("toy", (".toy",), ".toy (toy)", "railslosh.track.toyformat:read"),\n',
    )
    # the excitation channel: one module, one CHANNELS entry (and its import)
    (pkg / "excitation" / "toywind.py").write_text(TOY_CHANNEL)
    init = pkg / "excitation" / "__init__.py"
    init.write_text(
        init.read_text().replace(
            "CHANNELS = {",
            "from railslosh.excitation import toywind\n\nCHANNELS = {\n    toywind.NAME: toywind,",
        )
    )
    # the method: one module, one METHODS entry (and its import)
    methods = pkg / "study" / "methods" / "__init__.py"
    (methods.parent / "toy.py").write_text(TOY_METHOD)
    methods.write_text(
        methods.read_text()
        .replace(
            "from railslosh.study.methods import morris, sobol",
            "from railslosh.study.methods import morris, sobol, toy",
        )
        .replace(
            "METHODS = {sobol.NAME: sobol, morris.NAME: morris}",
            "METHODS = {sobol.NAME: sobol, morris.NAME: morris, toy.NAME: toy}",
        )
    )
    return root


def _env(root):
    return {**os.environ, "PYTHONPATH": str(root / "model")}


def test_the_toys_reach_a_tiny_study_end_to_end(extended, tmp_path):
    wd = tmp_path / "study"
    wd.mkdir()
    (wd / "curve.toy").write_text("600 300\n")
    cfg = {
        "study": "toys",
        "tracks": ["curve.toy"],
        "parameters": {
            "fill_level": {"distribution": "uniform", "low": 0.3, "high": 0.9},
            "speed_kmh": {"distribution": "uniform", "low": 30, "high": 60},
        },
        "sampling": {"method": "toy", "n": 16, "seed": 3},
        "model": {"channels": ["toywind"]},
        "outputs": [{"quantity": "peak_force"}, {"quantity": "damage_index"}],
        "chunk_size": 16,
        "paper": {"enabled": False},
    }
    (wd / "toys.yaml").write_text(yaml.safe_dump(cfg))
    proc = subprocess.run(
        [sys.executable, "-m", "snakemake", "-s", str(extended / "Snakefile"), "--cores", "2",
         "--configfile", "toys.yaml"],
        cwd=wd, env=_env(extended), capture_output=True, text=True, timeout=900,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-4000:]
    res = wd / "results" / "toys" / "curve"
    with xr.open_dataset(res / "runs.nc") as runs:
        runs = runs.load()
    with xr.open_dataset(res / "indices.nc") as ind:
        ind = ind.load()
    # the toy format: the track is the file's (600 m, R 300 m after 100 m)
    with xr.open_dataset(res / "track.nc") as trk:
        k = trk["curvature"].values
        s = trk["station"].values
        assert s[-1] == pytest.approx(600.0) and k[s > 101].min() == pytest.approx(1 / 300)
    # the toy method: its design (16 runs of plain Monte Carlo) and its indices, computed
    # here from the runs: squared correlations
    assert runs.sizes["run"] == 16 and ind.attrs["method"] == "toy"
    y = runs["peak_force"].sel(rail="right").values
    want = np.corrcoef(runs["speed_kmh"].values, y)[0, 1] ** 2
    got = float(ind["r2"].sel(output="peak_force_right", parameter="speed_kmh"))
    assert got == pytest.approx(want, rel=1e-12)
    report = (wd / "reports" / "toys.md").read_text()
    assert "squared correlations (toy)" in report and "r2 speed_kmh" in report
    # the toy channel: the study's forces are those of the library with the channel, and
    # differ from those without it
    code = textwrap.dedent(
        """
        import sys, numpy as np, xarray as xr
        from railslosh.damage.batch import damage_batch
        from railslosh.track.readers import load_track
        runs = xr.open_dataset(sys.argv[1])
        trk = load_track(sys.argv[2])
        p = {"fill_level": runs["fill_level"].values}
        v = runs["speed_kmh"].values
        kw = dict(speed_kmh=v, exponent=3.5, layout="paper", profile=False)
        a = damage_batch(trk, p, channels=("toywind",), **kw)["peak_force"].values
        b = damage_batch(trk, p, **kw)["peak_force"].values
        np.save(sys.argv[3], np.stack([a, b]))
        """
    )
    out = tmp_path / "forces.npy"
    proc = subprocess.run(
        [sys.executable, "-c", code, str(res / "runs.nc"), str(wd / "curve.toy"), str(out)],
        env=_env(extended), capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert proc.returncode == 0, proc.stderr[-3000:]
    with_wind, without = np.load(out)
    np.testing.assert_allclose(runs["peak_force"].values, with_wind, rtol=1e-12)
    assert np.max(np.abs(with_wind - without) / np.abs(without)) > 0.01
