"""Answers for a network: a study with several tracks, whose run i is the same train on every
track (the same design row), read as one network (docs/network.md).

* :func:`accumulate`: one pass over the tracks' ``runs.nc`` (one track in memory at a time):
  per run the network's sums (damage, static damage of the same length, the frozen cargo's
  damage, track-km above the threshold, unsafe and lift-off anywhere) and the network's
  worst segment (the argmax of the relative segment damage over every track, rail and
  segment; exact ties share the run equally);
* :func:`network_runs`: those per-run quantities (registry
  :mod:`railslosh.quantities.network`) with the design's inputs, ``network/runs.nc``;
* :func:`network_indices`: their sensitivity indices by the study's method, through
  :func:`railslosh.study.analysis.indices.analyse`;
* :func:`hot_spot_ranking`: one row per curve (and per straight that held the network's
  worst segment in some run) and rail of every track, with P(worst on network);
* :func:`network_geojson`: one RFC 7946 FeatureCollection of all segments of all lines
  (:func:`railslosh.study.analysis.geojson.segments_geojson` per track, with the line, track,
  km and curve radius as properties).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd
import xarray as xr

from railslosh.errors import StudyError
from railslosh.quantities.network import NETWORK_OUTPUTS, analysed_names, attrs_of
from railslosh.quantities.outputs import REFERENCES
from railslosh.study.analysis.hotspots import static_damage
from railslosh.track.curves import element_of, track_elements

#: the quantiles over runs of an element's extra damage in the ranking (5 %, median, 95 %)
EFFECT_QUANTILES = (0.05, 0.5, 0.95)


@dataclass
class NetworkSums:
    """The per-run sums over the network and where its worst segment lies (accumulate)."""

    tracks: list = field(default_factory=list)
    n_runs: int = 0
    damage: np.ndarray | None = None  # (run,) sum over tracks and rails of damage_total
    static: np.ndarray | None = None  # (run,) static damage of the same rail length
    frozen: dict = field(default_factory=dict)  # reference -> (run,) its damage sum
    km_above: np.ndarray | None = None  # (run,) km
    peak: np.ndarray | None = None  # (run,) max relative segment damage
    unsafe: np.ndarray | None = None  # (run,) bool
    lift_off: np.ndarray | None = None  # (run,) bool
    valid: np.ndarray | None = None  # (run,) damage valid on every track
    inputs: dict = field(default_factory=dict)  # the runs' input variables (run,)
    input_attrs: dict = field(default_factory=dict)  # their attributes
    length_km: dict = field(default_factory=dict)  # track -> analysed length, km
    threshold: float = 2.0
    #: per track: (run, rail, segment) of the segments equal to the track's maximum in a run
    ties: dict = field(default_factory=dict)
    track_max: dict = field(default_factory=dict)  # track -> (run,) its max relative damage
    unloading_limit: float = 0.6
    unsafe_share: dict = field(default_factory=dict)  # track -> share of runs unsafe there
    #: track -> (element_start (n_el,), quantiles (3, rail, n_el), rails): the 5, 50 and 95 %
    #: quantiles over the valid runs of each element's extra damage over the frozen cargo
    #: (``element_sloshing_effect_frozen``, percent)
    element_effect: dict = field(default_factory=dict)

    def worst_weights(self) -> dict:
        """Per track, (run, rail, segment, weight): each run's network-worst segment(s), the
        weight 1 / (number of exactly tied segments over the network) of a valid run."""
        m = np.stack([self.track_max[t] for t in self.tracks])  # (track, run)
        best = np.max(m, axis=0)
        counts = np.zeros(self.n_runs)
        for i, t in enumerate(self.tracks):
            r = self.ties[t][0]
            hit = m[i, r] == best[r]
            np.add.at(counts, r[hit], 1.0)
        out = {}
        for i, t in enumerate(self.tracks):
            r, rail, seg = self.ties[t]
            keep = (m[i, r] == best[r]) & self.valid[r]
            w = np.zeros(r.size)
            w[keep] = 1.0 / counts[r[keep]]
            out[t] = (r[keep], rail[keep], seg[keep], w[keep])
        return out


def _run_inputs(runs: xr.Dataset) -> dict:
    """The run-level variables of a track's runs that describe the train: the quantities
    of the input registry (sampled or fixed; the same on every track), not its results."""
    from railslosh.quantities.inputs import CATEGORICAL, PARAMETERS, RUN_QUANTITIES

    names = set(PARAMETERS) | set(RUN_QUANTITIES) | set(CATEGORICAL)
    names |= {f"damped_{n}" for n in PARAMETERS}  # the damped reference's own damping
    return {
        n: v
        for n, v in runs.data_vars.items()
        if v.dims == ("run",) and n in names and v.dtype.kind in "fiub"
    }


def accumulate(
    track_runs: Iterable[tuple[str, xr.Dataset]], *, threshold: float = 2.0
) -> NetworkSums:
    """The network's per-run sums from each track's ``runs.nc`` (name, Dataset with
    ``damage_profile``), one track at a time.  Every track must have the same runs."""
    acc = NetworkSums(threshold=float(threshold))
    for name, runs in track_runs:
        if "damage_profile" not in runs:
            raise StudyError(
                f"network: track '{name}' has no damage_profile in its runs.nc (the network's "
                "worst segment and km above the threshold need the profiles)"
            )
        n = runs.sizes["run"]
        if not acc.tracks:
            acc.n_runs = n
            z = np.zeros(n)
            acc.damage, acc.static, acc.km_above = z.copy(), z.copy(), z.copy()
            acc.peak = np.full(n, -np.inf)
            acc.unsafe = np.zeros(n, bool)
            acc.lift_off = np.zeros(n, bool)
            acc.valid = np.ones(n, bool)
            acc.inputs = {k: v.values.copy() for k, v in _run_inputs(runs).items()}
            acc.input_attrs = {k: dict(v.attrs) for k, v in _run_inputs(runs).items()}
            acc.unloading_limit = float(runs.attrs.get("unloading_limit", 0.6))
        elif n != acc.n_runs:
            raise StudyError(
                f"network: track '{name}' has {n} runs, the first track {acc.n_runs}: every "
                "track of a network study runs the same design rows"
            )
        acc.tracks.append(name)
        D = runs["damage_profile"].transpose("run", "rail", "segment").values.astype(float)
        static = static_damage(runs)  # (run, rail), one segment
        rel = D / static[:, :, None]
        ok = np.isfinite(rel).all(axis=(1, 2))
        acc.valid &= ok & (runs["valid"].values.astype(bool) if "valid" in runs else True)
        acc.damage += D.sum(axis=(1, 2))
        acc.static += (static * D.shape[2]).sum(axis=1)
        for ref in REFERENCES:  # (runs.nc's attribute "references" is its provenance)
            key = f"sloshing_effect_{ref}"
            if key in runs:
                tot = runs["damage_total"].transpose("run", "rail").values.astype(float)
                eff = runs[key].transpose("run", "rail").values.astype(float)
                acc.frozen.setdefault(ref, np.zeros(n))
                acc.frozen[ref] += (tot / (1.0 + eff / 100.0)).sum(axis=1)
        key = "element_sloshing_effect_frozen"
        if key in runs and "element_start" in runs.coords:
            eff = runs[key].transpose("run", "rail", "element").values.astype(float)
            valid = runs["valid"].values.astype(bool) if "valid" in runs else True
            good = ok & valid & np.isfinite(eff).any(axis=(1, 2))
            with warnings.catch_warnings():  # an element without segments: all NaN
                warnings.simplefilter("ignore", RuntimeWarning)
                qs = (
                    np.nanquantile(eff[good], EFFECT_QUANTILES, axis=0)
                    if good.any()
                    else np.full((len(EFFECT_QUANTILES), *eff.shape[1:]), np.nan)
                )
            rails = [str(r) for r in runs["rail"].values]
            acc.element_effect[name] = (runs["element_start"].values.astype(float), qs, rails)
        start = runs["segment_start"].values.astype(float)
        centre = runs["segment_centre"].values.astype(float)
        length = 2.0 * (centre - start)  # m
        acc.length_km[name] = float(length.sum()) / 1000.0
        above = (rel > threshold).any(axis=1)  # (run, segment): either rail
        acc.km_above += above @ length / 1000.0
        tmax = np.max(rel, axis=(1, 2))
        acc.track_max[name] = tmax
        # where this track's maximum lies, only in the runs where it can still be the
        # network's (the running maximum only grows): memory O(runs) but for exact ties
        live = np.flatnonzero(tmax >= acc.peak)
        r, rail, seg = np.nonzero(rel[live] == tmax[live, None, None])
        acc.ties[name] = (live[r], rail, seg)
        acc.peak = np.maximum(acc.peak, tmax)
        for flag in ("unsafe", "lift_off"):
            if flag in runs:
                hit = runs[flag].transpose("run", ...).values.astype(float).max(axis=-1) > 0.5
                getattr(acc, flag)[:] |= hit
                if flag == "unsafe":
                    acc.unsafe_share[name] = float(hit.mean())
    if not acc.tracks:
        raise StudyError("network: no tracks")
    return acc


def network_runs(acc: NetworkSums) -> xr.Dataset:
    """``network/runs.nc``: the network's per-run quantities (registry
    :mod:`railslosh.quantities.network`) beside the runs' inputs.  A run whose damage is
    withheld on some track (lift-off, a failed run) has NaN damage measures."""
    bad = ~acc.valid
    with np.errstate(divide="ignore", invalid="ignore"):
        values = {
            "network_damage_index": acc.damage / acc.static,
            "network_damage_total": acc.damage,
            "network_peak_relative_damage": acc.peak,
            "network_km_above_threshold": acc.km_above,
            "network_unsafe": acc.unsafe.astype(float),
            "network_lift_off": acc.lift_off.astype(float),
        }
        for ref, tot in acc.frozen.items():
            values[f"network_sloshing_effect_{ref}"] = 100.0 * (acc.damage / tot - 1.0)
    data = {}
    for name, v in values.items():
        v = np.asarray(v, dtype=float).copy()
        if NETWORK_OUTPUTS[name].damage:
            v[bad] = np.nan
        attrs = attrs_of(name)
        if name == "network_km_above_threshold":
            attrs["threshold"] = acc.threshold
        if name == "network_unsafe":
            attrs["unloading_limit"] = acc.unloading_limit
        data[name] = ("run", v, attrs)
    for k, v in acc.inputs.items():
        data[k] = ("run", v, acc.input_attrs.get(k, {}))
    data["valid"] = ("run", acc.valid, {"long_name": "damage valid on every track"})
    out = xr.Dataset(data, coords={"run": np.arange(acc.n_runs)})
    out.attrs.update(
        {
            "title": "Network outputs per run (railslosh)",
            "tracks": list(acc.tracks),
            "length_km": float(sum(acc.length_km.values())),
            "threshold": acc.threshold,
            "unloading_limit": acc.unloading_limit,
        }
    )
    return out


def network_output_values(runs: xr.Dataset, spec: Mapping) -> np.ndarray:
    """An output of the network (``{quantity: network_..., transform: none|log}``)."""
    q = spec["quantity"]
    if q not in NETWORK_OUTPUTS:
        raise StudyError(f"network outputs: '{q}' is not one of {', '.join(NETWORK_OUTPUTS)}")
    if q not in runs:
        raise StudyError(f"network outputs: '{q}' is not in network/runs.nc")
    y = runs[q].values.astype(float)
    if spec.get("transform", "none") == "log":
        with np.errstate(divide="ignore", invalid="ignore"):
            y = np.log(y)
    return y


def network_output_name(spec: Mapping) -> str:
    return f"{'log_' if spec.get('transform', 'none') == 'log' else ''}{spec['quantity']}"


def network_outputs(runs: xr.Dataset) -> list[dict]:
    """The network outputs that get indices: the registry's analysed ones present in the
    runs, the damage index also as its logarithm (a ratio of damages: docs/network.md)."""
    names = [n for n in analysed_names() if n in runs]
    out = [{"quantity": n} for n in names]
    if "network_damage_index" in names:
        out.insert(1, {"quantity": "network_damage_index", "transform": "log"})
    return out


def network_indices(runs: xr.Dataset, samples: xr.Dataset, analysis: Mapping) -> xr.Dataset:
    """The network outputs' indices by the study's method (the per-track index code)."""
    from railslosh.study.analysis.indices import analyse

    ind = analyse(
        runs,
        samples,
        network_outputs(runs),
        analysis,
        value_of=network_output_values,
        name_of=network_output_name,
    )
    ind.attrs["track"] = "network"
    return ind


# ------------------------------------------------------------------------- the ranking


def segment_elements(fld: xr.Dataset) -> tuple[pd.DataFrame, np.ndarray]:
    """A track's curves and straights (:func:`railslosh.track.curves.track_elements`)
    and the element of each segment (the one holding its centre station)."""
    elements = track_elements(fld["station"].values, fld["curvature"].values)
    return elements, element_of(elements, fld["segment_centre"].values)


RANKING_COLUMNS = [
    "line",
    "track",
    "kind",
    "km",
    "km_start",
    "km_end",
    "radius_m",
    "side",
    "rail",
    "relative_damage_p95",
    "p_worst",
    "p_hot_spot",
    "extra_over_frozen_p05",
    "extra_over_frozen_median",
    "extra_over_frozen_p95",
    "lon",
    "lat",
    "at_track_start",
]


def hot_spot_ranking(
    acc: NetworkSums, fields: Mapping[str, xr.Dataset], lines: Mapping[str, str] | None = None
) -> pd.DataFrame:
    """One row per curve and rail of every track (and per straight and rail that held the
    network's worst segment in some run): line, track, km of the element's worst segment
    (by its 95 % quantile), radius, side, rail, that 95 % quantile of the relative damage,
    ``p_worst`` (the share of the valid runs whose network-worst segment lies in the
    element and rail; exact ties share a run) and the track's own ``p_hot_spot``.  Sorted
    by p_worst, then the 95 % quantile, both descending."""
    lines = lines or {}
    weights = acc.worst_weights()
    n_valid = max(int(acc.valid.sum()), 1)
    rows = []
    for t in acc.tracks:
        fld = fields.get(t)
        if fld is None or fld.attrs.get("refused") or "curvature" not in fld:
            continue
        elements, which = segment_elements(fld)
        rails = [str(r) for r in fld["rail"].values]
        q = [float(v) for v in fld["quantile"].values]
        i95 = q.index(0.95) if 0.95 in q else None
        r, rail, seg, w = weights[t]
        p_worst = np.zeros((len(rails), len(elements)))
        np.add.at(p_worst, (rail, which[seg]), w)
        p_worst /= n_valid
        geo = "x" in fld.coords and fld.attrs.get("crs", "local") != "local"
        effect = element_effects(acc, t, elements, rails)
        for j, rname in enumerate(rails):
            f = fld.sel(rail=rname)
            rel = f["relative_damage_quantile"].transpose("quantile", "segment").values
            rank = rel[i95] if i95 is not None else f["relative_damage_mean"].values
            ph = f["p_hot_spot"].values if "p_hot_spot" in f else np.zeros(rank.size)
            for e in np.unique(which):
                el = elements.iloc[e]
                if el["kind"] != "curve" and p_worst[j, e] <= 0:
                    continue
                segs = np.flatnonzero(which == e)
                worst = segs[np.argmax(rank[segs])]
                rows.append(
                    {
                        "line": lines.get(t, t),
                        "track": t,
                        "kind": el["kind"],
                        "km": float(fld["segment_centre"].values[worst]) / 1000.0,
                        "km_start": el["start"] / 1000.0,
                        "km_end": el["end"] / 1000.0,
                        "radius_m": float(el["radius_m"]),
                        "side": el["side"],
                        "rail": rname,
                        "relative_damage_p95": float(rank[worst]),
                        "p_worst": float(p_worst[j, e]),
                        "p_hot_spot": float(ph[segs].sum()),
                        "extra_over_frozen_p05": float(effect[0, j, e]),
                        "extra_over_frozen_median": float(effect[1, j, e]),
                        "extra_over_frozen_p95": float(effect[2, j, e]),
                        "lon": float(fld["x"].values[worst]) if geo else np.nan,
                        "lat": float(fld["y"].values[worst]) if geo else np.nan,
                        # the track starts inside this curve: the car arrives through the
                        # lead-in's invented transition, whose end excites the roll mode
                        # (docs/network.md, "Where a track starts in a curve")
                        "at_track_start": bool(el["kind"] == "curve" and el["start"] <= 0.0),
                    }
                )
    df = pd.DataFrame(rows, columns=RANKING_COLUMNS)
    if df.empty:
        return df
    return df.sort_values(
        ["p_worst", "relative_damage_p95"], ascending=[False, False], kind="stable"
    ).reset_index(drop=True)


def element_effects(acc: NetworkSums, track: str, elements: pd.DataFrame, rails) -> np.ndarray:
    """(3, rail, element) the 5 %, 50 % and 95 % quantiles of each element's extra damage
    over the frozen cargo (percent) in the field's rail order; NaN where runs.nc has none
    or its elements are not those of the field (another curve threshold or track)."""
    out = np.full((len(EFFECT_QUANTILES), len(rails), len(elements)), np.nan)
    got = acc.element_effect.get(track)
    if got is None:
        return out
    start, qs, have = got
    if start.shape != (len(elements),) or not np.allclose(start, elements["start"].values):
        return out
    for j, r in enumerate(rails):
        if r in have:
            out[:, j] = qs[:, have.index(r)]
    return out


def ranking_csv(df: pd.DataFrame, path) -> None:
    """``network/hotspots.csv``: km to 3 decimals, radius to 1 m, probabilities to 4."""
    from railslosh.io.atomic import atomic_path

    out = df.copy()
    for k in ("km", "km_start", "km_end"):
        out[k] = out[k].round(3)
    out["radius_m"] = out["radius_m"].round(0)
    for k in ("lon", "lat"):
        out[k] = out[k].round(6)
    with atomic_path(path) as tmp:
        out.to_csv(tmp, index=False, float_format="%.6g")


def ranking_table(df: pd.DataFrame, k: int = 10) -> list[list[str]]:
    """The ``k`` first rows of the ranking as the report's table (header first)."""
    head = ["#", "line", "track", "km", "radius (m)", "side", "rail"]
    head += ["relative damage p95", "P(worst on network)", "extra over frozen, median (5–95 %)"]
    body = []
    for i, r in enumerate(df.head(k).itertuples(), start=1):
        body.append(
            [
                str(i),
                str(r.line),
                f"`{r.track}`",
                f"{r.km:.3f}" + (" (track start)" if getattr(r, "at_track_start", False) else ""),
                "–" if not np.isfinite(r.radius_m) else f"{r.radius_m:.0f}",
                r.side or "–",
                r.rail,
                f"{r.relative_damage_p95:.2f}",
                f"{r.p_worst:.3f}",
                _effect_cell(r),
            ]
        )
    return [head, *body]


def _effect_cell(r) -> str:
    """'+1.2 % (-0.3 to +2.9 %)': an element's extra damage over the frozen cargo."""
    med = getattr(r, "extra_over_frozen_median", np.nan)
    if not np.isfinite(med):
        return "–"
    lo, hi = r.extra_over_frozen_p05, r.extra_over_frozen_p95
    return f"{med:+.2f} % ({lo:+.2f} to {hi:+.2f} %)"


def per_track_summary(acc: NetworkSums, ranking: pd.DataFrame) -> dict:
    """Per track: analysed length (km), curves, max q95 of the relative damage, P(worst on
    network) (the sum of its rows) and the share of runs over the unloading limit there,
    for the lines table (``network/lines.csv``)."""
    out = {}
    for t in acc.tracks:
        rows = ranking[ranking["track"] == t] if not ranking.empty else ranking
        curves = rows[rows["kind"] == "curve"] if not rows.empty else rows
        n_curves = len(curves.drop_duplicates(["km_start"])) if not curves.empty else 0
        out[t] = {
            "length_km": acc.length_km[t],
            "curves": n_curves,
            "max_p95": float(rows["relative_damage_p95"].max()) if not rows.empty else np.nan,
            "p_worst": float(rows["p_worst"].sum()) if not rows.empty else 0.0,
            "unsafe_share": acc.unsafe_share.get(t, np.nan),
        }
    return out


# ------------------------------------------------------------------------- the GeoJSON


def segment_radius(fld: xr.Dataset) -> np.ndarray:
    """Per segment, the radius (m) of the curve holding its centre; NaN on a straight."""
    elements, which = segment_elements(fld)
    return elements["radius_m"].values[which]


def network_geojson(
    fields: Mapping[str, xr.Dataset],
    lines: Mapping[str, str] | None = None,
    origins: Mapping[str, object] | None = None,
    *,
    path=None,
) -> dict:
    """One RFC 7946 FeatureCollection of all segments of all lines: each track's
    :func:`railslosh.study.analysis.geojson.segments_geojson` features (both rails offset by
    half the contact arm) with ``line``, ``track``, ``km`` (the segment centre, 3 decimals)
    and ``curve_radius_m`` (null on a straight) added to their properties.  A track with no
    place on the Earth (local metres, no origin) or no field is listed under ``skipped``."""
    from railslosh.io.geojson import write_geojson
    from railslosh.study.analysis.geojson import RAIL_OFFSET, segments_geojson
    from railslosh.study.analysis.rail_field import xy_of

    lines, origins = lines or {}, origins or {}
    features, skipped = [], {}
    for t, fld in fields.items():
        why = fld.attrs.get("refused", "") if fld is not None else "no field"
        crs = fld.attrs.get("crs", "local") if not why else "local"
        if not why and crs == "local" and origins.get(t) is None:
            why = "in local metres with no origin: no place on the Earth"
        if why:
            skipped[t] = why
            continue
        radius = segment_radius(fld) if "curvature" in fld else None
        km = np.round(fld["segment_centre"].values / 1000.0, 3)
        extra = {
            "line": [lines.get(t, t)] * km.size,
            "track": [t] * km.size,
            "km": km.tolist(),
            "curve_radius_m": (
                [None if not np.isfinite(v) else round(float(v), 1) for v in radius]
                if radius is not None
                else [None] * km.size
            ),
        }
        fc = segments_geojson(
            fld,
            fld,
            xy_of(fld),
            crs,
            origin=origins.get(t),
            columns=extra,
        )
        features += fc["features"]
    fc = {"type": "FeatureCollection", "name": "network", "features": features}
    if features:
        fc["rail_offset_m"] = RAIL_OFFSET
    if skipped:
        fc["skipped"] = skipped
    if path is not None:
        write_geojson(fc, path)
    return fc


# ------------------------------------------------------------------------- the whole step


def lines_csv(summary: Mapping[str, dict], lines: Mapping[str, str], path) -> None:
    """``network/lines.csv``: one row per track (the report's table of the lines)."""
    from railslosh.io.atomic import atomic_path

    df = pd.DataFrame(
        [{"track": t, "line": lines.get(t, t), **s} for t, s in summary.items()],
        columns=["track", "line", "length_km", "curves", "max_p95", "p_worst", "unsafe_share"],
    )
    with atomic_path(path) as tmp:
        df.to_csv(tmp, index=False, float_format="%.6g")


def analyse_network(
    track_runs: Iterable[tuple[str, xr.Dataset]],
    fields: Mapping[str, xr.Dataset],
    samples: xr.Dataset,
    *,
    analysis: Mapping,
    threshold: float = 2.0,
    lines: Mapping[str, str] | None = None,
) -> dict:
    """The network's answers: ``runs`` (Dataset), ``indices`` (Dataset or None with the
    reason in ``refused``), ``ranking`` (DataFrame) and ``summary`` (per track)."""
    acc = accumulate(track_runs, threshold=threshold)
    runs = network_runs(acc)
    try:
        indices, refused = network_indices(runs, samples, analysis), ""
    except StudyError as exc:  # e.g. every output refused
        indices, refused = None, str(exc)
    ranking = hot_spot_ranking(acc, fields, lines)
    return {
        "runs": runs,
        "indices": indices,
        "refused": refused,
        "ranking": ranking,
        "summary": per_track_summary(acc, ranking),
    }
