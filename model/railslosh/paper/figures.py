"""The figures of the reproduction (matplotlib, Agg): one maker per file of :data:`FIGURES`."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railslosh.track.geometry import Track

from .beyond import fig_irregular
from .figure_names import FIGURES
from .numbers import value_at
from .scenarios import Reproduction
from .settings import DAMPINGS, FILL_LEVEL, INITIAL_SLOSH_RATE, PAPER, RAIL, REFERENCES, SPEEDS_KMH


def _plt():
    from railslosh.io.figures import pyplot

    return pyplot()


def _minmax_decimate(t, y, t_from: float = 5.0, bins_per_decade: int = 400):
    """Keep the samples before ``t_from``; after it keep each log bin's min and max (in order)."""
    keep = t <= t_from
    tail_t, tail_y = t[~keep], y[~keep]
    if tail_t.size < 4 * bins_per_decade:
        return t, y
    n_edges = int(bins_per_decade * np.log10(tail_t[-1] / tail_t[0])) + 2
    edges = np.geomspace(tail_t[0], tail_t[-1] * (1 + 1e-12), n_edges)
    idx = np.searchsorted(edges, tail_t, side="right") - 1
    out_t, out_y = [t[keep]], [y[keep]]
    starts = np.flatnonzero(np.diff(np.concatenate([[-1], idx])) != 0)
    ends = np.concatenate([starts[1:], [idx.size]])
    sel = []
    for a, b in zip(starts, ends, strict=True):
        seg = tail_y[a:b]
        i, j = a + int(np.argmin(seg)), a + int(np.argmax(seg))
        sel.extend(sorted({i, j}))
    sel = np.asarray(sel)
    out_t.append(tail_t[sel])
    out_y.append(tail_y[sel])
    return np.concatenate(out_t), np.concatenate(out_y)


def _shade_curves(ax, track: Track):
    for c in track.curves:
        ax.axvspan(c.start, c.end, color="C0" if c.direction > 0 else "C3", alpha=0.07, lw=0)


def fig_free(rep: Reproduction):
    """Figure 3: roll and slosh after phi'(0), three dampings, log time axis."""
    plt = _plt()
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 6.5), sharex=True, layout="constrained")
    f = rep.free.sel(model="paper")
    t = f["time"].values
    for name, c in DAMPINGS.items():
        for ax, var in zip(axes, ("roll", "slosh"), strict=True):
            tt, yy = _minmax_decimate(t, f[var].sel(damping=c).values)
            ax.plot(tt, yy, lw=0.8, label=f"{name} ({c:g} N m s/rad)")
    axes[0].set_ylabel("roll θ of the car body (rad)")
    axes[1].set_ylabel("slosh φ of the liquid (rad)")
    axes[1].set_xlabel("time t (s), logarithmic")
    for ax in axes:
        ax.set_xscale("log")
        ax.set_xlim(1e-3, t[-1])
        ax.grid(True, which="both", alpha=0.3)
        ax.axhline(0, color="k", lw=0.5)
    axes[0].legend(title="liquid damping", fontsize="small")
    fig.suptitle(
        f"Free response to φ'(0) = {INITIAL_SLOSH_RATE} rad/s (paper's Fig. 3), Table 1, fill 0.5"
    )
    return fig


def fig_forces(rep: Reproduction):
    """Figure 6: right-side wheel force along the track, the three cargoes, three speeds."""
    plt = _plt()
    h = rep.hist
    fig, axes = plt.subplots(
        len(SPEEDS_KMH), 1, figsize=(9, 8.5), sharex=True, layout="constrained"
    )
    s = h["station"].values
    styles = {
        "sloshing": dict(color="C3", lw=1.1, label="sloshing cargo"),
        "damped": dict(color="k", lw=1.0, ls="--", label="non-sloshing (damped reference)"),
        "frozen": dict(color="0.5", lw=0.9, ls=":", label="frozen liquid (rigid cargo)"),
    }
    for ax, v in zip(axes, SPEEDS_KMH, strict=True):
        for cargo in ("frozen", "damped", "sloshing"):
            ax.plot(s, h["force_right"].sel(cargo=cargo, speed=v).values / 1e3, **styles[cargo])
        _shade_curves(ax, rep.track)
        g = rep.grids["paper"]
        pk = value_at(g, "peak_increment_damped", speed=v, damping="medium", law=4)
        pkf = value_at(g, "peak_increment_frozen", speed=v, damping="medium", law=4)
        ax.set_title(
            f"{v:g} km/h: peak increment {pk:+.2f} % (damped), {pkf:+.1f} % (frozen)",
            fontsize="medium",
        )
        ax.set_ylabel("right-side force (kN)")
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize="small", ncol=3, loc="upper left")
    axes[-1].set_xlabel(
        "station along the track s (m)   (shaded: blue left-hand, red right-hand curves)"
    )
    fig.suptitle(
        "Wheel-rail force, all right-side wheels of one car, medium damping (paper's Fig. 6)"
    )
    return fig


