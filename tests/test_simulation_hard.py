"""The hard scenario, the 6-D wrench and the default scenario kept byte for byte."""

import hashlib
from collections import Counter

import numpy as np
import pytest

from mtshapelets.cli.main import main
from mtshapelets.io.dbcsv import load_db_csv, save_db_csv
from mtshapelets.simulation import (
    DIM_NAMES,
    EVENT_CLASSES,
    HARD_MIX,
    RECORDING_KINDS,
    SCENARIOS,
    Scenario,
    preset,
    simulate_wiping,
)
from mtshapelets.simulation.composition import plan_recordings
from mtshapelets.simulation.episodes import base_kind, simulate_recording

# SHA-256 of simulate_wiping(n_episodes=40, seed=3), computed with the code
# before the hard scenario and the 6-D wrench existed (commit 07c33e8)
DEFAULT_40_SEED_3_ARRAYS = "845e1b9cf5709e96113116e6b2f19858f57bad2c0755a3bfb32678e619414977"
DEFAULT_40_SEED_3_DBCSV = "1d3564f9aa48f344b9807d2f0c3f8c8e13377eb17d96c259971584db9f49172d"


def _digest(ds):
    h = hashlib.sha256()
    for ep in ds:
        h.update(np.ascontiguousarray(ep.series, dtype="<f8").tobytes())
        h.update(np.ascontiguousarray(ep.times, dtype="<f8").tobytes())
        for lab in sorted(ep.events):
            h.update(lab.encode())
            h.update(np.asarray(ep.events[lab], dtype="<i8").tobytes())
        h.update(b"|")
    return h.hexdigest()


@pytest.fixture(scope="module")
def hard_ds():
    return simulate_wiping(40, seed=0, scenario="hard")


# ---------------------------------------------------------------------------
# the default scenario is what it was
# ---------------------------------------------------------------------------


def test_default_scenario_is_byte_identical_to_before(tmp_path):
    ds = simulate_wiping(n_episodes=40, seed=3)
    assert _digest(ds) == DEFAULT_40_SEED_3_ARRAYS
    save_db_csv(ds, tmp_path / "d.csv")
    assert hashlib.sha256((tmp_path / "d.csv").read_bytes()).hexdigest() == DEFAULT_40_SEED_3_DBCSV
    # and by name
    assert _digest(simulate_wiping(40, seed=3, scenario="default")) == DEFAULT_40_SEED_3_ARRAYS


def test_presets():
    assert SCENARIOS == ("default", "hard")
    assert preset("default") == Scenario()
    hard = preset("hard")
    assert hard != Scenario()
    assert dict(hard.mix) == dict(HARD_MIX)
    # every switch of difficulty is on in the hard scenario, off by default
    for name in ("speed_variation", "hesitation", "stick_slip", "table_tilt", "vibration",
                 "bounce", "press_changes", "close_events", "heavy_box"):  # fmt: skip
        assert getattr(Scenario(), name) == 0.0 < getattr(hard, name), name
    assert hard.drift > Scenario().drift and hard.drift_swing > Scenario().drift_swing
    assert hard.speed[1] - hard.speed[0] > 5 * (Scenario().speed[1] - Scenario().speed[0])


# ---------------------------------------------------------------------------
# the hard scenario
# ---------------------------------------------------------------------------


def test_hard_composition_same_classes_plus_unlabelled_contact():
    kinds = plan_recordings(460, HARD_MIX)
    counts = Counter()
    unlabelled = Counter()
    for k in kinds:
        base = base_kind(k)
        if k == "plain_middle":
            unlabelled["contact"] += 1
            continue
        if base == "free":
            unlabelled["free"] += 1
            continue
        counts["wipe_start"] += 1
        counts["wipe_end"] += 0 if k.endswith("_truncated") else 1
        if base.startswith("screw"):
            counts["fixed_screw"] += int(base.split("_")[1])
        elif base.startswith("slide"):
            side = base.split("_")[1]
            counts[f"slide_{side}_start"] += 1
            counts[f"slide_{side}_end"] += 1
        elif base in ("movable_box", "force_inc", "force_dec"):
            counts[base] += 1
    assert set(counts) == set(EVENT_CLASSES)
    assert counts["wipe_start"] == 350 and counts["wipe_end"] == 340
    assert counts["fixed_screw"] == 160 and counts["movable_box"] == 70
    assert unlabelled == {"free": 20, "contact": 20}


