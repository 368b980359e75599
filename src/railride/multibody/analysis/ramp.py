"""Nonlinear critical speed by a speed ramp-down on straight track.

The vehicle runs at a speed above the linear critical speed from a disturbed state (the
leading wheelset displaced by ``disturbance``) until it hunts on its limit cycle, then
slows down at a constant rate. The limit-cycle amplitude (the largest lateral excursion of
any wheelset in each window) follows the stable branch of the bifurcation diagram down to
the nonlinear critical speed, where the cycle vanishes: the lowest speed at which the
amplitude is still at least ``threshold``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railride.multibody.dynamics.step import choose_step
from railride.multibody.dynamics.system import Dynamics

WINDOW = 0.5  # s: one amplitude per window (a few hunting cycles at 2–8 Hz)


@dataclass(frozen=True)
class Ramp:
    """Amplitude (m) against speed (m/s) along the ramp, and the speed where it ends.

    Attributes
    ----------
    speeds : ndarray, shape (m,)
        Mean speed of each window (m/s), decreasing.
    amplitudes : ndarray, shape (m,)
        Largest wheelset lateral excursion in each window (m).
    critical_speed : float
        Nonlinear critical speed (m/s), NaN if the cycle never formed or never vanished.
    threshold : float
        Amplitude (m) that counts as hunting.
    deceleration : float
        Rate of the ramp (m/s²).
    step : float
        Integration step (s).
    """

    speeds: np.ndarray
    amplitudes: np.ndarray
    critical_speed: float  # m/s, NaN if the cycle never formed or never vanished
    threshold: float  # m
    deceleration: float  # m/s²
    step: float  # s

    def as_dict(self) -> dict:
        """The result JSON-ready.

        Returns
        -------
        dict
            Speeds and the critical speed (km/h, NaN as None), amplitudes and threshold (mm),
            deceleration (m/s²), time step (s).
        """
        return {
            "speeds_kmh": (self.speeds * 3.6).tolist(),
            "amplitude_mm": (self.amplitudes * 1e3).tolist(),
            "nonlinear_critical_speed_kmh": (
                float(self.critical_speed * 3.6) if np.isfinite(self.critical_speed) else None
            ),
            "threshold_mm": self.threshold * 1e3,
            "deceleration_m_s2": self.deceleration,
            "time_step_s": self.step,
        }


def ramp_down(
    dynamics: Dynamics,
    start: float,
    end: float,
    *,
    deceleration: float = 0.5,
    settle: float = 5.0,
    disturbance: float = 0.006,
    threshold: float = 5e-4,
) -> Ramp:
    """Hunt at ``start`` (m/s) for ``settle`` s from the disturbed state, then slow to ``end``
    (m/s) at ``deceleration`` (m/s²); one amplitude per WINDOW.

    Parameters
    ----------
    dynamics : Dynamics
        The compiled vehicle.
    start, end : float
        Speeds (m/s) at the start (above the linear critical speed) and end of the ramp.
    deceleration : float
        Rate of the ramp (m/s²).
    settle : float
        Time (s) at ``start`` before the ramp, for the limit cycle to form.
    disturbance : float
        Initial lateral displacement (m) of the leading wheelset.
    threshold : float
        Amplitude (m) that counts as hunting.

    Returns
    -------
    Ramp
        Amplitude against speed and the nonlinear critical speed.
    """
    dt = min(choose_step(dynamics, end), choose_step(dynamics, start))
    every = max(1, int(round(0.01 / dt)))
    ys = [dynamics.index(f"{w}.y") for w in dynamics.wheelsets]
    x0 = dynamics.state({f"{dynamics.wheelsets[0]}.y": disturbance})
    _, hunt = dynamics.run(x0, start, settle, dt, every)
    duration = (start - end) / deceleration
    t, x = dynamics.run(hunt[-1], start, duration, dt, every, deceleration)
    per = max(1, int(round(WINDOW / (every * dt))))
    n = (t.size - 1) // per
    lateral = np.abs(x[1 : n * per + 1, ys]).max(axis=1).reshape(n, per)
    amplitudes = lateral.max(axis=1)
    speeds = start - deceleration * t[1 : n * per + 1].reshape(n, per).mean(axis=1)
    hunting = amplitudes >= threshold
    critical = float("nan")
    if hunting[0] and not hunting[-1]:
        critical = float(speeds[np.flatnonzero(hunting)[-1]])
    return Ramp(speeds, amplitudes, critical, threshold, deceleration, dt)
