"""The motion base as one object: washout → limiter → command, under an engage / run /
park state machine (docs/motion.md).

    PARKED --engage--> ENGAGING --at neutral--> RUNNING --no input for 100 ms--> STALE
    STALE --at neutral and fresh input--> RUNNING (washout restarted from zero)
    ENGAGING, RUNNING, STALE --park--> PARKING --at park--> PARKED
    any --NaN or absurd input, a non-finite pose target--> FAULT (moves to park; engage
        again once there)

Engage, park, fault and the stale wash-out follow a quintic from the current pose and
velocity (the acceleration steps once at the switch, within the envelope's limit) to the
goal at rest, with the shortest duration (within 1 %)
that keeps jerk, velocity and acceleration per DOF within the limits. Every command,
whatever the state, goes through `railride.motion.limits.Limiter`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import Enum

import numpy as np

from railride.motion.limits import Limiter, usage
from railride.motion.platform import GRAVITY, Platform
from railride.motion.washout import E_Z, Washout, WashoutFile


class State(str, Enum):
    """The motion base's states (module docstring)."""

    PARKED = "parked"
    ENGAGING = "engaging"
    RUNNING = "running"
    STALE = "stale"
    PARKING = "parking"
    FAULT = "fault"


@dataclass
class Command:
    """What leaves the motion base at one tick.

    Attributes
    ----------
    t : float
        Time of the tick (s).
    pose : ndarray, shape (6,)
        Pose from neutral (m, rad), package axes.
    lengths : ndarray, shape (6,)
        Leg lengths (m).
    state : State
        The state machine's state.
    envelope : ndarray, shape (6,)
        |pose| / range per DOF (-).
    actuator_usage : float
        Largest leg travel over the travel available (-).
    envelope_limited, actuator_limited, hard_stop : bool, default False
        What the limiter did (`railride.motion.limits.Limited`).
    stale : bool, default False
        No fresh vehicle state: washing out to neutral.
    washing_out : bool, default False
        Moving on a quintic (stale, parking or fault).
    reason : str, default ""
        Why the base is parking or faulted.
    """

    t: float  # s
    pose: np.ndarray  # (6,) m, rad from neutral, package axes
    lengths: np.ndarray  # (6,) m
    state: State
    envelope: np.ndarray  # (6,) |pose| / range
    actuator_usage: float  # largest leg travel / travel available
    envelope_limited: bool = False
    actuator_limited: bool = False
    stale: bool = False
    washing_out: bool = False
    hard_stop: bool = False
    reason: str = ""


@dataclass
class Quintic:
    """Rest-to-goal quintic per DOF: q(τ) = Σ c_n τⁿ, τ ∈ [0, T] (`quintic`).

    Attributes
    ----------
    c : ndarray, shape (6, 6)
        Coefficients c_n (rows n = 0…5) per DOF (columns), m/sⁿ or rad/sⁿ.
    T : float
        Duration (s); ``at(τ)`` holds the goal after it.
    """

    c: np.ndarray  # (6 coefficients, 6 DOF)
    T: float

    def at(self, tau: float) -> np.ndarray:
        """The pose at time ``tau`` along the path.

        Parameters
        ----------
        tau : float
            Time from the start (s), clamped to [0, T].

        Returns
        -------
        ndarray, shape (6,)
            Pose (m, rad).
        """
        tau = min(max(tau, 0.0), self.T)
        return self.c.T @ tau ** np.arange(6)


def _coefficients(q0, v0, a0, q1, T) -> np.ndarray:
    h = q1 - q0
    return np.array(
        [
            q0,
            v0,
            a0 / 2,
            (20 * h - 12 * v0 * T - 3 * a0 * T * T) / (2 * T**3),
            (-30 * h + 16 * v0 * T + 3 * a0 * T * T) / (2 * T**4),
            (12 * h - 6 * v0 * T - a0 * T * T) / (2 * T**5),
        ]
    )


def _fits(c: np.ndarray, T: float, jerk: np.ndarray, vel: np.ndarray, acc: np.ndarray) -> bool:
    tau = np.linspace(0.0, T, 65)
    powers = tau[:, None] ** np.arange(6)
    n = np.arange(6)
    v = (powers[:, :5] * n[1:]) @ c[1:]
    a = (powers[:, :4] * (n[2:] * n[1:-1])) @ c[2:]
    j = (powers[:, :3] * (n[3:] * n[2:-1] * n[1:-2])) @ c[3:]
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(c[5] != 0, -24 * c[4] / (120 * c[5]), 0.0)
    vertex = np.clip(vertex, 0.0, T)
    j_vertex = 6 * c[3] + 24 * c[4] * vertex + 60 * c[5] * vertex**2
    return bool(
        (np.abs(j) <= jerk).all()
        and (np.abs(j_vertex) <= jerk).all()
        and (np.abs(v) <= vel).all()
        and (np.abs(a) <= acc).all()
    )


