"""Motion of the track-following frame of a body running along the line (docs/track.md).

At the body's position the line gives curvature κ (1/m), its rate κ' = dκ/ds, cant D
(m), D' and D''; G is the rail spacing, φ_t = asin(D/G) the cant angle (the track plane
rolls by −φ_t about +x). At speed v (m/s) and acceleration a (m/s²) along the line:

    a_t = v²κ·cos φ_t − g·sin φ_t                       track-plane lateral acceleration
    ω = −v·φ_t',   α = dω/dt = −v²·φ_t'' − a·φ_t'        roll rate and acceleration
    r = v·κ,       dr/dt = a·κ + v²·κ'                   yaw rate and acceleration

with φ_t' = D'/(G cos φ_t) and φ_t'' = D''/(G cos φ_t) + D'² sin φ_t/(G² cos³ φ_t).
`frame_motion` is the one compiled formula: the real-time car calls it every step,
`frame_motion_along` over whole records for the curving runs (constant speed).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from railride.jit import njit

A_T, A_T_RATE, ROLL_RATE, ROLL_ACCEL, YAW_RATE, YAW_ACCEL = range(6)  # rows of the result


@njit(cache=True)
def frame_motion(
    v: float, a: float, k: float, k1: float, D: float, D1: float, D2: float, G: float, g: float
) -> tuple[float, float, float, float, float, float]:
    """Motion of the track-following frame at one point of the line (the module's formulas).

    Parameters
    ----------
    v : float
        Speed along the line (m/s).
    a : float
        Acceleration along the line (m/s²).
    k : float
        Curvature κ (1/m), positive to the left.
    k1 : float
        Curvature rate dκ/ds (1/m²).
    D : float
        Cant (m), |D| < G.
    D1 : float
        Cant rate dD/ds (m/m).
    D2 : float
        Second derivative d²D/ds² (1/m).
    G : float
        Rail spacing (m) the cant is measured over.
    g : float
        Gravity (m/s²).

    Returns
    -------
    tuple of 6 floats
        a_t (m/s²), da_t/dt (m/s³), roll rate ω (rad/s), roll acceleration α (rad/s²),
        yaw rate r (rad/s), yaw acceleration dr/dt (rad/s²); the rows `A_T` … `YAW_ACCEL`.
        With |D| > G the first four are NaN (no cant angle): the callers check D first.

    Examples
    --------
    On a 1000 m curve with no cant at 30 m/s, a_t = v²κ = 0.9 m/s² and r = v·κ:

    >>> from railride.constants import G
    >>> a_t, _, _, _, r, _ = frame_motion(30.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, 1.5, G)
    >>> round(a_t, 6), round(r, 6)
    (0.9, 0.03)
    """
    phi = math.asin(D / G)
    c, sn = math.cos(phi), math.sin(phi)
    p1 = D1 / (G * c)
    p2 = D2 / (G * c) + D1 * D1 * sn / (G * G * c**3)
    a_t = v * v * k * c - g * sn
    a_t_rate = v * (v * v * (k1 * c - k * sn * p1) - g * c * p1) + 2 * v * a * k * c
    return a_t, a_t_rate, -v * p1, -v * v * p2 - a * p1, v * k, a * k + v * v * k1


@njit(cache=True)
def _along(
    v: float,
    k: np.ndarray,
    k1: np.ndarray,
    D: np.ndarray,
    D1: np.ndarray,
    D2: np.ndarray,
    G: float,
    g: float,
    out: np.ndarray,
) -> None:
    for i in range(k.size):
        r = frame_motion(v, 0.0, k[i], k1[i], D[i], D1[i], D2[i], G, g)
        for j in range(6):
            out[j, i] = r[j]


def frame_motion_along(
    v: float,
    k: npt.ArrayLike,
    k1: npt.ArrayLike,
    D: npt.ArrayLike,
    D1: npt.ArrayLike,
    D2: npt.ArrayLike,
    G: float,
    g: float,
) -> np.ndarray:
    """`frame_motion` at constant speed along a record (a = 0).

    Parameters
    ----------
    v : float
        Speed (m/s).
    k, k1, D, D1, D2 : array_like, shape (n,) or scalars
        Curvature (1/m), dκ/ds (1/m²), cant (m), dD/ds (m/m) and d²D/ds² (1/m) at the n
        points of the record; a scalar stands for a constant value (they broadcast).
    G : float
        Rail spacing (m).
    g : float
        Gravity (m/s²).

    Returns
    -------
    ndarray, shape (6, n)
        Rows `A_T` (m/s²), `A_T_RATE` (m/s³), `ROLL_RATE` (rad/s), `ROLL_ACCEL` (rad/s²),
        `YAW_RATE` (rad/s), `YAW_ACCEL` (rad/s²).

    Examples
    --------
    Cant D = 0.15 m over G = 1.5 m balances v²κ·cos φ_t = g·sin φ_t:

    >>> import numpy as np
    >>> from railride.constants import G
    >>> k = G * 0.1 / np.sqrt(1 - 0.1**2) / 30.0**2
    >>> out = frame_motion_along(30.0, [0.0, k], 0.0, [0.0, 0.15], 0.0, 0.0, 1.5, G)
    >>> out.shape, bool(abs(out[A_T, 1]) < 1e-12)
    ((6, 2), True)
    """
    kk, kk1, dd, dd1, dd2 = (
        np.ascontiguousarray(x, dtype=float).ravel()
        for x in np.broadcast_arrays(*(np.atleast_1d(x) for x in (k, k1, D, D1, D2)))
    )
    out = np.empty((6, kk.size))
    _along(float(v), kk, kk1, dd, dd1, dd2, float(G), float(g), out)
    return out
