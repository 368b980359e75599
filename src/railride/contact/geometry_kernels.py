"""The compiled kernels of `railride.contact.geometry`: the gap between a wheel and its rail
at a wheelset position (y, roll φ, yaw ψ), its minimum along the wheel, and the roll that
balances the two sides' minima (regula falsi), per lateral position.
"""

from __future__ import annotations

import numpy as np

from railride.jit import njit

SECOND_POINT_GAP = 1e-4  # m: a second minimum this close counts as a contact point
SECOND_POINT_APART = 2e-3  # m: ... if this far from the first along the wheel
ROLL_BRACKET = 0.04  # rad: the roll is sought within ±this
COARSE = 5  # grid points: the roll search scans every 5th (0.25 mm)

Geo = tuple[float, float, np.ndarray, float, float, np.ndarray, float, float, float]
"""What the kernels read of a `Track`: wheel s0, ds, height; rail s0, ds, height (m, on
their grids); wheel offset, rail offset, taping-line radius (m)."""


@njit(cache=True)
def _rail(Y: float, side: float, geo: Geo) -> tuple[float, float]:
    """Rail height and slope dZ/dY at global lateral position Y on one side; (inf, 0) off the rail."""
    zr, drs, rs0, er = geo[5], geo[4], geo[3], geo[7]
    v = (side * Y - er - rs0) / drs
    j = int(np.floor(v))
    if j < 0 or j >= zr.size - 1:
        return np.inf, 0.0
    q = v - j
    return zr[j] * (1.0 - q) + zr[j + 1] * q, side * (zr[j + 1] - zr[j]) / drs


@njit(cache=True, inline="always")
def _sincos(theta: float) -> tuple[float, float]:
    """sin θ, cos θ for the small contact angles around a yawed wheel (|θ| < 0.2: error < 3e-9)."""
    t2 = theta * theta
    return theta * (1.0 - t2 / 6.0 * (1.0 - t2 / 20.0)), 1.0 - t2 / 2.0 * (
        1.0 - t2 / 12.0 * (1.0 - t2 / 30.0)
    )


@njit(cache=True, inline="always")
def _gap_point(
    rho: float,
    yb: float,
    y: float,
    c: float,
    sn: float,
    cy: float,
    sy: float,
    side: float,
    geo: Geo,
) -> tuple[float, float, float]:
    """(gap, θ, Y) of one wheel circle (radius rho at lateral yb from the centre, +1 left / −1 right
    side) over its rail, z = 0, with cos/sin of roll (c, sn) and yaw (cy, sy); Y where it touches.

    A yawed wheel touches a prismatic rail ahead of or behind its axle, at the angle θ from its
    bottom where the gap is stationary: θ = (dZ_rail/dY) sin ψ / cos φ (small θ, two passes)."""
    theta, st, ct = 0.0, 0.0, 1.0
    if sy != 0.0:
        for _ in range(2):
            _, slope = _rail(y + rho * st * sy + (yb * c + rho * ct * sn) * cy, side, geo)
            theta = slope * sy / c
            st, ct = _sincos(theta)
    Y = y + rho * st * sy + (yb * c + rho * ct * sn) * cy
    height, _ = _rail(Y, side, geo)
    if height == np.inf:
        return np.inf, theta, Y
    return yb * sn - rho * ct * c - height, theta, Y


@njit(cache=True)
def _gap_at(
    u: float, y: float, phi: float, psi: float, side: float, geo: Geo
) -> tuple[float, float, float]:
    """(gap, θ, Y of the contact) at the fractional wheel grid index u."""
    ws0, dws, hw, ew, r0 = geo[0], geo[1], geo[2], geo[6], geo[8]
    k = min(max(int(np.floor(u)), 0), hw.size - 2)
    t = u - k
    rho = r0 + hw[k] * (1.0 - t) + hw[k + 1] * t
    return _gap_point(
        rho,
        side * (ew + ws0 + dws * u),
        y,
        np.cos(phi),
        np.sin(phi),
        np.cos(psi),
        np.sin(psi),
        side,
        geo,
    )


@njit(cache=True)
def _gaps(
    y: float, phi: float, psi: float, side: float, geo: Geo, gap: np.ndarray, stride: int = 1
) -> None:
    """The gap at every stride-th wheel grid point, with the trigonometry of φ and ψ taken once."""
    ws0, dws, hw, ew, r0 = geo[0], geo[1], geo[2], geo[6], geo[8]
    c, sn, cy, sy = np.cos(phi), np.sin(phi), np.cos(psi), np.sin(psi)
    for m in range(gap.size):
        i = m * stride
        gap[m] = _gap_point(r0 + hw[i], side * (ew + ws0 + dws * i), y, c, sn, cy, sy, side, geo)[0]


