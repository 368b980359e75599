"""The dome screen: the calibration of its projectors and the options of a dome page.

A dome page (``/view?projection=dome``) renders the driver's view to a cube map and
resamples it: either to one equidistant (f-theta) fisheye image, the domemaster, of a
given aperture and dome tilt (``aperture=DEG``, ``tilt=DEG``), or, with
``projector=NAME``, to that projector's warped slice with its soft-edge blending mask,
from a calibration file (docs/dome.md). The resampling itself runs in the browser
(``static/dome.js``); this module reads and checks the calibration, validates a page's
query and gives the page what it needs as JSON; the geometry (where a projector lights the
dome, its blending, the faces a page samples) is `railride.gui.dome_geometry`, its
functions importable from here too.

Cab frame: x forward, y left, z up, origin at the dome centre. Azimuth (deg) from x
toward y (positive to the left), elevation (deg) above the x-y plane. A projector's
orientation: yaw about z (positive to the left), then pitch (positive raises its axis),
then roll about its axis (positive raises the left side of its image).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Literal

import numpy as np
from pydantic import Field

from railride.errors import InputError
from railride.files import Positive, Strict, read_toml, validate
from railride.gui.dome_geometry import (  # noqa: F401 (public names, importable here)
    blend_weights,
    dome_point,
    edge_factor,
    fisheye_faces,
    projector_axes,
    projector_faces,
    projector_pixel,
    region_edge,
)

SHIPPED = Path(__file__).parent / "domes"
FORMAT = "railride-dome/1"
APERTURE = (60.0, 360.0)  # deg: the fisheye apertures a page accepts
TILT = (-90.0, 90.0)  # deg: dome axis above the driver's horizontal forward direction
PATTERNS = ("none", "grid", "level", "white")  # alignment patterns drawn over the view

Vector = tuple[float, float, float]


class DomeSpec(Strict):
    """The dome of a calibration file (its ``[dome]`` table).

    Attributes
    ----------
    name : str
        The dome's name.
    diameter_mm : float
        Inner diameter of the dome screen (mm, > 0).
    eye_mm : tuple of 3 float
        The driver's eye from the dome centre (mm, cab frame).
    source : str
        Where the numbers come from.
    """

    name: str
    diameter_mm: float = Positive
    eye_mm: Vector = (0.0, 0.0, 0.0)  # the driver's eye from the dome centre, cab frame
    source: str  # where the numbers come from


class ProjectorSpec(Strict):
    """One projector of a calibration file (a ``[[projector]]`` table).

    Attributes
    ----------
    name : str
        Its name, 1 to 32 letters, digits, ``_`` or ``-``.
    position_mm : tuple of 3 float
        Lens centre from the dome centre (mm, cab frame).
    yaw_deg, pitch_deg, roll_deg : float
        Orientation (deg, the module's docstring): ±180, ±90, ±180 (roll default 0).
    lens : {"perspective", "fisheye"}
        The lens: a pinhole, or equidistant (f-theta).
    fov_deg : float
        Field of view across the image width (deg, 0 … 360).
    resolution : tuple of 2 int
        Image width and height (pixels).
    azimuth_deg, elevation_deg : tuple of 2 float
        The dome region it covers, [low, high] (deg).
    blend_deg : float
        Width of the soft edge inside the region's borders (deg, > 0).
    source : str
        Where the numbers come from.
    """

    name: str = Field(pattern=r"^[A-Za-z0-9_-]{1,32}$")
    position_mm: Vector  # lens centre from the dome centre, cab frame
    yaw_deg: float = Field(ge=-180, le=180)
    pitch_deg: float = Field(ge=-90, le=90)
    roll_deg: float = Field(default=0.0, ge=-180, le=180)
    lens: Literal["perspective", "fisheye"]
    fov_deg: float = Field(gt=0, lt=360)  # across the image width
    resolution: tuple[int, int]  # pixels, width × height
    azimuth_deg: tuple[float, float]  # the dome region it covers
    elevation_deg: tuple[float, float]
    blend_deg: float = Positive  # width of the soft edge inside the region's borders
    source: str


class CalibrationFile(Strict):
    """A dome calibration file (format ``railride-dome/1``, docs/dome.md).

    Attributes
    ----------
    format : {"railride-dome/1"}
        The file format.
    dome : DomeSpec
        The dome.
    projector : list of ProjectorSpec
        The projectors, at least one.
    """

    format: Literal["railride-dome/1"]
    dome: DomeSpec
    projector: list[ProjectorSpec] = Field(min_length=1)


def shipped() -> list[str]:
    """The names of the shipped calibrations.

    Returns
    -------
    list of str
        Sorted names (``seed-000``).
    """
    return sorted(p.stem for p in SHIPPED.glob("*.toml"))


def load_calibration(name_or_path: str | Path = "seed-000") -> CalibrationFile:
    """Read and check a calibration file (a shipped name or a path); `InputError` naming
    the file, the key and what was expected.

    Parameters
    ----------
    name_or_path : str or Path, optional
        A shipped calibration's name (default ``seed-000``) or a file.

    Returns
    -------
    CalibrationFile
        The calibration, each projector's region checked to lie within its image.

    Raises
    ------
    InputError
        A bad file or key, two projectors of one name, a region outside the image.
    """
    path = (
        SHIPPED / f"{name_or_path}.toml" if str(name_or_path) in shipped() else Path(name_or_path)
    )
    source = str(path)
    spec = validate(CalibrationFile, read_toml(path), source)
    names = [p.name for p in spec.projector]
    for i, p in enumerate(spec.projector):
        _check_projector(spec.dome, p, source, f"projector.{i}", names[:i])
    return spec


def _check_projector(dome: DomeSpec, p: ProjectorSpec, source: str, key: str, before) -> None:
    def refuse(field: str, message: str):
        raise InputError(message, source=source, key=f"{key}.{field}")

    if p.name in before:
        refuse("name", f"{p.name!r} names two projectors; expected one name per projector")
    if p.resolution[0] < 16 or p.resolution[1] < 16:
        refuse("resolution", f"expected at least 16 × 16 pixels (got {list(p.resolution)})")
    if p.lens == "perspective" and p.fov_deg >= 170:
        refuse("fov_deg", f"expected below 170° for a perspective lens (got {p.fov_deg:g})")
    radius = dome.diameter_mm / 2
    if math.dist(p.position_mm, (0, 0, 0)) >= radius:
        refuse("position_mm", f"expected inside the dome (radius {radius:g} mm)")
    for field, (lo, hi), limit in (
        ("azimuth_deg", p.azimuth_deg, 180),
        ("elevation_deg", p.elevation_deg, 90),
    ):
        if not -limit <= lo < hi <= limit:
            refuse(
                field, f"expected [low, high] with -{limit} ≤ low < high ≤ {limit} (got {[lo, hi]})"
            )
        if 2 * p.blend_deg > hi - lo:
            refuse(
                "blend_deg",
                f"expected at most half the region's {field[:-4]} width ({(hi - lo) / 2:g}°)",
            )
    az, el = region_edge(p)
    col, row = projector_pixel(p, dome_point(az, el, radius))
    w, h = p.resolution
    outside = ~((col >= -0.5) & (col <= w - 0.5) & (row >= -0.5) & (row <= h - 0.5))
    if outside.any():
        i = int(np.argmax(outside))
        refuse(
            "azimuth_deg",
            f"the region's point at azimuth {az[i]:.1f}°, elevation {el[i]:.1f}° is outside "
            "the projector's image; expected a region its lens covers",
        )


# ---- the page's options -------------------------------------------------------------
class QueryError(ValueError):
    """A bad query parameter of a dome page: ``field`` and what was expected.

    Parameters
    ----------
    field : str
        The query parameter (``aperture``, ``projector``).
    message : str
        What was expected.
    """

    def __init__(self, field: str, message: str):
        self.field, self.message = field, message
        super().__init__(f"{field}: {message}")


def _number(query: dict[str, str], field: str, default: float, limits) -> float:
    text = query.get(field)
    if text is None:
        return default
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and limits[0] <= value <= limits[1]):
        raise QueryError(
            field, f"expected degrees from {limits[0]:g} to {limits[1]:g} (got {text!r})"
        )
    return value


def view_options(query: dict[str, str], calibration: CalibrationFile) -> dict | None:
    """What a 3D view page with ``query`` (parameter → value) renders: None for the flat
    view, else the dome page's options (JSON-ready, angles in radians, lengths in m);
    `QueryError` for a bad parameter.

    Parameters
    ----------
    query : dict of str to str
        Query parameters: projection, aperture and tilt (deg), projector, pattern.
    calibration : CalibrationFile
        The dome calibration.

    Returns
    -------
    dict or None
        None for the flat view; else kind, pattern, eye and radius (m), faces, lens (rad).

    Raises
    ------
    QueryError
        An unknown value, an angle out of range, or a parameter that does not apply.
    """
    projection = query.get("projection", "flat")
    if projection not in ("flat", "dome"):
        raise QueryError("projection", f"expected 'flat' or 'dome' (got {projection!r})")
    dome_only = [k for k in ("aperture", "tilt", "projector", "pattern") if k in query]
    if projection == "flat":
        if dome_only:
            raise QueryError(dome_only[0], "applies to projection=dome only")
        return None
    pattern = query.get("pattern", "none")
    if pattern not in PATTERNS:
        raise QueryError("pattern", f"expected one of {', '.join(PATTERNS)} (got {pattern!r})")
    d = calibration.dome
    options = {
        "pattern": pattern,
        "eye": [v / 1e3 for v in d.eye_mm],
        "radius": d.diameter_mm / 2e3,
    }
    name = query.get("projector")
    if name is None:
        aperture = _number(query, "aperture", 180.0, APERTURE)
        tilt = _number(query, "tilt", 0.0, TILT)
        return {
            **options,
            "kind": "fisheye",
            "aperture": math.radians(aperture),
            "tilt": math.radians(tilt),
            "faces": fisheye_faces(math.radians(aperture), math.radians(tilt)),
        }
    names = [p.name for p in calibration.projector]
    if name not in names:
        raise QueryError("projector", f"expected one of {', '.join(names)} (got {name!r})")
    for field in ("aperture", "tilt"):
        if field in query:
            raise QueryError(
                field, "applies to the single fisheye; a projector's lens is in the calibration"
            )
    return {
        **options,
        "kind": "projector",
        "name": name,
        "projectors": [_projector_json(p) for p in calibration.projector],
        "faces": projector_faces(calibration.projector[names.index(name)], d),
    }


def _projector_json(p: ProjectorSpec) -> dict:
    return {
        "name": p.name,
        "position": [v / 1e3 for v in p.position_mm],
        "axes": projector_axes(p).tolist(),
        "lens": p.lens,
        "fov": math.radians(p.fov_deg),
        "resolution": list(p.resolution),
        "azimuth": [math.radians(v) for v in p.azimuth_deg],
        "elevation": [math.radians(v) for v in p.elevation_deg],
        "blend": math.radians(p.blend_deg),
    }
