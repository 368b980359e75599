"""The motion base as a real-time subsystem: VEHICLE_STATE and OPERATOR_COMMAND in, a
MOTION_COMMAND (pose + six actuator lengths) to the actuator controller and a MOTION_STATUS
to the status endpoint at every tick (60–100 Hz). All byte layouts are those of
`railride.realtime.protocol`, sent and received through `railride.realtime.link` (its
sequence rules, its optional authentication); this module only converts axes and paces.

The protocol carries driver's-seat cues and poses in cab axes (x forward, y right,
z down); this package uses y left, z up. One conversion each way, here:
y → −y, z → −z, pitch → −pitch, yaw → −yaw (roll and x unchanged).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from railride.motion.safety import Command, MotionBase, State
from railride.realtime import protocol as pr
from railride.realtime.link import Endpoint, parse_address
from railride.realtime.messages import OperatorCommand, VehicleState

CAB = np.array([1.0, -1.0, -1.0])  # vector components, package ↔ cab axes
CAB_POSE = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])
STATES = {
    State.PARKED: pr.MotionState.PARKED,
    State.ENGAGING: pr.MotionState.ENGAGING,
    State.RUNNING: pr.MotionState.RUNNING,
    State.STALE: pr.MotionState.RUNNING,
    State.PARKING: pr.MotionState.PARKING,
    State.FAULT: pr.MotionState.FAULT,
}
REQUEST = {
    State.PARKED: pr.MotionState.PARKED,
    State.ENGAGING: pr.MotionState.ENGAGED,
    State.RUNNING: pr.MotionState.RUNNING,
    State.STALE: pr.MotionState.RUNNING,
    State.PARKING: pr.MotionState.ENGAGED,
    State.FAULT: pr.MotionState.ENGAGED,
}


def seat_inputs(state) -> tuple[np.ndarray, np.ndarray]:
    """The seat's specific force and angular rate in package axes from a VehicleState.

    Parameters
    ----------
    state : VehicleState
        A protocol message: ``seat_force`` (m/s²) and ``seat_rate`` (rad/s) in cab axes
        (x forward, y right, z down).

    Returns
    -------
    f : ndarray, shape (3,)
        Specific force (m/s²), y left, z up.
    omega : ndarray, shape (3,)
        Angular rate (rad/s), same axes.

    Examples
    --------
    >>> from railride.realtime.messages import VehicleState
    >>> f, omega = seat_inputs(VehicleState(seat_force=(0.5, 1.0, -9.5), seat_rate=(0.01, 0.02, 0.03)))
    >>> f.tolist(), omega.tolist()
    ([0.5, -1.0, 9.5], [0.01, -0.02, -0.03])
    """
    return CAB * np.asarray(state.seat_force, dtype=float), CAB * np.asarray(
        state.seat_rate, dtype=float
    )


def command_message(c: Command) -> pr.MotionCommand:
    """The MOTION_COMMAND for one command.

    Parameters
    ----------
    c : Command
        The motion base's command at this tick.

    Returns
    -------
    MotionCommand
        Pose in cab axes (m, rad), leg lengths (m) and the state requested of the
        actuator controller.
    """
    return pr.MotionCommand(
        pose=tuple(float(v) for v in CAB_POSE * c.pose),
        lengths=tuple(float(v) for v in c.lengths),
        request=REQUEST[c.state],
    )


def status_message(c: Command) -> pr.MotionStatus:
    """The MOTION_STATUS for one command.

    Parameters
    ----------
    c : Command
        The motion base's command at this tick.

    Returns
    -------
    MotionStatus
        State, flags (stale input, envelope or actuator limited, washing out), envelope
        usage per DOF, actuator usage and leg lengths (m).
    """
    flags = (
        (pr.MotionFlag.STALE_INPUT if c.stale else 0)
        | (pr.MotionFlag.ENVELOPE_LIMITED if c.envelope_limited else 0)
        | (pr.MotionFlag.ACTUATOR_LIMITED if c.actuator_limited or c.hard_stop else 0)
        | (pr.MotionFlag.WASHING_OUT if c.washing_out else 0)
    )
    return pr.MotionStatus(
        state=STATES[c.state],
        flags=int(flags),
        envelope=tuple(float(v) for v in c.envelope),
        actuator_usage=float(c.actuator_usage),
        lengths=tuple(float(v) for v in c.lengths),
    )


@dataclass
class Counters:
    """What a `Node` has seen.

    Attributes
    ----------
    received : int
        Packets the link accepted.
    dropped : int
        Packets the link dropped (malformed, unauthenticated, duplicate, …).
    refused : int
        Vehicle states outside the base's input limits, not fed.
    ticks : int
        Ticks run.
    overruns : int
        Ticks started more than one step late.
    step_max : float
        Longest tick (s).
    states : dict of str to int
        Ticks per motion base state.
    """

    received: int = 0  # packets the link accepted
    dropped: int = 0  # packets the link dropped (malformed, unauthenticated, duplicate, …)
    refused: int = 0  # vehicle states outside the base's input limits: not fed
    ticks: int = 0
    overruns: int = 0
    step_max: float = 0.0  # s
    states: dict = field(default_factory=dict)


class Node:
    """One motion node: a link to listen on, endpoints to send to, a MotionBase.

    Parameters
    ----------
    base : MotionBase
        The motion base it drives.
    listen : str
        "host:port" (or "port", on 127.0.0.1) to receive VEHICLE_STATE and OPERATOR_COMMAND on
        (`railride.realtime.link.Endpoint`: the protocol's sequence rules).
    send : str
        "host:port" of the actuator controller (MOTION_COMMAND).
    status : str
        "host:port" of the status endpoint (MOTION_STATUS).
    key : bytes, optional
        Shared key: packets are authenticated when given.
    """

    def __init__(
        self, base: MotionBase, listen: str, send: str, status: str, key: bytes | None = None
    ):
        self.base = base
        self.link = Endpoint(parse_address(listen), key=key)
        self.send_to, self.status_to = [parse_address(send)], [parse_address(status)]
        self.count = Counters()
        self.sim_time = 0.0

    def close(self) -> None:
        """Close the link's socket."""
        self.link.close()

    def poll(self, now: float) -> None:
        """Take every waiting packet: vehicle states within the base's input limits feed
        it (others are refused and counted: one bad packet leaves the base as it was, and
        only input missing for the stale timeout washes it out), START engages, STOP parks;
        anything else is ignored.

        Parameters
        ----------
        now : float
            Time (s) since the node started.
        """
        for packet in self.link.poll():
            message = packet.message  # decoded to the class of its header's type
            if isinstance(message, VehicleState):
                self.sim_time = packet.header.sim_time
                f, omega = seat_inputs(message)
                if self.base.refusal(f, omega):
                    self.count.refused += 1
                else:
                    self.base.feed(now, f, omega)
            elif isinstance(message, OperatorCommand):
                if message.action == pr.Action.START:
                    self.base.engage()
                elif message.action == pr.Action.STOP:
                    self.base.park()
        c = self.link.counters
        self.count.received, self.count.dropped = c.received, c.dropped

    def tick(self, now: float) -> Command:
        """Poll, step the base, send command and status.

        Parameters
        ----------
        now : float
            Time (s) since the node started.

        Returns
        -------
        Command
            What the base commanded at this tick.
        """
        start = time.perf_counter()
        self.poll(now)
        c = self.base.step(now)
        self.link.send(command_message(c), self.send_to, self.sim_time)
        self.link.send(status_message(c), self.status_to, self.sim_time)
        self.count.ticks += 1
        self.count.states[c.state.value] = self.count.states.get(c.state.value, 0) + 1
        self.count.step_max = max(self.count.step_max, time.perf_counter() - start)
        return c

    def run(self, duration: float, engage: bool = True, report=lambda c, n: None) -> Counters:
        """Tick at the washout rate for ``duration`` (engaging first if asked), then park
        and keep ticking until parked.

        Parameters
        ----------
        duration : float
            Time to run before parking (s).
        engage : bool, default True
            Engage at the start.
        report : callable, optional
            ``report(command, counters)``, once a second.

        Returns
        -------
        Counters
            What the node saw.
        """
        dt = self.base.dt
        if engage:
            self.base.engage()
        t0 = time.monotonic()
        k, parking = 0, False
        while True:
            due = t0 + k * dt
            wait = due - time.monotonic()
            if wait > 0:
                time.sleep(wait)
            elif wait < -dt:
                self.count.overruns += 1
            now = time.monotonic() - t0
            if not parking and now >= duration:
                self.base.park()
                parking = True
            c = self.tick(now)
            if k % max(1, int(round(1 / dt))) == 0:
                report(c, self.count)
            if (
                parking
                and c.state in (State.PARKED, State.FAULT)
                and (self.base.path is None or self.base.tau >= self.base.path.T)
            ):
                return self.count
            k += 1
