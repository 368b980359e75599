"""The dome's geometry: directions, the dome's points, where a projector lights them, its
soft-edge blending and the cube-map faces a page samples (`railride.gui.dome` reads the
calibration file these take their projectors from).

Cab frame, azimuth, elevation and a projector's yaw, pitch and roll as in
`railride.gui.dome`. Lengths in mm as in the calibration file, the same unit throughout here.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from railride.gui.dome import DomeSpec, ProjectorSpec

EDGE_SAMPLES = 24  # points per region edge checked to lie in the projector's image
FACES = {  # the cube map's faces, by the cab direction each looks along
    "forward": (1, 0, 0),
    "back": (-1, 0, 0),
    "left": (0, 1, 0),
    "right": (0, -1, 0),
    "up": (0, 0, 1),
    "down": (0, 0, -1),
}
FACE_HALF = math.acos(1 / math.sqrt(3))  # rad: a cube face's centre to its corners
FACE_MARGIN = math.radians(2)  # faces this close to a direction shown are rendered too
REGION_STEP = 2.0  # deg between the region's directions checked for the faces they need


def direction(az_deg, el_deg) -> np.ndarray:
    """Unit vectors (…, 3) of azimuths and elevations (deg), cab frame.

    Parameters
    ----------
    az_deg, el_deg : float or array_like
        Azimuths and elevations (deg), broadcast together.

    Returns
    -------
    numpy.ndarray
        Unit vectors, shape (…, 3).
    """
    a, e = np.radians(az_deg), np.radians(el_deg)
    return np.stack([np.cos(e) * np.cos(a), np.cos(e) * np.sin(a), np.sin(e)], axis=-1)


def dome_point(az_deg, el_deg, radius: float) -> np.ndarray:
    """Points (…, 3) on the dome of ``radius`` seen from its centre at az, el.

    Parameters
    ----------
    az_deg, el_deg : float or array_like
        Azimuths and elevations (deg), broadcast together.
    radius : float
        Dome radius (mm).

    Returns
    -------
    numpy.ndarray
        Points (mm, cab frame), shape (…, 3).
    """
    return radius * direction(az_deg, el_deg)


def projector_axes(p: ProjectorSpec) -> np.ndarray:
    """Rows: the projector's optical axis, image left and image up, cab frame.

    Parameters
    ----------
    p : ProjectorSpec
        The projector.

    Returns
    -------
    numpy.ndarray
        Shape (3, 3): unit vectors in the cab frame, one per row.
    """
    y, pi, r = (math.radians(v) for v in (p.yaw_deg, p.pitch_deg, p.roll_deg))
    yaw = np.array([[math.cos(y), -math.sin(y), 0], [math.sin(y), math.cos(y), 0], [0, 0, 1]])
    pitch = np.array([[math.cos(pi), 0, -math.sin(pi)], [0, 1, 0], [math.sin(pi), 0, math.cos(pi)]])
    roll = np.array([[1, 0, 0], [0, math.cos(r), -math.sin(r)], [0, math.sin(r), math.cos(r)]])
    return (yaw @ pitch @ roll).T


def projector_pixel(p: ProjectorSpec, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Column and row (pixel centres at integers, row 0 at the top) where the projector
    ``p`` lights ``points`` (…, 3, mm, cab frame); NaN behind the lens.

    Parameters
    ----------
    p : ProjectorSpec
        The projector.
    points : array_like
        Points lit (mm, cab frame), shape (…, 3).

    Returns
    -------
    col, row : numpy.ndarray
        Pixel coordinates, shape (…).
    """
    v = (np.asarray(points) - np.asarray(p.position_mm)) @ projector_axes(p).T
    forward, left, up = v[..., 0], v[..., 1], v[..., 2]
    half = p.resolution[0] / 2
    half_fov = math.radians(p.fov_deg) / 2
    if p.lens == "perspective":
        with np.errstate(divide="ignore", invalid="ignore"):
            f = half / math.tan(half_fov)
            x = np.where(forward > 0, -left / forward * f, np.nan)
            y = np.where(forward > 0, up / forward * f, np.nan)
    else:
        theta = np.arctan2(np.hypot(left, up), forward)
        phi = np.arctan2(up, -left)
        r = theta / half_fov * half
        x, y = r * np.cos(phi), r * np.sin(phi)
    return half + x - 0.5, p.resolution[1] / 2 - y - 0.5


