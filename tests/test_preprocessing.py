import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from mtshapelets.errors import DataError
from mtshapelets.preprocessing import (
    _resample_poly,
    _resample_sinc,
    motion_frame_basis,
    resample,
    to_motion_frame,
)

# ---------------------------------------------------------------------------
# to_motion_frame
# ---------------------------------------------------------------------------


def _random_rotations(rng, n):
    return Rotation.random(n, random_state=int(rng.integers(1 << 31)))


def test_motion_frame_axes_for_a_horizontal_table():
    m = motion_frame_basis([3.0, 4.0, 0.7])
    x, y, z = m
    np.testing.assert_allclose(x, [0.6, 0.8, 0.0], atol=1e-15)
    np.testing.assert_allclose(z, [0.0, 0.0, -1.0])  # towards the table
    np.testing.assert_allclose(np.cross(x, y), z, atol=1e-15)  # right-handed
    np.testing.assert_allclose(m @ m.T, np.eye(3), atol=1e-15)


def test_motion_frame_from_start_and_end_points_and_tilted_table():
    up = np.array([0.0, np.sin(0.2), np.cos(0.2)])
    start, end = np.array([0.1, 0.2, 0.3]), np.array([0.5, 0.2, 0.3])
    m = motion_frame_basis(np.stack([start, end]), table_normal=2 * up)
    np.testing.assert_allclose(m[2], -up, atol=1e-15)
    assert abs(m[0] @ up) < 1e-15  # x lies in the table plane
    assert m[0][0] > 0.99


def test_known_rotation_is_undone_exactly(rng):
    n = 200
    f_motion = rng.normal(size=(n, 3))
    direction = np.array([np.cos(0.7), np.sin(0.7), 0.0])
    m = motion_frame_basis(direction)
    f_world = f_motion @ m  # rows: M^T f_motion
    r = _random_rotations(rng, 1).as_matrix()[0]  # sensor -> world
    f_sensor = f_world @ r  # rows: R^T f_world
    out = to_motion_frame(f_sensor, r, wipe_direction=direction)
    np.testing.assert_allclose(out, f_motion, atol=1e-12)


def test_per_sample_matrices_and_ros_quaternions_agree(rng):
    n = 50
    rots = _random_rotations(rng, n)
    f_world = rng.normal(size=(n, 3))
    f_sensor = np.einsum("nji,nj->ni", rots.as_matrix(), f_world)  # R_n^T f_n
    direction = [1.0, -2.0, 0.0]
    expected = f_world @ motion_frame_basis(direction).T
    by_matrix = to_motion_frame(f_sensor, rots.as_matrix(), wipe_direction=direction)
    by_quat = to_motion_frame(f_sensor, rots.as_quat(), wipe_direction=direction)  # x,y,z,w
    np.testing.assert_allclose(by_matrix, expected, atol=1e-12)
    np.testing.assert_allclose(by_quat, expected, atol=1e-12)


def test_wrench_rotates_forces_and_torques(rng):
    n = 20
    r = _random_rotations(rng, 1).as_matrix()[0]
    w = rng.normal(size=(n, 6))
    out = to_motion_frame(w, r, wipe_direction=[0.0, 1.0, 0.0])
    m = motion_frame_basis([0.0, 1.0, 0.0])
    np.testing.assert_allclose(out[:, :3], w[:, :3] @ (m @ r).T, atol=1e-12)
    np.testing.assert_allclose(out[:, 3:], w[:, 3:] @ (m @ r).T, atol=1e-12)


def test_world_frame_forces_without_orientation():
    f = np.array([[1.0, 0.0, -2.0]])  # along world x, table pushing up is +z world
    out = to_motion_frame(f, wipe_direction=[-1.0, 0.0, 0.0])
    np.testing.assert_allclose(out, [[-1.0, 0.0, 2.0]], atol=1e-15)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"forces": np.zeros((5, 4))}, "shape"),
        ({"forces": np.zeros(5)}, "shape"),
        ({"orientations": np.zeros((5, 3, 3))}, "orthonormal"),
        ({"orientations": np.diag([1.0, 1.0, -1.0])}, "determinant"),
        ({"orientations": np.zeros((4, 3, 3))}, "shape"),
        ({"orientations": [0.0, 0.0, 0.0, 2.0]}, "unit quaternions"),
        ({"orientations": np.full((3, 3), np.nan)}, "non-finite"),
        ({"wipe_direction": [0.0, 0.0, 0.0]}, "no component"),
        ({"wipe_direction": [0.0, 0.0, 5.0]}, "parallel"),
        ({"wipe_direction": [1.0, 0.0]}, "3-vector"),
        ({"wipe_direction": None}, "required"),
        ({"table_normal": [0.0, 0.0, 0.0]}, "zero vector"),
    ],
)
def test_to_motion_frame_rejects_bad_input(kwargs, match):
    args = {"forces": np.ones((5, 3)), "orientations": np.eye(3), "wipe_direction": [1, 0, 0]}
    args.update(kwargs)
    forces = args.pop("forces")
    with pytest.raises(DataError, match=match):
        to_motion_frame(forces, **args)


