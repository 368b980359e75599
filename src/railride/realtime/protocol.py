"""The simulator's UDP protocol: the header, encode and decode. The message types, enums,
layouts and ranges are in `railride.realtime.layouts`, the message classes (static and
typed) in `railride.realtime.messages`; both are re-exported here, so that
``from railride.realtime.protocol import ...`` reaches every name of the protocol.

A datagram is a 32-byte header, then the fixed payload of its type (little-endian, no
padding; docs/protocol.md has the tables, from `LAYOUTS`)::

    magic 4s "TTXS" | version u16 | type u16 | seq u32 | session u32
    | t_send_ns u64 (sender's monotonic clock) | sim_time f64 (s)

``seq`` counts per message type and sender; ``session`` is a random non-zero number a
sender draws when it starts, so that receivers recognise a restarted peer and resync.
`decode` raises `ProtocolError` for anything that is not a valid packet of this version:
short, long, wrong magic, version or type, non-finite numbers, enums out of range.

Axes: vehicle quantities are in the package's track frame (x forward, y left, z up; roll
positive left side up; curvature > 0 for a left-hand curve, cant angle with the sign of
the curvature on a normal curve; see docs/track.md). Driver's-seat cues, motion poses and
rates are in cab axes x forward, y right, z down (roll positive right side down, pitch
nose up, yaw nose right), the motion-cueing convention. A roll angle has the same sign
in both. SI units throughout (m, s, rad, m/s², rad/s).
"""

from __future__ import annotations

import math
import struct
from dataclasses import astuple, fields
from enum import IntEnum
from operator import le
from typing import Any, NamedTuple

from railride.realtime.layouts import (
    ACCEL,
    ANGLE,
    BOUNDS,
    CANT,
    CURVATURE,
    HEADING,
    LAYOUTS,
    LENGTH,
    OFFSET,
    POSITION,
    PREVIEW_POINTS,
    RATE,
    SPEED,
    SPREAD,
    TIME,
    TORQUE,
    VELOCITY,
    WHOLE,
    Action,
    Bound,
    Field,
    MotionFlag,
    MotionState,
    MsgType,
    RunState,
    Set,
    Subsystem,
    VehicleFlag,
)
from railride.realtime.messages import (
    Message,
    MotionCommand,
    MotionStatus,
    OperatorCommand,
    SubsystemStatus,
    TcuSensor,
    TiltCommand,
    TrackPreview,
    VehicleState,
)

__all__ = [
    # layouts
    "ACCEL", "ANGLE", "BOUNDS", "CANT", "CURVATURE", "HEADING", "LAYOUTS", "LENGTH", "OFFSET",
    "POSITION", "PREVIEW_POINTS", "RATE", "SPEED", "SPREAD", "TIME", "TORQUE", "VELOCITY",
    "WHOLE", "Action", "Bound", "Field", "MotionFlag", "MotionState", "MsgType", "RunState",
    "Set", "Subsystem", "VehicleFlag",
    # messages
    "Message", "MotionCommand", "MotionStatus", "OperatorCommand", "SubsystemStatus",
    "TcuSensor", "TiltCommand", "TrackPreview", "VehicleState",
    # this module
    "Datagram", "HEADER", "HEADER_SIZE", "MAGIC", "MAX_DATAGRAM", "MESSAGES", "MOTION_PORT", "PAYLOADS",
    "SIM_PORT", "SIZES", "TCU_PORT", "VERSION", "VIEW_PORT", "Header", "ProtocolError",
    "decode", "decode_header", "describe", "encode",
]  # fmt: skip

MAGIC = b"TTXS"
VERSION = 3  # 3: VEHICLE_STATE.run_state, RunState READY and ARRIVED, Action RESUME;
# 2: VEHICLE_STATE.body_ay, body_az, car_body_vertical
HEADER = struct.Struct("<4sHHIIQd")
HEADER_SIZE = HEADER.size  # 32
MAX_DATAGRAM = 1472  # bytes: one Ethernet frame without IP fragmentation

# Default UDP ports of each subsystem's receiving socket.
SIM_PORT = 47100  # dynamics server: tilt commands, operator commands
TCU_PORT = 47101  # tilt control unit: sensor data, track preview, operator commands
MOTION_PORT = 47102  # motion base: vehicle state, operator commands
VIEW_PORT = 47103  # GUI / visual / recorder: vehicle state, preview, status


Datagram = bytes | bytearray | memoryview
"""The bytes of one datagram, as a socket, a preallocated buffer or a slice of one gives them."""


class ProtocolError(ValueError):
    """Not a valid packet of this protocol version."""


