"""The Sobol analysis of all outputs and resamples at once equals SALib's, output by output.

The reference is ``SALib.analyze.sobol.analyze`` itself, called as the analysis called it
before it was vectorised: one output at a time, the bootstrap seeded with
``np.random.default_rng(seed)``."""

import warnings

import numpy as np
import pytest
from railslosh.study.methods import estimators as est
from railslosh.study.methods import sobol
from SALib.analyze import sobol as salib_sobol
from SALib.sample import sobol as salib_sample
from SALib.test_functions import Ishigami

KEYS = ("S1", "ST", "S1_conf", "ST_conf")


def salib(prob, y, seed, R, conf_level=0.95):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return salib_sobol.analyze(
            prob,
            y,
            calc_second_order=False,
            num_resamples=R,
            conf_level=conf_level,
            print_to_console=False,
            seed=np.random.default_rng(seed),
        )


def outputs(n, seed=3):
    prob = {"num_vars": 3, "names": ["x1", "x2", "x3"], "bounds": [[-np.pi, np.pi]] * 3}
    X = salib_sample.sample(prob, n, calc_second_order=False, seed=seed)
    rng = np.random.default_rng(1)
    Y = np.column_stack(
        [
            Ishigami.evaluate(X),
            np.log(Ishigami.evaluate(X) + 20.0),
            X[:, 0] ** 2 + rng.normal(size=len(X)),
            np.exp(X[:, 1]) + 0.3 * X[:, 2] * X[:, 0],
            1e6 + 1e-3 * X[:, 1],  # large mean, small spread
        ]
    )
    return prob, X, Y


def assert_equal_to_salib(got, prob, Y, seed, R, conf_level=0.95):
    for k in range(Y.shape[1]):
        ref = salib(prob, Y[:, k], seed, R, conf_level)
        for key in KEYS:
            np.testing.assert_allclose(got[key][k], ref[key], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", [1, 0, 20261212])
def test_all_outputs_at_once_equal_salib_on_ishigami(seed):
    prob, _, Y = outputs(2048)
    got = sobol.indices_of_columns(prob, Y, num_resamples=200, conf_level=0.9, seed=seed)
    assert_equal_to_salib(got, prob, Y, seed, 200, 0.9)
    S1, ST = got["S1"][0], got["ST"][0]  # and it is Ishigami's
    np.testing.assert_allclose(S1, [0.3139, 0.4424, 0.0], atol=0.05)
    np.testing.assert_allclose(ST, [0.5576, 0.4424, 0.2437], atol=0.05)


@pytest.mark.parametrize("n", [2, 4, 8])
def test_tiny_prefixes_equal_salib(n):
    """Few base samples: resamples of a few rows, whose variance is far below their mean
    (the one-pass variance of the bootstrap would lose digits there)."""
    prob, _, Y = outputs(64)
    Y = Y[: n * 5]
    got = sobol.indices_of_columns(prob, Y, num_resamples=100, seed=7)
    assert_equal_to_salib(got, prob, Y, 7, 100)


def test_constant_outputs_are_zero_as_before():
    prob, X, Y = outputs(64)
    Y = np.column_stack([Y[:, 0], np.full(len(Y), 2.5), 3.0 + 1e-16 * X[:, 0]])
    assert est.zero_variance(Y).tolist() == [False, True, True] and np.var(Y[:, 2]) > 0
    got = sobol.indices_of_columns(prob, Y, num_resamples=50, seed=3)
    for key in KEYS:
        np.testing.assert_array_equal(got[key][1], 0.0)  # np.var == 0: zeros, as before
        ref = sobol.indices(prob, Y[:, 2], second_order=False, num_resamples=50, seed=3)
        np.testing.assert_array_equal(got[key][2], ref[key])  # rounding noise: SALib's own
    assert_equal_to_salib({k: v[:1] for k, v in got.items()}, prob, Y[:, :1], 3, 50)


def test_analyse_equals_salib_output_by_output_and_prefix_by_prefix():
    prob, X, Y = outputs(256)
    names = [f"y{k}" for k in range(Y.shape[1])]
    analysis = {"num_resamples": 120, "convergence_resamples": 30, "conf_level": 0.95, "seed": 4}
    ys = dict(zip(names, Y.T, strict=True))
    data, coords, _ = sobol.analyse(prob, X, ys, names, 256, False, analysis)
    prefixes = coords["base_samples"][1]
    assert list(prefixes) == [32, 64, 128, 256]
    for k in range(Y.shape[1]):
        full = salib(prob, Y[:, k], 4, 120)
        for key in KEYS:
            np.testing.assert_allclose(data[key][1][k], full[key], rtol=1e-12, atol=1e-12)
        for j, nb in enumerate(prefixes):
            ref = full if nb == 256 else salib(prob, Y[: nb * 5, k], 4, 30)
            for key in KEYS:
                got = data[f"{key}_convergence"][1][k, j]
                np.testing.assert_allclose(got, ref[key], rtol=1e-12, atol=1e-12)
