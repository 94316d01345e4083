"""Torques of the 6-D wrench: where each contact force acts on the tool.

The physics returns the total contact force on the tool and, separately,
the force of each contact (box, fixed box, screw catch).  The torque about
the sensor's origin follows from where each acts: the sensor sits on the tool
axis ``lever`` metres above the sponge's face; the table's normal force and
friction act at the centre of the face, a box on the sponge's front face and
a fixed box on its side (``height`` above the face), a screw's catch at the
front edge.  The tool's own mass, ``com`` metres below the sensor, adds the
torque of its acceleration (the sensor reads contact minus inertia).

Frames as in :mod:`mtshapelets.simulation.physics` (task frame: x along the
wipe, y left, z up).
"""

from __future__ import annotations

import numpy as np

__all__ = ["contact_torque", "vibration_torque"]


def contact_torque(
    force: np.ndarray,
    acc: np.ndarray,
    diag: np.ndarray,
    p_cmd: np.ndarray,
    v_cmd: np.ndarray,
    env: dict[str, float],
    geometry: dict[str, float],
) -> np.ndarray:
    """Torque (n, 3) about the sensor's origin, task frame (N m).

    Parameters
    ----------
    force, acc : ndarray of shape (n, 3)
        Total contact force on the tool (N) and its acceleration (m/s^2),
        as returned by :func:`mtshapelets.simulation.physics.integrate`.
    diag : ndarray of shape (n, 5)
        The per-contact diagnostics of ``integrate`` (box, wall, catch force).
    p_cmd, v_cmd : ndarray of shape (n, 3)
        Commanded position and velocity (the tool follows them within
        millimetres; used to place the wall contact and its friction sign).
    env : dict
        The recording's environment (``box_cos``, ``wall_xs``, ...).
    geometry : dict
        ``lever`` (sensor to sponge face, m), ``com`` (sensor to the tool's
        centre of mass, m), ``mass`` (tool mass, kg), ``height`` (height of
        side contacts above the face, m), ``half_len``, ``half_wid`` (m).

    Examples
    --------
    A pure friction force of -2 N along x at the face, 0.1 m below the sensor,
    turns the tool about y:

    >>> import numpy as np
    >>> n = 3
    >>> f = np.tile([-2.0, 0.0, 0.0], (n, 1))
    >>> z = np.zeros((n, 3))
    >>> env = {"box_cos": 1.0, "box_sin": 0.0, "wall_side": 1.0, "wall_mu": 0.0,
    ...        "wall_xs": 0.0, "wall_xe": 0.0}
    >>> geo = {"lever": 0.1, "com": 0.05, "mass": 0.0, "height": 0.01,
    ...        "half_len": 0.05, "half_wid": 0.03}
    >>> contact_torque(f, z, np.zeros((n, 5)), z, z, env, geo)[0].round(6) + 0.0
    array([0. , 0.2, 0. ])
    """
    lever, height = geometry["lever"], geometry["height"]
    hl, hw = geometry["half_len"], geometry["half_wid"]
    n = force.shape[0]
    f_box, f_wall, catch = diag[:, 1], diag[:, 2], diag[:, 3]
    box = np.stack([-env["box_cos"] * f_box, -env["box_sin"] * f_box, np.zeros(n)], axis=1)
    side = env["wall_side"]
    wall = np.stack(
        [-env["wall_mu"] * f_wall * np.tanh(v_cmd[:, 0] / 0.005), -side * f_wall, np.zeros(n)],
        axis=1,
    )
    scr = np.stack([-catch, np.zeros(n), np.zeros(n)], axis=1)
    table = force - box - wall - scr
    # contact points relative to the sensor's origin
    below = np.array([0.0, 0.0, -lever])
    r_box = below + np.array([hl, 0.0, height])
    px = p_cmd[:, 0]
    lo = np.maximum(px - hl, env["wall_xs"])
    hi = np.minimum(px + hl, env["wall_xe"])
    r_wall = np.zeros((n, 3))
    r_wall[:, 0] = np.where(hi > lo, 0.5 * (lo + hi) - px, 0.0)
    r_wall[:, 1] = side * hw
    r_wall[:, 2] = height - lever
    r_scr = below + np.array([hl, 0.0, 0.0])
    r_com = np.array([0.0, 0.0, -geometry["com"]])
    tau = np.cross(below, table) + np.cross(r_box, box) + np.cross(r_wall, wall)
    tau += np.cross(r_scr, scr)
    tau -= np.cross(r_com, geometry["mass"] * acc)
    return tau


def vibration_torque(vib_sensor: np.ndarray, com: float) -> np.ndarray:
    """Torque (n, 3) of a vibration force (sensor frame) acting at the tool's centre of mass.

    The sensor's z axis points down the tool, so the centre of mass sits at
    ``(0, 0, com)`` in its frame.

    Examples
    --------
    >>> import numpy as np
    >>> vibration_torque(np.array([[1.0, 0.0, 0.0]]), 0.05).round(6) + 0.0
    array([[0.  , 0.05, 0.  ]])
    """
    return np.cross(np.array([0.0, 0.0, com]), vib_sensor)
