"""Rigid contact geometry of a wheelset on a track.

A wheelset at lateral displacement y (left, m) and yaw ψ is rolled by φ and lifted by z until
both wheels touch their rails with no penetration: the roll is the root of
min gap(left) − min gap(right) = 0 (regula falsi, compiled). With yaw zero the contact points
lie in the vertical plane through the axle; with yaw each wheel circle touches its (prismatic)
rail ahead of or behind the axle, where its gap is stationary (see _gap_at).

Conventions: global Y to the left, Z up, roll positive lifting the left wheel. Each side's
profiles are read in their own outward coordinate (see profiles.py). Contact angles are
positive when the contact normal leans towards the track centre (tread and flange), rolling
radius difference Δr = r_left − r_right.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from railride.contact.profiles import Profile
from railride.jit import njit

TAPING_LINE_FROM_FLANGE_BACK = 0.070  # m, EN 13715 (S1002 and its family)
GAUGE_DEPTH = 0.014  # m below the top of rail, EN 13848-1
SECOND_POINT_GAP = 1e-4  # m: a second minimum this close counts as a contact point
SECOND_POINT_APART = 2e-3  # m: ... if this far from the first along the wheel
JUMP = 1e-3  # m: a contact point moving more than this between steps jumps
FLANGE_ANGLE = np.radians(45.0)  # contact angle above which the contact is on the flange
ROLL_BRACKET = 0.04  # rad: the roll is sought within ±this
COARSE = 5  # grid points: the roll search scans every 5th (0.25 mm)

Geo = tuple[float, float, np.ndarray, float, float, np.ndarray, float, float, float]
"""What the kernels read of a `Track`: wheel s0, ds, height; rail s0, ds, height (m, on
their grids); wheel offset, rail offset, taping-line radius (m)."""


@dataclass(frozen=True)
class Track:
    """Wheel and rail profiles (one pair, used mirrored on both sides) and their placement."""

    wheel: Profile
    rail: Profile
    gauge: float = 1.435  # m, between gauge faces at GAUGE_DEPTH
    flange_back: float = 1.360  # m, between the wheels' back faces
    r0: float = 0.460  # m, taping-line radius
    grid: float = 5e-5  # m, profile resampling step

    @property
    def wheel_offset(self) -> float:
        """Lateral distance from the wheelset centre to each wheel's taping line (m)."""
        return 0.5 * self.flange_back + TAPING_LINE_FROM_FLANGE_BACK

    @property
    def rail_offset(self) -> float:
        """Lateral distance from the track centre to each rail profile's origin (m)."""
        top = np.max(self.rail.z)
        inner = np.flatnonzero(self.rail.z >= top - GAUGE_DEPTH)[0]
        if inner == 0:
            raise ValueError(
                f"rail profile {self.rail.name} does not reach {GAUGE_DEPTH * 1e3:g} mm below its top"
            )
        s0, s1, z0, z1 = (
            self.rail.s[inner - 1],
            self.rail.s[inner],
            self.rail.z[inner - 1],
            self.rail.z[inner],
        )
        gauge_point = s0 + (top - GAUGE_DEPTH - z0) * (s1 - s0) / (z1 - z0)
        return 0.5 * self.gauge - gauge_point


