"""Figures of a sensitivity study: indices, convergence, scatter, damage profiles, the
speed profile along the line."""

from __future__ import annotations

import numpy as np
import xarray as xr

from railslosh.io.figures import pyplot, save_figure
from railslosh.study.design.outputs import output_values
from railslosh.study.methods import method_of_indices
from railslosh.study.report.labels import output_label, parameter_label, parameter_name


def label(name: str) -> str:
    """The axis label of a sampled parameter (registry name, symbol and unit)."""
    return parameter_label(name)


def tick_name(name: str, width: int = 10) -> str:
    """A parameter's short name wrapped for a tick label."""
    import textwrap

    return "\n".join(textwrap.wrap(parameter_name(name), width, break_long_words=False))


def legend_below(fig, handles, labels, ncol: int = 4, **kw):
    """One legend for the figure, below all panels (never over data)."""
    return fig.legend(
        handles, labels, loc="outside lower center", ncol=min(ncol, len(labels)), **kw
    )


def _grid(plt, n_panels: int, **share):
    """A figure with one panel per output, at most three per row."""
    ncol = min(3, n_panels)
    nrow = int(np.ceil(n_panels / ncol))
    return plt.subplots(
        nrow, ncol, figsize=(4.2 * ncol, 3.4 * nrow), squeeze=False, layout="constrained", **share
    )


#: legend and axis labels of the methods' indices (others: their variable names)
INDEX_LABELS = {"S1": "S1 (first order)", "ST": "ST (total)", "mu_star": "mu* (Morris)"}
INDEX_AXIS = {"ST": "Sobol index [-]", "mu_star": "Morris mu* [output unit]"}


def plot_indices(ind: xr.Dataset, path, title: str = "") -> None:
    plt = pyplot()
    outputs = list(ind["output"].values)
    params = list(ind["parameter"].values)
    fig, axes = _grid(plt, len(outputs), sharey=True)
    x = np.arange(len(params))
    for ax, out in zip(axes.flat, outputs, strict=False):
        sel = ind.sel(output=out)
        pairs = method_of_indices(ind).REPORTED
        width = 0.8 / len(pairs)
        for k, (key, conf) in enumerate(pairs):
            ax.bar(
                x + (k - (len(pairs) - 1) / 2) * width,
                sel[key],
                width,
                yerr=sel[conf],
                capsize=3,
                label=INDEX_LABELS.get(key, key),
            )
        ax.set_ylabel(INDEX_AXIS.get(pairs[-1][0], "index [-]"))
        ax.set_xticks(x, [tick_name(p) for p in params], fontsize=7)
        ax.set_title(output_label(out), fontsize=9)
        ax.axhline(0, color="k", lw=0.5)
        ax.grid(axis="y", alpha=0.3)
    for ax in axes.flat[len(outputs) :]:
        ax.set_visible(False)
    legend_below(fig, *axes.flat[0].get_legend_handles_labels(), fontsize=8)
    fig.suptitle(
        title or f"Sensitivity indices, track {ind.attrs.get('track', '')} (95 % bootstrap CI)"
    )
    save_figure(fig, path)


def plot_convergence(ind: xr.Dataset, path, title: str = "") -> None:
    plt = pyplot()
    if "ST_convergence" not in ind:
        plot_message("convergence needs a Sobol design", path)
        return
    outputs = list(ind["output"].values)
    fig, axes = _grid(plt, len(outputs), sharex=True)
    nb = ind["base_samples"].values
    for ax, out in zip(axes.flat, outputs, strict=False):
        sel = ind.sel(output=out)
        for j, p in enumerate(ind["parameter"].values):
            (line,) = ax.plot(
                nb, sel["ST_convergence"].isel(parameter=j), "o-", label=parameter_name(p)
            )
            ax.fill_between(
                nb,
                sel["ST_convergence"].isel(parameter=j)
                - sel["ST_conf_convergence"].isel(parameter=j),
                sel["ST_convergence"].isel(parameter=j)
                + sel["ST_conf_convergence"].isel(parameter=j),
                color=line.get_color(),
                alpha=0.15,
            )
            ax.plot(
                nb,
                sel["S1_convergence"].isel(parameter=j),
                "x--",
                color=line.get_color(),
                alpha=0.7,
            )
        ax.set_xscale("log", base=2)
        ax.set_xlabel("base samples N [-]")
        ax.set_ylabel("index [-] (o ST, x S1)")
        ax.set_title(output_label(out), fontsize=9)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(outputs) :]:
        ax.set_visible(False)
    legend_below(fig, *axes.flat[0].get_legend_handles_labels(), fontsize=8)
    fig.suptitle(
        title
        or f"Convergence of the indices with the design size, track {ind.attrs.get('track', '')}"
    )
    save_figure(fig, path)


