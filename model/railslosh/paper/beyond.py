"""Beyond the paper: the reproduction's scenarios on an irregular track.

FRA classes 4 and 6 (band 3-150 m, docs/irregularities.md) on top of the paper's track, 32
fixed realisations each (seeds 1..32), Table 1 values with medium liquid damping, the
paper's power laws, 10 m segments, right rail: the sloshing effect against the ``damped``
reference and the hot-spot ratio of the sloshing cargo, as mean and 5-95 % range over the
realisations, beside the smooth-track value.

Two physics choices (docs/paper.md, "Beyond the paper: irregular track"):

* the excitation is the irregularity seen through the wheelbase filter of the ``tank-car``
  layout (the body feels the average over its four wheelsets); the paper's single contact
  point passes the short waves unfiltered and lifts wheels off;
* the damage is counted with the paper's layout (one contact point per side), as in the
  paper's table, so that the smooth column is the table's number.

A realisation in which any wheel of either cargo lifts off (minimum side force <= 0) at a
speed has no valid damage there: it is left out of every statistic of that cell and counted
(:class:`Spread` keeps the count).  One streaming batch per realisation and cargo holds every
speed and law.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from railslosh.damage.batch import stream_measures
from railslosh.damage.layout import axle_layout
from railslosh.excitation import irregular
from railslosh.quantities import outputs
from railslosh.simulation.setup import as_track

from .markdown import fmt, md_table, template
from .settings import (
    CANT_ROLL,
    DAMPINGS,
    LAWS,
    RAIL,
    SEGMENT_LENGTH,
    SPEEDS_KMH,
    scenario_params,
)

SPECTRUM = "fra"
CLASSES = (4, 6)  # FRA track classes; 6 is the better track
BAND = (3.0, 150.0)  # m, wavelengths of the irregularity
SEEDS = tuple(range(1, 33))  # the realisations, fixed
EXCITATION_LAYOUT = "tank-car"  # wheelbase filter of the excitation
DAMAGE_LAYOUT = "paper"  # contact points that count the damage (the paper's table)
DAMPING = DAMPINGS["medium"]  # N m s/rad, the damping of the paper's max/min ratios
REFERENCE = "damped"  # the non-sloshing cargo that matches the paper
QUANTILES = (5.0, 95.0)  # percent; numpy's linear interpolation between order statistics
CARGOES = ("sloshing", REFERENCE)
FIGURE = "irregular-track"
#: per run and rail: the measures kept of each cargo
_KEPT = ("hot_spot_ratio", "damage_total", "damage_index", "min_force", "unloading_ratio")


def runs(track, speeds, laws=LAWS, *, irregularity=None, damping: float = DAMPING) -> xr.Dataset:
    """Both cargoes on ``track`` (with ``irregularity`` attached if given) at every speed and
    law: one :func:`stream_measures` batch per cargo.

    Returns dims ``(speed, law, rail)``: ``<measure>_<cargo>`` for the measures of
    :data:`_KEPT`, ``sloshing_effect`` (percent, against :data:`REFERENCE`) and ``lifted``
    (a wheel of either cargo on either rail at or below zero force)."""
    trk = as_track(track)
    if irregularity is not None:
        trk = irregular.attach(trk, irregularity)
    speeds = np.asarray(speeds, dtype=float)
    V, N = np.meshgrid(speeds, np.asarray(laws, dtype=float), indexing="ij")
    kw = dict(
        speed_kmh=V.ravel(),
        exponent=N.ravel(),
        layout=axle_layout(DAMAGE_LAYOUT),
        segment_length=SEGMENT_LENGTH,
        cant_roll=CANT_ROLL,
    )
    params = scenario_params(liquid_damping=damping)
    meas, stable = {}, np.ones(V.size, dtype=bool)
    for cargo in CARGOES:
        meas[cargo], ok, plan, *_ = stream_measures(trk, params, cargo=cargo, **kw)
        stable &= ok
    if not stable.all():
        raise RuntimeError("unstable scenario in the irregular-track study")
    with np.errstate(divide="ignore", invalid="ignore"):
        effect = outputs.spec_of("sloshing_effect").compute(meas["sloshing"], meas[REFERENCE])
    lifted = np.logical_or.reduce([(meas[c]["min_force"] <= 0).any(axis=1) for c in CARGOES])
    shape, dims = V.shape, ("speed", "law", "rail")
    data = {
        f"{name}_{cargo}": (dims, np.asarray(meas[cargo][name]).reshape(shape + (2,)))
        for cargo in CARGOES
        for name in _KEPT
    }
    data["sloshing_effect"] = (dims, effect.reshape(shape + (2,)))
    data["lifted"] = (("speed", "law"), lifted.reshape(shape))
    coords = {"speed": speeds, "law": np.asarray(laws).astype(int), "rail": list(outputs.RAILS)}
    return xr.Dataset(data, coords=coords, attrs={"n_segments": plan.n_segments})


def irregularity_spec(spectrum_class, seed: int, *, band=BAND, scale: float = 1.0) -> dict:
    """The irregularity spectrum spec of one realisation."""
    return {
        "spectrum": SPECTRUM,
        "class": spectrum_class,
        "band": list(band),
        "seed": int(seed),
        "scale": float(scale),
    }


@dataclass
class IrregularStudy:
    """The realisations (dims ``class, seed, speed, law, rail``) and the smooth track."""

    grid: xr.Dataset
    smooth: xr.Dataset
    band: tuple[float, float] = BAND
    scale: float = 1.0
    meta: dict = field(default_factory=dict)

    def spread(self, name: str, spectrum_class, speed: float, law, rail: str = RAIL):
        """:class:`Spread` of ``name`` over the seeds at one class, speed and law; the
        realisations with lift-off left out."""
        g = self.grid.sel(**{"class": spectrum_class}, speed=speed, law=law)
        return spread(g[name].sel(rail=rail).values, ~g["lifted"].values)

    def smooth_value(self, name: str, speed: float, law, rail: str = RAIL) -> float:
        return float(self.smooth[name].sel(speed=speed, law=law, rail=rail))


def study(
    track,
    speeds=SPEEDS_KMH,
    laws=LAWS,
    *,
    classes=CLASSES,
    seeds=SEEDS,
    band=BAND,
    scale: float = 1.0,
    damping: float = DAMPING,
) -> IrregularStudy:
    """:func:`runs` on the smooth track and on every (class, seed) realisation; the
    irregularity is filtered by the wheelbase of :data:`EXCITATION_LAYOUT`."""
    trk = as_track(track)
    offsets = axle_layout(EXCITATION_LAYOUT).offsets
    smooth = runs(trk, speeds, laws, damping=damping)
    per_class = []
    for c in classes:
        per_seed = [
            runs(
                trk,
                speeds,
                laws,
                irregularity=irregular.from_spectrum(
                    trk, irregularity_spec(c, s, band=band, scale=scale), offsets=offsets
                ),
                damping=damping,
            )
            for s in seeds
        ]
        per_class.append(xr.concat(per_seed, dim=xr.DataArray(list(seeds), dims="seed")))
    grid = xr.concat(per_class, dim=xr.DataArray(list(classes), dims="class"))
    grid = grid.assign_coords(seed=list(seeds), **{"class": list(classes)})
    meta = dict(
        track=trk.name,
        spectrum=SPECTRUM,
        excitation_layout=EXCITATION_LAYOUT,
        wheel_offsets=tuple(offsets),
        damage_layout=DAMAGE_LAYOUT,
        damping=damping,
        reference=REFERENCE,
        n_segments=smooth.attrs["n_segments"],
    )
    return IrregularStudy(grid, smooth, tuple(band), float(scale), meta)


# ----------------------------------------------------------------------------- statistics


@dataclass(frozen=True)
class Spread:
    """Mean and the :data:`QUANTILES` range over the valid realisations of one cell."""

    mean: float
    low: float
    high: float
    n_valid: int
    n_total: int

    @property
    def n_lifted(self) -> int:
        return self.n_total - self.n_valid

    @property
    def lifted_share(self) -> float:
        return self.n_lifted / self.n_total if self.n_total else float("nan")

    @property
    def flagged(self) -> bool:
        """Some realisations were left out (a wheel lifted off)."""
        return self.n_valid < self.n_total

    @property
    def width(self) -> float:
        return self.high - self.low

    def text(self) -> str:
        """``mean [low, high]``, with ``(k of n valid)`` when realisations were left out."""
        if self.n_valid == 0:
            return f"— (0 of {self.n_total} valid: lift-off)"
        body = f"{fmt(self.mean)} [{fmt(self.low)}, {fmt(self.high)}]"
        return body + (f" ({self.n_valid} of {self.n_total} valid)" if self.flagged else "")


def spread(values, valid=None, quantiles=QUANTILES) -> Spread:
    """Mean and range of ``values`` (one per realisation) over ``valid`` (default: all);
    a non-finite value counts as not valid."""
    v = np.asarray(values, dtype=float).ravel()
    ok = np.isfinite(v) if valid is None else np.asarray(valid, dtype=bool).ravel()
    ok = ok & np.isfinite(v)
    if not ok.any():
        return Spread(float("nan"), float("nan"), float("nan"), 0, v.size)
    lo, hi = np.percentile(v[ok], quantiles)
    return Spread(float(v[ok].mean()), float(lo), float(hi), int(ok.sum()), v.size)


# ----------------------------------------------------------------------------- report


def _row_cells(st: IrregularStudy, name: str, v: float, n) -> list[str]:
    classes = sorted(st.grid["class"].values.tolist(), reverse=True)  # better track first
    return [fmt(st.smooth_value(name, v, n))] + [st.spread(name, c, v, n).text() for c in classes]


def tables(st: IrregularStudy, speeds=SPEEDS_KMH) -> tuple[str, str]:
    """The section's two tables: damage measures per speed and law; unloading and lift-off."""
    classes = sorted(st.grid["class"].values.tolist(), reverse=True)
    n_seeds = st.grid.sizes["seed"]
    head = ["Speed (km/h)", "Law", "Smooth"] + [f"FRA {c}" for c in classes]
    body = []
    for label, name in (
        ("Hot-spot ratio max/min", "hot_spot_ratio_sloshing"),
        ("Sloshing effect vs damped (%)", "sloshing_effect"),
    ):
        for v in speeds:
            for n in LAWS:
                body.append([label, f"{v:g}", str(n), *_row_cells(st, name, v, n)])
    damage = md_table(["Quantity", *head], body)
    head2 = ["Speed (km/h)", "Smooth: max ΔQ/Q₀"]
    for c in classes:
        head2 += [f"FRA {c}: max ΔQ/Q₀", f"FRA {c}: lift-off"]
    body2 = []
    for v in speeds:
        row = [f"{v:g}", fmt(_max_unloading(st.smooth.sel(speed=v)))]
        for c in classes:
            g = st.grid.sel(**{"class": c}, speed=v)
            u = spread(_max_unloading(g))  # valid after lift-off: every realisation
            lifted = int(g["lifted"].any("law").sum())
            row += [f"{fmt(u.mean)} [{fmt(u.low)}, {fmt(u.high)}]", f"{lifted} of {n_seeds}"]
        body2.append(row)
    return damage, md_table(head2, body2)


