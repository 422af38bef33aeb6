"""Figures of a sensitivity study: indices, convergence, scatter, damage profiles."""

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
