"""The dynamics server's payload writers: compiled functions (numba, cached) that write the
TCU_SENSOR and VEHICLE_STATE payloads straight from the car's arrays into the link's
datagrams (`Endpoint.datagram`), allocated once; the views of those datagrams they
write into (`doubles`)."""

from __future__ import annotations

import math

import numpy as np

from railride.realtime.car import ACCEL, CANT, CURVATURE, GRADIENT, HEADING, POSITION, SPEED
from railride.realtime.kernels import compiled
from railride.realtime.link import Endpoint
from railride.realtime.protocol import HEADER_SIZE, LAYOUTS, MsgType

TRACK_COLS = np.array([CURVATURE, CANT, GRADIENT, HEADING])  # of RealtimeCar.track_row


def doubles(link: Endpoint, mtype: MsgType) -> np.ndarray:
    """The float64 fields that lead a payload, as a writable array on the datagram.

    Parameters
    ----------
    link : Endpoint
        The link whose datagram (`Endpoint.datagram`) is written.
    mtype : MsgType
        The message type.

    Returns
    -------
    ndarray, shape (n,)
        Little-endian float64 view of the payload's leading ``d`` fields, in layout order.
    """
    n = 0
    for code, count, *_ in LAYOUTS[mtype].values():
        if code != "d":
            break
        n += count
    return np.frombuffer(link.datagram(mtype), "<f8", n, HEADER_SIZE)


@compiled
def sensor_payload(
    s: float,
    v: float,
    x: np.ndarray,
    y: np.ndarray,
    frame: np.ndarray,
    servo: np.ndarray,
    rows: np.ndarray,
    out: np.ndarray,
) -> None:
    """The TCU_SENSOR payload from the car's arrays, into ``out``.

    Parameters
    ----------
    s, v : float
        Car centre position (m) and speed (m/s).
    x, y : ndarray
        The car's state [q, q̇] and outputs (`RealtimeCar.x`, ``y``).
    frame : ndarray, shape (3, n_bodies)
        Track frame a_t, ω, yaw rate per body; columns 0, 1 the car body's and the front
        bogie's.
    servo : ndarray, shape (3, n_servos)
        Servo angle, rate, reference per bolster (none: zeros are sent).
    rows : ndarray of int, shape (8,)
        y rows of sensor_ay, floor_ay, car_roll, the two bolster torques (−1: none), x
        rows of the front bogie's yaw and roll rates and the car body's roll rate.
    out : ndarray, shape (12,)
        The payload's float64 fields (`doubles`).
    """
    out[0], out[1], out[2] = s, v, y[rows[0]]
    out[3] = frame[2, 1] + x[rows[5]]
    out[4] = frame[1, 1] + x[rows[6]]
    out[5], out[6] = y[rows[1]], y[rows[2]]
    out[7] = frame[1, 0] + x[rows[7]]
    for j in range(2):
        out[8 + j] = servo[0, j] if j < servo.shape[1] else 0.0
        out[10 + j] = y[rows[3 + j]] if rows[3 + j] >= 0 else 0.0


@compiled
def state_payload(
    state: np.ndarray,
    x: np.ndarray,
    y: np.ndarray,
    frame: np.ndarray,
    track_row: np.ndarray,
    track_cols: np.ndarray,
    servo: np.ndarray,
    body_rows: np.ndarray,
    y_rows: np.ndarray,
    vertical: np.ndarray,
    constants: np.ndarray,
    out: np.ndarray,
) -> None:
    """The VEHICLE_STATE float64 fields from the car's arrays, into ``out``.

    Parameters
    ----------
    state : ndarray, shape (6,)
        `RealtimeCar.state`: s, v, a at `POSITION`, `SPEED`, `ACCEL`.
    x, y : ndarray
        The car's state [q, q̇] and outputs.
    frame : ndarray, shape (3, n_bodies)
        Track frame a_t, ω, yaw rate per body (column 0: the car body).
    track_row : ndarray, shape (8,)
        The track table at the car centre (`RealtimeCar.track_row`).
    track_cols : ndarray of int, shape (4,)
        Its columns of the curvature, cant, gradient and heading (`TRACK_COLS`).
    servo : ndarray, shape (3, n_servos)
        Servo angle, rate, reference per bolster.
    body_rows : ndarray of int, shape (3, 6)
        x rows of the car body, front and rear bogie (y, roll, yaw, their rates).
    y_rows : ndarray of int, shape (2,)
        y rows of seat_ay and floor_ay.
    vertical : ndarray, shape (6,)
        The vertical car's outputs (`VERTICAL_OUTPUTS`; zeros without one).
    constants : ndarray, shape (3,)
        The line's start km, rail spacing G (m), gravity g (m/s²).
    out : ndarray, shape (42,)
        The payload's float64 fields (`doubles`).
    """
    s, v, a = state[POSITION], state[SPEED], state[ACCEL]
    start_km, G, g = constants[0], constants[1], constants[2]
    k, D = track_row[track_cols[0]], track_row[track_cols[1]]
    grade, heading = track_row[track_cols[2]], track_row[track_cols[3]]
    cant = math.asin(max(min(D / G, 1.0), -1.0))
    out[0], out[1], out[2], out[3] = s, start_km + s / 1000.0, v, a
    out[4], out[5], out[6] = k, cant, frame[0, 0]
    for b in range(3):
        for i in range(6):
            out[7 + 6 * b + i] = x[body_rows[b, i]]
    for j in range(2):
        out[25 + j] = servo[0, j] if j < servo.shape[1] else 0.0
    roll = -cant + out[8]  # absolute: the track plane rolls by −φ_t
    lateral = -v * v * k  # cab axes, y right: centripetal acceleration
    pitch = vertical[3]  # car body, about y left: nose down positive
    # seat specific force, cab axes (x forward, y right, z down)
    out[27], out[28] = a + g * (grade - pitch), -y[y_rows[0]]
    out[29] = -(lateral * math.sin(roll) + g * math.cos(roll)) - vertical[1]
    out[30], out[31], out[32] = (
        frame[1, 0] + out[11],
        -vertical[5],
        -(frame[2, 0] + out[12]),
    )  # p, q, r
    out[33], out[34], out[35] = roll, math.atan(grade) - pitch, -(heading + out[9])  # attitude
    out[36] = y[y_rows[1]]  # floor, car centre, y left
    out[37] = vertical[0]  # floor, car centre, z up
    for i in range(4):
        out[38 + i] = vertical[2 + i]