def region_edge(p: ProjectorSpec) -> tuple[np.ndarray, np.ndarray]:
    """Azimuths and elevations (deg) along the border of the projector's region.

    Parameters
    ----------
    p : ProjectorSpec
        The projector.

    Returns
    -------
    az, el : numpy.ndarray
        Azimuths and elevations (deg), shape (4 `EDGE_SAMPLES`,), round the border.
    """
    t = np.linspace(0, 1, EDGE_SAMPLES)
    (a0, a1), (e0, e1) = p.azimuth_deg, p.elevation_deg
    az = np.concatenate(
        [a0 + (a1 - a0) * t, np.full_like(t, a1), a1 - (a1 - a0) * t, np.full_like(t, a0)]
    )
    el = np.concatenate(
        [np.full_like(t, e0), e0 + (e1 - e0) * t, np.full_like(t, e1), e1 - (e1 - e0) * t]
    )
    return az, el


def _ramp(x):
    """Smoothstep of x clipped to 0…1: 0 at a region's border, 1 a blend width inside."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3 - 2 * x)


def edge_factor(p: ProjectorSpec, az_deg, el_deg) -> np.ndarray:
    """The projector's unnormalised soft-edge factor at az, el (deg): the product of the
    ramps from each of the region's four borders.

    Parameters
    ----------
    p : ProjectorSpec
        The projector.
    az_deg, el_deg : float or array_like
        Azimuths and elevations (deg), broadcast together.

    Returns
    -------
    numpy.ndarray
        Factors in 0 … 1, the broadcast shape: 0 outside the region, 1 a blend width inside.
    """
    (a0, a1), (e0, e1), b = p.azimuth_deg, p.elevation_deg, p.blend_deg
    az, el = np.asarray(az_deg, dtype=float), np.asarray(el_deg, dtype=float)
    return _ramp((az - a0) / b) * _ramp((a1 - az) / b) * _ramp((el - e0) / b) * _ramp((e1 - el) / b)


def blend_weights(projectors: list[ProjectorSpec], az_deg, el_deg) -> np.ndarray:
    """Weights (projector, …) of each projector at az, el: its edge factor over the sum of
    all (so they add to 1 wherever a region covers the point, 0 elsewhere).

    Parameters
    ----------
    projectors : list of ProjectorSpec
        The projectors.
    az_deg, el_deg : float or array_like
        Azimuths and elevations (deg), broadcast together.

    Returns
    -------
    numpy.ndarray
        Weights in 0 … 1, shape (len(projectors), …).
    """
    f = np.stack([edge_factor(p, az_deg, el_deg) for p in projectors])
    total = f.sum(axis=0)
    return np.divide(f, total, out=np.zeros_like(f), where=total > 0)


def fisheye_faces(aperture: float, tilt: float) -> list[str]:
    """The cube faces a fisheye of ``aperture`` (rad) about an axis raised by ``tilt``
    (rad) samples: those whose pyramid comes within the cone of directions shown.

    Parameters
    ----------
    aperture : float
        Fisheye aperture (rad).
    tilt : float
        Dome axis above the driver's horizontal forward direction (rad).

    Returns
    -------
    list of str
        Face names, in `FACES` order.
    """
    axis = np.array([math.cos(tilt), 0, math.sin(tilt)])
    return [
        name
        for name, n in FACES.items()
        if math.acos(np.clip(axis @ n, -1, 1)) < aperture / 2 + FACE_HALF + FACE_MARGIN
    ]


def projector_faces(p: ProjectorSpec, dome: DomeSpec) -> list[str]:
    """The cube faces projector ``p`` samples: those the eye's directions to its region
    of the dome fall in (or within `FACE_MARGIN` of).

    Parameters
    ----------
    p : ProjectorSpec
        The projector.
    dome : DomeSpec
        The dome (its diameter and the eye's position).

    Returns
    -------
    list of str
        Face names, in `FACES` order.
    """
    (a0, a1), (e0, e1) = p.azimuth_deg, p.elevation_deg
    az = np.linspace(a0, a1, max(int((a1 - a0) / REGION_STEP), 1) + 1)
    el = np.linspace(e0, e1, max(int((e1 - e0) / REGION_STEP), 1) + 1)
    points = dome_point(*np.meshgrid(az, el), dome.diameter_mm / 2).reshape(-1, 3)
    d = points - np.asarray(dome.eye_mm)
    d /= np.linalg.norm(d, axis=1, keepdims=True)
    normals = np.array(list(FACES.values()), dtype=float)
    along = d @ normals.T  # (point, face)
    others = np.stack([np.delete(along, k, axis=1).max(axis=1) for k in range(len(FACES))], 1)
    near = along >= others - math.sin(FACE_MARGIN)
    return [name for name, hit in zip(FACES, near.any(axis=0), strict=True) if hit]