def test_hard_data_set_shapes_labels_and_determinism(hard_ds):
    ds = hard_ds
    assert len(ds) == 40 and ds.dim_names == ("x", "y", "z") and ds.rate == 25.0
    assert set(ds.classes) <= set(EVENT_CLASSES)
    for ep in ds:
        assert ep.series.shape == (ep.n_samples, 3) and np.isfinite(ep.series).all()
        assert set(ep.events) == set(ep.labels)
        assert all(0 <= i < ep.n_samples for idx in ep.events.values() for i in idx)
    assert ds == simulate_wiping(40, seed=0, scenario="hard")
    assert ds != simulate_wiping(40, seed=1, scenario="hard")
    assert ds != simulate_wiping(40, seed=0)


def test_hard_has_unlabelled_pieces_in_contact(hard_ds):
    empty = [ep for ep in hard_ds if not ep.labels]
    contact = [ep for ep in empty if "plain_middle" in ep.name]
    free = [ep for ep in empty if "free" in ep.name]
    assert contact and free
    for ep in contact:  # pressed onto the table all through: F_z < 0, friction F_x < 0
        assert np.median(ep.series[:, 2]) < -0.4 and np.median(ep.series[:, 0]) < -0.1
    # the free-space pieces read only the sensor's offset and drift
    in_air = np.mean([np.median(ep.series[:, 2]) for ep in free])
    assert np.mean([np.median(ep.series[:, 2]) for ep in contact]) < in_air - 1.0


@pytest.mark.parametrize("kind", sorted(RECORDING_KINDS))
def test_every_kind_yields_its_events_in_the_hard_scenario(kind):
    hard = preset("hard")
    for seed in range(2):
        rec = simulate_recording(kind, hard, np.random.default_rng(seed))
        base = base_kind(kind)
        if base == "free":
            assert rec.events == {}
            continue
        assert {"wipe_start", "wipe_end"} <= set(rec.events)
        if base.startswith("screw"):
            assert len(rec.events["fixed_screw"]) == int(base.split("_")[1])
        if kind.endswith("_split") or kind.endswith("_truncated"):
            assert 0 < rec.cut < rec.series.shape[0]
            assert all(i != rec.cut for v in rec.events.values() for i in v)
        if kind == "plain_middle":
            a, b = rec.keep
            assert b - a >= 25
            assert all(not a <= i < b for v in rec.events.values() for i in v)


def _truths(kind, scenario, n):
    return [
        simulate_recording(kind, scenario, np.random.default_rng(s), keep_truth=True).truth
        for s in range(n)
    ]


def test_hard_speed_varies_within_and_between_wipes():
    def cruise_speeds(tr):
        rate = tr.rate
        a = round((tr.phases.starts["wipe"] + 1.0) * rate)
        b = round((tr.phases.ends["wipe"] - 1.0) * rate)
        v = np.gradient(tr.p_cmd[:, 0], 1.0 / rate)[a:b]
        return v

    hard = [cruise_speeds(t) for t in _truths("plain", preset("hard"), 6)]
    default = [cruise_speeds(t) for t in _truths("plain", Scenario(), 6)]
    assert max(np.std(v) / np.mean(v) for v in default) < 1e-3
    assert min(np.std(v) / np.mean(v) for v in hard) > 0.03
    means = [np.mean(v) for v in hard]
    assert max(means) > 1.5 * min(means)


def test_hard_tables_tilt_boxes_come_light_and_heavy_events_repeat():
    hard = preset("hard")
    plain = _truths("plain", hard, 8)
    assert all(t.params["slope"] == 0.0 for t in _truths("plain", Scenario(), 3))
    assert sum(t.params["slope"] != 0.0 for t in plain) == len(plain)
    assert any("bounce" in t.phases.starts for t in plain)
    assert any("rebrush" in t.phases.starts for t in plain)
    assert not any("bounce" in t.phases.starts for t in _truths("plain", Scenario(), 3))

    def press_range(tr):  # how far the commanded depth moves during the wipe
        a, b = (round(tr.phases.starts[k] * tr.rate) for k in ("wipe", "stop"))
        return np.ptp(tr.p_cmd[a:b, 2]) / tr.params["depth"]

    assert any(press_range(t) > 0.2 for t in plain)
    assert all(press_range(t) == 0.0 for t in _truths("plain", Scenario(), 3))
    masses = [t.params["box_mass"] for t in _truths("movable_box", hard, 12)]
    assert min(masses) <= hard.box_mass[1] and max(masses) >= hard.heavy_box_mass[0]
    assert any(t.params["tight"] for t in _truths("screw_3", hard, 8))