@njit(cache=True)
def _refined(
    i: float, y: float, phi: float, psi: float, side: float, geo: Geo, width: int = 1
) -> tuple[float, float]:
    """(index, gap) of the continuous minimum near grid point i: golden section on [i − width, i + width]."""
    lo, hi = max(i - float(width), 0.0), min(i + float(width), geo[2].size - 1.0)
    g = 0.3819660112501051
    a, b = lo + g * (hi - lo), hi - g * (hi - lo)
    fa, fb = _gap_at(a, y, phi, psi, side, geo)[0], _gap_at(b, y, phi, psi, side, geo)[0]
    for _ in range(40 + 3 * (width > 1)):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = lo + g * (hi - lo)
            fa = _gap_at(a, y, phi, psi, side, geo)[0]
        else:
            lo, a, fa = a, b, fb
            b = hi - g * (hi - lo)
            fb = _gap_at(b, y, phi, psi, side, geo)[0]
    u = 0.5 * (lo + hi)
    return u, _gap_at(u, y, phi, psi, side, geo)[0]


@njit(cache=True)
def _second(gap: np.ndarray, first: int, apart: int) -> int:
    """Index of the lowest other local minimum within SECOND_POINT_GAP of the first, or −1."""
    best, bi = np.inf, -1
    g0 = gap[first]
    for i in range(1, gap.size - 1):
        if abs(i - first) >= apart and gap[i] <= gap[i - 1] and gap[i] <= gap[i + 1]:
            if gap[i] - g0 < SECOND_POINT_GAP and gap[i] < best:
                best, bi = gap[i], i
    return bi


@njit(cache=True)
def _imbalance(y: float, phi: float, psi: float, geo: Geo, gL: np.ndarray, gR: np.ndarray) -> float:
    """Left minus right minimum gap; the search scans every COARSE-th grid point, then refines."""
    _gaps(y, phi, psi, 1.0, geo, gL, COARSE)
    _gaps(y, phi, psi, -1.0, geo, gR, COARSE)
    left = _refined(int(np.argmin(gL)) * COARSE, y, phi, psi, 1.0, geo, COARSE)[1]
    right = _refined(int(np.argmin(gR)) * COARSE, y, phi, psi, -1.0, geo, COARSE)[1]
    return left - right


@njit(cache=True)
def _roll(y: float, psi: float, geo: Geo, gL: np.ndarray, gR: np.ndarray) -> float:
    """The roll (rad) at which both wheels touch: Illinois regula falsi on the gap imbalance,
    which rises with roll (lifting the left wheel opens its gap and closes the right one)."""
    lo, hi = -ROLL_BRACKET, ROLL_BRACKET
    gL, gR = gL[: (gL.size - 1) // COARSE + 1], gR[: (gR.size - 1) // COARSE + 1]
    flo = _imbalance(y, lo, psi, geo, gL, gR)
    fhi = _imbalance(y, hi, psi, geo, gL, gR)
    side = 0
    p = 0.0
    for _ in range(100):
        p = (lo * fhi - hi * flo) / (fhi - flo)
        f = _imbalance(y, p, psi, geo, gL, gR)
        if f == 0.0 or hi - lo < 1e-11:
            break
        if f > 0.0:
            hi, fhi = p, f
            if side == 1:
                flo *= 0.5
            side = 1
        else:
            lo, flo = p, f
            if side == -1:
                fhi *= 0.5
            side = -1
    return p


@njit(cache=True)
def _solve(ys: np.ndarray, psis: np.ndarray, geo: Geo) -> tuple[np.ndarray, ...]:
    """Per (y, ψ): roll, centre height, wheel grid indices of the contacts (left, right),
    of the second points (−1: none), contact Y and θ (left, right)."""
    n = ys.size
    phi, zc, iL, iR = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    yc, th = np.empty((2, n)), np.empty((2, n))
    jL, jR = np.empty(n, np.int64), np.empty(n, np.int64)
    hw = geo[2]
    gL, gR = np.empty(hw.size), np.empty(hw.size)
    apart = int(SECOND_POINT_APART / geo[1])
    for m in range(n):
        y, psi = ys[m], psis[m]
        p = _roll(y, psi, geo, gL, gR)
        _gaps(y, p, psi, 1.0, geo, gL)
        _gaps(y, p, psi, -1.0, geo, gR)
        a, b = int(np.argmin(gL)), int(np.argmin(gR))
        iL[m], left = _refined(a, y, p, psi, 1.0, geo)
        iR[m], right = _refined(b, y, p, psi, -1.0, geo)
        phi[m], zc[m] = p, -0.5 * (left + right)
        jL[m], jR[m] = _second(gL, a, apart), _second(gR, b, apart)
        for k in range(2):
            _, th[k, m], yc[k, m] = _gap_at(
                iL[m] if k == 0 else iR[m], y, p, psi, 1.0 - 2.0 * k, geo
            )
    return phi, zc, iL, iR, jL, jR, yc[0], yc[1], th[0], th[1]
