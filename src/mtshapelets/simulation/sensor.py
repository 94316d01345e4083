"""The wrist force/torque sensor: frames, imperfections and read-out.

The sensor sits between the robot's flange and the gripper, so it measures
the contact force on the tool minus the force that accelerates the tool's
own mass (after gravity compensation), expressed in its own frame.  On top
come the imperfections of a real sensor: a per-axis offset, the residual of
an imperfect gravity compensation (a mass error along world gravity), slow
drift (a rate plus a slow oscillation, as from temperature), white noise,
mains hum and quantisation.  The orientation the robot *believes* the
sensor has differs from the true one by a small calibration error, so the
later transform to the motion frame leaves a little cross-talk, as on a
real robot.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from mtshapelets.simulation.physics import GRAVITY
from mtshapelets.simulation.scenario import Scenario

__all__ = ["TORQUE_SCALE", "SensorModel", "rot_x", "rot_z", "small_rotation"]

#: Ratio (m) of a torque channel's imperfections (N m) to a force channel's
#: (N): the ratio of rated torque to rated force of common wrist F/T sensors
#: lies around 0.01--0.08 m.
TORQUE_SCALE = 0.03


def rot_z(a: float) -> np.ndarray:
    """Rotation by ``a`` radians about z.

    Examples
    --------
    >>> rot_z(np.pi / 2).round(6) @ [1.0, 0.0, 0.0] + 0.0
    array([0., 1., 0.])
    """
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rot_x(a: float) -> np.ndarray:
    """Rotation by ``a`` radians about x.

    Examples
    --------
    >>> rot_x(np.pi).round(6) @ [0.0, 0.0, 1.0] + 0.0
    array([ 0.,  0., -1.])
    """
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def small_rotation(axis_angle: np.ndarray) -> np.ndarray:
    """Rotation matrix of a rotation vector (Rodrigues' formula).

    Examples
    --------
    >>> small_rotation(np.array([0.0, 0.0, np.pi / 2])).round(6) @ [1.0, 0.0, 0.0] + 0.0
    array([0., 1., 0.])
    """
    w = np.asarray(axis_angle, dtype=np.float64)
    a = float(np.linalg.norm(w))
    if a < 1e-15:
        return np.eye(3)
    k = w / a
    kx = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + np.sin(a) * kx + (1 - np.cos(a)) * (kx @ kx)


@dataclass(frozen=True)
class SensorModel:
    """One recording's sensor: true and believed orientation and imperfections.

    Attributes
    ----------
    r_true, r_believed : ndarray (3, 3)
        Sensor-to-world rotation, true and as known to the robot.
    tool_mass : float
        Mass between the sensor and the sponge (kg).
    offset : ndarray (3,)
        Constant reading in the sensor frame (N): offset plus the residual of
        the gravity compensation.
    drift_rate, drift_amp, drift_freq, drift_phase : ndarray (3,)
        Drift ``rate * t + amp * (sin(2 pi f t + phase) - sin(phase))`` (N).
    noise_std, hum_amp, hum_phase, resolution : float
        White noise (N), 50 Hz hum amplitude (N) and phase, quantisation (N).
    """

    r_true: np.ndarray
    r_believed: np.ndarray
    tool_mass: float
    offset: np.ndarray
    drift_rate: np.ndarray
    drift_amp: np.ndarray
    drift_freq: np.ndarray
    drift_phase: np.ndarray
    noise_std: float
    hum_amp: float
    hum_phase: float
    resolution: float

    @classmethod
    def draw(
        cls,
        rng: np.random.Generator,
        scenario: Scenario,
        *,
        wipe_yaw: float,
        sponge_angle: float,
        mount_yaw: float,
    ) -> SensorModel:
        """Draw the sensor of one recording.

        The sensor's z axis points down along the tool (a flange-mounted
        sensor above a gripper that holds the sponge downwards); the gripper
        is turned by the sponge angle against the wipe direction
        ``wipe_yaw`` (world frame), the sensor by ``mount_yaw`` against the
        gripper, and the tool axis is tilted by up to 3 degrees.
        """
        g = scenario.noise
        tilt_dir = rng.uniform(0, 2 * np.pi)
        tilt = rng.uniform(0, np.deg2rad(3.0))
        r_tilt = small_rotation(tilt * np.array([np.cos(tilt_dir), np.sin(tilt_dir), 0.0]))
        r_true = r_tilt @ rot_z(wipe_yaw + sponge_angle + mount_yaw) @ rot_x(np.pi)
        err = rng.normal(0.0, np.deg2rad(0.7) * g, 3)
        r_believed = small_rotation(err) @ r_true
        mass_error = rng.normal(0.0, 0.02) * g  # kg, of the gravity compensation
        residual_world = np.array([0.0, 0.0, -GRAVITY * mass_error])
        offset = rng.normal(0.0, scenario.bias, 3) * g + r_true.T @ residual_world
        tool_mass = float(rng.uniform(0.6, 1.0))
        return cls(
            r_true=r_true,
            r_believed=r_believed,
            tool_mass=tool_mass,
            offset=offset,
            **_drift_and_noise(rng, scenario, g),
            resolution=0.01 if g > 0 else 0.0,
        )

    def torque_channels(
        self, rng: np.random.Generator, scenario: Scenario, scale: float = TORQUE_SCALE
    ) -> SensorModel:
        """Return the same sensor's torque channels: same frame, imperfections in N m.

        A six-axis sensor's torque channels share its orientation; their
        offset, drift, noise, hum and resolution are those of the force
        channels times ``scale`` (m), drawn anew from ``rng``.  Inertia is
        left to the caller (``tool_mass`` is 0).

        Examples
        --------
        >>> import numpy as np
        >>> from mtshapelets.simulation.scenario import Scenario
        >>> s = SensorModel.draw(np.random.default_rng(0), Scenario(),
        ...                      wipe_yaw=0.0, sponge_angle=0.0, mount_yaw=0.0)
        >>> t = s.torque_channels(np.random.default_rng(1), Scenario())
        >>> bool(np.array_equal(t.r_true, s.r_true)), t.tool_mass, round(t.noise_std, 6)
        (True, 0.0, 0.0075)
        """
        g = scenario.noise * scale
        return SensorModel(
            r_true=self.r_true,
            r_believed=self.r_believed,
            tool_mass=0.0,
            offset=rng.normal(0.0, scenario.bias, 3) * g,
            **_drift_and_noise(rng, scenario, g),
            resolution=self.resolution * scale,
        )

    def read(
        self,
        force_world: np.ndarray,
        acc_world: np.ndarray,
        rate: float,
        rng: np.random.Generator,
    ) -> np.ndarray:
        """Sensor-frame readings (n, 3) of contact forces and tool accelerations (world).

        Examples
        --------
        >>> import numpy as np
        >>> from mtshapelets.simulation.scenario import Scenario
        >>> s = SensorModel.draw(np.random.default_rng(0), Scenario(noise=0.0),
        ...                      wipe_yaw=0.0, sponge_angle=0.0, mount_yaw=0.0)
        >>> f = s.read(np.tile([0.0, 0.0, 2.0], (3, 1)), np.zeros((3, 3)), 1000.0,
        ...            np.random.default_rng(1))
        >>> bool(np.allclose(s.r_true @ f[0], [0.0, 0.0, 2.0]))
        True
        """
        n = force_world.shape[0]
        f = force_world - self.tool_mass * acc_world
        f = f @ self.r_true  # rows: R^T f
        f += self.offset
        # drift is slow (periods of 15 s and more): evaluate it every 10 ms
        step = max(1, round(rate / 100.0))
        tc = np.arange(0, n + step, step) / rate
        ph = 2 * np.pi * self.drift_freq * tc[:, None] + self.drift_phase
        coarse = tc[:, None] * self.drift_rate + self.drift_amp * (
            np.sin(ph) - np.sin(self.drift_phase)
        )
        t = np.arange(n) / rate
        for k in range(3):
            f[:, k] += np.interp(t, tc, coarse[:, k])
        if self.noise_std > 0:
            f += self.noise_std * rng.standard_normal((n, 3))
        if self.hum_amp > 0:
            f += (self.hum_amp * np.sin(2 * np.pi * 50.0 * t + self.hum_phase))[:, None]
        if self.resolution > 0:
            np.rint(f / self.resolution, out=f)
            f *= self.resolution
        return f


def _drift_and_noise(rng: np.random.Generator, scenario: Scenario, g: float) -> dict[str, Any]:
    """Draw a sensor's drift, noise and hum, in this order, scaled by ``g``."""
    return {
        "drift_rate": rng.normal(0.0, scenario.drift, 3) * g,
        "drift_amp": rng.uniform(0.0, scenario.drift_swing, 3) * g,
        "drift_freq": rng.uniform(1 / 60, 1 / 15, 3),
        "drift_phase": rng.uniform(0, 2 * np.pi, 3),
        "noise_std": scenario.sensor_noise * g,
        "hum_amp": float(rng.uniform(0.0, 0.05)) * g,
        "hum_phase": float(rng.uniform(0, 2 * np.pi)),
    }