def fig_effect(rep: Reproduction):
    """Figure 7: sloshing effect on the summed damage against damping, both references."""
    plt = _plt()
    g = rep.grids["paper"]
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.8), layout="constrained")
    c = g["damping"].values
    for ax, ref in zip(axes, REFERENCES, strict=True):
        for i, v in enumerate(SPEEDS_KMH):
            for n, ls, mk in ((3, "--", "s"), (4, "-", "o")):
                y = g[f"sloshing_effect_{ref}"].sel(speed=v, law=n, rail=RAIL).values
                ax.plot(c, y, ls=ls, marker=mk, ms=3, color=f"C{i}", label=f"{v:g} km/h, law {n}")
        for n, mk in ((3, "x"), (4, "+")):
            ax.plot(
                [DAMPINGS["light"], DAMPINGS["heavy"]],
                [PAPER[f"effect70_n{n}_light"], PAPER[f"effect70_n{n}_heavy"]],
                mk,
                color="k",
                ms=9,
                mew=1.5,
                label=f"paper, 70 km/h, law {n}",
            )
        ax.set_xlabel("liquid damping C (N m s/rad)")
        ax.set_ylabel("sloshing effect on summed damage (%)")
        ax.set_title(
            f"against the '{ref}' reference" + (" (the paper's reading)" if ref == "damped" else "")
        )
        ax.grid(True, alpha=0.3)
        ax.set_yscale("log")
    axes[1].legend(fontsize="x-small", ncol=2)
    fig.suptitle(
        "Sloshing effect 100 (D_sloshing / D_reference - 1), right rail, paper-path "
        "(paper's Fig. 7)"
    )
    return fig


def fig_profiles(rep: Reproduction):
    """Figure 8: damage per segment along the track, laws 4 and 3, lowest and highest speed."""
    plt = _plt()
    p = rep.prof
    speeds = (SPEEDS_KMH[0], SPEEDS_KMH[-1])
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, layout="constrained")
    for i, n in enumerate((4, 3)):
        for j, v in enumerate(speeds):
            ax = axes[i, j]
            q = p.sel(law=n, speed=v, rail=RAIL)
            x = q["segment_centre"].values
            sloshing = q["relative"].sel(cargo="sloshing").values
            ax.step(x, sloshing, where="mid", color="C3", lw=1.0, label="sloshing")
            ax.step(
                x,
                q["relative"].sel(cargo="damped").values,
                where="mid",
                color="k",
                lw=0.8,
                ls="--",
                label="damped reference",
            )
            k = int(np.argmax(sloshing))
            ax.plot(x[k], sloshing[k], "v", color="C3", ms=7)
            _shade_curves(ax, rep.track)
            r = float(q["hot_spot_ratio"].sel(cargo="sloshing"))
            ax.set_title(f"law {n}, {v:g} km/h: max/min = {r:.3g}", fontsize="medium")
            ax.set_ylabel("damage per 10 m segment /\nstatic-load damage (1)")
            ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("segment centre station s (m)")
    axes[0, 0].legend(fontsize="small")
    fig.suptitle(
        "Rail damage along the track, right rail, medium damping (paper's Fig. 8); ▼ hot spot"
    )
    return fig


