"""The gateway's picture of the simulation, built from protocol packets alone: the plot
samples pushed to the browsers, the ride values, and the health of every subsystem.

`Monitor.packet` takes each accepted `railride.realtime.link.Packet`; `Monitor.sample`,
called after each drain of the socket, gives a plot sample when one is due: at most one
per `SAMPLE_PERIOD` of wall time, of the newest vehicle state received (the last of the
drain, so that what the browser shows is never older than it must be; the states in
between feed the ride values but are not forwarded). `status` sums
up each subsystem for the status panel. Units SI; ``tw`` is the sim's send time as Unix
epoch milliseconds (the sender's CLOCK_MONOTONIC moved to the wall clock of this host,
valid when the dynamics server runs on the same host), for the display-delay figure.
"""

from __future__ import annotations

import collections
import math
import time

from railride.gui.ride import RunningComfort, TransitionComfort
from railride.model.assembly import GRAVITY
from railride.realtime.protocol import (
    MotionFlag,
    MotionState,
    MsgType,
    RunState,
    Subsystem,
    VehicleFlag,
)

SAMPLE_PERIOD = 0.02  # s of wall time between plot samples (50 Hz)
HISTORY_S = 60.0  # s of samples kept for a browser that connects
ALIVE_S = 2.0  # s: a subsystem not heard for longer is shown as silent
RATE_WINDOW = 2.0  # s over which message rates are measured
MONO_TO_EPOCH_NS = time.time_ns() - time.monotonic_ns()


def _r(value: float, digits: int = 6) -> float:
    return round(float(value), digits)


def _flag_names(enum, bits: int) -> list[str]:
    return [f.name for f in enum if bits & f]


class Rates:
    """Messages per second by key, over the last `RATE_WINDOW` s."""

    def __init__(self):
        self._times: dict[str, collections.deque] = {}

    def hit(self, key: str, now: float) -> None:
        """Count one message of ``key`` received at ``now``.

        Parameters
        ----------
        key : str
            What arrived (``state``, ``preview``).
        now : float
            Monotonic time (s).
        """
        self._times.setdefault(key, collections.deque()).append(now)

    def rate(self, key: str, now: float) -> float:
        """The rate of ``key`` over the last `RATE_WINDOW` s before ``now``.

        Parameters
        ----------
        key : str
            What arrived.
        now : float
            Monotonic time (s).

        Returns
        -------
        float
            Messages per second.
        """
        q = self._times.get(key)
        if not q:
            return 0.0
        while q and q[0] < now - RATE_WINDOW:
            q.popleft()
        return len(q) / RATE_WINDOW


class Losses:
    """Packets missing by sequence number, per message type (per sender session)."""

    def __init__(self):
        self._last: dict[tuple, int] = {}
        self.lost: dict[str, int] = collections.Counter()

    def see(self, header) -> None:
        """Count the packets missing before ``header``'s sequence number (a duplicate or one out
        of order counts none).

        Parameters
        ----------
        header : railride.realtime.protocol.Header
            The packet's header: type, session, sequence number.
        """
        key = (header.type, header.session)
        last = self._last.get(key)
        if last is not None:
            gap = (header.seq - last) & 0xFFFFFFFF
            if 1 < gap < 1 << 31:
                self.lost[header.type.name] += gap - 1
        self._last[key] = header.seq


