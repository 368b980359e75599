"""Stewart platform kinematics: inverse (pose → six leg lengths), the leg Jacobian, forward
kinematics by Newton iteration (lengths → pose) and the workspace checks.

A pose is q = (x, y, z, roll, pitch, yaw) of the platform frame from neutral (m, rad),
package axes (x forward, y left, z up). The platform frame sits at the centre of the
platform joint circle, ``home_height`` above the base joint plane at neutral, and rotates
by R = R_z(yaw)·R_y(pitch)·R_x(roll) (intrinsic Z-Y-X, tilt-and-motion.md §3.2 [V]):

    l_i = T + R·p_i − b_i,   T = (x, y, home_height + z),   L_i = |l_i|

Joints: pairs at 120° (k = 0, 1, 2); leg (k, s), s = ∓1, joins the base joint at
120°·k + s·α_b/2 to the platform joint at 120°·k + s·(60° − α_p/2), so that all legs are
equal at neutral [D].

The one-pose functions are compiled (numba, cached on disk; `rotation` … `valid_pose`) and
take a pose as a float array (6,): they are the limiter's per-command path. The functions
for many poses loop over them.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numba
import numpy as np


class Geometry(NamedTuple):
    """Joint positions and the limits the checks use; a NamedTuple, so the compiled
    functions take it as it is.

    Attributes
    ----------
    base : ndarray, shape (6, 3)
        Base joints in the base frame (m), legs in order (`layout`).
    platform : ndarray, shape (6, 3)
        Platform joints in the platform frame (m).
    home_height : float
        Height of the platform frame above the base joint plane at neutral (m).
    min_length, max_length : float
        Leg length limits (m).
    margin : float
        Kept from each stroke end when shaping targets (m).
    base_joint_max, platform_joint_max : float
        Largest angle of a leg against the base and the platform normal (rad).
    max_condition : float
        Largest condition number of the twist Jacobian accepted (-).

    Examples
    --------
    Base joints on a 1 m circle, platform joints on 0.6 m, 1 m apart at neutral: every leg
    is √(1 + |p − b|²) long.

    >>> import numpy as np
    >>> g = Geometry(*layout(1.0, 20.0, 0.6, 20.0), 1.0, 0.8, 1.6, 0.02, 1.0, 1.0, 100.0)
    >>> lengths(g, np.zeros(6)).round(6).tolist()
    [1.200311, 1.200311, 1.200311, 1.200311, 1.200311, 1.200311]
    """

    base: np.ndarray  # (6, 3) base joints in the base frame
    platform: np.ndarray  # (6, 3) platform joints in the platform frame
    home_height: float
    min_length: float
    max_length: float
    margin: float  # m kept from each stroke end when shaping targets
    base_joint_max: float  # rad, leg against the base normal
    platform_joint_max: float  # rad, leg against the platform normal
    max_condition: float


def joint_circle(radius: float, angles_deg: list[float]) -> np.ndarray:
    """Points on a circle in the z = 0 plane.

    Parameters
    ----------
    radius : float
        Circle radius (m).
    angles_deg : list of float
        Angles of the points from +x towards +y (°).

    Returns
    -------
    ndarray, shape (n, 3)
        The points (m).

    Examples
    --------
    >>> joint_circle(1.0, [0.0, 90.0]).round(12).tolist()
    [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]]
    """
    a = np.radians(angles_deg)
    return np.column_stack([radius * np.cos(a), radius * np.sin(a), np.zeros(a.size)])


def layout(
    base_radius: float,
    base_separation_deg: float,
    platform_radius: float,
    platform_separation_deg: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Base and platform joints of the standard 6-6 layout (module docstring).

    Parameters
    ----------
    base_radius : float
        Radius of the base joint circle (m).
    base_separation_deg : float
        Angle α_b between the two base joints of a pair (°).
    platform_radius : float
        Radius of the platform joint circle (m).
    platform_separation_deg : float
        Angle α_p between the two platform joints of a pair (°).

    Returns
    -------
    base : ndarray, shape (6, 3)
        Base joints (m), legs in order (k, s).
    platform : ndarray, shape (6, 3)
        Platform joints (m), in the same order.
    """
    base, plat = [], []
    for k in range(3):
        for s in (-1, 1):
            base.append(120.0 * k + s * base_separation_deg / 2)
            plat.append(120.0 * k + s * (60.0 - platform_separation_deg / 2))
    return joint_circle(base_radius, base), joint_circle(platform_radius, plat)


