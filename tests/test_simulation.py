import ast
import csv
import math
from collections import Counter

import numpy as np
import pytest

from mtshapelets.cli.main import main
from mtshapelets.dataset import Dataset
from mtshapelets.io.dbcsv import load_db_csv
from mtshapelets.simulation import (
    DEFAULT_MIX,
    EVENT_CLASSES,
    RECORDING_KINDS,
    Scenario,
    physics,
    simulate_wiping,
)
from mtshapelets.simulation.composition import episodes_per_recording, plan_recordings
from mtshapelets.simulation.episodes import base_kind, simulate_recording
from mtshapelets.simulation.trajectory import cruise, hold, minimum_jerk, sample_segments

TABLE_I = {
    "wipe_start": 370,
    "wipe_end": 360,
    "force_inc": 30,
    "force_dec": 30,
    "slide_left_start": 30,
    "slide_left_end": 30,
    "slide_right_start": 30,
    "slide_right_end": 30,
    "movable_box": 70,
    "fixed_screw": 160,
}


def read_db_csv_independently(path):
    """A reader that shares no code with the library: csv + ast.literal_eval."""
    csv.field_size_limit(1 << 30)
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh, delimiter=";"))
    header, body = rows[0], rows[1:]
    out = []
    for row in body:
        rec = dict(zip(header, row, strict=True))
        out.append(
            {
                "t": ast.literal_eval(rec["t"]),
                "x": ast.literal_eval(rec["x"]),
                "y": ast.literal_eval(rec["y"]),
                "z": ast.literal_eval(rec["z"]),
                "label": ast.literal_eval(rec["label"]),
                "time_stamps": ast.literal_eval(rec["time_stamps"]),
            }
        )
    return header, out


@pytest.fixture(scope="module")
def default_file(tmp_path_factory):
    """`mtshapelets simulate out.csv --seed 1`, the acceptance command."""
    path = tmp_path_factory.mktemp("sim") / "out.csv"
    assert main(["simulate", str(path), "--seed", "1", "--quiet"]) == 0
    return path


@pytest.fixture(scope="module")
def default_ds(default_file):
    return load_db_csv(default_file)


# ---------------------------------------------------------------------------
# composition and the acceptance command
# ---------------------------------------------------------------------------


def test_cli_writes_table_i(default_file):
    header, rows = read_db_csv_independently(default_file)
    assert header == ["t", "x", "y", "z", "label", "time_stamps"]
    assert len(rows) == 460
    counts = Counter()
    minutes = 0.0
    for r in rows:
        n = len(r["t"])
        assert len(r["x"]) == len(r["y"]) == len(r["z"]) == n
        np.testing.assert_allclose(r["t"], np.arange(n) / 25.0, atol=1e-9)  # 25 Hz stamps
        assert len(r["label"]) == len(r["time_stamps"])
        for lab, idx in zip(r["label"], r["time_stamps"], strict=True):
            assert lab in TABLE_I
            assert all(isinstance(i, int) and 0 <= i < n for i in idx)
            counts[lab] += len(idx)
        minutes += n / 25.0 / 60.0
    assert dict(counts) == TABLE_I
    assert any(not r["label"] for r in rows)
    assert 60.0 <= minutes <= 130.0


def test_default_mix_plans_table_i_exactly():
    kinds = plan_recordings(460, DEFAULT_MIX)
    assert sum(episodes_per_recording(k) for k in kinds) == 460
    assert Counter(kinds) == Counter(dict(DEFAULT_MIX))
    expected = Counter()
    for k in kinds:
        base = base_kind(k)
        if base != "free":
            expected["wipe_start"] += 1
            expected["wipe_end"] += 0 if k.endswith("_truncated") else 1
        if base.startswith("screw"):
            expected["fixed_screw"] += int(base.split("_")[1])
        elif base.startswith("slide"):
            side = base.split("_")[1]
            expected[f"slide_{side}_start"] += 1
            expected[f"slide_{side}_end"] += 1
        elif base in ("movable_box", "force_inc", "force_dec"):
            expected[base] += 1
    assert dict(expected) == TABLE_I


