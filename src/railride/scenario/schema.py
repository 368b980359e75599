"""Scenario files (TOML): vehicle, track input, speeds, duration, time step, outputs.

Units: speeds in m/s (``speeds``) or km/h (``speeds_kmh``), times in s, lengths in m.
Track distance s = 0 is where the leading wheelset stands at t = 0.
"""

from __future__ import annotations

from itertools import pairwise
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, field_validator, model_validator

from railride.errors import InputError
from railride.files import Strict, read_toml, validate


class CosineBumpInput(Strict):
    """(1 − cos) bump of height H (m; negative for a dip) and length L (m) at ``start`` (m)."""

    type: Literal["cosine_bump"]
    height: float
    length: float = Field(gt=0)
    start: float = Field(default=0.0, ge=0)
    rails: Literal["both", "left", "right"] = "both"

    @field_validator("height")
    @classmethod
    def _nonzero(cls, value: float) -> float:
        if value == 0.0:
            raise ValueError("height must be non-zero")
        return value


class DipInput(Strict):
    """Smooth dip: half-cosine ramps of ``ramp`` m, flat bottom ``flat`` m, ``depth`` m (> 0 down)."""

    type: Literal["dip"]
    depth: float
    ramp: float = Field(gt=0)
    flat: float = Field(default=0.0, ge=0)
    start: float = Field(default=0.0, ge=0)
    rails: Literal["both", "left", "right"] = "both"


class JointInput(Strict):
    """Dipped rail joint at ``position`` m: rail ends droop ``depth`` m over ``half_length`` m."""

    type: Literal["joint"]
    position: float = Field(ge=0)
    depth: float
    half_length: float = Field(gt=0)
    rails: Literal["both", "left", "right"] = "both"


class RandomInput(Strict):
    """Random irregularities synthesised from a standard spectrum (docs/track.md)."""

    type: Literal["random"]
    family: Literal["fra", "german"]
    level: int | Literal["low", "high"]
    wavelength_min: float | None = Field(default=None, gt=0)  # m
    wavelength_max: float | None = Field(default=None, gt=0)  # m
    seed: int = 0
    components: list[Literal["vertical", "cross_level", "alignment", "gauge"]] = [
        "vertical",
        "cross_level",
    ]


class MeasuredInput(Strict):
    """Measured irregularities from a CSV file (path relative to the scenario; docs/track.md)."""

    type: Literal["measured"]
    file: str


Irregularity = Annotated[
    CosineBumpInput | DipInput | JointInput | RandomInput | MeasuredInput,
    Field(discriminator="type"),
]


class OutputSpec(Strict):
    """Output channels: a point on a body (``body``, ``at``, ``direction``) or an element."""

    name: str = Field(min_length=1)
    body: str = ""
    at: list[float] = [0.0, 0.0, 0.0]
    direction: Literal["x", "y", "z"] = "z"
    element: str = ""
    quantities: list[Literal["displacement", "velocity", "acceleration", "deflection"]] = Field(
        min_length=1
    )

    @model_validator(mode="after")
    def _one_target(self):
        if bool(self.body) == bool(self.element):
            raise ValueError("give either body (a point on a body) or element (a deflection)")
        if self.element and set(self.quantities) != {"deflection"}:
            raise ValueError("an element output has quantities = ['deflection']")
        if self.body and "deflection" in self.quantities:
            raise ValueError("deflection is for element outputs; use element = '…'")
        if len(self.at) not in (2, 3):
            raise ValueError("at is [x, y] or [x, y, z] in m on the vehicle")
        return self


class ComfortSpec(Strict):
    """Sperling settings: band (Hz) of the seed-001 per-line form and of the integral form."""

    lines_band: tuple[float, float] = (0.0, 25.0)
    integral_band: tuple[float, float] = (0.5, 30.0)

    @field_validator("lines_band", "integral_band")
    @classmethod
    def _ordered(cls, band: tuple[float, float]) -> tuple[float, float]:
        if not 0.0 <= band[0] < band[1]:
            raise ValueError(f"a band is [low, high] in Hz with 0 <= low < high, got {list(band)}")
        return band


class Reference(Strict):
    """Published values to print beside the results: Wz per speed (m/s) for one channel."""

    source: str
    channel: str
    wz: dict[str, float]

    @field_validator("wz")
    @classmethod
    def _speed_keys(cls, value: dict[str, float]) -> dict[str, float]:
        for key in value:
            try:
                float(key)
            except ValueError:
                raise ValueError(f"keys are speeds in m/s, got {key!r}") from None
        return value