@numba.njit(cache=True)
def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = R_z(yaw)·R_y(pitch)·R_x(roll), platform → base axes.

    Parameters
    ----------
    roll, pitch, yaw : float
        Euler angles (rad), applied x, then y, then z (intrinsic Z-Y-X).

    Returns
    -------
    ndarray, shape (3, 3)
        The rotation matrix.

    Examples
    --------
    A yaw of 90° turns the platform's x axis into the base's y axis:

    >>> import math
    >>> rotation(0.0, 0.0, math.pi / 2).round(12)[:, 0].tolist()
    [0.0, 1.0, -0.0]
    """
    cr, sr, cp, sp, cy, sy = (
        math.cos(roll),
        math.sin(roll),
        math.cos(pitch),
        math.sin(pitch),
        math.cos(yaw),
        math.sin(yaw),
    )
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    R[1, 0], R[1, 1], R[1, 2] = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    R[2, 0], R[2, 1], R[2, 2] = -sp, cp * sr, cp * cr
    return R


@numba.njit(cache=True)
def _legs(g: Geometry, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(R, r, l, L) of one pose: the rotation, the platform joints about the platform centre
    r_i = R·p_i and the leg vectors l_i = T + r_i − b_i, (6, 3) m, base axes, and the leg
    lengths L_i = |l_i|, (6,) m."""
    R = rotation(pose[3], pose[4], pose[5])
    T = (pose[0], pose[1], g.home_height + pose[2])
    p = g.platform
    r, l, L = np.empty((6, 3)), np.empty((6, 3)), np.empty(6)
    for i in range(6):
        for j in range(3):
            r[i, j] = R[j, 0] * p[i, 0] + R[j, 1] * p[i, 1] + R[j, 2] * p[i, 2]
            l[i, j] = T[j] + r[i, j] - g.base[i, j]
        L[i] = math.sqrt(l[i, 0] * l[i, 0] + l[i, 1] * l[i, 1] + l[i, 2] * l[i, 2])
    return R, r, l, L


@numba.njit(cache=True)
def lengths(g: Geometry, pose: np.ndarray) -> np.ndarray:
    """Inverse kinematics: the six leg lengths of ``pose``.

    Parameters
    ----------
    g : Geometry
        The platform.
    pose : ndarray, shape (6,)
        Pose (x, y, z, roll, pitch, yaw) from neutral (m, rad).

    Returns
    -------
    ndarray, shape (6,)
        Leg lengths L_i = |T + R·p_i − b_i| (m).
    """
    return _legs(g, pose)[3]


def lengths_many(g: Geometry, poses: np.ndarray) -> np.ndarray:
    """Leg lengths for many poses.

    Parameters
    ----------
    g : Geometry
        The platform.
    poses : array_like, shape (n, 6) or (6,)
        Poses from neutral (m, rad).

    Returns
    -------
    ndarray, shape (n, 6)
        Leg lengths (m).
    """
    return np.array([lengths(g, q) for q in np.atleast_2d(np.asarray(poses, dtype=float))])


@numba.njit(cache=True)
def jacobian(g: Geometry, pose: np.ndarray) -> np.ndarray:
    """Twist Jacobian: dL/dt = J·[v; ω], ω the angular velocity in base axes.

    Row i = [n_iᵀ, (r_i × n_i)ᵀ], n_i = l_i/L_i, r_i = R·p_i (tilt-and-motion.md §3.3).

    Parameters
    ----------
    g : Geometry
        The platform.
    pose : ndarray, shape (6,)
        Pose (x, y, z, roll, pitch, yaw) from neutral (m, rad).

    Returns
    -------
    ndarray, shape (6, 6)
        dL_i/dt per unit velocity (m/s per m/s) and angular velocity (m/s per rad/s).
    """
    _, r, l, L = _legs(g, pose)
    J = np.empty((6, 6))
    for i in range(6):
        n0, n1, n2 = l[i, 0] / L[i], l[i, 1] / L[i], l[i, 2] / L[i]
        J[i, 0], J[i, 1], J[i, 2] = n0, n1, n2
        J[i, 3] = r[i, 1] * n2 - r[i, 2] * n1
        J[i, 4] = r[i, 2] * n0 - r[i, 0] * n2
        J[i, 5] = r[i, 0] * n1 - r[i, 1] * n0
    return J