def quintic(q0, v0, a0, q1, jerk, vel, acc) -> Quintic:
    """The shortest (to 1 %) quintic from (q0, v0, a0) to q1 at rest within the limits.

    The velocity limit is widened to |v0| if the start is faster; the limiter still bounds
    every command.

    Parameters
    ----------
    q0, v0, a0 : ndarray, shape (6,)
        Start pose (m, rad), velocity and acceleration.
    q1 : ndarray, shape (6,)
        Goal pose, reached at rest.
    jerk, vel, acc : ndarray, shape (6,)
        Jerk, velocity and acceleration limits per DOF (m/s³, m/s, m/s² or rad units).

    Returns
    -------
    Quintic
        The trajectory.

    Raises
    ------
    ValueError
        No quintic of 600 s or less within the limits.

    Examples
    --------
    Rest to rest over h = 0.1 m, the jerk limit 1 m/s³ binding: the peak jerk of the quintic
    is 60 h/T³, so T ≥ 6^(1/3) = 1.817 s.

    >>> import numpy as np
    >>> rest, goal = np.zeros(6), np.array([0.0, 0.0, 0.1, 0.0, 0.0, 0.0])
    >>> path = quintic(rest, rest, rest, goal, np.ones(6), np.full(6, 10.0), np.full(6, 10.0))
    >>> path.T, float(path.at(path.T / 2)[2]), float(path.at(path.T).round(12)[2])
    (1.828125, 0.05, 0.1)
    """
    vel = np.maximum(vel, np.abs(v0))
    T = 0.25
    while not _fits(_coefficients(q0, v0, a0, q1, T), T, jerk, vel, acc):
        T *= 2.0
        if T > 600.0:
            raise ValueError("no quintic within the limits")
    lo, hi = T / 2, T
    while hi - lo > 0.01 * hi:
        mid = (lo + hi) / 2
        lo, hi = (
            (lo, mid)
            if _fits(_coefficients(q0, v0, a0, q1, mid), mid, jerk, vel, acc)
            else (mid, hi)
        )
    return Quintic(_coefficients(q0, v0, a0, q1, hi), hi)