class ActuatorSpec(Strict):
    """The actuators (all alike): force limit (N), bandwidth (Hz), stroke limit (± m)."""

    use: list[str] = []  # names of the vehicle's actuators to drive; empty: all of them
    replaces_damper: bool = False  # the actuator takes the place of the damper beside it
    force_limit: float = Field(gt=0)
    bandwidth_hz: float = Field(gt=0)
    stroke_limit: float = Field(gt=0)


SensorKind = Literal[
    "car_body_displacement", "car_body_velocity", "car_body_acceleration", "stroke", "stroke_rate"
]


# reconstructed: an accelerometer's anti-alias filter (≈ 1–2 ms group delay), one cycle of a
# 1 kHz controller and the fieldbus + power stage to the actuator (≈ 2 ms); no source gives it
SENSOR_DELAY = 0.005  # s


class SensorSpec(Strict):
    """Noise on the measured signals: standard deviation (SI) per kind; generator seed;
    the sensor + computation delay (s) from measurement to the actuator's force command."""

    noise: dict[SensorKind, Annotated[float, Field(ge=0)]] = {}
    seed: int = 0
    delay: float = Field(default=SENSOR_DELAY, gt=0)


class PIDSpec(Strict):
    """PID per actuator on one measured signal above it: gains given or Ziegler–Nichols."""

    type: Literal["pid"]
    name: str = Field(default="pid", min_length=1)
    measure: SensorKind = "car_body_displacement"
    tuning: Literal["given", "step_response", "ultimate_gain"] = "step_response"
    rule: Literal["p", "pi", "pid"] = "pid"
    kp: float | None = Field(default=None, ge=0)  # N per measured unit
    ki: float | None = Field(default=None, ge=0)
    kd: float | None = Field(default=None, ge=0)
    step_force: float = Field(default=1000.0, gt=0)  # N, the open-loop tuning step
    step_on: Literal["own", "all"] = "own"  # the loop's own actuator, or all at once
    step_duration: float = Field(default=5.0, gt=0)  # s
    derivative_filter_hz: float = Field(default=20.0, gt=0)
    tracking_time: float | None = Field(default=None, ge=0)  # s; 0: no anti-windup

    @model_validator(mode="after")
    def _gains(self):
        given = [k for k in ("kp", "ki", "kd") if getattr(self, k) is not None]
        if self.tuning == "given" and len(given) != 3:
            raise ValueError("tuning = 'given' needs kp, ki and kd")
        if self.tuning != "given" and given:
            raise ValueError(
                f"kp, ki, kd are tuned by {self.tuning}; give them only with tuning = 'given'"
            )
        return self


class SkyhookSpec(Strict):
    """Skyhook damping c_sky (N·s/m) on the absolute car body velocity above each actuator."""

    type: Literal["skyhook"]
    name: str = Field(default="skyhook", min_length=1)
    c_sky: float = Field(gt=0)
    passive_limit: bool = False
    max_damping: float | None = Field(default=None, gt=0)  # N·s/m, with passive_limit


Weight = Annotated[float, Field(ge=0)] | list[Annotated[float, Field(ge=0)]]


class LQRWeights(Strict):
    """Cost weights, one number for all actuators or one per actuator: car body
    acceleration above each (s⁴/m²), stroke (1/m²), commanded force (1/N², > 0)."""

    acceleration: Weight
    stroke: Weight = 0.0
    force: Annotated[float, Field(gt=0)] | list[Annotated[float, Field(gt=0)]]


class LQRSpec(Strict):
    type: Literal["lqr"]
    name: str = Field(default="lqr", min_length=1)
    weights: LQRWeights


ControllerSpec = Annotated[PIDSpec | SkyhookSpec | LQRSpec, Field(discriminator="type")]


class ActiveReference(Strict):
    """Published active results per speed (m/s): Wz and its improvement (%) over passive,
    and the reductions (%) of the car body's peak displacement and acceleration."""

    source: str
    wz: dict[str, float] = {}
    improvement_percent: dict[str, float] = {}
    displacement_peak_reduction_percent: dict[str, float] = {}
    acceleration_peak_reduction_percent: dict[str, float] = {}


class ControlSpec(Strict):
    """Active suspension study: passive and each controller at every speed."""

    actuators: ActuatorSpec
    sensors: SensorSpec = SensorSpec()
    controllers: list[ControllerSpec] = Field(min_length=1)
    acceleration_channel: str = "car_body_centre_acceleration"
    displacement_channel: str = "car_body_centre_displacement"
    reference: ActiveReference | None = None

    @model_validator(mode="after")
    def _names(self):
        names = [c.name for c in self.controllers]
        twice = next((n for n in names if names.count(n) > 1), None)
        if twice or "passive" in names:
            raise ValueError(
                f"controller names must be unique and not 'passive' "
                f"(got {twice or 'passive'!r} twice or reserved)"
            )
        return self