def _flat_bounds(
    mtype: MsgType,
) -> tuple[tuple[float, ...], tuple[float, ...], tuple[str, ...]]:
    """Per payload value of ``mtype``, in order: lower bound, upper bound, field name."""
    lo: list[float] = []
    hi: list[float] = []
    names: list[str] = []
    for name, (_code, count, *_rest) in LAYOUTS[mtype].items():
        given = BOUNDS[mtype][name]
        per = given if isinstance(given, list) else [given] * count
        if len(per) != count:
            raise ValueError(f"BOUNDS[{mtype.name}][{name!r}] needs {count} pairs")
        for a, b in per:
            lo.append(a)
            hi.append(b)
            names.append(name)
    return tuple(lo), tuple(hi), tuple(names)


Slot = tuple[str, int, int]  # field name, index of its first value, count
EnumSlot = tuple[int, str, type[IntEnum]]  # value index, field name, enum


def _slots(mtype: MsgType) -> tuple[tuple[Slot, ...], tuple[EnumSlot, ...]]:
    """(name, first value index, count) per field, and (index, name, enum) per enum field."""
    slots: list[Slot] = []
    enums: list[EnumSlot] = []
    i = 0
    for name, (_code, count, _unit, _meaning, enum) in LAYOUTS[mtype].items():
        slots.append((name, i, count))
        if enum is not None:
            enums.append((i, name, enum))
        i += count
    return tuple(slots), tuple(enums)


_CHECKS = {t: _flat_bounds(t) for t in LAYOUTS}
_SLOTS = {t: _slots(t) for t in LAYOUTS}


class Header(NamedTuple):
    """A datagram's header, checked (a tuple: decoded for every packet, cheap to build).

    Attributes
    ----------
    version : int
        Protocol version.
    type : MsgType
        Message type of the payload.
    seq : int
        Per sender and message type, +1 per packet, wraps mod 2³².
    session : int
        Random, non-zero, drawn when the sender starts.
    t_send_ns : int
        Sender's monotonic clock at sending (ns).
    sim_time : float
        Simulation time the data belongs to (s).
    """

    version: int
    type: MsgType
    seq: int
    session: int
    t_send_ns: int
    sim_time: float


MESSAGES: dict[MsgType, type[Message]] = {
    cls.TYPE: cls
    for cls in (
        VehicleState,
        TrackPreview,
        TcuSensor,
        TiltCommand,
        MotionCommand,
        MotionStatus,
        OperatorCommand,
        SubsystemStatus,
    )
}
for _type, _cls in MESSAGES.items():  # the typed classes and the layouts: one field list
    if [f.name for f in fields(_cls)] != list(LAYOUTS[_type]):
        raise ImportError(f"messages.{_cls.__name__} fields differ from LAYOUTS[{_type.name}]")
PAYLOADS = {
    t: struct.Struct("<" + "".join(f"{c[1]}{c[0]}" for c in layout.values()))
    for t, layout in LAYOUTS.items()
}
SIZES = {t: HEADER_SIZE + p.size for t, p in PAYLOADS.items()}  # bytes per datagram
_TYPES = {int(t): t for t in MESSAGES}  # header type number → MsgType


def encode(message: Message, seq: int, session: int, t_send_ns: int, sim_time: float) -> bytes:
    """One datagram for a message.

    Parameters
    ----------
    message : Message
        Any of the message classes (`railride.realtime.messages`); array fields of their
        layout's length.
    seq : int
        Sequence number of this type from this sender (taken mod 2³²).
    session : int
        The sender's session number (mod 2³²).
    t_send_ns : int
        The sender's monotonic clock (ns, mod 2⁶⁴).
    sim_time : float
        Simulation time (s).

    Returns
    -------
    bytes
        Header and payload, `SIZES` [type] bytes, little-endian.

    Raises
    ------
    ValueError
        An array field of the wrong length.
    struct.error
        A value its struct code cannot hold (an integer field out of range).

    Examples
    --------
    >>> data = encode(TiltCommand(echo_seq=7, active=1, angle=(0.01, 0.02)), 3, 9, 0, 1.5)
    >>> len(data) == SIZES[MsgType.TILT_COMMAND] == 32 + 4 + 4 + 8 + 16
    True
    """
    mtype = message.TYPE
    values: list[float] = []
    for field, (_code, count, *_rest) in LAYOUTS[mtype].items():
        value = getattr(message, field)
        if count > 1:
            if len(value) != count:
                raise ValueError(f"{type(message).__name__}.{field} needs {count} values")
            values.extend(value)
        else:
            values.append(value)
    head = HEADER.pack(
        MAGIC,
        VERSION,
        mtype,
        seq & 0xFFFFFFFF,
        session & 0xFFFFFFFF,
        t_send_ns & 0xFFFFFFFFFFFFFFFF,
        sim_time,
    )
    return head + PAYLOADS[mtype].pack(*values)