class Monitor:
    """Plot samples, ride values and subsystem health from the packets received.

    ``compensation`` (0–1) is the ratio the operator asked for, ``floor_gain`` the
    vehicle's quasi-static floor value per unit track-plane acceleration (1 + s_r): the
    two quasi-static references of the lateral-acceleration plot.

    Parameters
    ----------
    line : dict
        The line as `railride.gui.geometry.line_payload` gives it (its ``transitions``
        and ``start_km``).
    floor_gain : float
        Quasi-static floor gain (dimensionless).
    compensation : float
        Tilt compensation (0 … 1).
    """

    def __init__(self, line: dict, floor_gain: float, compensation: float):
        self.line, self.floor_gain, self.compensation = line, floor_gain, compensation
        self.history: collections.deque = collections.deque(maxlen=int(HISTORY_S / SAMPLE_PERIOD))
        self.comfort = RunningComfort()
        self.transitions = TransitionComfort(line["transitions"], line["start_km"])
        self.rates, self.losses = Rates(), Losses()
        self.heard: dict[str, float] = {}  # subsystem → monotonic s last heard
        self.status_msgs: dict[Subsystem, tuple] = {}  # → (message, steps rate, now)
        self.motion = None
        self.latest: dict | None = None
        self.preview = None
        self.session: int | None = None
        self.new_results: list[dict] = []
        self.run_state: RunState | None = None  # the dynamics server's, from VEHICLE_STATE
        self.resets = 0  # the dynamics restarted or its run was reset
        self._last_sample = -math.inf
        self._last_t = None
        self._newest: tuple | None = None  # (header, message): the newest state not sampled

    # ---- input ---------------------------------------------------------------------
    def packet(self, packet, now: float) -> None:
        """Take one packet received at ``now`` (monotonic s).

        Parameters
        ----------
        packet : railride.realtime.link.Packet
            The packet (header and decoded message).
        now : float
            Monotonic time (s) it arrived.
        """
        h, m = packet.header, packet.message
        self.losses.see(h)
        if h.type is MsgType.VEHICLE_STATE:
            self.rates.hit("state", now)
            self.heard["dynamics"] = now
            self._state(h, m)
        elif h.type is MsgType.TRACK_PREVIEW:
            self.rates.hit("preview", now)
            self.preview = m
        elif h.type is MsgType.TILT_COMMAND:
            self.rates.hit("tilt_command", now)
            self.heard["tcu"] = now
        elif h.type is MsgType.MOTION_STATUS:
            self.rates.hit("motion_status", now)
            self.heard["motion"] = now
            self.motion = m
        elif h.type is MsgType.MOTION_COMMAND:
            self.rates.hit("motion_command", now)
        elif h.type is MsgType.SUBSYSTEM_STATUS:
            self._subsystem(m, now)

    def _subsystem(self, m, now: float) -> None:
        name = Subsystem(m.subsystem).name.lower()
        self.heard[name] = now
        previous = self.status_msgs.get(m.subsystem)
        rate = None
        if previous is not None and m.uptime > previous[0].uptime:
            rate = (m.steps - previous[0].steps) / (m.uptime - previous[0].uptime)
        self.status_msgs[m.subsystem] = (
            m,
            rate if rate is not None and rate >= 0 else (previous[1] if previous else None),
            now,
        )

    def alive(self, name: str, now: float) -> bool:
        """True when subsystem ``name`` was heard within `ALIVE_S` of ``now`` (monotonic s).

        Parameters
        ----------
        name : str
            ``dynamics``, ``tcu`` or ``motion``.
        now : float
            Monotonic time (s).

        Returns
        -------
        bool
            Whether it was heard.
        """
        t = self.heard.get(name)
        return t is not None and now - t <= ALIVE_S

    def _state(self, h, m) -> None:
        self.run_state = RunState(m.run_state)
        if h.session != self.session or (
            self._last_t is not None and h.sim_time < self._last_t - 1e-9
        ):
            self._restart(h.session)
        elif self._last_t is not None and h.sim_time <= self._last_t:
            return  # paused: the same instant again
        self._last_t = h.sim_time
        self.comfort.add(h.sim_time, m.body_ay, m.body_az)  # floor, car centre, y left, z up
        self.transitions.add(h.sim_time, m.s, m.body_ay, m.seat_rate[0])
        self.new_results.extend(self.transitions.check(m.s))
        self._newest = (h, m)

    def sample(self, now: float) -> dict | None:
        """The plot sample of the newest state received, if one is due at ``now``
        (monotonic s) and a state came since the last sample; else None.

        Parameters
        ----------
        now : float
            Monotonic time (s).

        Returns
        -------
        dict or None
            The sample, keyed as `railride.gui.export.SAMPLE_COLUMNS` (SI units) plus the
            send time ``tw`` (Unix ms), bogie angles and flags.
        """
        if self._newest is None or now - self._last_sample < SAMPLE_PERIOD:
            return None
        self._last_sample = now
        (h, m), self._newest = self._newest, None
        ay = m.body_ay
        vertical = bool(m.flags & VehicleFlag.VERTICAL)  # else no vertical motion to rate
        cc_y, cc_z = self.comfort.value()
        c = self.compensation
        limit = self.preview.speed_limit[0] if self.preview is not None else None
        sample = {
            "t": _r(h.sim_time, 4),
            "tw": (h.t_send_ns + MONO_TO_EPOCH_NS) / 1e6,
            "s": _r(m.s, 3),
            "km": _r(m.km, 5),
            "v": _r(m.speed, 4),
            "a": _r(m.accel, 4),
            "k": _r(m.curvature, 7),
            "cant": _r(m.cant_angle, 6),
            "at": _r(m.track_accel, 4),
            "ay": _r(ay, 4),
            "aq0": _r(self.floor_gain * m.track_accel, 4),
            "aq1": _r((1.0 - c) * m.track_accel, 4),
            "roll": _r(m.car_body[1], 6),
            "bolster": _r(0.5 * (m.bolster[0] + m.bolster[1]), 6),
            "ideal": _r(-math.atan(c * m.track_accel / GRAVITY), 6),
            "rr": _r(m.seat_rate[0], 6),
            "cy": None if cc_y is None else _r(cc_y, 4),
            "cz": None if cc_z is None or not vertical else _r(cc_z, 4),
            "body": [_r(v) for v in m.car_body],
            "b1": _r(m.bogie_1[1]),
            "b2": _r(m.bogie_2[1]),
            "limit": None if limit is None else _r(limit, 3),
            "flags": m.flags,
        }
        self.latest = sample
        self.history.append(sample)
        return sample

    def _restart(self, session: int) -> None:
        """A new dynamics session or a reset run: forget the old run's samples."""
        self.session = session
        self.history.clear()
        self.comfort.reset()
        self.transitions.reset()
        self.preview = None
        self._last_t = None
        self._newest = None
        self.resets += 1

    # ---- output --------------------------------------------------------------------
    def status(self, now: float, gateway: dict, views: list[dict]) -> dict:
        """Every subsystem's health for the status panel (JSON-ready).

        Parameters
        ----------
        now : float
            Monotonic time (s).
        gateway : dict
            The gateway's own counters (`railride.gui.gateway_views.GatewayViews.gateway_status`).
        views : list of dict
            Per 3D view its ``fps``, ``scale``, ``delay_ms`` and ``skipped`` frames.

        Returns
        -------
        dict
            ``dynamics``, ``tcu``, ``motion``, ``gui`` (``gateway``) and ``visual`` (the
            ``views``) entries: heard or not, rates (Hz), losses, the nodes' own status.
        """

        def alive(name):
            return self.alive(name, now)

        def node(subsystem):
            entry = self.status_msgs.get(subsystem)
            if entry is None:
                return {}
            m, rate, _t = entry
            return {
                "state": RunState(m.state).name,
                "uptime": _r(m.uptime, 1),
                "steps": m.steps,
                "loop_hz": None if rate is None else _r(rate, 1),
                "overruns": m.overruns,
                "events": m.events,
                "step_max_ms": _r(1e3 * m.step_max, 3),
                "lateness_max_ms": _r(1e3 * m.lateness_max, 3),
                "received": m.received,
                "dropped": m.dropped,
                "lost": m.lost,
            }

        flags = self.latest["flags"] if self.latest else 0
        lost = self.losses.lost
        dynamics = {
            "alive": alive("dynamics"),
            **node(Subsystem.DYNAMICS),
            "state_hz": _r(self.rates.rate("state", now), 1),
            "preview_hz": _r(self.rates.rate("preview", now), 1),
            "state_lost": lost.get("VEHICLE_STATE", 0),
            "flags": _flag_names(VehicleFlag, flags),
        }
        tcu = {
            "alive": alive("tcu"),
            **node(Subsystem.TCU),
            "command_hz": _r(self.rates.rate("tilt_command", now), 1),
            "command_lost": lost.get("TILT_COMMAND", 0),
            "mode": "external" if flags & VehicleFlag.TCU_EXTERNAL else "internal",
            "timeout": bool(flags & VehicleFlag.TCU_TIMEOUT),
            "timeouts": dynamics.get("events", 0),
        }
        motion = {
            "alive": alive("motion"),
            "status_hz": _r(self.rates.rate("motion_status", now), 1),
            "status_lost": lost.get("MOTION_STATUS", 0),
        }
        if self.motion is not None:
            mo = self.motion
            motion.update(
                state=MotionState(mo.state).name,
                flags=_flag_names(MotionFlag, mo.flags),
                envelope=[_r(v, 4) for v in mo.envelope],
                actuator_usage=_r(mo.actuator_usage, 4),
                lengths=[_r(v, 5) for v in mo.lengths],
            )
        return {
            "dynamics": dynamics,
            "tcu": tcu,
            "motion": motion,
            "gui": gateway,
            "visual": {"alive": bool(views), "views": views},
        }
