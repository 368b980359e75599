"""The protocol's messages as static, typed classes (frozen dataclasses), one per message
type, fields in payload order; arrays are tuples of their fixed length. The byte layout,
units and ranges of every field are in `railride.realtime.layouts` (``LAYOUTS``,
``BOUNDS``); `railride.realtime.protocol` checks at import that these fields match them,
name for name. ``TYPE`` is the header's message type (`layouts.MsgType`). Defaults are zeros, or the
value nearest zero that the ranges allow, so that a default message decodes.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from railride.realtime.layouts import MsgType


@dataclass(frozen=True)
class VehicleState:
    """Dynamics → all: where the car is and how it moves."""

    TYPE: ClassVar[MsgType] = MsgType.VEHICLE_STATE
    s: float = 0.0  # m
    km: float = 0.0  # km
    speed: float = 0.0  # m/s
    accel: float = 0.0  # m/s²
    curvature: float = 0.0  # 1/m
    cant_angle: float = 0.0  # rad
    track_accel: float = 0.0  # m/s²
    car_body: tuple[float, ...] = (0.0,) * 6  # m, rad, m/s, rad/s
    bogie_1: tuple[float, ...] = (0.0,) * 6  # m, rad, m/s, rad/s
    bogie_2: tuple[float, ...] = (0.0,) * 6  # m, rad, m/s, rad/s
    bolster: tuple[float, ...] = (0.0,) * 2  # rad
    seat_force: tuple[float, ...] = (0.0,) * 3  # m/s²
    seat_rate: tuple[float, ...] = (0.0,) * 3  # rad/s
    seat_attitude: tuple[float, ...] = (0.0,) * 3  # rad
    body_ay: float = 0.0  # m/s²
    body_az: float = 0.0  # m/s²
    car_body_vertical: tuple[float, ...] = (0.0,) * 4  # m, rad, m/s, rad/s
    flags: int = 0
    run_state: int = 0  # RunState


@dataclass(frozen=True)
class TrackPreview:
    """Dynamics → TCU, view: the track ahead of the car."""

    TYPE: ClassVar[MsgType] = MsgType.TRACK_PREVIEW
    s0: float = 0.0  # m
    ds: float = 0.01  # m: the smallest spacing the ranges allow
    curvature: tuple[float, ...] = (0.0,) * 64  # 1/m
    cant_angle: tuple[float, ...] = (0.0,) * 64  # rad
    speed_limit: tuple[float, ...] = (0.0,) * 64  # m/s


@dataclass(frozen=True)
class TcuSensor:
    """Dynamics → TCU: what the tilt control unit's sensors read."""

    TYPE: ClassVar[MsgType] = MsgType.TCU_SENSOR
    s: float = 0.0  # m
    speed: float = 0.0  # m/s
    bogie_ay: float = 0.0  # m/s²
    bogie_yaw_rate: float = 0.0  # rad/s
    bogie_roll_rate: float = 0.0  # rad/s
    body_ay: float = 0.0  # m/s²
    body_roll: float = 0.0  # rad
    body_roll_rate: float = 0.0  # rad/s
    bolster_angle: tuple[float, ...] = (0.0,) * 2  # rad
    bolster_torque: tuple[float, ...] = (0.0,) * 2  # N·m


@dataclass(frozen=True)
class TiltCommand:
    """TCU → dynamics: bolster angle commands."""

    TYPE: ClassVar[MsgType] = MsgType.TILT_COMMAND
    echo_seq: int = 0
    active: int = 0
    echo_t_send_ns: int = 0  # ns
    angle: tuple[float, ...] = (0.0,) * 2  # rad


@dataclass(frozen=True)
class MotionCommand:
    """Motion host → motion base (and view): platform pose and lengths."""

    TYPE: ClassVar[MsgType] = MsgType.MOTION_COMMAND
    pose: tuple[float, ...] = (0.0,) * 6  # m, rad
    lengths: tuple[float, ...] = (0.0,) * 6  # m
    request: int = 0  # MotionState


@dataclass(frozen=True)
class MotionStatus:
    """Motion base → all: state, envelope usage, flags."""

    TYPE: ClassVar[MsgType] = MsgType.MOTION_STATUS
    state: int = 0  # MotionState
    flags: int = 0
    envelope: tuple[float, ...] = (0.0,) * 6  # 1
    actuator_usage: float = 0.0  # 1
    lengths: tuple[float, ...] = (0.0,) * 6  # m


@dataclass(frozen=True)
class OperatorCommand:
    """GUI → dynamics, TCU: operator commands."""

    TYPE: ClassVar[MsgType] = MsgType.OPERATOR_COMMAND
    action: int = 0  # Action
    set: int = 0
    speed_setpoint: float = 0.0  # m/s
    tilt_enabled: int = 0
    tcu_external: int = 0
    compensation: float = 0.0  # 1


@dataclass(frozen=True)
class SubsystemStatus:
    """Any subsystem → all: heartbeat, health."""

    TYPE: ClassVar[MsgType] = MsgType.SUBSYSTEM_STATUS
    subsystem: int = 1  # Subsystem
    state: int = 0  # RunState
    uptime: float = 0.0  # s
    steps: int = 0
    overruns: int = 0
    events: int = 0
    step_max: float = 0.0  # s
    lateness_max: float = 0.0  # s
    received: int = 0
    dropped: int = 0
    lost: int = 0


Message = (
    VehicleState
    | TrackPreview
    | TcuSensor
    | TiltCommand
    | MotionCommand
    | MotionStatus
    | OperatorCommand
    | SubsystemStatus
)
"""Any message of the protocol."""
