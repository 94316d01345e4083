"""Figures of mtshapelets.plotting: valid PNGs, and the data they show is the model's."""

import subprocess
import sys

import numpy as np
import pytest

from mtshapelets.dataset import Dataset, Episode
from mtshapelets.detector import ShapeletEventDetector
from mtshapelets.learning.thresholds import train_threshold
from mtshapelets.plotting import (
    channel_colors,
    place_shapelet,
    plot_detection,
    plot_parameter_influence,
    plot_shapelets,
    plot_threshold,
    threshold_curves,
)
from toydata import toy_dataset

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PARAMS = {"sl_max": 20, "n_lengths": 2, "w_ext": 5}


def assert_png(path):
    data = path.read_bytes()
    assert data[:8] == PNG_MAGIC
    assert len(data) > 5000  # a drawn figure, not an empty canvas
    from matplotlib.image import imread

    img = imread(path)
    assert img.ndim == 3 and img.shape[0] > 200 and img.shape[1] > 200
    # not a blank page: a good share of pixels is not white
    assert (img[..., :3] < 0.9).any(axis=2).mean() > 0.01


@pytest.fixture(scope="module")
def toy():
    series, _labels, events = toy_dataset(seed=3, n=30)
    ds = Dataset([Episode(s, events=e) for s, e in zip(series, events, strict=True)])
    det = ShapeletEventDetector(**PARAMS).fit(ds.series, ds.labels)
    return ds, det


def test_threshold_figure_shows_the_models_delta_and_the_kde_it_was_chosen_from(toy, tmp_path):
    ds, det = toy
    for label in det.classes_:
        path = tmp_path / f"t_{label}.png"
        fig = plot_threshold(det, ds.series, ds.labels, label, path=path)
        assert_png(path)
        data = fig.mts_data
        shp = det.shapelets_[label]
        assert data["delta"] == shp.delta
        k = det.classes_.index(label)
        np.testing.assert_array_equal(data["bmd"], det.transform(ds.series)[:, k])
        np.testing.assert_array_equal(data["contains"], [label in lab for lab in ds.labels])
        # on the training data, Alg. 3 on the plotted BMDs gives the model's delta again
        assert train_threshold(data["bmd"], data["contains"]).delta == pytest.approx(shp.delta)
        # the dashed vertical line of the figure is at delta in both panels
        xs = [
            line.get_xdata()[0]
            for ax in fig.axes
            for line in ax.get_lines()
            if line.get_linestyle() == "--"
        ]
        assert xs == [pytest.approx(shp.delta)] * 2
        if shp.provenance.get("threshold") == "kde":
            step = data["grid"][1] - data["grid"][0]
            assert min(abs(c - shp.delta) for c in data["crossings"]) <= step


def test_threshold_curves_equal_scipy_gaussian_kde_and_eq3():
    from scipy.stats import gaussian_kde

    rng = np.random.default_rng(0)
    pos = rng.normal(0.2, 0.05, 15)
    neg = rng.normal(0.7, 0.1, 40)
    d = np.r_[pos, neg, np.inf]
    y = np.r_[np.ones(15, bool), np.zeros(41, bool)]
    c = threshold_curves(d, y)
    g = c["grid"]
    np.testing.assert_allclose(c["f_pos"], gaussian_kde(pos)(g), rtol=1e-9, atol=1e-300)
    np.testing.assert_allclose(c["f_neg"], gaussian_kde(neg)(g), rtol=1e-9, atol=1e-300)
    p = 15 / 56  # priors over all episodes, the infinite one included
    assert c["p_pos"] == pytest.approx(p)
    num = p * gaussian_kde(pos)(g)
    expect = num / (num + (1 - p) * gaussian_kde(neg)(g))
    ok = np.isfinite(expect)
    np.testing.assert_allclose(c["P_c"][ok], expect[ok], atol=1e-9)
    assert len(c["crossings"]) >= 1
    # densities integrate to one over a grid spanning three bandwidths
    from scipy.integrate import trapezoid

    assert trapezoid(c["f_pos"], g) == pytest.approx(1.0, abs=0.01)


