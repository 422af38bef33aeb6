"""The report's headline: sizes with their spread, in an engineer's words, before any index.

Per track, over the valid runs of the design (docs/workflow.md, "The report"):

* the extra damage of the sloshing cargo over the same load frozen and over a heavily
  damped liquid (``sloshing_effect_frozen``, ``sloshing_effect_damped``: percent of the
  rail's total damage), median and 5-95 %;
* the peak segment damage relative to static (the most damaged segment's damage over the
  damage of the static wheel load on it), median and 95 %;
* the share of runs whose wheel unloading exceeds the limit on either rail, and where in the
  parameter space they are;
* the most likely hot spot (by curve);
* the parameters that change the peak damage most, each with the direction and size of its
  effect: the median over the runs whose value of the parameter lies in its top fifth of the
  design against the median over its bottom fifth (the other parameters vary as designed).

Each number is computed from ``runs.nc`` (and the hot spots from ``field.nc``); the rail
reported is the one with the larger median.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import xarray as xr

from railslosh.io.markdown import md_table

#: quantiles of the spread: 5-95 %
LOW, HIGH = 5.0, 95.0
#: the fifths of a parameter's values compared in its effect
FIFTH = 20.0


def _valid(runs: xr.Dataset) -> np.ndarray:
    v = runs["valid"] if "valid" in runs else runs["stable"]
    return v.values.astype(bool)


def peak_relative_damage(runs: xr.Dataset) -> xr.DataArray | None:
    """Per run and rail, the largest segment damage over the static segment damage (None
    without stored profiles)."""
    from railslosh.study.analysis.hotspots import static_damage

    if "damage_profile" not in runs:
        return None
    static = static_damage(runs)
    peak = runs["damage_profile"].transpose("run", "rail", "segment").max("segment")
    return peak.astype(float) / xr.DataArray(static, dims=("run", "rail"))


def spread(values) -> dict | None:
    """Median and the 5 and 95 % quantiles of the finite values (None if there are none)."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return None
    lo, med, hi = np.percentile(v, [LOW, 50.0, HIGH])
    return {"median": float(med), "low": float(lo), "high": float(hi), "n": int(v.size)}


def worse_rail(per_rail: xr.DataArray, ok: np.ndarray) -> tuple[str, dict] | None:
    """The rail whose valid runs have the larger median, and its spread."""
    best = None
    for rail in [str(r) for r in per_rail["rail"].values]:
        s = spread(per_rail.sel(rail=rail).values[ok])
        if s is not None and (best is None or s["median"] > best[1]["median"]):
            best = (rail, s)
    return best


def effects(runs: xr.Dataset, y: np.ndarray, names, ok: np.ndarray, k: int = 3) -> list[dict]:
    """The ``k`` sampled parameters with the largest |median(y | top fifth) - median(y |
    bottom fifth)| over the valid runs, largest first."""
    out = []
    for name in names:
        x = runs[name].values.astype(float)[ok]
        yy = y[ok]
        good = np.isfinite(yy)
        x, yy = x[good], yy[good]
        if x.size < 10 or np.ptp(x) == 0:
            continue
        lo, hi = np.percentile(x, [FIFTH, 100.0 - FIFTH])
        bot, top = x <= lo, x >= hi
        if not bot.any() or not top.any():
            continue
        out.append(
            {
                "parameter": name,
                "x_low": (float(x[bot].min()), float(lo)),
                "x_high": (float(hi), float(x[top].max())),
                "y_low": float(np.median(yy[bot])),
                "y_high": float(np.median(yy[top])),
            }
        )
    out.sort(key=lambda e: -abs(e["y_high"] - e["y_low"]))
    return out[:k]


def track_headline(runs: xr.Dataset, field: xr.Dataset | None, names, peak=None) -> dict:
    """The headline numbers of one track (see the module doc); ``peak``: the runs' peak
    relative damage if already at hand (:func:`peak_relative_damage`), so that ``runs``
    need not hold the profiles."""
    ok = _valid(runs)
    h: dict = {"runs": int(runs.sizes["run"]), "valid": int(ok.sum())}
    for ref in ("frozen", "damped"):
        key = f"sloshing_effect_{ref}"
        if key in runs:
            h[f"extra_{ref}"] = worse_rail(runs[key], ok)
    peak = peak_relative_damage(runs) if peak is None else peak
    if peak is not None:
        h["peak"] = worse_rail(peak, ok)
        if h["peak"] is not None:
            y = peak.sel(rail=h["peak"][0]).values
            h["effects"] = effects(runs, y, names, ok)
    if "unsafe" in runs:
        unsafe = (runs["unsafe"].fillna(0) > 0).any("rail").values
        h["unsafe_share"] = float(unsafe.mean()) if unsafe.size else 0.0
        if unsafe.any():
            from railslosh.study.design.validity import failure_region

            h["unsafe_region"] = failure_region(runs, names, unsafe, what="unsafe")
    if field is not None and "p_hot_spot" in field and "curvature" in field:
        from railslosh.study.analysis.curves import hot_spots_by_curve

        top = hot_spots_by_curve(field)
        if not top.empty:
            h["hot_spot"] = top.iloc[0].to_dict()
    return h


