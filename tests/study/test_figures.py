"""Figures an engineer can read (issue 24): labels from the registries, legends off the data,
map labels that do not overlap, colour bars that fit the map, north-up plan views, no
empty panels.  Each rule checked on the drawn matplotlib objects (window extents)."""

import json
import re

import numpy as np
import pytest
import xarray as xr
from railslosh.quantities import inputs as input_registry
from railslosh.quantities import outputs as output_registry
from railslosh.study.analysis.hotspots import hot_spot_stats
from railslosh.study.analysis.segment_indices import field_indices
from railslosh.study.report import labels, maps, plots
from railslosh.track import plot as track_plot
from railslosh.track.planview import plan_view_dataset
from railslosh.track.polyline import load_geojson, project_lonlat
from SALib.sample import sobol as salib_sample

#: a code name: lower-case words joined by underscores (mathtext subscripts are $a_{b}$)
CODE = re.compile(r"\b[a-z][a-z0-9]*(?:_[a-z0-9]+)+\b")
NAMES = ["fill_level", "liquid_damping", "speed_kmh"]


def code_names(text: str) -> list[str]:
    return CODE.findall(re.sub(r"\$[^$]*\$", "", text))


@pytest.fixture
def figures(monkeypatch):
    """Every figure the plot functions save, drawn (so window extents are final)."""
    saved = []
    for mod in (plots, maps, track_plot):
        real = mod.save_figure

        def capture(fig, path, *a, _real=real, **kw):
            out = _real(fig, path, *a, **kw)
            fig.draw_without_rendering()
            saved.append(fig)
            return out

        monkeypatch.setattr(mod, "save_figure", capture)
    return saved


def texts(fig) -> list[str]:
    out = [t.get_text() for t in fig.texts]
    if getattr(fig, "_suptitle", None) is not None:
        out.append(fig._suptitle.get_text())
    for leg in fig.legends:
        out += [t.get_text() for t in leg.get_texts()] + [leg.get_title().get_text()]
    for ax in fig.axes:
        out += [ax.get_title(loc) for loc in ("left", "center", "right")]
        out += [ax.get_xlabel(), ax.get_ylabel()]
        out += [t.get_text() for t in ax.get_xticklabels() + ax.get_yticklabels()]
        out += [t.get_text() for t in ax.texts]
        if ax.get_legend() is not None:
            leg = ax.get_legend()
            out += [t.get_text() for t in leg.get_texts()] + [leg.get_title().get_text()]
    return [t for t in out if t]


def extent(artist):
    return artist.get_window_extent(artist.figure._get_renderer())


# ------------------------------------------------------------------------------ toy study
def toy(n=16, nseg=62, seed=1):
    """runs.nc-, indices.nc- and field-like Datasets of a 3-parameter Sobol design on a
    620 m track with three curves (one left, two right)."""
    prob = {"num_vars": 3, "names": NAMES, "bounds": [[0.3, 0.9], [1000, 5000], [30, 70]]}
    X = salib_sample.sample(prob, n, calc_second_order=False, seed=seed)
    st = np.linspace(0, 620, 1241)
    kap = np.interp(
        st,
        [0, 60, 80, 150, 170, 240, 260, 330, 350, 420, 440, 620],
        [0, 0, 1 / 300, 1 / 300, 0, 0, -1 / 250, -1 / 250, 0, 0, -1 / 400, -1 / 400],
    )
    start = 10.0 * np.arange(nseg)
    centre = start + 5.0
    k_seg = np.abs(np.interp(centre, st, kap))
    u = (X[:, [2]] / 50.0) ** 2 * (1 + 0.3 * X[:, [0]])
    rng = np.random.default_rng(seed)
    right = 20 + 300 * k_seg[None] * u + 0.01 * np.sin(centre / 30.0)[None] * X[:, [1]] / 1000
    right += (k_seg > 0)[None] * rng.normal(0, 0.5, right.shape)  # hot spots in every curve
    left = 20 - 100 * k_seg[None] * u + 0.01 * X[:, [0]]
    dp = np.exp(np.stack([right, left], axis=1))
    runs = xr.Dataset(
        {"damage_profile": (("run", "rail", "segment"), dp)},
        coords={
            "run": np.arange(len(X)),
            "rail": ["right", "left"],
            "segment": np.arange(nseg),
            "segment_start": ("segment", start),
            "segment_centre": ("segment", centre),
        },
        attrs={"segment_length": 10.0, "track": "toy"},
    )
    for i, name in enumerate(NAMES):
        runs[name] = ("run", X[:, i])
    runs["damage_total"] = (("run", "rail"), dp.sum(axis=-1))
    runs["damage_index"] = runs["damage_total"] / (np.exp(20.0) * nseg)
    runs["hot_spot_ratio"] = (("run", "rail"), dp.max(axis=-1) / dp.min(axis=-1))
    runs["unloading_ratio"] = (("run", "rail"), np.tile(0.1 * X[:, [2]] / 30, (1, 2)))
    runs["lift_off"] = xr.zeros_like(runs["unloading_ratio"])
    runs["unsafe"] = (runs["unloading_ratio"] > 0.2).astype(float)
    runs["stable"] = ("run", np.ones(len(X), bool))
    outputs = ["log_hot_spot_ratio_right", "sloshing_effect_damped_right", "unloading_ratio_left"]
    nb = [4, 8, 16]
    ind = xr.Dataset(
        {
            v: (("output", "parameter"), rng.uniform(0, 0.5, (3, 3)))
            for v in ("S1", "ST", "S1_conf", "ST_conf")
        }
        | {
            v: (("output", "base_samples", "parameter"), rng.uniform(0, 0.5, (3, 3, 3)))
            for v in ("S1_convergence", "ST_convergence", "ST_conf_convergence")
        },
        coords={"output": outputs, "parameter": NAMES, "base_samples": nb},
        attrs={"track": "toy"},
    )
    f = field_indices(runs, prob, num_resamples=10, seed=1)
    h = hot_spot_stats(runs, static=np.exp(20.0), field=f)
    h = h.assign_coords(station=st)
    h["curvature"] = ("station", kap)
    return runs, ind, f, h, (st, kap, plan_view_dataset(st, kap))


