"""The tilt actuator: a position servo that rolls a bogie's bolster (tilt-and-motion.md §1.5).

Per bolster, at a fixed step dt:

    reference r: the command clamped to ±θ_max, then moved at most θ̇_max·dt per step;
    servo:       θ̈ = ω_a²·(r − θ) − 2ζ_a·ω_a·θ̇   (exact over the step, r held);
    torque:      the bolster stalls (θ̇ = 0, θ held) while the torque the suspension
                 loads it with, |M|, is at the limit and the motion would raise it;
    end stop:    a rigid, fully inelastic mechanical stop at ±θ_max (the limit of a stiff,
                 critically damped spring-damper beyond the stroke): a step that would
                 carry θ past it ends on the stop with no outward rate. The servo
                 overshoots a clamped reference (a step by exp(−πζ/√(1−ζ²)) = 4.6 % at ζ_a = 0.7), so the
                 clamp alone lets θ pass θ_max; the stop holds |θ| ≤ θ_max exactly.

It returns the angle θ (rad) and rate θ̇ (rad/s) at the next instant, which the plant
takes as the prescribed bolster inputs "w:bolster_<j>", "wdot:bolster_<j>". It counts
the steps on which each limit acted (angle: the reference clamped or a bolster on its
stop), for the results.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from railride.jit import njit


@dataclass(frozen=True)
class ServoSpec:
    """The tilt servo's dynamics and limits (module docstring).

    Attributes
    ----------
    bandwidth_hz : float
        Natural frequency f_a = ω_a/2π of the position loop (Hz).
    damping_ratio : float
        Its damping ratio ζ_a (-).
    max_angle : float
        Angle limit θ_max (rad, ±): reference clamp and end stop.
    max_rate : float
        Rate limit of the reference θ̇_max (rad/s).
    max_torque : float
        Torque limit (N·m): the bolster stalls against a load at it.
    """

    bandwidth_hz: float
    damping_ratio: float
    max_angle: float
    max_rate: float
    max_torque: float


class TiltServo:
    """``n`` identical bolster servos stepped together (module docstring).

    ``angle``, ``rate`` (arrays of n, rad and rad/s) hold the state, ``hits`` the steps on
    which each limit acted; the arithmetic is `servo_step`, which compiled loops call
    directly.

    Parameters
    ----------
    spec : ServoSpec
        Dynamics and limits.
    n : int
        Number of bolsters.
    dt : float
        Step (s).

    Examples
    --------
    A command of 0.2 rad beyond the 0.14 rad limit: the reference ramps at 0.1 rad/s
    (140 steps of 1 mrad, 139 of them rate-limited) and the bolsters settle on the limit.

    >>> servo = TiltServo(ServoSpec(2.0, 0.7, 0.14, 0.1, 1e5), n=2, dt=0.01)
    >>> for _ in range(500):
    ...     angle, rate = servo.step(0.2, [0.0, 0.0])
    >>> angle.round(6).tolist(), rate.round(9).tolist(), servo.hits
    ([0.14, 0.14], [0.0, 0.0], {'angle': 500, 'rate': 139, 'torque': 0})
    """

    def __init__(self, spec: ServoSpec, n: int, dt: float):
        self.spec, self.n, self.dt = spec, n, dt
        w, z = 2 * math.pi * spec.bandwidth_hz, spec.damping_ratio
        F = np.zeros((3, 3))
        F[0, 1], F[1, 0], F[1, 1], F[1, 2] = 1.0, -w * w, -2 * z * w, w * w
        E = expm(F * dt)
        # a00, a01, b0, a10, a11, b1 of the exact step, then the limits
        self.params = np.array(
            [
                E[0, 0],
                E[0, 1],
                E[0, 2],
                E[1, 0],
                E[1, 1],
                E[1, 2],
                spec.max_angle,
                spec.max_rate * dt,
                spec.max_torque,
            ]
        )
        self.reset()

    def reset(self) -> None:
        """Bolsters level and at rest; limit counters cleared."""
        self.state = np.zeros((3, self.n))  # angle, rate, rate-limited reference
        self.counts = np.zeros(3, dtype=np.int64)  # steps with the angle, rate, torque limit

    @property
    def angle(self) -> np.ndarray:
        return self.state[0]

    @property
    def rate(self) -> np.ndarray:
        return self.state[1]

    @property
    def hits(self) -> dict[str, int]:
        return dict(zip(("angle", "rate", "torque"), (int(c) for c in self.counts), strict=True))

    def step(self, command: float, torques) -> tuple[np.ndarray, np.ndarray]:
        """Advance one step with the tilt command and the latest bolster loads.

        Parameters
        ----------
        command : float
            Tilt command (rad).
        torques : array_like, shape (n,)
            Loads on the bolsters (N·m).

        Returns
        -------
        angle : ndarray, shape (n,)
            Bolster angles (rad) at the next instant.
        rate : ndarray, shape (n,)
            Their rates (rad/s).
        """
        servo_step(
            self.params, self.state, self.counts, float(command), np.asarray(torques, dtype=float)
        )
        return self.angle, self.rate


@njit(cache=True)
def servo_step(
    params: np.ndarray, state: np.ndarray, counts: np.ndarray, command: float, torques: np.ndarray
) -> None:
    """One step of every servo in place (module docstring); compiled.

    Parameters
    ----------
    params : ndarray, shape (9,)
        `TiltServo.params`: the exact step's a00, a01, b0, a10, a11, b1, then θ_max (rad),
        θ̇_max·dt (rad) and the torque limit (N·m).
    state : ndarray, shape (3, n)
        Angle (rad), rate (rad/s) and rate-limited reference (rad) per bolster; updated.
    counts : ndarray of int64, shape (3,)
        Steps on which the angle, rate and torque limits acted; incremented.
    command : float
        Tilt command (rad).
    torques : ndarray, shape (n,)
        The loads on the bolsters (N·m).
    """
    a00, a01, b0, a10, a11, b1, max_angle, max_step, max_torque = params
    target = command
    angle_hit = abs(target) > max_angle
    if angle_hit:
        target = math.copysign(max_angle, target)
    rate_hit = torque_hit = False
    for j in range(state.shape[1]):
        r = state[2, j]
        if abs(target - r) > max_step:
            r += math.copysign(max_step, target - r)
            rate_hit = True
        else:
            r = target
        state[2, j] = r
        th, om = state[0, j], state[1, j]
        th_new = a00 * th + a01 * om + b0 * r
        om_new = a10 * th + a11 * om + b1 * r
        load = torques[j]
        if abs(load) >= max_torque and (th_new - th) * load < 0.0:
            th_new, om_new = th, 0.0
            torque_hit = True
        if abs(th_new) > max_angle:  # on the end stop
            th_new = math.copysign(max_angle, th_new)
            if om_new * th_new > 0.0:
                om_new = 0.0
            angle_hit = True
        state[0, j], state[1, j] = th_new, om_new
    counts[0] += angle_hit
    counts[1] += rate_hit
    counts[2] += torque_hit
