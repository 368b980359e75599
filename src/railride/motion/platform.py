"""Platform files (TOML): joint geometry, actuators, home height and the envelope per DOF.

Files use mm and degrees with the unit in the key name; `load_platform` converts to SI and
refuses a geometry whose neutral (home) pose is not valid, naming the key to change.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydantic import Field

from railride.constants import G
from railride.errors import InputError
from railride.files import Strict, read_toml, validate
from railride.motion import stewart

GRAVITY = G  # m/s², standard gravity (the envelope's "g")
DOFS = ("surge", "sway", "heave", "roll", "pitch", "yaw")
PLATFORMS = Path(__file__).parent / "platforms"


class GeometrySection(Strict):
    """[geometry] of a platform file: the 6-6 joint layout (`railride.motion.stewart.layout`).

    Attributes
    ----------
    base_radius_mm, platform_radius_mm : float
        Radii of the base and platform joint circles (mm), > 0.
    base_pair_separation_deg, platform_pair_separation_deg : float
        Angle between the two joints of a pair (°), 0 ≤ α < 120.
    home_height_mm : float
        Platform joint plane above the base joint plane at neutral (mm), > 0.
    """

    base_radius_mm: float = Field(gt=0)
    base_pair_separation_deg: float = Field(ge=0, lt=120)
    platform_radius_mm: float = Field(gt=0)
    platform_pair_separation_deg: float = Field(ge=0, lt=120)
    home_height_mm: float = Field(gt=0)  # platform joint plane above base joint plane at neutral


class ActuatorSection(Strict):
    """[actuator] of a platform file: the six identical legs.

    Attributes
    ----------
    min_length_mm : float
        Joint to joint, fully retracted (mm).
    stroke_mm : float
        Stroke (mm); the longest leg is min_length_mm + stroke_mm.
    margin_mm : float, default 10
        Kept from each stroke end when shaping targets (mm).
    max_speed_mm_s : float
        Leg speed limit (mm/s).
    max_acceleration_mm_s2 : float
        Leg acceleration (mm/s²), reported, not enforced.
    base_joint_max_deg, platform_joint_max_deg : float
        Joint angle limits against the base and platform normals (°), ≤ 90.
    max_condition : float, default 50
        Largest Jacobian condition number accepted at neutral (-).
    """

    min_length_mm: float = Field(gt=0)  # joint to joint, fully retracted
    stroke_mm: float = Field(gt=0)
    margin_mm: float = Field(default=10.0, ge=0)  # kept from each end when shaping targets
    max_speed_mm_s: float = Field(gt=0)
    max_acceleration_mm_s2: float = Field(gt=0)
    base_joint_max_deg: float = Field(gt=0, le=90)
    platform_joint_max_deg: float = Field(gt=0, le=90)
    max_condition: float = Field(default=50.0, gt=1)


class TranslationLimits(Strict):
    """The envelope of one translation (surge, sway, heave), single-axis values.

    Attributes
    ----------
    range_mm : float
        Range ± from neutral (mm).
    velocity_mm_s : float
        Velocity limit (mm/s).
    acceleration_g : float
        Acceleration limit (in standard gravity g, `GRAVITY`).
    """

    range_mm: float = Field(gt=0)
    velocity_mm_s: float = Field(gt=0)
    acceleration_g: float = Field(gt=0)


class RotationLimits(Strict):
    """The envelope of one rotation (roll, pitch, yaw), single-axis values.

    Attributes
    ----------
    range_deg : float
        Range ± from neutral (°), < 90.
    velocity_deg_s : float
        Rate limit (°/s).
    acceleration_deg_s2 : float
        Angular acceleration limit (°/s²).
    """

    range_deg: float = Field(gt=0, lt=90)
    velocity_deg_s: float = Field(gt=0)
    acceleration_deg_s2: float = Field(gt=0)


class EnvelopeSection(Strict):
    """[envelope.*] of a platform file: the limits per DOF.

    Attributes
    ----------
    surge, sway, heave : TranslationLimits
        The translations.
    roll, pitch, yaw : RotationLimits
        The rotations.
    """

    surge: TranslationLimits
    sway: TranslationLimits
    heave: TranslationLimits
    roll: RotationLimits
    pitch: RotationLimits
    yaw: RotationLimits


class PlatformFile(Strict):
    """A platform file (TOML) as read, in the file's units (module docstring).

    Attributes
    ----------
    name : str
        The platform's name.
    title : str, default ""
        One line for reports.
    notes : list of str
        Caveats printed with results.
    park_heave_mm : float
        Heave of the settled (park) pose, ≤ 0 and within the heave range (mm).
    geometry : GeometrySection
        Joint layout.
    actuator : ActuatorSection
        The legs.
    envelope : EnvelopeSection
        Limits per DOF.
    sources : dict of str to str
        Where each value comes from, by key.
    """

    name: str
    title: str = ""
    notes: list[str] = []
    park_heave_mm: float = Field(le=0)  # settled pose below neutral, within the heave range
    geometry: GeometrySection
    actuator: ActuatorSection
    envelope: EnvelopeSection
    sources: dict[str, str] = {}


@dataclass(frozen=True)
class Platform:
    """A platform in SI: kinematics plus the envelope per DOF (surge … yaw).

    Attributes
    ----------
    name : str
        The platform's name.
    source : str
        The file it was read from.
    geometry : Geometry
        Joints and leg limits (`railride.motion.stewart`).
    position : ndarray, shape (6,)
        Range ± per DOF (m, rad).
    velocity : ndarray, shape (6,)
        Velocity limit per DOF (m/s, rad/s).
    acceleration : ndarray, shape (6,)
        Acceleration limit per DOF (m/s², rad/s²).
    leg_speed : float
        Leg speed limit (m/s).
    leg_acceleration : float
        Leg acceleration (m/s²), reported only.
    park : ndarray, shape (6,)
        The park pose (m, rad).
    home_length : float
        Leg length at neutral (m).
    notes : tuple of str
        Caveats printed with results.

    Examples
    --------
    >>> platform = load_platform("seed-000")
    >>> platform.position.round(4).tolist(), round(platform.home_length, 6), float(platform.park[2])
    ([0.2, 0.2, 0.18, 0.3142, 0.3142, 0.3491], 1.51631, -0.17)
    """

    name: str
    source: str
    geometry: stewart.Geometry
    position: np.ndarray  # (6,) range per DOF, m and rad
    velocity: np.ndarray  # (6,) m/s and rad/s
    acceleration: np.ndarray  # (6,) m/s² and rad/s²
    leg_speed: float  # m/s
    leg_acceleration: float  # m/s²
    park: np.ndarray  # (6,) park pose
    home_length: float  # m, leg length at neutral
    notes: tuple[str, ...]


def resolve(name_or_path: str | Path) -> Path:
    """A shipped platform by name ("seed-000") or a file path.

    Parameters
    ----------
    name_or_path : str or Path
        A shipped platform's name, or the path of a .toml file.

    Returns
    -------
    Path
        The file: the shipped one when a name matches and it is not a .toml path.

    Examples
    --------
    >>> resolve("seed-000").name
    'seed-000.toml'
    """
    path = Path(name_or_path)
    shipped = PLATFORMS / f"{name_or_path}.toml"
    return path if path.suffix == ".toml" or not shipped.exists() else shipped


def load_platform(name_or_path: str | Path = "seed-000") -> Platform:
    """Read and check a platform file.

    Parameters
    ----------
    name_or_path : str or Path, default "seed-000"
        A shipped platform's name or a file path (`resolve`).

    Returns
    -------
    Platform
        In SI.

    Raises
    ------
    InputError
        An unreadable file, a key missing or out of range, or a geometry without a valid
        home or park pose, naming the file and the key to change.
    """
    path = resolve(name_or_path)
    source = str(path)
    spec = validate(PlatformFile, read_toml(path), source)
    return build(spec, source)


def build(spec: PlatformFile, source: str) -> Platform:
    """SI platform from a validated file; the home and park poses must be valid.

    Parameters
    ----------
    spec : PlatformFile
        The file as read.
    source : str
        Where it came from, for error messages.

    Returns
    -------
    Platform
        In SI (mm → m, ° → rad, g → m/s²).

    Raises
    ------
    InputError
        A margin that leaves no stroke, legs too short or long at neutral, joints past
        their limits or a near-singular Jacobian at neutral, or a park pose outside the
        heave range or the workspace, naming the key.
    """
    geo, act, env = spec.geometry, spec.actuator, spec.envelope
    base, plat = stewart.layout(
        geo.base_radius_mm / 1e3,
        geo.base_pair_separation_deg,
        geo.platform_radius_mm / 1e3,
        geo.platform_pair_separation_deg,
    )
    g = stewart.Geometry(
        base,
        plat,
        geo.home_height_mm / 1e3,
        act.min_length_mm / 1e3,
        (act.min_length_mm + act.stroke_mm) / 1e3,
        act.margin_mm / 1e3,
        math.radians(act.base_joint_max_deg),
        math.radians(act.platform_joint_max_deg),
        act.max_condition,
    )
    if 2 * act.margin_mm >= act.stroke_mm:
        raise InputError(
            f"a margin of {act.margin_mm:g} mm at each end leaves no stroke of "
            f"{act.stroke_mm:g} mm",
            source=source,
            key="actuator.margin_mm",
        )
    _check_home(g, act, source)
    trans = [getattr(env, d) for d in DOFS[:3]]
    rot = [getattr(env, d) for d in DOFS[3:]]
    position = np.array(
        [t.range_mm / 1e3 for t in trans] + [math.radians(r.range_deg) for r in rot]
    )
    velocity = np.array(
        [t.velocity_mm_s / 1e3 for t in trans] + [math.radians(r.velocity_deg_s) for r in rot]
    )
    acceleration = np.array(
        [t.acceleration_g * GRAVITY for t in trans]
        + [math.radians(r.acceleration_deg_s2) for r in rot]
    )
    if -spec.park_heave_mm > env.heave.range_mm:
        raise InputError(
            f"{spec.park_heave_mm:g} mm is outside the heave range ±{env.heave.range_mm:g} mm",
            source=source,
            key="park_heave_mm",
        )
    park = np.array([0.0, 0.0, spec.park_heave_mm / 1e3, 0.0, 0.0, 0.0])
    if not stewart.valid(g, park, g.margin)[0]:
        raise InputError(
            "the park pose puts a leg outside its stroke (with margin) or a joint "
            "past its angle limit",
            source=source,
            key="park_heave_mm",
        )
    return Platform(
        spec.name,
        source,
        g,
        position,
        velocity,
        acceleration,
        act.max_speed_mm_s / 1e3,
        act.max_acceleration_mm_s2 / 1e3,
        park,
        float(stewart.lengths(g, np.zeros(6))[0]),
        tuple(spec.notes),
    )


def _check_home(g: stewart.Geometry, act: ActuatorSection, source: str) -> None:
    home = np.zeros(6)
    L = stewart.lengths(g, home)[0]
    if L < g.min_length + g.margin:
        raise InputError(
            f"no valid home pose: legs of {1e3 * L:.1f} mm at neutral, shorter than "
            f"min_length_mm + margin_mm = {1e3 * (g.min_length + g.margin):.1f} mm",
            source=source,
            key="geometry.home_height_mm",
        )
    if L > g.max_length - g.margin:
        raise InputError(
            f"no valid home pose: legs of {1e3 * L:.1f} mm at neutral, longer than "
            f"min_length_mm + stroke_mm − margin_mm = "
            f"{1e3 * (g.max_length - g.margin):.1f} mm",
            source=source,
            key="geometry.home_height_mm",
        )
    base, plat = stewart.joint_angles(g, home)
    if base.max() > g.base_joint_max:
        raise InputError(
            f"no valid home pose: base joints at {math.degrees(base.max()):.1f}° "
            f"exceed {act.base_joint_max_deg:g}°",
            source=source,
            key="actuator.base_joint_max_deg",
        )
    if plat.max() > g.platform_joint_max:
        raise InputError(
            f"no valid home pose: platform joints at {math.degrees(plat.max()):.1f}° "
            f"exceed {act.platform_joint_max_deg:g}°",
            source=source,
            key="actuator.platform_joint_max_deg",
        )
    kappa = stewart.condition(g, home)
    if kappa > g.max_condition:
        raise InputError(
            f"no valid home pose: Jacobian condition number {kappa:.1f} at neutral "
            f"exceeds {act.max_condition:g} (near-singular geometry)",
            source=source,
            key="geometry.home_height_mm",
        )