def fig_ratio(rep: Reproduction):
    """Figure 9: maximum-to-minimum segment damage against speed, with the paper's values."""
    plt = _plt()
    g = rep.grids["paper"]
    v = g["speed"].values
    fig, ax = plt.subplots(figsize=(7.5, 5), layout="constrained")
    for n, color in ((4, "C3"), (3, "C0")):
        sel = dict(law=n, rail=RAIL)
        ratio = g["hot_spot_ratio"]
        ax.fill_between(
            v,
            ratio.sel(damping=DAMPINGS["light"], **sel),
            ratio.sel(damping=DAMPINGS["heavy"], **sel),
            color=color,
            alpha=0.2,
            lw=0,
        )
        ax.plot(
            v,
            ratio.sel(damping=DAMPINGS["medium"], **sel),
            "-o",
            ms=3,
            color=color,
            label=f"law {n}, sloshing (band: light to heavy damping)",
        )
        ax.plot(
            v,
            g["hot_spot_ratio_damped"].sel(damping=DAMPINGS["medium"], **sel),
            "--",
            color=color,
            label=f"law {n}, damped reference",
        )
        ax.plot(
            [SPEEDS_KMH[-1]],
            [PAPER[f"ratio70_n{n}"]],
            "*",
            color="k",
            ms=11,
            mfc=color,
            label=f"paper, law {n}, 70 km/h: {PAPER[f'ratio70_n{n}']:g}",
        )
    ax.set_yscale("log")
    ax.set_xlabel("speed v (km/h)")
    ax.set_ylabel("maximum / minimum segment damage (1)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize="small")
    ax.set_title("Max/min damage along the rail (10 m segments, right rail) (paper's Fig. 9)")
    return fig


def fig_modal(rep: Reproduction):
    """Beyond the paper: the modal sloshing model against the paper's pendulum."""
    plt = _plt()
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), layout="constrained")
    fm = rep.fill_modes
    ax = axes[0, 0]
    for model, color in (("paper", "C0"), ("modal", "C1")):
        ax.plot(
            fm["fill_level"],
            fm[f"coupled_{model}"],
            "-",
            color=color,
            label=f"{model}: coupled slosh mode",
        )
        ax.plot(
            fm["fill_level"],
            fm[f"pendulum_{model}"],
            ":",
            color=color,
            label=f"{model}: pendulum alone",
        )
    ax.axvline(FILL_LEVEL, color="k", lw=0.5)
    ax.set_xlabel("fill level f (1)")
    ax.set_ylabel("frequency (Hz)")
    ax.set_title("first sloshing frequency", fontsize="medium")
    ax.legend(fontsize="small")
    ax = axes[0, 1]
    f = rep.free.sel(damping=DAMPINGS["medium"])
    keep = f["time"].values <= 20
    t = f["time"].values[keep]
    for model, color in (("paper", "C0"), ("modal", "C1")):
        ax.plot(
            t,
            f["slosh"].sel(model=model).values[keep],
            color=color,
            lw=0.9,
            label=f"{model}: slosh φ",
        )
        ax.plot(
            t,
            10 * f["roll"].sel(model=model).values[keep],
            color=color,
            lw=0.9,
            ls="--",
            label=f"{model}: 10 × roll θ",
        )
    ax.set_xlabel("time t (s)")
    ax.set_ylabel("angle (rad)")
    ax.set_title(
        f"free response, φ'(0) = {INITIAL_SLOSH_RATE} rad/s, medium damping", fontsize="medium"
    )
    ax.legend(fontsize="small", ncol=2)
    panels = (
        (axes[1, 0], "sloshing_effect_damped", "sloshing effect vs damped (%)"),
        (axes[1, 1], "hot_spot_ratio", "max / min segment damage (1)"),
    )
    for ax, quantity, ylabel in panels:
        for model, color in (("paper", "C0"), ("modal", "C1")):
            g = rep.grids[model]
            for n, ls in ((3, "--"), (4, "-")):
                ax.plot(
                    g["speed"],
                    g[quantity].sel(damping=DAMPINGS["medium"], law=n, rail=RAIL),
                    ls=ls,
                    color=color,
                    marker="o",
                    ms=2.5,
                    label=f"{model}, law {n}",
                )
        if quantity == "hot_spot_ratio":
            g = rep.grids["tank-car"]
            for n, ls in ((3, "--"), (4, "-")):
                ax.plot(
                    g["speed"],
                    g[quantity].sel(damping=DAMPINGS["medium"], law=n, rail=RAIL),
                    ls=ls,
                    color="C2",
                    lw=0.9,
                    label=f"paper model, tank-car layout, law {n}",
                )
        ax.set_yscale("log")
        ax.set_xlabel("speed v (km/h)")
        ax.set_ylabel(ylabel)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize="x-small")
    axes[1, 0].set_title("summed damage, right rail, medium damping", fontsize="medium")
    axes[1, 1].set_title("hot spots, right rail, medium damping", fontsize="medium")
    for ax in axes[0]:
        ax.grid(True, alpha=0.3)
    fig.suptitle(
        "Beyond the paper: linear-sloshing ('modal') pendulum against the paper's pendulum"
    )
    return fig


#: the makers of the figures drawn here (fig4-5-track is railslosh.track.plot.plot_track's)
FIGURE_MAKERS = {
    "fig3-free-response": fig_free,
    "fig6-wheel-forces": fig_forces,
    "fig7-sloshing-effect": fig_effect,
    "fig8-damage-distribution": fig_profiles,
    "fig9-max-min-ratio": fig_ratio,
    "modal-vs-paper": fig_modal,
    "irregular-track": fig_irregular,
}


def make_figures(rep: Reproduction, fig_dir) -> list[Path]:
    """Write every figure of :data:`FIGURES` (PNG and SVG) to ``fig_dir``."""
    from railslosh.io.figures import save_figure
    from railslosh.track.plot import plot_track

    fig_dir = Path(fig_dir)
    fig_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for stem in FIGURES:
        path = fig_dir / f"{stem}.png"
        if stem == "fig4-5-track":
            for suffix in (".png", ".svg"):
                target = path.with_suffix(suffix)
                written.append(plot_track(rep.track, target, radius=True, dpi=130))
            continue
        fig = FIGURE_MAKERS[stem](rep)
        written.extend(save_figure(fig, path))
    return written