def decode_header(data: Datagram) -> Header:
    """The header of a datagram, checked: magic, version, known type, exact size, and a
    sim_time within ±`TIME`.

    Parameters
    ----------
    data : bytes, bytearray or memoryview
        One datagram.

    Returns
    -------
    Header
        Its fields, the type as a `MsgType`.

    Raises
    ------
    ProtocolError
        Any of the checks fails; the message says which.
    """
    if len(data) < HEADER_SIZE:
        raise ProtocolError(f"truncated: {len(data)} bytes, header needs {HEADER_SIZE}")
    magic, version, mtype, seq, session, t_send, sim_time = HEADER.unpack_from(data)
    if magic != MAGIC:
        raise ProtocolError(f"bad magic {magic!r}")
    if version != VERSION:
        raise ProtocolError(f"version {version}, this side speaks {VERSION}")
    if mtype not in _TYPES:
        raise ProtocolError(f"unknown message type {mtype}")
    mtype = _TYPES[mtype]
    if len(data) != SIZES[mtype]:
        raise ProtocolError(f"{mtype.name}: {len(data)} bytes, expected {SIZES[mtype]}")
    if not -TIME <= sim_time <= TIME:
        raise ProtocolError(_refusal("sim_time", sim_time, -TIME, TIME))
    return Header(version, mtype, seq, session, t_send, sim_time)


def decode(data: Datagram) -> tuple[Header, Message]:
    """The header and message of one datagram, every number checked.

    Parameters
    ----------
    data : bytes, bytearray or memoryview
        One datagram.

    Returns
    -------
    header : Header
        As `decode_header`.
    message : Message
        The message class of its type, array fields as tuples.

    Raises
    ------
    ProtocolError
        Not a valid packet: the header's checks (`decode_header`), a number non-finite or
        outside `BOUNDS` (the field named), an enum field not one of its values.

    Examples
    --------
    >>> header, m = decode(encode(TiltCommand(echo_seq=7, active=1, angle=(0.01, 0.02)), 3, 9, 0, 1.5))
    >>> header.type.name, header.seq, m.angle
    ('TILT_COMMAND', 3, (0.01, 0.02))
    """
    header = decode_header(data)
    mtype = header.type
    values = PAYLOADS[mtype].unpack_from(data, HEADER_SIZE)
    lo, hi, names = _CHECKS[mtype]
    if not (all(map(le, lo, values)) and all(map(le, values, hi))):  # also false for NaN
        i = next(
            i for i, (v, a, b) in enumerate(zip(values, lo, hi, strict=True)) if not a <= v <= b
        )
        raise ProtocolError(_refusal(f"{mtype.name}.{names[i]}", values[i], lo[i], hi[i]))
    slots, enums = _SLOTS[mtype]
    for i, name, enum in enums:
        if values[i] not in enum._value2member_map_:
            raise ProtocolError(f"{mtype.name}.{name}: {values[i]} is not a {enum.__name__}")
    kwargs: dict[str, Any] = {
        name: values[i] if count == 1 else values[i : i + count] for name, i, count in slots
    }
    return header, MESSAGES[mtype](**kwargs)


def _refusal(what: str, value: float, low: float, high: float) -> str:
    if not math.isfinite(value):
        return f"{what}: non-finite value"
    return f"{what}: {value:.6g} outside [{low:g}, {high:g}]"


def describe(header: Header, message: Message) -> str:
    """One readable line: type, seq, session, times, then the fields.

    Parameters
    ----------
    header : Header
        The packet's header.
    message : Message
        Its message.

    Returns
    -------
    str
        ``TYPE seq=… session=… t_send=… sim=… field=value …``: floats to 6 significant
        digits, arrays longer than 6 cut to their first 3 and "…".
    """
    parts: list[str] = []
    for field, value in zip((f.name for f in fields(message)), astuple(message), strict=True):
        if isinstance(value, tuple):
            shown = value if len(value) <= 6 else value[:3] + ("…",)
            parts.append(
                f"{field}=["
                + ", ".join(v if isinstance(v, str) else f"{v:.6g}" for v in shown)
                + "]"
            )
        elif isinstance(value, float):
            parts.append(f"{field}={value:.6g}")
        else:
            parts.append(f"{field}={value}")
    return (
        f"{header.type.name} seq={header.seq} session={header.session:08x} "
        f"t_send={header.t_send_ns / 1e9:.6f} sim={header.sim_time:.4f} " + " ".join(parts)
    )