# Above the rail speed record (574.8 km/h, TGV V150, 2007): not a run of a railway vehicle.
MAX_SPEED_KMH = 600.0
Speed = Annotated[float, Field(gt=0, le=MAX_SPEED_KMH / 3.6)]  # m/s
SpeedKmh = Annotated[float, Field(gt=0, le=MAX_SPEED_KMH)]


class Scenario(Strict):
    name: str = Field(min_length=1)
    title: str = ""
    vehicle: str
    speeds: list[Speed] | None = Field(default=None, min_length=1)
    speeds_kmh: list[SpeedKmh] | None = Field(default=None, min_length=1)
    speed_profile_kmh: list[tuple[Annotated[float, Field(ge=0)], SpeedKmh]] | None = Field(
        default=None, min_length=1
    )  # [[distance from the start in km, speed in km/h], …]
    duration: float = Field(gt=0)
    time_step: float = Field(gt=0)
    irregularities: list[Irregularity] = Field(min_length=1)
    outputs: list[OutputSpec] = []
    comfort: ComfortSpec = ComfortSpec()
    reference: Reference | None = None
    control: ControlSpec | None = None

    @model_validator(mode="after")
    def _speeds(self):
        given = [k for k in ("speeds", "speeds_kmh", "speed_profile_kmh") if getattr(self, k)]
        if len(given) != 1:
            raise ValueError(
                "give exactly one of speeds (m/s), speeds_kmh (km/h) or "
                "speed_profile_kmh ([[km, km/h], …])"
            )
        if self.speed_profile_kmh:
            km = [p[0] for p in self.speed_profile_kmh]
            if any(b <= a for a, b in pairwise(km)):
                raise ValueError("speed_profile_kmh distances must increase")
        return self

    @property
    def speeds_ms(self) -> list[float]:
        """Constant speeds (m/s) of the cases; empty for a speed profile."""
        if self.speeds:
            return list(self.speeds)
        return [v / 3.6 for v in self.speeds_kmh] if self.speeds_kmh else []


def load_scenario(path: Path) -> Scenario:
    """Read and validate a scenario file; errors name the file and key."""
    data = read_toml(path)
    return validate(Scenario, data, str(path))


def vehicle_for(name: str, source: str):
    """The vehicle ``name`` of the scenario file ``source``; an unknown one names the
    scenario file and its ``vehicle`` key."""
    from railride.vehicles import load, resolve

    folder = Path(source).parent
    try:
        resolve(name, folder)
    except InputError as exc:
        raise InputError(str(exc), source=source, key="vehicle") from None
    return load(name, folder)


def require(condition: bool, message: str, source: str, key: str) -> None:
    if not condition:
        raise InputError(message, source=source, key=key)


class AlignmentInput(Strict):
    """Random lateral alignment of the rails from a standard spectrum (docs/track.md): the
    one irregularity the full vehicle's lateral model takes."""

    family: Literal["fra", "german"]
    level: int | Literal["low", "high"]
    wavelength_min: float | None = Field(default=None, gt=0)  # m
    wavelength_max: float | None = Field(default=None, gt=0)  # m
    seed: int = 0


class MultibodyScenario(Strict):
    """``kind = "multibody"``: a full vehicle on wheel–rail contact (``railride.multibody``)
    at one constant speed on straight track with a random alignment; docs/multibody.md."""

    kind: Literal["multibody"]
    name: str = Field(min_length=1)
    title: str = ""
    vehicle: str  # a shipped full vehicle (manchester-v1, ttx) or a file beside the scenario
    speed_kmh: SpeedKmh
    duration: float = Field(gt=0)  # s
    time_step: float = Field(default=1e-3, gt=0)  # s, the RK4 step
    settle: float = Field(default=2.0, ge=0)  # s at the start left out of the evaluation
    floor_height: float = Field(default=1.1, gt=0)  # m above rail, the floor points
    irregularity: AlignmentInput | None = None  # none: perfect straight track
    comfort: ComfortSpec = ComfortSpec()

    @model_validator(mode="after")
    def _settle(self):
        if self.settle >= self.duration:
            raise ValueError(f"settle ({self.settle:g} s) must be shorter than the duration")
        return self