@dataclass
class MotionBase:
    """Platform + washout + limiter + state machine; `feed` inputs, `step` at every tick.

    Parameters
    ----------
    platform : Platform
        The motion base.
    spec : WashoutFile
        The washout; its rate is the tick rate.
    state : State, default State.PARKED
        The starting state.
    reason : str, default ""
        Why it is in that state.

    Examples
    --------
    >>> from railride.motion.platform import load_platform
    >>> from railride.motion.washout import load_washout
    >>> base = MotionBase(load_platform("seed-000"), load_washout("train")[0])
    >>> base.engage()
    >>> command = base.step(0.0)
    >>> command.state.value, base.refusal([0.0, 0.0, GRAVITY], [0.0, 0.0, float("nan")])
    ('engaging', 'non-finite or malformed vehicle state')
    """

    platform: Platform
    spec: WashoutFile
    state: State = State.PARKED
    reason: str = ""
    washout: Washout = field(init=False)
    limiter: Limiter = field(init=False)

    def __post_init__(self):
        self.washout = Washout(self.spec)
        self.dt = self.washout.dt
        self.limiter = Limiter(self.platform, self.dt)
        s = self.spec.safety
        self.jerk = np.array([s.jerk_m_s3] * 3 + [math.radians(s.jerk_deg_s3)] * 3)
        self.max_f = self.spec.input.max_specific_force_m_s2
        self.max_w = math.radians(self.spec.input.max_angular_rate_deg_s)
        self.last_input = -math.inf
        self.f, self.omega = GRAVITY * E_Z, np.zeros(3)
        self.path: Quintic | None = None
        self.tau = 0.0

    def refusal(self, f, omega) -> str:
        """Why a vehicle state is unusable ("" if it is not): NaN, infinite or malformed, or
        beyond the input limits (|f − g| or |ω|).

        Parameters
        ----------
        f : array_like, shape (3,)
            Specific force at the seat (m/s²).
        omega : array_like, shape (3,)
            Angular rate (rad/s).

        Returns
        -------
        str
            The reason, or "".
        """
        f, omega = np.asarray(f, dtype=float), np.asarray(omega, dtype=float)
        if (
            f.shape != (3,)
            or omega.shape != (3,)
            or not all(map(math.isfinite, f.tolist() + omega.tolist()))
        ):
            return "non-finite or malformed vehicle state"
        fx, fy, fz = f.tolist()
        deviation, rate = math.hypot(fx, fy, fz - GRAVITY), max(map(abs, omega.tolist()))
        if deviation > self.max_f:
            return f"specific force deviates {deviation:.3g} m/s² from g"
        if rate > self.max_w:
            return f"angular rate {math.degrees(rate):.3g} °/s"
        return ""

    def feed(self, t: float, f, omega) -> bool:
        """A vehicle state at the driver's seat. NaN, infinite or absurd values (`refusal`)
        are refused and park the platform. (The real-time node checks `refusal` first and
        does not feed those.)

        Parameters
        ----------
        t : float
            Time (s).
        f : array_like, shape (3,)
            Specific force (m/s²).
        omega : array_like, shape (3,)
            Angular rate (rad/s).

        Returns
        -------
        bool
            False when refused (the base faults).
        """
        bad = self.refusal(f, omega)
        if bad:
            self.fault(f"absurd input: {bad}")
            return False
        self.f, self.omega, self.last_input = np.asarray(f, float), np.asarray(omega, float), t
        return True

    def engage(self) -> None:
        """From PARKED (or a FAULT that has reached park): move to neutral, then cue."""
        if self.state in (State.PARKED, State.FAULT) and (
            self.path is None or self.tau >= self.path.T
        ):
            self._go(State.ENGAGING, np.zeros(6), "")

    def park(self) -> None:
        """Move to the park pose and stay there."""
        if self.state in (State.ENGAGING, State.RUNNING, State.STALE):
            self._go(State.PARKING, self.platform.park, "park requested")

    def fault(self, reason: str) -> None:
        """Refuse further cueing and park (latched until `engage` at park).

        Parameters
        ----------
        reason : str
            Why; reported with the commands.
        """
        if self.state != State.FAULT:
            self._go(State.FAULT, self.platform.park, reason)

    def _go(self, state: State, goal: np.ndarray, reason: str) -> None:
        lim = self.limiter  # from pose and velocity; the acceleration steps once here
        self.path = quintic(
            lim.q,
            lim.v,
            np.zeros(6),
            goal,
            self.jerk,
            self.platform.velocity,
            self.platform.acceleration,
        )
        self.tau, self.state, self.reason = 0.0, state, reason

    def step(self, t: float) -> Command:
        """The command for the tick at time ``t``.

        Parameters
        ----------
        t : float
            Time (s).

        Returns
        -------
        Command
            Pose, legs, state and flags.
        """
        fresh = t - self.last_input <= self.spec.safety.stale_timeout_s
        done = self.path is not None and self.tau >= self.path.T
        if self.state == State.ENGAGING and done:
            self.state, self.path = State.RUNNING, None
            self.washout.reset()
        if self.state == State.RUNNING and not fresh:
            self._go(
                State.STALE,
                np.zeros(6),
                f"no vehicle state for {1e3 * self.spec.safety.stale_timeout_s:.0f} ms",
            )
        elif self.state == State.STALE and done and fresh:
            self.state, self.path, self.reason = State.RUNNING, None, ""
            self.washout.reset()
        elif self.state == State.PARKING and done:
            self.state = State.PARKED
        if self.state == State.RUNNING:
            target = self.washout.step(self.f, self.omega).pose
        elif self.path is not None:
            self.tau += self.dt
            target = self.path.at(self.tau)
        else:
            target = self.limiter.q
        out = self.limiter.step(target)
        if out.invalid_target and self.state != State.FAULT:
            self.fault("the pose target is not finite")
        elif out.hard_stop and self.state != State.FAULT:
            self.fault("an actuator limit would be broken even when braking")
        env, act = usage(self.platform, out.pose, out.lengths)
        moving = self.state in (State.STALE, State.PARKING, State.FAULT)
        return Command(
            t,
            out.pose,
            out.lengths,
            self.state,
            env,
            act,
            out.envelope_limited,
            out.actuator_limited,
            self.state == State.STALE,
            moving,
            out.hard_stop,
            self.reason,
        )