def test_hard_sensor_vibrates_and_drifts_more():
    def roughness(ds):  # high-frequency content of the free-space episodes
        return np.mean([np.std(np.diff(ep.series, axis=0)) for ep in ds])

    quiet = simulate_wiping(4, seed=2, mix={"free": 1})
    shaky = simulate_wiping(4, seed=2, scenario="hard", mix={"free": 1})
    assert roughness(shaky) > 2 * roughness(quiet)


def test_hard_scenario_overrides_combine():
    ds = simulate_wiping(4, seed=0, scenario="hard", mix={"plain": 1}, vibration=0.0)
    assert all(lab == frozenset({"wipe_start", "wipe_end"}) for lab in ds.labels)


# ---------------------------------------------------------------------------
# the 6-D wrench
# ---------------------------------------------------------------------------


@pytest.mark.parametrize("scenario", SCENARIOS)
def test_wrench_has_six_named_dims_and_the_same_forces(scenario):
    three = simulate_wiping(8, seed=5, scenario=scenario)
    six = simulate_wiping(8, seed=5, scenario=scenario, dims=6)
    assert six.dim_names == DIM_NAMES[6] == ("fx", "fy", "fz", "tx", "ty", "tz")
    assert [ep.events for ep in six] == [ep.events for ep in three]
    for a, b in zip(three, six, strict=True):
        assert b.series.shape == (a.n_samples, 6)
        np.testing.assert_array_equal(b.series[:, :3], a.series)


def test_wrench_torques_are_forces_times_lever_arms():
    ds = simulate_wiping(12, seed=1, dims=6, mix={"plain": 3, "free": 1})
    for ep in ds:
        s = ep.series
        if not ep.labels:
            assert np.abs(s[:, 3:]).max() < 0.1  # no contact: only the sensor's imperfections
            continue
        a, b = ep.events["wipe_start"][0] + 30, ep.events["wipe_end"][0] - 15
        fx, ty = np.median(s[a:b, 0]), np.median(s[a:b, 4])
        # friction F_x at the sponge face, 5-15 cm below the sensor, turns it about y
        ratio = ty / fx
        assert 0.04 < abs(ratio) < 0.17


def test_wrench_round_trips_through_db_csv(tmp_path):
    ds = simulate_wiping(5, seed=0, scenario="hard", dims=6)
    save_db_csv(ds, tmp_path / "w.csv")
    header = (tmp_path / "w.csv").read_text().splitlines()[0]
    assert header == "t;fx;fy;fz;tx;ty;tz;label;time_stamps"
    assert load_db_csv(tmp_path / "w.csv") == ds


# ---------------------------------------------------------------------------
# command line and bad input
# ---------------------------------------------------------------------------


def test_cli_scenario_and_dims(tmp_path, capsys):
    out = tmp_path / "h.csv"
    assert main(["simulate", str(out), "--episodes", "6", "--seed", "2", "--scenario", "hard",
                 "--dims", "6", "-q"]) == 0  # fmt: skip
    assert "scenario hard, dimensions fx, fy, fz, tx, ty, tz" in capsys.readouterr().out
    assert load_db_csv(out) == simulate_wiping(6, seed=2, scenario="hard", dims=6)


def test_cli_unknown_scenario_is_one_line(tmp_path, capsys):
    rc = main(["simulate", str(tmp_path / "x.csv"), "--scenario", "easy", "-q"])
    err = capsys.readouterr().err
    assert rc == 2 and err.count("\n") == 1
    assert "unknown scenario 'easy'; valid: default, hard" in err
    assert not (tmp_path / "x.csv").exists()


def test_cli_bad_dims_is_one_line(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", str(tmp_path / "x.csv"), "--dims", "4"])
    err = capsys.readouterr().err
    assert exc.value.code == 2 and err.count("\n") == 1 and "--dims" in err


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"scenario": "easy"}, ValueError, r"unknown scenario 'easy'; valid: default, hard"),
        ({"scenario": 3}, TypeError, "scenario must be a Scenario or one of default, hard"),
        ({"dims": 4}, ValueError, "dims must be 3"),
        ({"dims": True}, ValueError, "dims must be 3"),
        ({"bounce": 1.5}, ValueError, "bounce"),
        ({"scenario": "hard", "table_tilt": -1.0}, ValueError, "table_tilt"),
        ({"lever_arm": (0.2, 0.1)}, ValueError, "lever_arm"),
    ],
)
def test_bad_scenario_or_dims(kwargs, error, match):
    with pytest.raises(error, match=match):
        simulate_wiping(2, seed=0, **kwargs)
