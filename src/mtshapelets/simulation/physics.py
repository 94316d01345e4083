"""Rigid-body and contact physics of one wiping recording, at the sensor's rate.

Everything here lives in the *task frame*: x along the wipe, y to the left
of it, z up; the origin is on the table, under the sponge centre at
touch-down.  The tool (gripper and sponge, with the arm's effective mass) is
a point mass driven by a Cartesian impedance controller towards a commanded
trajectory, and touches its environment only through the sponge:

* **Table** -- the sponge is a nonlinear spring--damper in compression
  (``N = k c (1 + c / c_ref) + d dc/dt``, no adhesion).  The table may be
  tilted along the wipe (``slope``) and has a height undulation of a few
  tenths of a millimetre (``h_grid``).
* **Friction** -- a two-dimensional LuGre model whose bristle is the
  sponge's shear deflection: static peak ``mu_s N`` at motion onset
  (Stribeck), kinetic level ``mu_k N`` modulated by the surface texture
  (``tex_grid``), bristle stiffness and damping proportional to the load,
  and a friction anisotropy of the sponge (``aniso``, the sponge's rotation
  against the wipe makes the friction not quite anti-parallel to the
  motion).
* **Movable box** -- a block of mass ``m_b`` on the table in the path.  The
  sponge's front face meets it as a spring--damper (impact), then pushes it
  once the contact force beats the box's static friction; the box slides
  with Coulomb friction and sticks again when it stops.
* **Fixed screws** -- heads a few millimetres high under the path.  The
  sponge's front edge catches on a head (a spring that loads until the
  indentation ``e_ride`` lets the foam ride over it), releases suddenly,
  carries the head under it (extra normal load) and drops off it at its
  rear edge.
* **Fixed box beside the path** -- a rigid wall parallel to the wipe, left
  or right.  Where the sponge's footprint overlaps the wall's extent along
  the path, the side of the sponge is compressed against it: a lateral
  force proportional to the contact length and the penetration, with wall
  friction along -x.

The integrator is semi-implicit Euler; the LuGre bristle uses the exact
exponential update for the current velocity, so it is stable at any load.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from mtshapelets._config import NJIT_FLAGS

__all__ = ["GRAVITY", "N_PARAMS", "PARAM_INDEX", "integrate", "pack_params"]

#: Standard gravity (m/s^2).
GRAVITY = 9.81

#: Names of the entries of the parameter vector of :func:`integrate`, in order.
PARAM_NAMES: tuple[str, ...] = (
    # robot: effective moving mass and impedance gains
    "mass", "kx", "ky", "kz", "dx", "dy", "dz",
    # sponge: normal stiffness, stiffening length, damping, half footprint
    "ks", "c_ref", "ds", "half_len", "half_wid",
    # friction sponge/table (LuGre, per newton of load) and anisotropy
    "mu_k", "mu_s", "v_stribeck", "sigma0", "sigma1", "sigma2",
    "a00", "a01", "a10", "a11",
    # table: slope along x, texture/undulation grid origin and spacing
    "slope", "grid_x0", "grid_dx",
    # movable box
    "box_on", "box_x0", "box_mass", "box_mu_s", "box_mu_k", "box_k", "box_d",
    "box_cos", "box_sin",
    # fixed box beside the path (wall)
    "wall_on", "wall_side", "wall_y", "wall_xs", "wall_xe", "wall_k", "wall_d", "wall_mu",
    # screws: head radius, exit half-width, exit push fraction, release ramp (s)
    "screw_r", "screw_exit", "screw_rho", "screw_trel",
    # heights of the movable and the fixed box (contact only below their top)
    "box_h", "wall_h",
)  # fmt: skip

PARAM_INDEX: dict[str, int] = {name: i for i, name in enumerate(PARAM_NAMES)}
N_PARAMS = len(PARAM_NAMES)


def pack_params(**values: float) -> np.ndarray:
    """Return the parameter vector of :func:`integrate` from named values.

    Every name of ``PARAM_NAMES`` must be given exactly once.

    Examples
    --------
    >>> names = dict.fromkeys(PARAM_NAMES, 0.0)
    >>> pack_params(**names).shape == (N_PARAMS,)
    True
    """
    missing = [n for n in PARAM_NAMES if n not in values]
    extra = [n for n in values if n not in PARAM_INDEX]
    if missing or extra:
        raise ValueError(f"pack_params: missing {missing}, unknown {extra}")
    return np.array([float(values[n]) for n in PARAM_NAMES], dtype=np.float64)


@njit(**NJIT_FLAGS)
def _grid(grid: np.ndarray, x0: float, dx: float, x: float) -> float:
    """Linear interpolation of ``grid`` sampled at ``x0 + k dx``, clamped at the ends."""
    u = (x - x0) / dx
    if u <= 0.0:
        return grid[0]
    k = int(u)
    if k >= grid.shape[0] - 1:
        return grid[grid.shape[0] - 1]
    f = u - k
    return grid[k] * (1.0 - f) + grid[k + 1] * f


@njit(**NJIT_FLAGS)
def integrate(  # noqa: C901, PLR0913 - a numba kernel (one loop over time steps)
    p_cmd: np.ndarray,
    v_cmd: np.ndarray,
    par: np.ndarray,
    h_grid: np.ndarray,
    tex_grid: np.ndarray,
    screw_x: np.ndarray,
    screw_dn: np.ndarray,
    screw_k: np.ndarray,
    screw_ride: np.ndarray,
    dt: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Integrate one recording.

    Parameters
    ----------
    p_cmd, v_cmd : ndarray of shape (n, 3)
        Commanded tool position (m) and velocity (m/s) in the task frame.
    par : ndarray of shape (N_PARAMS,)
        Physical parameters, see ``PARAM_NAMES`` and :func:`pack_params`.
    h_grid, tex_grid : ndarray of shape (g,)
        Table height undulation (m) and friction texture factor along x,
        sampled at ``grid_x0 + k grid_dx``.
    screw_x, screw_dn, screw_k, screw_ride : ndarray of shape (k,)
        Per screw: position of the head along x (m), extra normal load while
        it is under the sponge (N), stiffness of the catch (N/m) and the
        indentation at which the foam rides over the head (m).
    dt : float
        Time step (s).

    Returns
    -------
    force : ndarray of shape (n, 3)
        Total contact force on the tool (N), task frame.
    acc : ndarray of shape (n, 3)
        Tool acceleration (m/s^2).
    diag : ndarray of shape (n, 5)
        Normal load (N), box contact force (N), wall normal force (N),
        screw catch force (N) and box position (m), for labelling.
    release : ndarray of shape (k,), int64
        Step at which each screw's catch released (-1 if never).
    """
    n = p_cmd.shape[0]
    n_sc = screw_x.shape[0]
    force = np.zeros((n, 3))
    acc = np.zeros((n, 3))
    diag = np.zeros((n, 5))
    release = -np.ones(n_sc, dtype=np.int64)
    state = np.zeros(n_sc, dtype=np.int64)
    t_rel = np.zeros(n_sc, dtype=np.int64)

    mass = par[0]
    kx, ky, kz = par[1], par[2], par[3]
    dx_, dy_, dz_ = par[4], par[5], par[6]
    ks, c_ref, ds, half_len, half_wid = par[7], par[8], par[9], par[10], par[11]
    mu_k, mu_s, v_str = par[12], par[13], par[14]
    sig0, sig1, sig2 = par[15], par[16], par[17]
    a00, a01, a10, a11 = par[18], par[19], par[20], par[21]
    slope, gx0, gdx = par[22], par[23], par[24]
    box_on, box_x, box_m = par[25] > 0.5, par[26], par[27]
    box_mus, box_muk, box_k, box_d = par[28], par[29], par[30], par[31]
    box_c, box_s = par[32], par[33]
    wall_on, wall_side, wall_y = par[34] > 0.5, par[35], par[36]
    wall_xs, wall_xe, wall_k, wall_d, wall_mu = par[37], par[38], par[39], par[40], par[41]
    sc_r, sc_exit, sc_rho, sc_trel = par[42], par[43], par[44], par[45]
    box_h, wall_h = par[46], par[47]
    n_trel = max(1.0, sc_trel / dt)
    norm_t = 1.0 / np.sqrt(1.0 + slope * slope)

    px, py, pz = p_cmd[0, 0], p_cmd[0, 1], p_cmd[0, 2]
    vx, vy, vz = v_cmd[0, 0], v_cmd[0, 1], v_cmd[0, 2]
    zbx = 0.0
    zby = 0.0
    box_v = 0.0
    box_stuck = True

    for i in range(n):
        fx = 0.0
        fy = 0.0
        fz = 0.0
        # --- table: sponge compression -----------------------------------
        und = _grid(h_grid, gx0, gdx, px)
        h = slope * px + und
        hslope = slope + (_grid(h_grid, gx0, gdx, px + 1e-4) - und) / 1e-4
        c = h - pz
        n_sp = 0.0
        if c > 0.0:
            cdot = hslope * vx - vz
            n_sp = ks * c * (1.0 + c / c_ref) + ds * cdot
            if n_sp < 0.0:
                n_sp = 0.0
        contact = n_sp > 0.0
        # --- screws --------------------------------------------------------
        dn = 0.0
        catch = 0.0
        front = px + half_len
        rear = px - half_len
        for j in range(n_sc):
            if state[j] == 0 and front >= screw_x[j] - sc_r:
                state[j] = 1
            if state[j] == 1:
                e = front - (screw_x[j] - sc_r)
                if e >= screw_ride[j]:
                    state[j] = 2
                    t_rel[j] = i
                    release[j] = i
                elif contact:
                    catch += screw_k[j] * e
            if state[j] == 2:
                ramp = (i - t_rel[j]) / n_trel
                if ramp > 1.0:
                    ramp = 1.0
                if contact:
                    dn += screw_dn[j] * ramp
                if rear >= screw_x[j] - sc_exit:
                    state[j] = 3
            if state[j] == 3:
                f = (rear - (screw_x[j] - sc_exit)) / (2.0 * sc_exit)
                if f >= 1.0:
                    state[j] = 4
                elif contact:
                    dn += screw_dn[j] * (1.0 - f)
                    fx += sc_rho * screw_k[j] * screw_ride[j] * 4.0 * f * (1.0 - f)
        fx -= catch
        n_tot = n_sp + dn
        # normal force along the (tilted) table normal
        fx += -slope * n_tot * norm_t
        fz += n_tot * norm_t
        # --- friction (LuGre, 2-D) -----------------------------------------
        if n_tot > 0.0:
            vt = np.sqrt(vx * vx + vy * vy)
            mu_tex = mu_k * _grid(tex_grid, gx0, gdx, px)
            g = (mu_tex + (mu_s - mu_k) * np.exp(-((vt / v_str) ** 2))) * n_tot
            s0 = sig0 * n_tot
            a = s0 * vt / g
            if a * dt > 1e-12:
                ex = np.exp(-a * dt)
                zbx = vx / a + (zbx - vx / a) * ex
                zby = vy / a + (zby - vy / a) * ex
            else:
                zbx += vx * dt
                zby += vy * dt
            zdx = vx - a * zbx
            zdy = vy - a * zby
            ffx = -(s0 * zbx + sig1 * n_tot * zdx + sig2 * n_tot * vx)
            ffy = -(s0 * zby + sig1 * n_tot * zdy + sig2 * n_tot * vy)
            fx += a00 * ffx + a01 * ffy
            fy += a10 * ffx + a11 * ffy
        else:
            zbx = 0.0
            zby = 0.0
        # --- wall beside the path ----------------------------------------
        f_wall = 0.0
        if wall_on:
            lo = rear if rear > wall_xs else wall_xs
            hi = front if front < wall_xe else wall_xe
            ell = hi - lo
            pen = wall_side * py + half_wid - wall_y
            if ell > 0.0 and pen > 0.0 and pz < wall_h:
                f_wall = ell * (wall_k * pen + wall_d * wall_side * vy)
                if f_wall < 0.0:
                    f_wall = 0.0
                fy -= wall_side * f_wall
                fx -= wall_mu * f_wall * np.tanh(vx / 0.005)
        # --- movable box ---------------------------------------------------
        f_box = 0.0
        if box_on:
            pen = front - box_x
            if pen > 0.0 and pz < box_h:
                f_box = box_k * pen + box_d * (vx - box_v)
                if f_box < 0.0:
                    f_box = 0.0
            push = f_box * box_c
            if box_stuck:
                if push > box_mus * box_m * GRAVITY:
                    box_stuck = False
            if not box_stuck:
                box_v += (push - box_muk * box_m * GRAVITY) / box_m * dt
                if box_v <= 0.0:
                    box_v = 0.0
                    box_stuck = True
                box_x += box_v * dt
            fx -= f_box * box_c
            fy -= f_box * box_s
        # --- robot ---------------------------------------------------------
        ax = (kx * (p_cmd[i, 0] - px) + dx_ * (v_cmd[i, 0] - vx) + fx) / mass
        ay = (ky * (p_cmd[i, 1] - py) + dy_ * (v_cmd[i, 1] - vy) + fy) / mass
        az = (kz * (p_cmd[i, 2] - pz) + dz_ * (v_cmd[i, 2] - vz) + fz) / mass
        force[i, 0] = fx
        force[i, 1] = fy
        force[i, 2] = fz
        acc[i, 0] = ax
        acc[i, 1] = ay
        acc[i, 2] = az
        diag[i, 0] = n_tot
        diag[i, 1] = f_box
        diag[i, 2] = f_wall
        diag[i, 3] = catch
        diag[i, 4] = box_x
        vx += ax * dt
        vy += ay * dt
        vz += az * dt
        px += vx * dt
        py += vy * dt
        pz += vz * dt
    return force, acc, diag, release