# ------------------------------------------------------------------------------ labels
@pytest.mark.parametrize("transform", ["none", "log"])
def test_output_labels_are_words_with_the_registry_unit(transform):
    for name in output_registry.analysable_names():
        for rail in output_registry.RAILS:
            text = labels.output_label({"quantity": name, "rail": rail, "transform": transform})
            assert not code_names(text), text
            unit = labels.unit_text(output_registry.spec_of(name).units)
            assert text.endswith(f", {rail} rail [{'-' if transform == 'log' else unit}]"), text
            stored = f"{'log_' if transform == 'log' else ''}{name}_{rail}"
            assert labels.output_label(stored) == text
    assert labels.output_label("log_hot_spot_ratio_right") == (
        "ln(max/min segment damage), right rail [-]"
    )


def test_parameter_labels_are_words_with_the_registry_unit():
    for name, spec in input_registry.INPUTS.items():
        text = labels.parameter_label(name)
        assert not code_names(text), text
        assert text.endswith(f"[{labels.unit_text(spec.unit)}]"), text
    assert labels.parameter_label("speed_kmh") == "speed $v$ [km/h]"


# ------------------------------------------------------------------------------ study figures
def test_study_figures_use_no_code_names(tmp_path, figures):
    runs, ind, f, h, (st, kap, plan) = toy()
    spec = {"quantity": "hot_spot_ratio", "rail": "right", "transform": "log"}
    plots.plot_indices(ind, tmp_path / "i.png")
    plots.plot_convergence(ind, tmp_path / "c.png")
    plots.plot_scatter(runs, NAMES, spec, tmp_path / "s.png")
    plots.plot_profiles(runs, tmp_path / "p.png")
    plots.plot_validity(runs, ind, tmp_path / "v.png")
    maps.plot_map(h, plan, "relative_damage_p95", tmp_path / "m.png")
    maps.plot_dominant_map(h, plan, tmp_path / "d.png")
    maps.plot_along_track(h, f, tmp_path / "a.png", station=st, curvature=kap)
    assert len(figures) == 8
    for fig in figures:
        all_text = texts(fig)
        assert all_text
        for t in all_text:
            assert not code_names(t), t


def _data_axes(fig):
    """The axes that show data (not colour bars)."""
    return [ax for ax in fig.axes if ax.get_label() != "<colorbar>" and ax.get_visible()]


def test_legends_do_not_cover_the_data(tmp_path, figures):
    runs, ind, f, h, (st, kap, plan) = toy()
    maps.plot_along_track(h, f, tmp_path / "a.png", station=st, curvature=kap)
    plots.plot_profiles(runs, tmp_path / "p.png")
    plots.plot_indices(ind, tmp_path / "i.png")
    plots.plot_validity(runs, ind, tmp_path / "v.png")
    maps.plot_dominant_map(h, plan, tmp_path / "d.png")
    for fig in figures:
        legends = [*fig.legends, *(ax.get_legend() for ax in fig.axes if ax.get_legend())]
        assert legends
        for leg in legends:
            box = extent(leg)
            for ax in _data_axes(fig):
                assert not box.overlaps(extent(ax.patch)), (ax.get_title(), box)