def test_threshold_curves_without_a_kde_still_return_the_priors():
    c = threshold_curves([0.3, 0.3, 0.9, 1.0], [1, 1, 0, 0])  # no spread on one side
    assert c["f_pos"] is None and c["P_c"] is None and c["f_neg"] is not None
    assert c["p_pos"] == 0.5


def test_detection_figure_marks_exactly_what_detect_finds(toy, tmp_path):
    ds, det = toy
    checked = 0
    for i, ep in enumerate(ds):
        for label in det.classes_:
            if label not in ep.events:
                continue
            path = tmp_path / f"d_{i}_{label}.png"
            fig = plot_detection(
                det,
                ep.series,
                label,
                events=ep.events,
                dim_names=ds.dim_names,
                rate=ds.rate,
                path=path,
            )
            data = fig.mts_data
            expect = [e.index for e in det.detect(ep.series) if e.label == label]
            assert data["indices"] == expect
            assert data["truth"] == ep.events[label]
            shp = det.shapelets_[label]
            np.testing.assert_array_equal(data["clipped"], np.minimum(data["profile"], shp.delta))
            assert all(data["clipped"][o] < shp.delta for o in data["offsets"])
            assert [o + shp.length // 2 for o in data["offsets"]] == expect
            for _o, placed in zip(data["offsets"], data["placed"], strict=True):
                assert placed.shape == shp.values.shape
            # the markers of the bottom panel sit at the detections (seconds)
            markers = [ln for ln in fig.axes[-1].get_lines() if ln.get_marker() == "o"]
            if expect:
                np.testing.assert_allclose(markers[0].get_xdata(), np.array(expect) / ds.rate)
            if checked < 2:
                assert_png(path)
            checked += 1
            if checked >= 6:
                return
    assert checked > 0


def test_detection_accepts_plain_truth_indices_and_refuses_unknown_classes(toy):
    ds, det = toy
    label = det.classes_[0]
    fig = plot_detection(det, ds.series[0], label, events=[5, 10])
    assert fig.mts_data["truth"] == [5, 10]
    with pytest.raises(ValueError, match="no shapelet for 'nope'"):
        plot_detection(det, ds.series[0], "nope")
    with pytest.raises(ValueError, match="fitted"):
        plot_detection(ShapeletEventDetector(), ds.series[0], label)


def test_place_shapelet_inverts_the_z_normalisation(rng):
    w = rng.normal(3.0, 2.0, size=(20, 2))
    z = (w - w.mean(0)) / w.std(0)
    np.testing.assert_allclose(place_shapelet(z, w, sigma_min=0.1), w)
    flat = np.full((20, 1), 4.0) + rng.normal(0, 1e-3, (20, 1))
    zf = flat - flat.mean(0)  # std below sigma_min: only centred
    np.testing.assert_allclose(place_shapelet(zf, flat, sigma_min=0.1), flat)


def test_shapelet_figure_has_one_panel_per_class_in_channel_colours(toy, tmp_path):
    ds, det = toy
    path = tmp_path / "s.png"
    fig = plot_shapelets(det, dim_names=ds.dim_names, rate=ds.rate, path=path)
    assert_png(path)
    data = fig.mts_data
    assert sorted(data["classes"]) == sorted(det.classes_)
    colours = channel_colors(ds.dim_names)
    from matplotlib.colors import to_hex

    drawn = [ax for ax in fig.axes if ax.get_lines()]
    assert len(drawn) == len(det.classes_)
    for ax, label in zip(drawn, data["classes"], strict=True):
        shp = det.shapelets_[label]
        names = [ds.dim_names[d] for d in shp.dims]
        assert data["panels"][label]["dims"] == names
        assert [to_hex(ln.get_color()) for ln in ax.get_lines()] == [colours[n] for n in names]
        for ln, j in zip(ax.get_lines(), range(len(names)), strict=True):
            np.testing.assert_array_equal(ln.get_ydata(), shp.values[:, j])
        assert label in ax.get_title()


def test_channel_colours_follow_names_not_positions():
    a = channel_colors(["x", "y", "z"])
    b = channel_colors(["z", "x"])
    assert a["z"] == b["z"] and a["x"] == b["x"]
    assert len(set(a.values())) == 3
    wrench = channel_colors(["fx", "fy", "fz", "tx", "ty", "tz"])
    assert len(set(wrench.values())) == 6
    other = channel_colors(["x", "p", "q"])
    assert len(set(other.values())) == 3 and other["x"] == a["x"]


SWEEP_DOC = {
    "grid": {"d_max": [0.3, 0.5], "pruning": ["both", "cluster"]},
    "design": "grid",
    "split": {"folds": 3, "seed": 0},
    "points": [
        {
            "varied": {"d_max": d, "pruning": p},
            "average": {"precision": pr, "recall": rc},
            "mean_fit_seconds": t,
            "fit_seconds": [t],
        }
        for (d, p, pr, rc, t) in [
            (0.3, "both", 0.9, 1.0, 2.0),
            (0.3, "cluster", 0.8, 0.9, 4.0),
            (0.5, "both", 1.0, 0.95, 1.0),
            (0.5, "cluster", 0.7, None, 3.0),
        ]
    ],
}


def test_parameter_influence_figure_averages_over_the_rest_of_the_grid(tmp_path):
    path = tmp_path / "sweep.png"
    fig = plot_parameter_influence(SWEEP_DOC, path=path)
    assert_png(path)
    d = fig.mts_data
    assert d["d_max"]["precision"] == pytest.approx([0.85, 0.85])
    assert d["d_max"]["precision_min"] == [0.8, 0.7]
    assert d["d_max"]["recall"] == pytest.approx([0.95, 0.95])  # undefined recall left out
    assert d["pruning"]["fit_seconds"] == pytest.approx([1.5, 3.5])
    assert d["pruning"]["n_points"] == [2, 2]
    # one panel per parameter, each with its twin time axis
    assert sum(1 for ax in fig.axes if ax.get_lines()) == 4
    with pytest.raises(ValueError, match="not a sweep"):
        plot_parameter_influence({"points": []})


def test_core_never_imports_matplotlib_and_plotting_leaves_its_state_alone():
    code = """
import sys
import mtshapelets as mts
from mtshapelets import detector, distance, detection, evaluation, streaming
from mtshapelets.learning import pipeline, thresholds
mts.ShapeletEventDetector
assert "matplotlib" not in sys.modules, "core imported matplotlib"
import matplotlib
before = dict(dict.items(matplotlib.rcParams))  # raw: no backend resolution
backend = matplotlib.rcParams._get_backend_or_none()
import numpy as np
from mtshapelets.plotting import plot_parameter_influence
doc = {"grid": {"w_ext": [5, 9]}, "points": [
    {"varied": {"w_ext": 5}, "average": {"precision": 1.0, "recall": 1.0},
     "mean_fit_seconds": 1.0},
    {"varied": {"w_ext": 9}, "average": {"precision": 0.5, "recall": 1.0},
     "mean_fit_seconds": 2.0}]}
plot_parameter_influence(doc).savefig(sys.argv[1])
assert "matplotlib.pyplot" not in sys.modules, "pyplot imported"
assert dict(dict.items(matplotlib.rcParams)) == before, "rcParams changed"
assert matplotlib.rcParams._get_backend_or_none() == backend, "backend selected"
print("ok")
"""
    import tempfile

    with tempfile.TemporaryDirectory() as d:
        out = subprocess.run(
            [sys.executable, "-c", code, f"{d}/f.png"],
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