def _max_unloading(ds: xr.Dataset) -> np.ndarray:
    """Largest wheel unloading of either cargo on either rail (the first law's runs)."""
    u = xr.concat([ds[f"unloading_ratio_{c}"] for c in CARGOES], dim="cargo")
    return u.isel(law=0).max(("cargo", "rail")).values


def bogie_zero(offsets) -> float:
    """First zero (m) of the wheelbase filter of two bogies: twice their centre spacing."""
    d = np.sort(np.asarray(offsets, dtype=float))
    half = len(d) // 2
    return float(2 * (d[half:].mean() - d[:half].mean()))


def irregular_markdown(st: IrregularStudy, slosh_hz: float, figure: str = "") -> str:
    """The section "Irregular track" of the report (prose in ``templates/irregular.md``);
    ``slosh_hz`` is the coupled slosh mode's frequency, ``figure`` the figure's block."""
    damage_table, safety_table = tables(st)
    hi, lo = SPEEDS_KMH[-1], SPEEDS_KMH[0]
    classes = sorted(st.grid["class"].values.tolist())  # worse track first
    worst, best, n4 = classes[0], classes[-1], max(LAWS)
    hot = "hot_spot_ratio_sloshing"
    cells = [(v, n) for v in SPEEDS_KMH for n in LAWS]
    spreads = {(c, v, n): st.spread(hot, c, v, n) for c in classes for v, n in cells}
    above = sum(
        s.n_valid > 0 and s.mean >= st.smooth_value(hot, v, n) for (c, v, n), s in spreads.items()
    )
    narrower = sum(spreads[(best, v, n)].width < spreads[(worst, v, n)].width for v, n in cells)
    top = spreads[(worst, hi, n4)]
    effect_lo = st.spread("sloshing_effect", worst, lo, n4)
    g = st.grid.sel(**{"class": worst}, speed=hi)
    unloading = spread(_max_unloading(g))
    zero = bogie_zero(st.meta["wheel_offsets"])
    lengths = {v: v / 3.6 / slosh_hz for v in SPEEDS_KMH}  # m, the slosh mode's wavelength
    near = min(SPEEDS_KMH, key=lambda v: abs(lengths[v] - zero))
    offsets = np.sort(st.meta["wheel_offsets"])
    return template(
        "irregular.md",
        classes=" and ".join(str(c) for c in sorted(classes, reverse=True)),
        worst=worst,
        best=best,
        band_lo=st.band[0],
        band_hi=st.band[1],
        n_seeds=st.grid.sizes["seed"],
        seed_first=int(st.grid["seed"].values[0]),
        seed_last=int(st.grid["seed"].values[-1]),
        offsets=", ".join(f"{d:+.2f}" for d in offsets),
        bogies=zero / 2,
        axles=offsets[1] - offsets[0],
        spread_m=offsets[-1] - offsets[0],
        zero=zero,
        n_segments=st.meta["n_segments"],
        damping=st.meta["damping"],
        q_lo=QUANTILES[0],
        q_hi=QUANTILES[1],
        damage_table=damage_table,
        safety_table=safety_table,
        figure=figure,
        hi=hi,
        lo=lo,
        law=n4,
        speeds=", ".join(f"{v:g}" for v in SPEEDS_KMH),
        slosh_hz=slosh_hz,
        wavelengths=", ".join(f"{x:.1f}" for x in lengths.values()),
        near=near,
        effect_near=st.spread("sloshing_effect", worst, near, n4).text(),
        smooth_effect_max=fmt(max(st.smooth_value("sloshing_effect", v, n) for v, n in cells)),
        above=above,
        n_cells=len(spreads),
        narrower=narrower,
        n_pairs=len(cells),
        flagged=sum(s.flagged for s in spreads.values()),
        smooth_hi=fmt(st.smooth_value(hot, hi, n4)),
        top=top.text(),
        effect_lo=effect_lo.text(),
        effect_lo_smooth=fmt(st.smooth_value("sloshing_effect", lo, n4)),
        unloading=f"{fmt(unloading.mean)} [{fmt(unloading.low)}, {fmt(unloading.high)}]",
        lifted_hi=int(g["lifted"].any("law").sum()),
    )