def test_to_motion_frame_names_the_bad_sample():
    f = np.ones((6, 3))
    f[4, 1] = np.inf
    with pytest.raises(DataError, match="sample 4"):
        to_motion_frame(f, wipe_direction=[1, 0, 0])


# ---------------------------------------------------------------------------
# resample
# ---------------------------------------------------------------------------


def _tone(f, rate, n, phase=0.3):
    return np.sin(2 * np.pi * f * np.arange(n) / rate + phase)


def _amplitude(y, trim=25):
    core = y[trim:-trim]
    return float(np.sqrt(2.0 * np.mean(core**2)))


@pytest.mark.parametrize(
    ("rate_in", "rate_out", "f"),
    [
        (1000.0, 25.0, 13.0),
        (1000.0, 25.0, 20.0),
        (1000.0, 25.0, 180.0),
        (100.0, 30.0, 16.0),
        (1001.3, 25.0, 14.0),  # not a small rational ratio: windowed-sinc path
    ],
)
def test_tone_above_new_nyquist_is_suppressed(rate_in, rate_out, f):
    x = _tone(f, rate_in, int(20 * rate_in))
    y = resample(x, rate_in, rate_out)
    assert 20 * np.log10(_amplitude(y) + 1e-300) < -40.0


@pytest.mark.parametrize(
    ("rate_in", "rate_out", "f"),
    [
        (1000.0, 25.0, 2.0),
        (1000.0, 25.0, 7.0),
        (100.0, 30.0, 5.0),
        (1001.3, 25.0, 3.0),
        (25.0, 100.0, 4.0),  # upsampling
    ],
)
def test_tone_well_below_passes(rate_in, rate_out, f):
    n = int(20 * rate_in)
    y = resample(_tone(f, rate_in, n), rate_in, rate_out)
    ref = _tone(f, rate_out, y.shape[0])
    trim = int(rate_out)
    assert abs(_amplitude(y, trim) - 1.0) < 0.01
    np.testing.assert_allclose(y[trim:-trim], ref[trim:-trim], atol=0.01)


@pytest.mark.parametrize(
    ("n", "rate_in", "rate_out"),
    [(1000, 1000.0, 25.0), (1017, 1000.0, 25.0), (13, 1000.0, 25.0), (999, 100.0, 30.0),
     (5003, 1001.3, 25.0), (7, 25.0, 100.0), (1, 1000.0, 25.0), (40, 50.0, 50.0)],
)  # fmt: skip
def test_output_length(n, rate_in, rate_out):
    x = np.random.default_rng(n).normal(size=(n, 2))
    assert resample(x, rate_in, rate_out).shape == (round(n * rate_out / rate_in), 2)


def test_constant_and_line_survive_to_the_edges():
    n = 4000
    line = np.stack([np.full(n, 3.5), np.linspace(-2.0, 6.0, n)], axis=1)
    y = resample(line, 1000.0, 25.0)
    t = np.arange(y.shape[0]) * 40.0
    np.testing.assert_allclose(y[:, 0], 3.5, atol=1e-12)
    np.testing.assert_allclose(y[:, 1], -2.0 + 8.0 * t / (n - 1), atol=1e-10)


def test_columns_are_independent_and_1d_stays_1d(rng):
    x = rng.normal(size=(3000, 3))
    y = resample(x, 1000.0, 25.0)
    for d in range(3):
        y1 = resample(x[:, d], 1000.0, 25.0)
        assert y1.ndim == 1
        np.testing.assert_allclose(y[:, d], y1, atol=1e-13)


def test_sinc_path_agrees_with_polyphase_path(rng):
    # the two implementations of the same filter specification
    x = np.cumsum(rng.normal(size=(6000, 2)), axis=0) * 0.01
    a = _resample_poly(x, 1, 40, 10.0, 12.5, 1000.0, 150)
    b = _resample_sinc(x, 1000.0, 25.0, 10.0, 12.5, 150)
    np.testing.assert_allclose(a[10:-10], b[10:-10], atol=2e-3 * np.abs(x).max())


def test_zero_length_series():
    assert resample(np.zeros((0, 3)), 1000.0, 25.0).shape == (0, 3)


@pytest.mark.parametrize(
    ("series", "rate_in", "rate_out", "match"),
    [
        (np.zeros((10, 2)), 0.0, 25.0, "rate_in"),
        (np.zeros((10, 2)), 1000.0, -1.0, "rate_out"),
        (np.zeros((10, 2)), float("nan"), 25.0, "rate_in"),
        (np.zeros((2, 2, 2)), 1000.0, 25.0, "shape"),
        (np.array([0.0, np.nan, 1.0]), 1000.0, 25.0, "sample 1"),
    ],
)
def test_resample_rejects_bad_input(series, rate_in, rate_out, match):
    with pytest.raises(DataError, match=match):
        resample(series, rate_in, rate_out)