def plot_scatter(runs: xr.Dataset, params: list[str], spec: dict, path, title: str = "") -> None:
    plt = pyplot()
    y = output_values(runs, spec)
    ok = np.isfinite(y)
    fig, axes = plt.subplots(
        1,
        len(params),
        figsize=(3.0 * len(params), 3.0),
        sharey=True,
        squeeze=False,
        layout="constrained",
    )
    for ax, p in zip(axes.flat, params, strict=True):
        ax.scatter(runs[p].values[ok], y[ok], s=2, alpha=0.3, rasterized=True)
        ax.set_xlabel(label(p))
        ax.grid(alpha=0.3)
    axes.flat[0].set_ylabel(output_label(spec))
    if (
        spec.get("transform", "none") == "none"
        and np.nanmin(y) > 0
        and np.nanmax(y) / np.nanmin(y) > 20
    ):
        axes.flat[0].set_yscale("log")
    fig.suptitle(
        title
        or f"{output_label(spec, unit=False)}, against each parameter, "
        f"track {runs.attrs.get('track', '')}"
    )
    save_figure(fig, path)


def plot_profiles(runs: xr.Dataset, path, rail: str = "right", title: str = "") -> None:
    """Damage profile along the track for the runs with the highest and lowest hot-spot ratio."""
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.5), layout="constrained")
    if "damage_profile" not in runs:
        ax.text(
            0.5, 0.5, "damage profiles were not stored (model.store_profiles: false)", ha="center"
        )
        ax.set_axis_off()
        save_figure(fig, path)
        return
    hsr = runs["hot_spot_ratio"].sel(rail=rail).values
    ok = np.isfinite(hsr)
    idx = np.flatnonzero(ok)
    hi, lo = idx[np.argmax(hsr[ok])], idx[np.argmin(hsr[ok])]
    x = runs["segment_centre"].values
    for i, style in ((hi, "-"), (lo, "--")):
        prof = runs["damage_profile"].sel(rail=rail).isel(run=i).values
        static = prof.sum() / runs["damage_index"].sel(rail=rail).isel(run=i).values / prof.size
        desc = ", ".join(
            f"{parameter_name(p)} {float(runs[p].isel(run=i)):.4g}"
            for p in ("fill_level", "speed_kmh", "damage_exponent")
            if p in runs
        )
        ax.plot(
            x,
            prof / static,
            style,
            lw=1,
            label=f"run {int(runs['run'][i])}: max/min segment damage {hsr[i]:.3g} ({desc})",
        )
    ax.set_yscale("log")
    from matplotlib.ticker import FuncFormatter, NullFormatter

    plain = FuncFormatter(lambda v, _: f"{v:g}")
    ax.yaxis.set_major_formatter(plain)
    ax.yaxis.set_minor_formatter(NullFormatter())
    lo, hi = ax.get_ylim()
    if hi / lo < 10:  # within a decade a linear axis reads better
        ax.set_yscale("linear")
    ax.set_xlabel("station [m]")
    ax.set_ylabel(f"segment damage / static, {rail} rail [-]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=1, frameon=False)
    ax.set_title(
        title
        or f"Damage along {runs.attrs.get('track', '')}: the runs with the highest and the "
        "lowest max/min segment damage",
        fontsize=10,
    )
    save_figure(fig, path)


#: runs whose speed profiles the speed figure recomputes at most (the first of the design:
#: a Sobol or Morris design's prefix covers the parameter space)
SPEED_FIGURE_RUNS = 512


def run_speeds(track, runs: xr.Dataset, fixed=None, model=None, max_runs=SPEED_FIGURE_RUNS):
    """(N, n_stations) speeds in m/s of the first ``max_runs`` runs on ``track``: each run's
    profile on a track with limits (recomputed from the design's values, as the runner
    computes it: :func:`railslosh.study.design.runner.run_profiles`), else its constant
    speed_kmh.  A value not in ``runs`` is the study's ``fixed`` one, else the registry's
    default."""
    from railslosh.constants import KMH
    from railslosh.quantities.inputs import RUN_QUANTITIES
    from railslosh.study.design.runner import run_profiles

    fixed = dict(fixed or {})
    n = min(int(runs.sizes["run"]), max_runs)

    def values(name):
        if name in runs:
            return runs[name].values[:n].astype(float)
        return np.full(n, float(fixed.get(name, RUN_QUANTITIES[name].default)))

    if track.speed_limit is None:
        return np.repeat(values("speed_kmh")[:, None] * KMH, track.n_stations, axis=1)
    return run_profiles(track, values, dict(model or {}))


def plot_speed_profile(
    track, runs: xr.Dataset, path, *, fixed=None, model=None, title: str = ""
) -> None:
    """The speed along the line in km/h: the line's limits (a step line), the median and
    the 5-95 % band of the runs' speeds (:func:`run_speeds`), the curves shaded and the
    stops marked."""
    from railslosh.constants import KMH

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(9, 3.5), layout="constrained")
    km = track.station / 1000.0
    v = run_speeds(track, runs, fixed, model) / KMH
    for c in track.curves:
        ax.axvspan(c.start / 1000, c.end / 1000, color="0.9", lw=0, zorder=0)
    lo, mid, hi = np.percentile(v, [5, 50, 95], axis=0)
    ax.fill_between(km, lo, hi, color="tab:blue", alpha=0.3, lw=0, label="5-95 % of the runs")
    ax.plot(km, mid, color="tab:blue", lw=1.2, label="median of the runs")
    if track.speed_limit is not None:
        ax.plot(km, track.speed_limit / KMH, color="k", lw=1, drawstyle="steps-post",
                label="line speed limit")  # fmt: skip
        what = f"the speed profiles of {v.shape[0]} runs"
    else:
        what = f"the constant speeds of {v.shape[0]} runs (no speed limits: speed_kmh)"
    for s in track.stops:
        ax.axvline(s / 1000, color="tab:red", lw=0.8, ls=":")
    ax.plot([], [], color="0.85", lw=6, label="curves")
    if track.stops:
        ax.plot([], [], color="tab:red", lw=0.8, ls=":", label="stops")
    ax.set_xlim(km[0], km[-1])
    ax.set_ylim(bottom=0)
    ax.set_xlabel("distance along the line [km]")
    ax.set_ylabel("speed [km/h]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.18), ncol=5, frameon=False)
    ax.set_title(title or f"Speed along {track.name}: {what}", fontsize=10)
    save_figure(fig, path)


def plot_validity(runs: xr.Dataset, ind: xr.Dataset, path, title: str = "") -> None:
    """Valid, unsafe and lifted runs over the two parameters most influential for the
    unloading (largest total index of an unloading/lift-off output, else of the first output)."""
    plt = pyplot()
    params = [str(p) for p in ind["parameter"].values]
    key = next(
        (o for o in ind["output"].values if "unloading" in str(o) or "lift" in str(o)),
        ind["output"].values[0],
    )
    score = ind[method_of_indices(ind).REPORTED[-1][0]].sel(output=key).values
    score = np.nan_to_num(score, nan=-1.0)
    order = np.argsort(score)[::-1]
    px, py = params[order[0]], params[order[1] if len(params) > 1 else order[0]]
    x, y = runs[px].values, runs[py].values
    lifted = np.zeros(x.size, bool)
    unsafe = np.zeros(x.size, bool)
    if "lift_off" in runs:
        lifted = np.nan_to_num(runs["lift_off"].values).max(axis=-1) > 0
        unsafe = (np.nan_to_num(runs["unsafe"].values).max(axis=-1) > 0) & ~lifted
    failed = ~runs["stable"].values.astype(bool)
    fig, ax = plt.subplots(figsize=(6.0, 5.0), layout="constrained")
    ok = ~(lifted | unsafe | failed)
    ax.scatter(x[ok], y[ok], s=4, c="0.7", label=f"valid ({ok.sum()})", rasterized=True)
    ax.scatter(
        x[unsafe], y[unsafe], s=6, c="tab:orange", label=f"unsafe, dQ/Q0 > limit ({unsafe.sum()})"
    )
    ax.scatter(x[lifted], y[lifted], s=6, c="tab:red", label=f"wheel lift-off ({lifted.sum()})")
    if failed.any():
        ax.scatter(x[failed], y[failed], s=8, marker="x", c="k", label=f"failed ({failed.sum()})")
    ax.set_xlabel(label(px))
    ax.set_ylabel(label(py))
    ax.set_title(
        title
        or "validity of the runs over the two parameters driving\n" + output_label(key, unit=False),
        fontsize=10,
    )
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    save_figure(fig, path)
    plt.close(fig)


def plot_message(text: str, path) -> None:
    """A figure that says why there is nothing to plot (so that the report's link holds)."""
    import textwrap

    plt = pyplot()
    fig, ax = plt.subplots(figsize=(6.0, 2.0), layout="constrained")
    ax.axis("off")
    ax.text(0.5, 0.5, "\n".join(textwrap.wrap(text, 80)), ha="center", va="center", fontsize=9)
    save_figure(fig, path)
    plt.close(fig)