@numba.njit(cache=True)
def euler_rate_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """E with ω (base axes) = E·(roll rate, pitch rate, yaw rate), for R_z R_y R_x.

    Parameters
    ----------
    roll, pitch, yaw : float
        Euler angles (rad), applied x, then y, then z (intrinsic Z-Y-X).

    Returns
    -------
    ndarray, shape (3, 3)
        The matrix E (the identity at zero angles).
    """
    cp, sp, cy, sy = math.cos(pitch), math.sin(pitch), math.cos(yaw), math.sin(yaw)
    E = np.zeros((3, 3))
    E[0, 0], E[0, 1] = cy * cp, -sy
    E[1, 0], E[1, 1] = sy * cp, cy
    E[2, 0], E[2, 2] = -sp, 1.0
    return E


@numba.njit(cache=True)
def pose_jacobian(g: Geometry, pose: np.ndarray) -> np.ndarray:
    """dL/dq with respect to the pose coordinates: the twist Jacobian's rotational columns
    times E (`euler_rate_matrix`).

    Parameters
    ----------
    g : Geometry
        The platform.
    pose : ndarray, shape (6,)
        Pose (x, y, z, roll, pitch, yaw) from neutral (m, rad).

    Returns
    -------
    ndarray, shape (6, 6)
        dL_i/dq_j (m/m for x, y, z; m/rad for roll, pitch, yaw).

    Examples
    --------
    At neutral, dL_i/dz = h/L_i (1 m over 1.200311 m):

    >>> import numpy as np
    >>> g = Geometry(*layout(1.0, 20.0, 0.6, 20.0), 1.0, 0.8, 1.6, 0.02, 1.0, 1.0, 100.0)
    >>> pose_jacobian(g, np.zeros(6))[:, 2].round(6).tolist()
    [0.833117, 0.833117, 0.833117, 0.833117, 0.833117, 0.833117]
    """
    J = jacobian(g, pose)
    E = euler_rate_matrix(pose[3], pose[4], pose[5])
    for i in range(6):
        w0, w1, w2 = J[i, 3], J[i, 4], J[i, 5]
        for j in range(3):
            J[i, 3 + j] = w0 * E[0, j] + w1 * E[1, j] + w2 * E[2, j]
    return J


def forward(
    g: Geometry, target: np.ndarray, guess=None, tol: float = 1e-13, max_iter: int = 30
) -> np.ndarray:
    """Forward kinematics by Newton iteration on the pose coordinates.

    Parameters
    ----------
    g : Geometry
        The platform.
    target : ndarray, shape (6,)
        Leg lengths (m).
    guess : array_like, shape (6,), optional
        Starting pose (m, rad); neutral if omitted.
    tol : float, default 1e-13
        Largest leg length residual accepted (m).
    max_iter : int, default 30
        Newton steps before giving up.

    Returns
    -------
    ndarray, shape (6,)
        The pose (m, rad) whose leg lengths are ``target``.

    Raises
    ------
    ValueError
        No convergence (e.g. a target no pose reaches).

    Examples
    --------
    >>> import numpy as np
    >>> g = Geometry(*layout(1.0, 20.0, 0.6, 20.0), 1.0, 0.8, 1.6, 0.02, 1.0, 1.0, 100.0)
    >>> pose = np.array([0.05, 0.0, 0.1, 0.02, 0.0, 0.0])
    >>> bool(np.allclose(forward(g, lengths(g, pose)), pose, atol=1e-12))
    True
    """
    q = np.zeros(6) if guess is None else np.array(guess, dtype=float)
    target = np.asarray(target, dtype=float)
    for _ in range(max_iter):
        residual = target - lengths(g, q)
        if np.max(np.abs(residual)) < tol:
            return q
        q = q + np.linalg.solve(pose_jacobian(g, q), residual)
    if np.max(np.abs(target - lengths(g, q))) < 1e3 * tol:
        return q
    raise ValueError("forward kinematics did not converge")


