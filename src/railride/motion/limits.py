"""Limiting every pose command to the envelope (position, velocity, acceleration per DOF)
and to the actuators (stroke, speed) before it leaves, by scaling rather than clipping legs.

Per command, from the last command q_k with velocity v_k, at step dt:

1. **Target** — clamp each DOF to its range, then scale the pose towards neutral (largest
   λ ∈ [0, 1] on a 1/256 grid) until every leg is within its stroke less the margin and
   every joint within its angle limit.
2. **Envelope** — per DOF, the velocity of the step lies in |v| ≤ V, |v − v_k| ≤ A·dt and
   keeps the stopping point inside the range: q_k + v·dt + v|v|/(2A) ∈ [−P, P]. Full
   braking (v_k reduced by A·dt) always satisfies all three, so the set is never empty and
   no later step can be forced out of the range [D, docs/motion.md].
3. **Actuators** — the step velocity is v_brake + μ·(v_env − v_brake), μ ∈ [0, 1] as large
   as possible (1/256 grid) such that the legs keep their stopping distance from the stroke
   ends less the margin and a leg-speed headroom for the next braking step, and the pose
   after the step and its stopping pose keep the legs within the margin and the joints
   within their limits. If even braking breaks the hard stroke, speed or joint limit the
   platform holds its pose and reports a hard stop.

A target that is not finite (NaN, ±inf) is replaced by the last pose — braking — and
reported (`Limited.invalid_target`); `MotionBase` faults on it.

The three steps are one compiled function (numba, cached on disk), `_limit`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from railride.motion import stewart
from railride.motion.platform import Platform

GRID = np.linspace(0.0, 1.0, 17)


@dataclass
class Limited:
    """One limited command and what acted on it.

    Attributes
    ----------
    pose : ndarray, shape (6,)
        The pose sent (m, rad).
    lengths : ndarray, shape (6,)
        Its leg lengths (m).
    envelope_limited : bool
        The range, velocity or acceleration changed the target.
    actuator_limited : bool
        The legs (target scaling or step scaling) changed it.
    hard_stop : bool
        Even braking broke a hard actuator limit: the pose is held.
    invalid_target : bool, default False
        The target was not finite: braking towards the last pose.
    """

    pose: np.ndarray
    lengths: np.ndarray
    envelope_limited: bool  # the range, velocity or acceleration changed the target
    actuator_limited: bool  # the legs (target scaling or step scaling) changed it
    hard_stop: bool  # even braking broke a hard actuator limit: pose held
    invalid_target: bool = False  # the target was not finite: braking towards the last pose


class Limiter:
    """Stateful limiter for one platform (module docstring), at rest at its park pose.

    Parameters
    ----------
    platform : Platform
        Envelope, legs and joints.
    dt : float
        Command step (s).

    Examples
    --------
    From rest, a 0.2 m surge step moves by A·dt² = 0.5 g·(0.01 s)² in the first step:

    >>> import numpy as np
    >>> from railride.motion.platform import load_platform
    >>> limiter = Limiter(load_platform("seed-000"), dt=0.01)
    >>> out = limiter.step([0.2, 0.0, -0.17, 0.0, 0.0, 0.0])
    >>> round(float(out.pose[0]), 6), out.envelope_limited, out.hard_stop
    (0.00049, True, False)
    """

    def __init__(self, platform: Platform, dt: float):
        self.p, self.g, self.dt = platform, platform.geometry, dt
        self.reset(platform.park)
        self.step(platform.park)  # compile, or load from numba's cache, before the first tick
        self.reset(platform.park)

    def reset(self, pose: np.ndarray) -> None:
        """At rest at ``pose``.

        Parameters
        ----------
        pose : ndarray, shape (6,)
            Pose (m, rad).
        """
        self.q = np.array(pose, dtype=float)
        self.v = np.zeros(6)
        self.L = stewart.lengths(self.g, self.q)

    def step(self, target) -> Limited:
        """Limit ``target`` and advance one step; the result is safe to send.

        Parameters
        ----------
        target : array_like, shape (6,)
            Pose asked for, from neutral (m, rad); a non-finite one means braking.

        Returns
        -------
        Limited
            The pose sent, its leg lengths and what acted.
        """
        p = self.p
        self.q, self.v, self.L, env, act, hard, invalid = _limit(
            self.g,
            p.position,
            p.velocity,
            p.acceleration,
            p.leg_speed,
            self.dt,
            self.q,
            self.v,
            self.L,
            np.array(target, dtype=float),
        )  # copied: see Washout.step
        return Limited(self.q.copy(), self.L.copy(), env, act, hard, invalid)


@numba.njit(cache=True)
def _limit(g, P, V, A, leg_speed, dt, q, v, L, target):
    """Steps 1–3 from pose q (m, rad), velocity v and leg lengths L: the next pose, velocity,
    lengths and the flags (envelope limited, actuator limited, hard stop, target not
    finite — then the target is q: braking)."""
    finite = True
    for i in range(6):
        finite = finite and math.isfinite(target[i])
    if not finite:  # no target: brake towards the last pose
        target = q.copy()
    shaped, env, act = _shape(g, P, target)
    brake, wanted, dv = np.empty(6), np.empty(6), np.empty(6)
    for i in range(6):  # step 2, per DOF
        up = _stop_bound(q[i], P[i], A[i], dt)
        down = -_stop_bound(-q[i], P[i], A[i], dt)
        lo = max(-V[i], v[i] - A[i] * dt, down)
        hi = max(min(V[i], v[i] + A[i] * dt, up), lo)
        asked = (shaped[i] - q[i]) / dt
        brake[i] = min(max(v[i] - min(max(v[i], -A[i] * dt), A[i] * dt), lo), hi)
        wanted[i] = min(max(asked, lo), hi)
        dv[i] = wanted[i] - brake[i]
        env = env or abs(wanted[i] - asked) > 1e-12
    J = stewart.pose_jacobian(g, q)  # step 3: |dL/dq| and the leg travel left per step
    headroom = np.empty(6)
    for i in range(6):
        for j in range(6):
            J[i, j] = abs(J[i, j])
        headroom[i] = dt * (leg_speed - dt * _dot(J[i], A))
    if _keeps_clear(wanted, g, q, L, J, A, headroom, dt):
        mu = 1.0
    else:
        mu = _largest(_blend_keeps_clear, (g, q, L, J, A, headroom, dt, brake, dv))
    act = act or mu < 1.0
    hard = False
    if mu < 0.0:  # braking alone, unless even that breaks the stroke or the leg speed
        q0 = _add(q, dt, brake)
        L0 = stewart.lengths(g, q0)
        mu = 0.0
        hard = not stewart.valid_pose(g, q0, 0.0)  # hard stroke ends, joint limits
        for i in range(6):
            hard = hard or abs(L0[i] - L[i]) > leg_speed * dt
    vel = np.zeros(6) if hard else _add(brake, mu, dv)
    q1 = _add(q, dt, vel)
    return q1, vel, stewart.lengths(g, q1), env, act, hard, not finite


@numba.njit(cache=True)
def _shape(g, P, target):
    """Step 1: (target clamped to the ranges and scaled into the valid workspace, whether
    the ranges acted, whether the scaling acted)."""
    clamped = np.empty(6)
    env = False
    for i in range(6):
        clamped[i] = min(max(target[i], -P[i]), P[i])
        env = env or clamped[i] != target[i]
    if stewart.valid_pose(g, clamped, g.margin):
        return clamped, env, False
    return _scale(max(_largest(_scaled_valid, (g, clamped)), 0.0), clamped), env, True


@numba.njit(cache=True)
def _scaled_valid(s, g, pose):
    return stewart.valid_pose(g, _scale(s, pose), g.margin)


@numba.njit(cache=True)
def _stop_bound(q, P, A, dt):
    """Largest v with q + v·dt + v|v|/(2A) ≤ P (the stopping point inside +P)."""
    room = P - q
    if room >= 0:
        return A * (-dt + math.sqrt(dt * dt + 2 * room / A))
    return A * (dt - math.sqrt(dt * dt + 2 * -room / A))


@numba.njit(cache=True)
def _keeps_clear(vel, g, q, L, J, A, headroom, dt):
    """Step 3's test of a step velocity: after the step every leg can still stop (stopping
    distance Σ|J|·v²/2A) inside its stroke less the margin and moves by at most
    ``headroom`` from L, and the pose after the step and the stopping pose (each DOF
    braked at A: q + v|v|/2A) are valid (legs within the margin, joints within limits)."""
    q1 = _add(q, dt, vel)
    L1 = stewart.lengths(g, q1)
    braking, stop_pose = np.empty(6), np.empty(6)  # per DOF
    for j in range(6):
        braking[j] = vel[j] * vel[j] / (2 * A[j])
        stop_pose[j] = q1[j] + (braking[j] if vel[j] >= 0 else -braking[j])
    for i in range(6):
        stop = _dot(J[i], braking)
        if not (
            L1[i] - stop >= g.min_length + g.margin
            and L1[i] + stop <= g.max_length - g.margin
            and abs(L1[i] - L[i]) <= headroom[i]
        ):
            return False
    return stewart.valid_pose(g, q1, g.margin) and stewart.valid_pose(g, stop_pose, g.margin)


@numba.njit(cache=True)
def _blend_keeps_clear(mu, g, q, L, J, A, headroom, dt, brake, dv):
    return _keeps_clear(_add(brake, mu, dv), g, q, L, J, A, headroom, dt)


# inlined: a compiled function passed as a value would keep the caller out of numba's cache
@numba.njit(cache=True, inline="always")
def _largest(ok, args):
    """Largest s on [0, 1] (a 1/16 grid, then 1/256 inside the first failing interval) with
    ok(s, *args) true there and at every grid point below; −1 if ok(0) is false."""
    if not ok(GRID[0], *args):
        return -1.0
    for i in range(1, GRID.size):
        if not ok(GRID[i], *args):
            lo = GRID[i - 1]
            for j in range(1, GRID.size - 1):
                if not ok(lo + GRID[j] / 16.0, *args):
                    return lo + GRID[j - 1] / 16.0
            return lo + GRID[-2] / 16.0
    return 1.0


@numba.njit(cache=True)
def _dot(a, b):
    """a·b."""
    s = 0.0
    for i in range(a.size):
        s += a[i] * b[i]
    return s


@numba.njit(cache=True)
def _add(x, a, y):
    """x + a·y."""
    out = np.empty(x.size)
    for i in range(x.size):
        out[i] = x[i] + a * y[i]
    return out


@numba.njit(cache=True)
def _scale(a, x):
    """a·x."""
    out = np.empty(x.size)
    for i in range(x.size):
        out[i] = a * x[i]
    return out


def usage(platform: Platform, pose: np.ndarray, lengths: np.ndarray) -> tuple[np.ndarray, float]:
    """How much of the envelope and of the legs' travel a pose uses.

    Parameters
    ----------
    platform : Platform
        Ranges and leg limits.
    pose : ndarray, shape (6,)
        Pose (m, rad).
    lengths : ndarray, shape (6,)
        Its leg lengths (m).

    Returns
    -------
    envelope : ndarray, shape (6,)
        |pose| / range per DOF (-).
    travel : float
        The largest leg travel from neutral over the travel available towards that end
        (0 at neutral, 1 at an end stop).

    Examples
    --------
    >>> import numpy as np
    >>> from railride.motion.platform import load_platform
    >>> platform = load_platform("seed-000")
    >>> envelope, travel = usage(platform, np.array([0.1, 0, 0, 0, 0, 0]),
    ...                          np.full(6, platform.home_length))
    >>> envelope.tolist(), travel
    ([0.5, 0.0, 0.0, 0.0, 0.0, 0.0], 0.0)
    """
    g, L0 = platform.geometry, platform.home_length
    travel = max(
        (L - L0) / (g.max_length - L0) if L >= L0 else (L0 - L) / (L0 - g.min_length)
        for L in lengths.tolist()
    )
    return np.abs(pose) / platform.position, travel
