"""The ``[control]`` section of a scenario file: an active suspension study (actuators,
sensors, controllers; docs/control.md), read by `railride.scenario.schema.Scenario`.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import Field, model_validator

from railride.files import Strict


class ActuatorSpec(Strict):
    """The actuators (all alike), ``[control.actuators]`` (docs/control.md).

    Attributes
    ----------
    use : list of str
        Names of the vehicle's actuators to drive; empty: all of them.
    replaces_damper : bool, default False
        Whether each actuator takes the place of the damper between its ends.
    force_limit : float
        Force limit (N): the command is saturated before the lag.
    bandwidth_hz : float
        Corner of the actuator's first-order lag (Hz).
    stroke_limit : float
        End of travel (± m): a command pushing further out is cut to zero.
    """

    use: list[str] = []
    replaces_damper: bool = False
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
    """The measured signals, ``[control.sensors]``.

    Attributes
    ----------
    noise : dict of SensorKind to float
        White Gaussian noise: one standard deviation per signal kind (SI: m, m/s, m/s²).
    seed : int, default 0
        Seed of the noise generator.
    delay : float, default SENSOR_DELAY
        Sensor + computation delay from measurement to the force command (s).
    """

    noise: dict[SensorKind, Annotated[float, Field(ge=0)]] = {}
    seed: int = 0
    delay: float = Field(default=SENSOR_DELAY, gt=0)


class PIDSpec(Strict):
    """PID per actuator on one measured signal above it: gains given or Ziegler–Nichols.

    Attributes
    ----------
    type : "pid"
    name : str, default "pid"
        The controller's name in the results.
    measure : SensorKind, default "car_body_displacement"
        The signal each loop measures, above its actuator.
    tuning : {"given", "step_response", "ultimate_gain"}, default "step_response"
        Gains as given, or by Ziegler–Nichols from the open-loop step or the ultimate gain.
    rule : {"p", "pi", "pid"}, default "pid"
        The Ziegler–Nichols rule.
    kp, ki, kd : float or None
        Gains with ``tuning = "given"`` (N per measured unit, and per its integral and rate).
    step_force : float, default 1000.0
        The open-loop tuning step (N).
    step_on : {"own", "all"}, default "own"
        The step on the loop's own actuator, or on all at once.
    step_duration : float, default 5.0
        Length of the tuning step response (s).
    derivative_filter_hz : float, default 20.0
        Corner of the derivative's low-pass (Hz).
    tracking_time : float or None
        Anti-windup tracking time Tt (s); None: √(Ti Td), or Ti; 0: no anti-windup.
    """

    type: Literal["pid"]
    name: str = Field(default="pid", min_length=1)
    measure: SensorKind = "car_body_displacement"
    tuning: Literal["given", "step_response", "ultimate_gain"] = "step_response"
    rule: Literal["p", "pi", "pid"] = "pid"
    kp: float | None = Field(default=None, ge=0)
    ki: float | None = Field(default=None, ge=0)
    kd: float | None = Field(default=None, ge=0)
    step_force: float = Field(default=1000.0, gt=0)
    step_on: Literal["own", "all"] = "own"
    step_duration: float = Field(default=5.0, gt=0)
    derivative_filter_hz: float = Field(default=20.0, gt=0)
    tracking_time: float | None = Field(default=None, ge=0)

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
    """Skyhook damping c_sky (N·s/m) on the absolute car body velocity above each actuator.

    Attributes
    ----------
    type : "skyhook"
    name : str, default "skyhook"
        The controller's name in the results.
    c_sky : float
        Skyhook damping (N·s/m): f = −c_sky v.
    passive_limit : bool, default False
        The semi-active law: force only when v · ṡ > 0, at most ``max_damping`` · |ṡ|.
    max_damping : float or None
        The semi-active bound (N·s/m), with ``passive_limit``.
    """

    type: Literal["skyhook"]
    name: str = Field(default="skyhook", min_length=1)
    c_sky: float = Field(gt=0)
    passive_limit: bool = False
    max_damping: float | None = Field(default=None, gt=0)


Weight = Annotated[float, Field(ge=0)] | list[Annotated[float, Field(ge=0)]]


class LQRWeights(Strict):
    """Cost weights, one number for all actuators or one per actuator: car body
    acceleration above each (s⁴/m²), stroke (1/m²), commanded force (1/N², > 0).

    Attributes
    ----------
    acceleration : float or list of float
        Weight on the car body acceleration above each actuator (s⁴/m²).
    stroke : float or list of float, default 0.0
        Weight on the strokes (1/m²).
    force : float or list of float
        Weight on the commanded forces (1/N², > 0).
    """

    acceleration: Weight
    stroke: Weight = 0.0
    force: Annotated[float, Field(gt=0)] | list[Annotated[float, Field(gt=0)]]


class LQRSpec(Strict):
    """Linear-quadratic regulator on the full state (docs/control.md).

    Attributes
    ----------
    type : "lqr"
    name : str, default "lqr"
        The controller's name in the results.
    weights : LQRWeights
        The cost weights.
    """

    type: Literal["lqr"]
    name: str = Field(default="lqr", min_length=1)
    weights: LQRWeights


ControllerSpec = Annotated[PIDSpec | SkyhookSpec | LQRSpec, Field(discriminator="type")]


class ActiveReference(Strict):
    """Published active results per speed (m/s): Wz and its improvement (%) over passive,
    and the reductions (%) of the car body's peak displacement and acceleration.

    Attributes
    ----------
    source : str
        Where the values are published.
    wz : dict of str to float
        Wz per speed (keys: m/s).
    improvement_percent : dict of str to float
        Improvement of Wz over passive per speed (%).
    displacement_peak_reduction_percent, acceleration_peak_reduction_percent : dict
        Reductions of the car body's peak displacement and acceleration per speed (%).
    """

    source: str
    wz: dict[str, float] = {}
    improvement_percent: dict[str, float] = {}
    displacement_peak_reduction_percent: dict[str, float] = {}
    acceleration_peak_reduction_percent: dict[str, float] = {}


class ControlSpec(Strict):
    """Active suspension study, ``[control]``: passive and each controller at every speed.

    Attributes
    ----------
    actuators : ActuatorSpec
        The actuators.
    sensors : SensorSpec
        Noise and delay of the measurements.
    controllers : list of PIDSpec, SkyhookSpec or LQRSpec
        The controllers compared, names unique and not "passive".
    acceleration_channel, displacement_channel : str
        The output channels compared (acceleration, displacement).
    reference : ActiveReference or None
        Published active results.
    """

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