def test_map_labels_do_not_overlap_and_stay_off_the_ticks(tmp_path, figures):
    runs, ind, f, h, (st, kap, plan) = toy()
    maps.plot_map(h, plan, "relative_damage_p95", tmp_path / "m.png", k=5)
    (fig,) = figures
    ax = _data_axes(fig)[0]
    anns = [t for t in ax.texts if t.get_text().startswith("km ")]
    assert len(anns) >= 2  # the toy track has three curves with hot spots
    boxes = [extent(a) for a in anns]
    frame = extent(ax.patch)
    (marks,) = [ln for ln in ax.lines if ln.get_marker() == "o"]  # the hot spots' circles
    marks = ax.transData.transform(np.column_stack(marks.get_data()))
    for i, b in enumerate(boxes):
        assert frame.x0 <= b.x0 and b.x1 <= frame.x1 and frame.y0 <= b.y0 and b.y1 <= frame.y1
        for c in boxes[i + 1 :]:
            assert not b.overlaps(c)
        assert not any(b.contains(mx, my) for mx, my in marks)  # no hot spot hidden
    # one label per curve: the km of each lies in a different element
    km = sorted(float(a.get_text().split()[1].rstrip(",")) for a in anns)
    assert len(set(np.searchsorted([0.07, 0.16, 0.25, 0.34, 0.43], km))) == len(km)


def test_map_colour_bar_fits_below_the_map(tmp_path, figures):
    runs, ind, f, h, (st, kap, plan) = toy()
    maps.plot_map(h, plan, "relative_damage_p95", tmp_path / "m.png")
    (fig,) = figures
    (cbar,) = [ax for ax in fig.axes if ax.get_label() == "<colorbar>"]
    (ax,) = _data_axes(fig)
    cb, mb = extent(cbar), extent(ax)
    assert cb.y1 < mb.y0  # below the map
    assert cb.width <= mb.width and cb.height < 0.2 * mb.height
    w, hgt = fig.get_size_inches()
    xy = np.column_stack([plan["x"].values, plan["y"].values])
    aspect = np.ptp(xy[:, 1]) / np.ptp(xy[:, 0])
    assert hgt <= maps.MAP_WIDTH * max(aspect, maps.MAP_HEIGHT[0] / maps.MAP_WIDTH) + 1.5


# ------------------------------------------------------------------------------ track plot
def _lonlat_line(tmp_path):
    """A 2 km GeoJSON line near 48 deg N heading north-east, then turning to the north."""
    t = np.linspace(0, 1, 60)
    lon = 15.6 + 0.012 * np.sin(0.5 * np.pi * t)
    lat = 48.2 + 0.012 * t + 0.004 * t**2
    path = tmp_path / "line.geojson"
    feature = {
        "type": "Feature",
        "properties": {"name": "toy line"},
        "geometry": {"type": "LineString", "coordinates": np.column_stack([lon, lat]).tolist()},
    }
    path.write_text(json.dumps({"type": "FeatureCollection", "features": [feature]}))
    return path, lon, lat


def test_track_plot_of_a_lonlat_track_is_north_up_with_equal_scales(tmp_path, figures):
    path, lon, lat = _lonlat_line(tmp_path)
    track = load_geojson(path, ds=1.0)
    track_plot.plot_track(track, tmp_path / "t.png")
    (fig,) = figures
    plan = fig.axes[0]
    assert plan.get_aspect() == 1.0
    assert "north" in plan.get_ylabel() and "east" in plan.get_xlabel()
    x, y = plan.lines[0].get_data()
    ex, ny = project_lonlat(lon, lat)
    scale = 1e-3 if "(km)" in plan.get_xlabel() else 1.0
    np.testing.assert_allclose(x, ex * scale, atol=1e-9)
    np.testing.assert_allclose(y, ny * scale, atol=1e-9)
    assert np.corrcoef(y, lat)[0, 1] > 0.99 and np.corrcoef(x, lon)[0, 1] > 0.99
    # no cant on a plan-view polyline: no cant panel, and the figure says so
    assert len(fig.axes) == 2
    assert "no cant" in fig.axes[1].get_title()


def test_track_plot_of_a_local_track_says_what_x_is(tmp_path, figures):
    from railslosh.track.geometry import track_from_arrays

    track = track_from_arrays(
        [0, 100, 200, 400], [0, 0, 1 / 300, 1 / 300], [0, 0, 0.05, 0.05], ds=0.5, name="t"
    )
    track_plot.plot_track(track, tmp_path / "t.png")
    (fig,) = figures
    assert "first heading" in fig.axes[0].get_xlabel()
    assert "first heading" in fig.axes[0].get_ylabel()
    assert len(fig.axes) == 3  # with cant: its panel
    assert np.ptp(fig.axes[2].lines[0].get_ydata()) == pytest.approx(50.0)