def signed(x: float) -> str:
    """A signed percentage with the digits its size needs: +4.0, +0.04, +2.1e-03."""
    a = abs(x)
    return f"{x:+.1f}" if a >= 1 or a == 0 else f"{x:+.2f}" if a >= 0.01 else f"{x:+.1e}"


def _pct(s: dict | None) -> str:
    if s is None:
        return "–"
    return f"{signed(s['median'])} % ({signed(s['low'])} to {signed(s['high'])} %)"


def _rail_pct(v) -> str:
    return "–" if not v else f"{_pct(v[1])}, {v[0]} rail"


def _times(v) -> str:
    if not v:
        return "–"
    rail, s = v
    return f"median {s['median']:.2f} ×, 95 % {s['high']:.2f} × ({rail} rail)"


def _share(h: Mapping) -> str:
    share, n = h.get("unsafe_share"), h["runs"]
    if share is None:
        return "–"
    k = int(round(share * n))
    if k == 0:
        return "none"
    return f"{100 * share:.1f} % ({k} of {n} runs)" if k / n >= 1e-3 else f"{k} of {n} runs"


def _hot_spot(hs: Mapping | None) -> str:
    if not hs:
        return "–"
    where = (
        f"curve R {hs['radius_m']:.0f} m ({hs['side']}-hand)"
        if hs["kind"] == "curve"
        else "straight"
    )
    return f"km {hs['km_worst']:.3f}, {where}, {hs['rail']} rail (P = {hs['p_hot_spot']:.2f})"


def summary_table(headlines: Mapping[str, dict]) -> list[str]:
    """The study's first table: one row per track."""
    head = [
        "track",
        "extra damage vs frozen cargo, median (5-95 %)",
        "vs damped liquid",
        "peak segment damage / static",
        "runs over the unloading limit",
        "most likely hot spot",
    ]
    body = []
    for name, h in headlines.items():
        body.append(
            [
                f"`{name}`",
                _rail_pct(h.get("extra_frozen")),
                _rail_pct(h.get("extra_damped")),
                _times(h.get("peak")),
                _share(h),
                _hot_spot(h.get("hot_spot")),
            ]
        )
    return md_table(head, body).splitlines()


def _unit(runs: xr.Dataset, name: str) -> str:
    u = str(runs[name].attrs.get("units", ""))
    return "" if u in ("", "1") else f" {u}"


def _label(runs: xr.Dataset, name: str) -> str:
    """The parameter's long name from the registry (as runs.nc carries it), and its key."""
    long = str(runs[name].attrs.get("long_name", "")).strip()
    return f"{long[:1].upper()}{long[1:]} (`{name}`)" if long else f"`{name}`"


def effect_lines(runs: xr.Dataset, h: dict) -> list[str]:
    """One sentence per parameter that matters: its effect on the peak damage."""
    out = []
    rail = h["peak"][0] if h.get("peak") else ""
    for e in h.get("effects", []):
        u = _unit(runs, e["parameter"])
        d = e["y_high"] - e["y_low"]
        out.append(
            f"- **{_label(runs, e['parameter'])}**: the runs in its top fifth "
            f"({e['x_high'][0]:.3g}-{e['x_high'][1]:.3g}{u}) have a median peak damage of "
            f"{e['y_high']:.2f} × static on the {rail} rail, those in its bottom fifth "
            f"({e['x_low'][0]:.3g}-{e['x_low'][1]:.3g}{u}) {e['y_low']:.2f} × "
            f"({'+' if d >= 0 else '-'}{abs(d):.2f} ×)."
        )
    return out


def track_lines(runs: xr.Dataset, h: dict) -> list[str]:
    """The headline paragraph of a track's section."""
    lines = [
        f"{h['valid']} of {h['runs']} runs valid. Extra damage of the sloshing cargo over the "
        f"same load frozen: {_rail_pct(h.get('extra_frozen'))}; over a heavily damped liquid: "
        f"{_rail_pct(h.get('extra_damped'))}. Peak segment damage, in multiples of the "
        f"damage of the static wheel load: {_times(h.get('peak'))}.",
        "",
    ]
    share = h.get("unsafe_share")
    if share is not None:
        if share > 0:
            lines += [
                f"**Safety: {_share(h)} exceed the wheel-unloading limit** on at least one "
                f"rail; they lie at {h.get('unsafe_region', '')}.",
                "",
            ]
        else:
            lines += ["No run exceeds the wheel-unloading limit.", ""]
    if h.get("effects"):
        lines += ["What changes the peak damage most (medians over the design's runs):", ""]
        lines += [*effect_lines(runs, h), ""]
    return lines