# ----------------------------------------------------------------------------- figure


def fig_irregular(rep):
    """Hot-spot ratio and sloshing effect against speed: smooth track, and per FRA class the
    mean and the 5-95 % band over the valid realisations; open circles where realisations
    were left out (lift-off)."""
    from railslosh.io.figures import pyplot

    plt = pyplot()
    st: IrregularStudy = rep.irregular
    v = st.grid["speed"].values
    fig, axes = plt.subplots(2, len(LAWS), figsize=(10, 7), sharex=True, layout="constrained")
    colors = {c: f"C{i}" for i, c in enumerate(sorted(st.grid["class"].values.tolist()))}
    for row, (name, label) in enumerate(
        (
            ("hot_spot_ratio_sloshing", "maximum / minimum segment damage (1)"),
            ("sloshing_effect", "sloshing effect against damped (%)"),
        )
    ):
        for ax, n in zip(axes[row], LAWS, strict=True):
            ax.plot(v, [st.smooth_value(name, s, n) for s in v], "k-", lw=1.5, label="smooth")
            for c, color in colors.items():
                sp = [st.spread(name, c, s, n) for s in v]
                mean = np.array([x.mean for x in sp])
                ax.fill_between(
                    v, [x.low for x in sp], [x.high for x in sp], color=color, alpha=0.2, lw=0
                )
                ax.plot(v, mean, "-o", ms=3, color=color, label=f"FRA {c}: mean, 5-95 %")
                bad = np.array([x.flagged for x in sp])
                if bad.any():
                    ax.plot(v[bad], mean[bad], "o", ms=8, mfc="none", color=color)
            ax.set_title(f"law {n}", fontsize="medium")
            ax.grid(True, which="both", alpha=0.3)
            ax.set_ylabel(label)
            if row == 0:
                ax.set_yscale("log")
    for ax in axes[-1]:
        ax.set_xlabel("speed v (km/h)")
        ax.axhline(0, color="k", lw=0.5)
    axes[0, 0].legend(
        fontsize="small",
        title="open circle: realisations left out (lift-off)",
        title_fontsize="small",
    )
    fig.suptitle(
        f"Beyond the paper: irregular track, {st.grid.sizes['seed']} realisations per class "
        f"(band {st.band[0]:g}-{st.band[1]:g} m, tank-car wheelbase filter), right rail, "
        "medium damping",
        fontsize="medium",
    )
    return fig
