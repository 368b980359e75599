"""Rigid contact geometry of a wheelset on a track.

A wheelset at lateral displacement y (left, m) and yaw ψ is rolled by φ and lifted by z until
both wheels touch their rails with no penetration: the roll is the root of
min gap(left) − min gap(right) = 0 (regula falsi, compiled). With yaw zero the contact points
lie in the vertical plane through the axle; with yaw each wheel circle touches its (prismatic)
rail ahead of or behind the axle, where its gap is stationary; the compiled search is in
`railride.contact.geometry_kernels`.

Conventions: global Y to the left, Z up, roll positive lifting the left wheel. Each side's
profiles are read in their own outward coordinate (see profiles.py). Contact angles are
positive when the contact normal leans towards the track centre (tread and flange), rolling
radius difference Δr = r_left − r_right.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from railride.contact.geometry_kernels import Geo, _gaps, _solve
from railride.contact.profiles import Profile

TAPING_LINE_FROM_FLANGE_BACK = 0.070  # m, EN 13715 (S1002 and its family)
GAUGE_DEPTH = 0.014  # m below the top of rail, EN 13848-1
JUMP = 1e-3  # m: a contact point moving more than this between steps jumps
FLANGE_ANGLE = np.radians(45.0)  # contact angle above which the contact is on the flange


@dataclass(frozen=True)
class Track:
    """Wheel and rail profiles (one pair, used mirrored on both sides) and their placement.

    Attributes
    ----------
    wheel, rail : Profile
        The profiles (`railride.contact.profiles`).
    gauge : float, default 1.435
        Between the gauge faces at GAUGE_DEPTH (m).
    flange_back : float, default 1.360
        Between the wheels' back faces (m).
    r0 : float, default 0.460
        Taping-line radius (m).
    grid : float, default 5e-5
        Profile resampling step (m).
    """

    wheel: Profile
    rail: Profile
    gauge: float = 1.435
    flange_back: float = 1.360
    r0: float = 0.460
    grid: float = 5e-5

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
    """Contact geometry over a lateral grid; every array has one value per y (SI, radians).

    Attributes
    ----------
    y : ndarray, shape (n,)
        Lateral displacement of the wheelset (m, left).
    roll : ndarray, shape (n,)
        Its roll φ (rad, positive lifting the left wheel).
    z : ndarray, shape (n,)
        Wheelset centre lift relative to y = 0 (m).
    centre_height : ndarray, shape (n,)
        Wheelset centre above the rail profiles' origin (m).
    r_left, r_right : ndarray, shape (n,)
        Rolling radii (m).
    angle_left, angle_right : ndarray, shape (n,)
        Contact angles (rad, positive leaning towards the track centre).
    s_wheel_left, s_wheel_right : ndarray, shape (n,)
        Contact point on each wheel profile (m, outward).
    s_rail_left, s_rail_right : ndarray, shape (n,)
        Contact point on each rail profile (m, outward).
    lead_left, lead_right : ndarray, shape (n,)
        Contact point ahead of the wheel's centre plane (m), with yaw.
    second_left, second_right : ndarray, shape (n,)
        Second contact point on the wheel (m), NaN if none.
    curvature_wheel_left, curvature_wheel_right : ndarray, shape (n,)
        Lateral curvature of the wheel profile at the contact (1/m, convex +).
    curvature_rail_left, curvature_rail_right : ndarray, shape (n,)
        Lateral curvature of the rail profile at the contact (1/m, convex +).
    """

    y: np.ndarray
    roll: np.ndarray
    z: np.ndarray
    centre_height: np.ndarray
    r_left: np.ndarray
    r_right: np.ndarray
    angle_left: np.ndarray
    angle_right: np.ndarray
    s_wheel_left: np.ndarray
    s_wheel_right: np.ndarray
    s_rail_left: np.ndarray
    s_rail_right: np.ndarray
    lead_left: np.ndarray
    lead_right: np.ndarray
    second_left: np.ndarray
    second_right: np.ndarray
    curvature_wheel_left: np.ndarray
    curvature_wheel_right: np.ndarray
    curvature_rail_left: np.ndarray
    curvature_rail_right: np.ndarray

    @property
    def delta_r(self) -> np.ndarray:
        """Rolling radius difference r_left − r_right (m)."""
        return self.r_left - self.r_right

    def jumps(self) -> np.ndarray:
        """Where a contact point jumps along a wheel by more than JUMP between grid points.

        Returns
        -------
        ndarray
            y midway between the two grid points of each jump (m).
        """
        d = np.maximum(np.abs(np.diff(self.s_wheel_left)), np.abs(np.diff(self.s_wheel_right)))
        k = np.flatnonzero(d > JUMP)
        return 0.5 * (self.y[k] + self.y[k + 1])

    def flange_contact_onset(self) -> float:
        """Where the flange takes the contact.

        Returns
        -------
        float
            Smallest |y| (m) at which either wheel's contact angle exceeds FLANGE_ANGLE; NaN
            if none.
        """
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