@numba.njit(cache=True)
def _joint_cosines(g: Geometry, pose: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Leg lengths (m) and the cosines of each leg against the base normal (+z) and against
    the platform normal (R·e_z), (6,) each."""
    R, _, l, L = _legs(g, pose)
    cos_base, cos_plat = np.empty(6), np.empty(6)
    for i in range(6):
        cos_base[i] = l[i, 2] / L[i]
        cos_plat[i] = (l[i, 0] * R[0, 2] + l[i, 1] * R[1, 2] + l[i, 2] * R[2, 2]) / L[i]
    return L, cos_base, cos_plat


def joint_angles(g: Geometry, poses: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Base and platform joint angles: each leg against the base normal (+z) and against
    the platform normal (R·e_z).

    Parameters
    ----------
    g : Geometry
        The platform.
    poses : array_like, shape (n, 6) or (6,)
        Poses from neutral (m, rad).

    Returns
    -------
    base : ndarray, shape (n, 6)
        Angles at the base joints (rad).
    platform : ndarray, shape (n, 6)
        Angles at the platform joints (rad).
    """
    cosines = np.array(
        [_joint_cosines(g, q)[1:] for q in np.atleast_2d(np.asarray(poses, dtype=float))]
    )
    angles = np.arccos(np.clip(cosines, -1.0, 1.0))
    return angles[:, 0], angles[:, 1]


@numba.njit(cache=True)
def valid_pose(g: Geometry, pose: np.ndarray, margin: float) -> bool:
    """Whether one pose keeps every leg within [L_min + margin, L_max − margin] and every
    joint within its angle limit.

    Parameters
    ----------
    g : Geometry
        The platform.
    pose : ndarray, shape (6,)
        Pose (x, y, z, roll, pitch, yaw) from neutral (m, rad).
    margin : float
        Kept from each stroke end (m).

    Returns
    -------
    bool
        True when every leg and joint is within its limits.
    """
    L, cos_base, cos_plat = _joint_cosines(g, pose)
    cb, cp = math.cos(g.base_joint_max), math.cos(g.platform_joint_max)
    for i in range(6):
        if not (
            g.min_length + margin <= L[i] <= g.max_length - margin
            and cos_base[i] >= cb
            and cos_plat[i] >= cp
        ):
            return False
    return True


def valid(g: Geometry, poses: np.ndarray, margin: float = 0.0) -> np.ndarray:
    """`valid_pose` for one pose or many.

    Parameters
    ----------
    g : Geometry
        The platform.
    poses : array_like, shape (n, 6) or (6,)
        Poses from neutral (m, rad).
    margin : float, default 0.0
        Kept from each stroke end (m).

    Returns
    -------
    ndarray of bool, shape (n,)
        Per pose, whether it is within the limits.

    Examples
    --------
    Raised by 0.7 m the legs would be √(1.7² + 0.44) = 1.825 m, past the 1.6 m stroke:

    >>> import numpy as np
    >>> g = Geometry(*layout(1.0, 20.0, 0.6, 20.0), 1.0, 0.8, 1.6, 0.02, 1.0, 1.0, 100.0)
    >>> valid(g, [np.zeros(6), [0.0, 0.0, 0.7, 0.0, 0.0, 0.0]]).tolist()
    [True, False]
    """
    return np.array(
        [valid_pose(g, q, margin) for q in np.atleast_2d(np.asarray(poses, dtype=float))],
        dtype=bool,
    )


def condition(g: Geometry, pose) -> float:
    """Condition number of the twist Jacobian, translations in m and rotations in rad.

    Parameters
    ----------
    g : Geometry
        The platform.
    pose : array_like, shape (6,)
        Pose from neutral (m, rad).

    Returns
    -------
    float
        The 2-norm condition number of `jacobian` (-).
    """
    return float(np.linalg.cond(jacobian(g, np.asarray(pose, dtype=float))))