@dataclass(frozen=True)
class ContactTable:
    """Contact geometry over a lateral grid; every array has one value per y (SI, radians)."""

    y: np.ndarray
    roll: np.ndarray
    z: np.ndarray  # wheelset centre lift relative to y = 0 (m)
    centre_height: np.ndarray  # wheelset centre above the rail profiles' origin (m)
    r_left: np.ndarray
    r_right: np.ndarray
    angle_left: np.ndarray
    angle_right: np.ndarray
    s_wheel_left: np.ndarray  # contact point on each wheel profile (m, outward)
    s_wheel_right: np.ndarray
    s_rail_left: np.ndarray  # ... and on each rail profile
    s_rail_right: np.ndarray
    lead_left: np.ndarray  # contact point ahead of the wheel's centre plane (m), yaw ≠ 0
    lead_right: np.ndarray
    second_left: np.ndarray  # second contact point on the wheel (m), NaN if none
    second_right: np.ndarray
    curvature_wheel_left: np.ndarray  # lateral profile curvatures at the contact (1/m, convex +)
    curvature_wheel_right: np.ndarray
    curvature_rail_left: np.ndarray
    curvature_rail_right: np.ndarray

    @property
    def delta_r(self) -> np.ndarray:
        """Rolling radius difference r_left − r_right (m)."""
        return self.r_left - self.r_right

    def jumps(self) -> np.ndarray:
        """y (m) between grid points where a contact point jumps along a wheel by more than JUMP."""
        d = np.maximum(np.abs(np.diff(self.s_wheel_left)), np.abs(np.diff(self.s_wheel_right)))
        k = np.flatnonzero(d > JUMP)
        return 0.5 * (self.y[k] + self.y[k + 1])

    def flange_contact_onset(self) -> float:
        """Smallest |y| (m) at which either wheel's contact angle exceeds FLANGE_ANGLE; NaN if none."""
        hit = (self.angle_left > FLANGE_ANGLE) | (self.angle_right > FLANGE_ANGLE)
        return float(np.min(np.abs(self.y[hit]))) if hit.any() else float("nan")

    def curvature_sums(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Hertz curvature sums of the left and right contacts: A = cos δ / (2r), the wheel's
        curvature in the rolling direction (Meusnier); B = half the lateral curvatures' sum.

        Returns
        -------
        A_left, B_left, A_right, B_right : ndarray, shape (n,)
            The sums (1/m) per y of the table, the input of `railride.contact.hertz.ellipse`.
        """
        return (
            np.cos(self.angle_left) / (2 * self.r_left),
            0.5 * (self.curvature_wheel_left + self.curvature_rail_left),
            np.cos(self.angle_right) / (2 * self.r_right),
            0.5 * (self.curvature_wheel_right + self.curvature_rail_right),
        )

    def lookup(self, y: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The table at y by linear interpolation: the time-integration view.

        Parameters
        ----------
        y : array_like
            Lateral displacements (m, left).

        Returns
        -------
        delta_r, roll, angle_left, angle_right : ndarray
            Δr (m), roll (rad), contact angles (rad), the shape of ``y``.
        """
        x = np.asarray(y, dtype=float)
        return (
            np.interp(x, self.y, self.delta_r),
            np.interp(x, self.y, self.roll),
            np.interp(x, self.y, self.angle_left),
            np.interp(x, self.y, self.angle_right),
        )


def contact_table(track: Track, y: npt.ArrayLike, yaw: npt.ArrayLike = 0.0) -> ContactTable:
    """Rigid contact geometry of a wheelset on its track.

    Parameters
    ----------
    track : Track
        Profiles and their placement.
    y : array_like, shape (n,)
        Lateral displacements of the wheelset (m, left).
    yaw : array_like, default 0.0
        Yaw angle (rad): a scalar, or one per y.

    Returns
    -------
    ContactTable
        Roll, lift, rolling radii, contact angles, contact points and profile curvatures,
        one value per y.

    Raises
    ------
    ValueError
        The rail profile does not reach the gauge depth (`Track.rail_offset`).

    """
    geo = _geo(track)
    ws0, dws, hw, rs0, drs, zr = geo[:6]
    y = np.asarray(y, dtype=float)
    yy = np.concatenate([[0.0], y])  # the centred position first, for z
    psi = np.concatenate([[0.0], np.broadcast_to(np.asarray(yaw, dtype=float), y.shape)])
    phi, zc, iL, iR, jL, jR, ycL, ycR, thL, thR = _solve(yy, psi, geo)

    def sw(i: np.ndarray) -> np.ndarray:
        return ws0 + dws * i

    def at(arr: np.ndarray, s0: float, ds: float, s: np.ndarray) -> np.ndarray:
        return np.interp(s, s0 + ds * np.arange(arr.size), arr)

    def curv(d1: np.ndarray, d2: np.ndarray) -> np.ndarray:
        return -d2 / (1.0 + d1**2) ** 1.5

    hw1, hw2 = np.gradient(hw, dws), np.gradient(np.gradient(hw, dws), dws)
    zr1, zr2 = np.gradient(zr, drs), np.gradient(np.gradient(zr, drs), drs)
    sL, sR = sw(iL), sw(iR)
    srL, srR = ycL - track.rail_offset, -ycR - track.rail_offset
    slope_L, slope_R = at(hw1, ws0, dws, sL), at(hw1, ws0, dws, sR)
    rL, rR = track.r0 + at(hw, ws0, dws, sL), track.r0 + at(hw, ws0, dws, sR)
    return ContactTable(
        y=y,
        roll=phi[1:],
        z=zc[1:] - zc[0],
        centre_height=zc[1:],
        r_left=rL[1:],
        r_right=rR[1:],
        angle_left=(np.arctan(-slope_L) + phi)[1:],
        angle_right=(np.arctan(-slope_R) - phi)[1:],
        s_wheel_left=sL[1:],
        s_wheel_right=sR[1:],
        s_rail_left=srL[1:],
        s_rail_right=srR[1:],
        lead_left=(rL * np.sin(thL))[1:],
        lead_right=(rR * np.sin(thR))[1:],
        second_left=np.where(jL >= 0, sw(jL), np.nan)[1:],
        second_right=np.where(jR >= 0, sw(jR), np.nan)[1:],
        curvature_wheel_left=curv(slope_L, at(hw2, ws0, dws, sL))[1:],
        curvature_wheel_right=curv(slope_R, at(hw2, ws0, dws, sR))[1:],
        curvature_rail_left=curv(at(zr1, rs0, drs, srL), at(zr2, rs0, drs, srL))[1:],
        curvature_rail_right=curv(at(zr1, rs0, drs, srR), at(zr2, rs0, drs, srR))[1:],
    )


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


def _geo(track: Track) -> Geo:
    """The track as the kernels read it: both profiles resampled on its grid, the offsets."""
    ws0, dws, hw = track.wheel.resampled(track.grid)
    rs0, drs, zr = track.rail.resampled(track.grid)
    return (ws0, dws, hw, rs0, drs, zr, track.wheel_offset, track.rail_offset, track.r0)


def separation(
    track: Track,
    table: ContactTable,
    k: int,
    side: str = "left",
    half_width: float = 0.015,
    step: float = 2e-5,
) -> tuple[np.ndarray, np.ndarray]:
    """Undeformed separation between wheel and rail normal to the contact plane at one
    contact of a table: the input of a non-Hertzian normal contact
    (`railride.contact.kik_piotrowski.patch`). Yaw is neglected here.

    Parameters
    ----------
    track : Track
        The profiles the table was computed for.
    table : ContactTable
        The contact geometry.
    k : int
        Index of the contact (of ``table.y``).
    side : {"left", "right"}, default "left"
        Which wheel.
    half_width : float, default 0.015
        The tangent coordinate's range, ±half_width (m).
    step : float, default 2e-5
        Its spacing (m).

    Returns
    -------
    t : ndarray, shape (m,)
        Tangent coordinate (m, outward, 0 at the contact).
    f : ndarray, shape (m,)
        Separation (m, ≥ 0, 0 at the contact).
    """
    sign = 1.0 if side == "left" else -1.0
    geo = _geo(track)
    ws0, dws, hw = geo[:3]
    y, phi = float(table.y[k]), float(table.roll[k])
    gap = np.empty(hw.size)
    _gaps(y, phi, 0.0, sign, geo, gap)
    gap += table.centre_height[k]
    yb = sign * (track.wheel_offset + ws0 + dws * np.arange(hw.size))
    Y = y + yb * np.cos(phi) + (track.r0 + hw) * np.sin(phi)
    s_c = table.s_wheel_left[k] if side == "left" else table.s_wheel_right[k]
    Yc = np.interp(s_c, ws0 + dws * np.arange(hw.size), Y)
    delta = table.angle_left[k] if side == "left" else table.angle_right[k]
    t_wheel = sign * (Y - Yc) / np.cos(delta)
    order = np.argsort(t_wheel)
    t = np.arange(-half_width, half_width + 0.5 * step, step)
    f = np.interp(t, t_wheel[order], np.where(np.isfinite(gap), gap, 1.0)[order]) * np.cos(delta)
    return t, np.maximum(f - f[np.argmin(np.abs(t))], 0.0)