@pytest.mark.parametrize("n", [1, 2, 7, 40, 99, 461])
def test_other_sizes_give_exactly_n_episodes(n):
    kinds = plan_recordings(n, DEFAULT_MIX)
    assert sum(episodes_per_recording(k) for k in kinds) == n
    if n >= 2:
        assert "free" in kinds  # sigma_min can be estimated


def test_same_seed_same_bytes_other_seed_other_bytes(tmp_path):
    a, b, c = (tmp_path / f"{k}.csv" for k in "abc")
    assert main(["simulate", str(a), "--episodes", "12", "--seed", "5", "-q"]) == 0
    assert main(["simulate", str(b), "--episodes", "12", "--seed", "5", "-q"]) == 0
    assert main(["simulate", str(c), "--episodes", "12", "--seed", "6", "-q"]) == 0
    assert a.read_bytes() == b.read_bytes()
    assert a.read_bytes() != c.read_bytes()


def test_dataset_is_deterministic_and_round_trips(tmp_path):
    ds = simulate_wiping(14, seed=3)
    assert ds == simulate_wiping(14, seed=3)
    assert ds != simulate_wiping(14, seed=4)
    from mtshapelets.io.dbcsv import save_db_csv

    save_db_csv(ds, tmp_path / "r.csv")
    assert load_db_csv(tmp_path / "r.csv") == ds


