"""Irregular-track scenarios beside their smooth tracks: how much the liquid matters.

A study may run one track file twice, smooth and with track irregularities (a scenario entry
of ``tracks``, :mod:`railslosh.study.config.tracks`, whose ``scenario_pairs`` finds the pairs).
:func:`side_by_side` tabulates, for each pair and output, a parameter's indices (the liquid
damping's by default) on the smooth and on the irregular track, with the share of the
variance that the irregularities' own factors (the realisation, the amplitude) take on the
irregular one; :func:`plot_side_by_side` draws the same as bars.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from railslosh.io.markdown import md_table

#: the parameter whose indices are compared (the liquid's; the paper's question)
PARAMETER = "liquid_damping"
#: the irregularity factors, with what their index means
FACTOR_MEANING = {
    "irregularity_seed": "realisation",
    "irregularity_scale": "amplitude",
    "irregularity_class": "track class",
}


def irregularity_label(irr: Mapping) -> str:
    """'ERRI B176 low disturbance, band 3-150 m' for an irregularity spec."""
    from railslosh.excitation.irregularity.spectra import spectrum

    level = irr.get("class", irr.get("level"))
    lo, hi = irr["band"]
    if level is not None:
        what = spectrum(irr["spectrum"], level).label
    else:  # the class is a factor of the design
        what = f"{irr['spectrum'].upper()} spectra, class sampled (irregularity_class)"
    return f"{what}, band {lo:g}-{hi:g} m"


def _cell(ind: xr.Dataset, output: str, parameter: str, key: str) -> str:
    if parameter not in ind["parameter"].values or output not in ind["output"].values:
        return "–"
    v = float(ind[key].sel(output=output, parameter=parameter))
    c = float(ind[f"{key}_conf"].sel(output=output, parameter=parameter))
    return "n/a" if not np.isfinite(v) else f"{v:.3f} ± {c:.3f}"


def side_by_side(
    pair_list, indices: Mapping[str, xr.Dataset], labels: Mapping[str, str] | None = None,
    parameter: str = PARAMETER,
) -> list[str]:  # fmt: skip
    """Markdown lines: per pair, a table with one row per output (Sobol indices only)."""
    if not pair_list or "ST" not in indices[pair_list[0][1]]:
        return []
    lines = []
    for smooth, rough in pair_list:
        a, b = indices[smooth], indices[rough]
        factors = [f for f in FACTOR_MEANING if f in b["parameter"].values]
        label = (labels or {}).get(rough, rough)
        lines += [
            f"**`{smooth}`: smooth, and `{rough}` ({label})**",
            "",
        ]
        head = ["output", "ST smooth", "ST irregular", "S1 smooth", "S1 irregular"]
        head += [f"ST {FACTOR_MEANING[f]}" for f in factors]
        body = [
            [
                out,
                _cell(a, out, parameter, "ST"),
                _cell(b, out, parameter, "ST"),
                _cell(a, out, parameter, "S1"),
                _cell(b, out, parameter, "S1"),
                *(_cell(b, out, f, "ST") for f in factors),
            ]
            for out in [str(o) for o in b["output"].values]
        ]
        lines += [*md_table(head, body).splitlines(), ""]
    return lines


def plot_side_by_side(pair_list, indices: Mapping[str, xr.Dataset], path, parameter=PARAMETER):
    """Bars of ``parameter``'s ST (95 % CI) for every output: smooth beside irregular, one
    panel per pair."""
    from railslosh.io.figures import pyplot, save_figure

    plt = pyplot()
    n = len(pair_list)
    fig, axes = plt.subplots(
        1, n, figsize=(4.6 * n, 3.8), squeeze=False, sharey=True, layout="constrained"
    )
    for ax, (smooth, rough) in zip(axes.flat, pair_list, strict=True):
        outs = [str(o) for o in indices[rough]["output"].values]
        x = np.arange(len(outs))
        for shift, name, what in ((-0.2, smooth, "smooth"), (0.2, rough, "irregular")):
            ind = indices[name].reindex(output=outs)  # NaN for an output it lacks
            st, ci = (ind[k].sel(parameter=parameter).values for k in ("ST", "ST_conf"))
            ax.bar(x + shift, st, 0.4, yerr=ci, capsize=3, label=f"{what} ({name})")
        ax.set_xticks(x, [o.replace("_", " ") for o in outs], fontsize=7, rotation=35, ha="right")
        ax.set_title(smooth, fontsize=9)
        ax.set_ylabel(f"ST of {parameter} [-]")
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(f"How much the liquid matters: ST of {parameter}, smooth and irregular track")
    save_figure(fig, path)