def test_cli_reports_bad_arguments_in_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", str(tmp_path / "x.csv"), "--episodes", "0"])
    assert exc.value.code == 2
    assert "positive integer" in capsys.readouterr().err
    rc = main(["simulate", str(tmp_path / "missing" / "x.csv"), "-q"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1 and "does not exist" in err


# ---------------------------------------------------------------------------
# the data set: splits, free space, sigma_min
# ---------------------------------------------------------------------------


def test_pieces_separate_co_occurring_events(default_ds):
    labels = default_ds.labels
    assert any("wipe_start" in lab and "wipe_end" not in lab for lab in labels)
    assert any("wipe_end" in lab and "wipe_start" not in lab for lab in labels)
    for side in ("left", "right"):
        s, e = f"slide_{side}_start", f"slide_{side}_end"
        assert any(s in lab and e not in lab for lab in labels)
        assert any(e in lab and s not in lab for lab in labels)
    for ep in default_ds:
        if not ep.labels:
            assert ep.events == {}


def test_sigma_min_estimate_on_free_space_episodes(default_ds):
    from numpy.lib.stride_tricks import sliding_window_view

    free = [ep.series for ep in default_ds if not ep.labels]
    assert len(free) >= 10
    est = max(float(sliding_window_view(s, 16, axis=0).std(axis=-1).max()) for s in free)
    assert 0.25 <= est <= 0.5  # the paper estimated 0.325-0.4 N


def test_classes_and_rate(default_ds):
    assert set(default_ds.classes) == set(EVENT_CLASSES)
    assert default_ds.rate == 25.0 and default_ds.dim_names == ("x", "y", "z")


# ---------------------------------------------------------------------------
# physical sanity
# ---------------------------------------------------------------------------


def _window_mean(x, a, b):
    a, b = max(0, a), min(len(x), b)
    return float(np.mean(x[a:b]))


def test_normal_force_sign_and_range(default_ds):
    for ep in default_ds:
        ev = ep.events
        if "wipe_start" in ev and "wipe_end" in ev:
            a, b = ev["wipe_start"][0] + 10, ev["wipe_end"][0] - 5
            fz = ep.series[a:b, 2]
            assert np.median(fz) < -0.5  # pressed onto the table: z points towards it
            assert fz.min() > -9.7 - 1.0  # paper: 0 .. 9.7 N (plus sensor noise)
    peak = max(float(np.linalg.norm(s, axis=1).max()) for s in default_ds.series)
    assert 5.0 < peak < 12.0


def test_friction_opposes_motion(default_ds):
    n = 0
    for ep in default_ds:
        if ep.labels == frozenset({"wipe_start", "wipe_end"}):
            a, b = ep.events["wipe_start"][0] + 30, ep.events["wipe_end"][0] - 15
            if b - a > 20:
                assert np.median(ep.series[a:b, 0]) < -0.2  # x along the motion
                n += 1
    assert n > 50


@pytest.mark.parametrize(("side", "sign"), [("left", 1.0), ("right", -1.0)])
def test_lateral_force_sign_per_side(default_ds, side, sign):
    n = 0
    for ep in default_ds:
        ev = ep.events
        s, e = ev.get(f"slide_{side}_start"), ev.get(f"slide_{side}_end")
        if s and e:
            inside = ep.series[s[0] + 5 : e[0] - 5, 1]
            before = ep.series[max(0, s[0] - 20) : s[0] - 5, 1]
            assert sign * (np.median(inside) - np.median(before)) > 0.4
            n += 1
    assert n >= 10


def _step(series, i, dim, gap=3, width=8):
    """Mean after minus mean before sample ``i`` (skipping ``gap`` samples)."""
    x = series[:, dim]
    return _window_mean(x, i + gap, i + gap + width) - _window_mean(x, i - gap - width, i - gap)


def test_event_indices_sit_at_the_visible_change(default_ds):
    checked = Counter()
    for ep in default_ds:
        s = ep.series
        for lab, idx in ep.events.items():
            for i in idx:
                assert 0 <= i < ep.n_samples
                if lab == "wipe_start":
                    assert _step(s, i, 2) < -0.4  # normal force builds up
                elif lab == "wipe_end":
                    assert _step(s, i, 2) > 0.4  # and goes away
                elif lab == "movable_box":
                    assert _step(s, i, 0, gap=2) < -0.3  # the push adds to -x
                elif lab == "fixed_screw":
                    x = s[:, 0]
                    dip = x[max(0, i - 2) : i + 3].min()
                    assert dip < np.median(x[max(0, i - 15) : i - 4]) - 0.2  # the catch
                elif lab.startswith("slide_"):
                    sign = 1.0 if "_left_" in lab else -1.0
                    sign *= 1.0 if lab.endswith("_start") else -1.0
                    assert sign * _step(s, i, 1, gap=3, width=6) > 0.3
                elif lab in ("force_inc", "force_dec"):
                    # the ramp ends at a force_inc label and starts at a force_dec one
                    a, b = (i - 40, i - 8) if lab == "force_inc" else (i + 8, i + 40)
                    z = s[max(0, a) : b, 2]
                    slope = np.polyfit(np.arange(z.size), z, 1)[0] * 25.0  # N/s
                    # |normal force| = -z grows for force_inc, falls for force_dec
                    assert (-slope if lab == "force_inc" else slope) > 0.3
                checked[lab] += 1
    assert set(checked) == set(TABLE_I)


def test_truth_forces_are_physical():
    sc = Scenario(noise=0.0)
    kinds = ["plain", "movable_box", "screw_2", "slide_left", "slide_right", "force_inc",
             "force_dec", "free"]  # fmt: skip
    for k, kind in enumerate(kinds):
        rec = simulate_recording(kind, sc, np.random.default_rng(100 + k), keep_truth=True)
        tr = rec.truth
        ph, rate = tr.phases, tr.rate
        f = tr.force  # motion frame: x along the wipe, z towards the table
        if kind == "free":
            assert np.abs(f).max() == 0.0
            continue
        a = round((ph.starts["wipe"] + 0.6) * rate)
        b = round(ph.starts["stop"] * rate)
        assert (f[a:b, 2] < 0).all()  # the table pushes the tool up, i.e. along -z
        assert (tr.diag[:, 0] >= 0).all()  # no adhesion
        assert -f[a:b, 2].max() > 0.3 and -f[a:b, 2].min() < 9.7
        if kind.startswith("screw"):
            # friction resists the motion; the heads push a little at the rear edge
            assert np.median(f[a:b, 0]) < -0.2
        else:
            assert (f[a:b, 0] < 0).all()  # friction (and the box, the wall) resist it
        if kind.startswith("slide"):
            sign = 1.0 if kind == "slide_left" else -1.0
            wall = tr.diag[:, 2] > 0.5
            assert wall.any() and (sign * f[wall, 1] > 0).all()


def test_noise_free_pipeline_matches_the_physics():
    from mtshapelets.preprocessing import resample

    sc = Scenario(noise=0.0)
    rec = simulate_recording("screw_1", sc, np.random.default_rng(7), keep_truth=True)
    tr = rec.truth
    want = resample(tr.force, tr.rate, sc.rate)
    a = round(tr.phases.starts["wipe"] * sc.rate) + 10
    b = round(tr.phases.starts["stop"] * sc.rate)
    # what is left is the tool's inertia (small while wiping, except for the few
    # samples where the sponge catches on a screw head and is jerked over it)
    # and rounding
    keep = np.ones(b - a, dtype=bool)
    for i in rec.events.get("fixed_screw", []):
        keep[max(0, i - 4 - a) : max(0, i + 5 - a)] = False
    assert keep.sum() > 0.9 * keep.size
    np.testing.assert_allclose(rec.series[a:b][keep], want[a:b][keep], atol=0.15)


@pytest.mark.parametrize("kind", sorted(RECORDING_KINDS))
def test_every_kind_yields_its_events(kind):
    for seed in range(3):
        rec = simulate_recording(kind, Scenario(), np.random.default_rng(seed))
        base = base_kind(kind)
        labels = set(rec.events)
        if base == "free":
            assert labels == set()
            continue
        assert {"wipe_start", "wipe_end"} <= labels
        if base.startswith("screw"):
            assert len(rec.events["fixed_screw"]) == int(base.split("_")[1])
        if kind.endswith("_split") or kind.endswith("_truncated"):
            cut = rec.cut
            assert cut is not None and 0 < cut < rec.series.shape[0]
            margin = 25
            assert all(abs(i - cut) >= margin for v in rec.events.values() for i in v)


# ---------------------------------------------------------------------------
# scenario parameters
# ---------------------------------------------------------------------------


def _mean_wipe_force(ds, dim):
    vals = []
    for ep in ds:
        if ep.labels == frozenset({"wipe_start", "wipe_end"}):
            a, b = ep.events["wipe_start"][0] + 30, ep.events["wipe_end"][0] - 15
            vals.append(np.median(ep.series[a:b, dim]))
    return float(np.mean(vals))


def test_scenario_overrides_change_the_data():
    plain = {"mix": {"plain": 1}}
    base = simulate_wiping(6, seed=2, **plain)
    fast = simulate_wiping(6, seed=2, speed=(0.1, 0.1), **plain)
    assert fast.duration_s < base.duration_s - 6 * 1.5
    slippery = simulate_wiping(6, seed=2, friction=(0.1, 0.1), **plain)
    sticky = simulate_wiping(6, seed=2, friction=(0.7, 0.7), **plain)
    assert _mean_wipe_force(sticky, 0) < _mean_wipe_force(slippery, 0) - 0.5
    hard = simulate_wiping(6, seed=2, normal_force=(5.0, 5.0), **plain)
    soft = simulate_wiping(6, seed=2, normal_force=(1.5, 1.5), **plain)
    assert _mean_wipe_force(hard, 2) < _mean_wipe_force(soft, 2) - 2.5
    assert all(lab == frozenset({"wipe_start", "wipe_end"}) for lab in base.labels)


def test_noise_level_scales_free_space_noise():
    def noise(ds):
        return np.mean([np.std(np.diff(ep.series, axis=0)) for ep in ds])

    quiet = simulate_wiping(4, seed=1, mix={"free": 1}, noise=0.0)
    loud = simulate_wiping(4, seed=1, mix={"free": 1}, noise=3.0)
    assert noise(loud) > 3 * noise(quiet)


def test_heavier_box_pushes_harder():
    def push(ds):
        return np.mean([
            _step(ep.series, ep.events["movable_box"][0], 0, gap=8, width=15) for ep in ds
        ])  # fmt: skip

    light = simulate_wiping(4, seed=1, mix={"movable_box": 1}, box_mass=(0.2, 0.2))
    heavy = simulate_wiping(4, seed=1, mix={"movable_box": 1}, box_mass=(1.0, 1.0))
    assert push(heavy) < push(light) - 1.0


def test_scenario_object_and_overrides_combine():
    sc = Scenario(mix={"plain": 1, "free": 1})
    ds = simulate_wiping(4, seed=0, scenario=sc, noise=0.5)
    assert isinstance(ds, Dataset) and len(ds) == 4


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": (0.2, 0.1)}, "speed"),
        ({"speed": 0.05}, "speed"),
        ({"friction": (0.3, math.nan)}, "friction"),
        ({"normal_force": (0.0, 100.0)}, "normal_force"),
        ({"noise": -1.0}, "noise"),
        ({"physics_rate": 100.0}, "physics_rate"),
        ({"mix": {"plain": 1, "boxes": 2}}, "unknown recording kind"),
        ({"mix": {"plain": -1}}, "non-negative"),
        ({"mix": {"plain": 0}}, "no positive weight"),
        ({"colour": "red"}, "unknown scenario parameter"),
    ],
)
def test_bad_scenario_values_are_refused(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate_wiping(2, seed=0, **kwargs)


@pytest.mark.parametrize(("kwargs", "match"), [({"n_episodes": 0}, "n_episodes"),
                                               ({"seed": -1}, "seed"),
                                               ({"n_episodes": 2.5}, "n_episodes")])  # fmt: skip
def test_bad_size_or_seed(kwargs, match):
    with pytest.raises(ValueError, match=match):
        simulate_wiping(**{"n_episodes": 2, "seed": 0, **kwargs})


def test_split_only_mix_cannot_make_an_odd_count():
    with pytest.raises(ValueError, match="split recordings only"):
        plan_recordings(3, {"plain_split": 1})


# ---------------------------------------------------------------------------
# trajectories
# ---------------------------------------------------------------------------


def test_trajectory_segments_are_continuous():
    p0, p1 = np.zeros(3), np.array([0.3, 0.0, 0.0])
    segs = [hold(p0, 0.5, "a"), cruise(p0, p1, 0.05, 0.3, "b"),
            minimum_jerk(p1, p1 + np.array([0, 0, 0.1]), 1.0, "c")]  # fmt: skip
    p, v, ph = sample_segments(segs, 1000.0)
    assert p.shape == (round(ph.duration * 1000) + 1, 3)
    # no jumps: no step beyond the fastest segment's peak speed (a minimum-jerk
    # move of 0.1 m in 1 s peaks at 1.875 * 0.1 m/s)
    assert np.abs(np.diff(p, axis=0)).max() < 1.875 * 0.1 / 1000 * 1.01
    np.testing.assert_allclose(p[-1], [0.3, 0.0, 0.1], atol=1e-12)
    # velocity is the derivative of position
    np.testing.assert_allclose(np.gradient(p[:, 0], 1e-3)[1:-1], v[1:-1, 0], atol=2e-3)
    assert ph.starts["b"] == 0.5 and ph.ends["b"] == pytest.approx(0.5 + 6.3)


# ---------------------------------------------------------------------------
# the physics kernel against a slow, obvious twin
# ---------------------------------------------------------------------------


def _interp(grid, x0, dx, x):
    u = (x - x0) / dx
    if u <= 0:
        return grid[0]
    k = int(u)
    if k >= len(grid) - 1:
        return grid[-1]
    return grid[k] + (u - k) * (grid[k + 1] - grid[k])


def integrate_naive(p_cmd, v_cmd, P, h_grid, tex, screws, dt):
    """Step-by-step twin of physics.integrate with named parameters."""
    g = physics.GRAVITY
    n = len(p_cmd)
    pos = list(p_cmd[0])
    vel = list(v_cmd[0])
    bristle = [0.0, 0.0]
    box = {"x": P["box_x0"], "v": 0.0, "stuck": True}
    st = [{"state": 0, "t": 0} for _ in screws]
    force, acc, diag = np.zeros((n, 3)), np.zeros((n, 3)), np.zeros((n, 5))
    release = [-1] * len(screws)
    for i in range(n):
        x, y, z = pos
        vx, vy, vz = vel
        f = [0.0, 0.0, 0.0]
        und = _interp(h_grid, P["grid_x0"], P["grid_dx"], x)
        und2 = _interp(h_grid, P["grid_x0"], P["grid_dx"], x + 1e-4)
        comp = P["slope"] * x + und - z
        n_sponge = 0.0
        if comp > 0:
            rate = (P["slope"] + (und2 - und) / 1e-4) * vx - vz
            n_sponge = max(0.0, P["ks"] * comp * (1 + comp / P["c_ref"]) + P["ds"] * rate)
        touching = n_sponge > 0
        front, rear = x + P["half_len"], x - P["half_len"]
        extra, catch = 0.0, 0.0
        for j, s in enumerate(screws):
            head = s["x"] - P["screw_r"]
            if st[j]["state"] == 0 and front >= head:
                st[j]["state"] = 1
            if st[j]["state"] == 1:
                e = front - head
                if e >= s["ride"]:
                    st[j]["state"], st[j]["t"], release[j] = 2, i, i
                elif touching:
                    catch += s["k"] * e
            if st[j]["state"] == 2:
                if touching:
                    extra += s["dn"] * min(1.0, (i - st[j]["t"]) / max(1.0, P["screw_trel"] / dt))
                if rear >= s["x"] - P["screw_exit"]:
                    st[j]["state"] = 3
            if st[j]["state"] == 3:
                u = (rear - (s["x"] - P["screw_exit"])) / (2 * P["screw_exit"])
                if u >= 1:
                    st[j]["state"] = 4
                elif touching:
                    extra += s["dn"] * (1 - u)
                    f[0] += P["screw_rho"] * s["k"] * s["ride"] * 4 * u * (1 - u)
        f[0] -= catch
        normal = n_sponge + extra
        cos_t = 1 / math.sqrt(1 + P["slope"] ** 2)
        f[0] -= P["slope"] * normal * cos_t
        f[2] += normal * cos_t
        if normal > 0:
            speed = math.hypot(vx, vy)
            limit = normal * (
                P["mu_k"] * _interp(tex, P["grid_x0"], P["grid_dx"], x)
                + (P["mu_s"] - P["mu_k"]) * math.exp(-((speed / P["v_stribeck"]) ** 2))
            )
            stiff = P["sigma0"] * normal
            a = stiff * speed / limit
            new = []
            for k, v in enumerate((vx, vy)):
                if a * dt > 1e-12:
                    new.append(v / a + (bristle[k] - v / a) * math.exp(-a * dt))
                else:
                    new.append(bristle[k] + v * dt)
            bristle = new
            ff = [
                -(stiff * bristle[k] + P["sigma1"] * normal * (v - a * bristle[k])
                  + P["sigma2"] * normal * v)
                for k, v in enumerate((vx, vy))
            ]  # fmt: skip
            f[0] += P["a00"] * ff[0] + P["a01"] * ff[1]
            f[1] += P["a10"] * ff[0] + P["a11"] * ff[1]
        else:
            bristle = [0.0, 0.0]
        wall = 0.0
        if P["wall_on"] > 0.5:
            overlap = min(front, P["wall_xe"]) - max(rear, P["wall_xs"])
            depth = P["wall_side"] * y + P["half_wid"] - P["wall_y"]
            if overlap > 0 and depth > 0 and z < P["wall_h"]:
                wall = max(0.0, overlap * (P["wall_k"] * depth + P["wall_d"] * P["wall_side"] * vy))
                f[1] -= P["wall_side"] * wall
                f[0] -= P["wall_mu"] * wall * math.tanh(vx / 0.005)
        fb = 0.0
        if P["box_on"] > 0.5:
            depth = front - box["x"]
            if depth > 0 and z < P["box_h"]:
                fb = max(0.0, P["box_k"] * depth + P["box_d"] * (vx - box["v"]))
            push = fb * P["box_cos"]
            if box["stuck"] and push > P["box_mu_s"] * P["box_mass"] * g:
                box["stuck"] = False
            if not box["stuck"]:
                box["v"] += (push - P["box_mu_k"] * P["box_mass"] * g) / P["box_mass"] * dt
                if box["v"] <= 0:
                    box["v"], box["stuck"] = 0.0, True
                box["x"] += box["v"] * dt
            f[0] -= fb * P["box_cos"]
            f[1] -= fb * P["box_sin"]
        gains = ((P["kx"], P["dx"]), (P["ky"], P["dy"]), (P["kz"], P["dz"]))
        a3 = [
            (k * (p_cmd[i][d] - pos[d]) + c * (v_cmd[i][d] - vel[d]) + f[d]) / P["mass"]
            for d, (k, c) in enumerate(gains)
        ]
        force[i], acc[i] = f, a3
        diag[i] = [normal, fb, wall, catch, box["x"]]
        vel = [vel[d] + a3[d] * dt for d in range(3)]
        pos = [pos[d] + vel[d] * dt for d in range(3)]
    return force, acc, diag, np.array(release)


@pytest.mark.twin
@pytest.mark.parametrize("seed", [0, 1])
def test_physics_kernel_matches_naive_twin(seed):
    rng = np.random.default_rng(seed)
    n, dt = 1500, 1e-3
    t = np.arange(n) * dt
    # press into the table, then slide 6 cm with a wobble in y
    p_cmd = np.stack([0.04 * np.clip(t - 0.3, 0, None), 0.002 * np.sin(7 * t),
                      0.004 - 0.02 * np.clip(t / 0.3, 0, 1)], axis=1)  # fmt: skip
    v_cmd = np.gradient(p_cmd, dt, axis=0)
    names = dict.fromkeys(physics.PARAM_NAMES, 0.0)
    names.update(
        mass=rng.uniform(2, 4), kx=1500, ky=800, kz=500, dx=90, dy=60, dz=50,
        ks=rng.uniform(800, 2500), c_ref=0.01, ds=10, half_len=0.05, half_wid=0.03,
        mu_k=0.5, mu_s=0.7, v_stribeck=0.003, sigma0=1200, sigma1=1.0, sigma2=1.0,
        a00=1.0, a01=0.05, a10=0.05, a11=0.9, slope=rng.uniform(-0.02, 0.02),
        grid_x0=-0.1, grid_dx=2e-4,
        box_on=1.0, box_x0=0.07, box_mass=0.5, box_mu_s=0.6, box_mu_k=0.4, box_k=3000,
        box_d=10, box_cos=0.99, box_sin=0.14, box_h=0.05,
        wall_on=1.0, wall_side=-1.0, wall_y=0.029, wall_xs=0.0, wall_xe=0.03, wall_k=2e5,
        wall_d=400, wall_mu=0.3, wall_h=0.04,
        screw_r=0.005, screw_exit=0.005, screw_rho=0.3, screw_trel=0.03,
    )  # fmt: skip
    g = 1500
    h_grid = rng.normal(0, 1e-4, g)
    tex = 1 + rng.normal(0, 0.05, g)
    screws = [{"x": 0.06, "dn": 0.8, "k": 400.0, "ride": 0.004},
              {"x": 0.03, "dn": 0.5, "k": 300.0, "ride": 0.003}]  # fmt: skip
    arr = {k: np.array([s[k] for s in screws]) for k in screws[0]}
    fast = physics.integrate(p_cmd, v_cmd, physics.pack_params(**names), h_grid, tex,
                             arr["x"], arr["dn"], arr["k"], arr["ride"], dt)  # fmt: skip
    slow = integrate_naive(p_cmd, v_cmd, names, h_grid, tex, screws, dt)
    for a, b in zip(fast, slow, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-9, atol=1e-9)
    assert (fast[2][:, 0] > 0).any() and (fast[2][:, 1] > 0).any() and (fast[2][:, 2] > 0).any()
    assert (fast[3] >= 0).all()  # both screws released


# ---------------------------------------------------------------------------
# the gallery figure
# ---------------------------------------------------------------------------


def test_gallery_writes_a_png(tmp_path):
    from mtshapelets.plotting._episodes import plot_episode_gallery

    ds = simulate_wiping(8, seed=0, mix={"screw_1": 1, "slide_left_split": 1, "free": 1})
    out = plot_episode_gallery(ds, tmp_path / "g.png")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000
    with pytest.raises(ValueError, match="not in the data set"):
        plot_episode_gallery(ds, tmp_path / "h.png", classes=["movable_box"])


def test_gallery_via_cli(tmp_path):
    png = tmp_path / "g.png"
    assert main(["simulate", str(tmp_path / "d.csv"), "--episodes", "6", "--gallery",
                 str(png), "-q"]) == 0  # fmt: skip
    assert png.read_bytes()[:4] == b"\x89PNG"
