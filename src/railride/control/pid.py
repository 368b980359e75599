"""PID controller, one identical loop per channel, with a filtered derivative and
anti-windup by back-calculation.

    e = r − y,   u = Kp e + I + D,   (eq. 15 of seed 001, parallel form)

- Derivative: D = Kd s/(1 + s Tf) e, discretised exactly for an error that is linear over
  each step: D[k] = a D[k−1] + Kd (1 − a)/dt (e[k] − e[k−1]), a = exp(−dt/Tf). Its corner
  is 1/(2π Tf) Hz. At the first step e[−1] = e[0] (no derivative kick).
- Integral: I[k+1] = I[k] + dt (Ki e[k] + (u_sat[k] − u[k])/Tt). With a constant error
  under saturation the output settles at u = u_sat + Tt Ki e instead of winding up
  (Åström & Hägglund's back-calculation; Tt defaults to √(Ti Td), or Ti without derivative).
"""

from __future__ import annotations

import math

import numpy as np

from railride.control.affine_loop import AffineLaw
from railride.control.linear import LinearForm


class PID:
    """PID loops, one identical loop per channel (module docstring).

    Parameters
    ----------
    kp, ki, kd : float
        Gains, ≥ 0, in command units per measurement unit (e.g. N/m, N/(m·s), N·s/m).
    measurements : sequence of str
        Names of the measured channels, one per command.
    commands : sequence of str
        Names of the commanded inputs (actuators).
    derivative_filter_hz : float, optional
        Corner 1/(2π Tf) of the derivative (Hz); required when kd ≠ 0.
    limit : float, default inf
        Output bound (± command units) that the anti-windup tracks.
    tracking_time : float, optional
        Anti-windup time Tt (s); default √(Ti Td), or Ti without derivative; 0 or inf
        switch it off.
    setpoint : float, default 0.0
        r, in measurement units.

    Raises
    ------
    ValueError
        Negative gains, a derivative without its filter, a limit not > 0, or as many
        measurements as commands not given.

    Examples
    --------
    A constant error of 1: u = Kp·e at the first step, then the integral adds Ki·e·dt per
    step.

    >>> import numpy as np
    >>> pid = PID(2.0, 10.0, 0.0, ["z"], ["f"])
    >>> [float(pid.step(np.array([-1.0]), 0.01)[0]) for _ in range(3)]
    [2.0, 2.1, 2.2]
    """

    def __init__(
        self,
        kp: float,
        ki: float,
        kd: float,
        measurements,
        commands,
        *,
        derivative_filter_hz: float | None = None,
        limit: float = math.inf,
        tracking_time: float | None = None,
        setpoint: float = 0.0,
    ):
        if len(measurements) != len(commands):
            raise ValueError("one measurement per command")
        if min(kp, ki, kd) < 0:
            raise ValueError(f"PID gains must be ≥ 0, got kp={kp}, ki={ki}, kd={kd}")
        if kd and not (derivative_filter_hz and derivative_filter_hz > 0):
            raise ValueError("a derivative needs derivative_filter_hz > 0")
        if not limit > 0:
            raise ValueError(f"limit must be > 0, got {limit}")
        self.kp, self.ki, self.kd = float(kp), float(ki), float(kd)
        self.measurements, self.commands = tuple(measurements), tuple(commands)
        self.filter_time = (
            1.0 / (2 * np.pi * derivative_filter_hz) if kd and derivative_filter_hz else 0.0
        )
        self.limit, self.setpoint = float(limit), float(setpoint)
        if tracking_time is None:
            ti = kp / ki if ki else math.inf
            td = kd / kp if kp and kd else 0.0
            tracking_time = math.sqrt(ti * td) if td else ti
        self.tracking_time = float(tracking_time)
        self.reset()

    def reset(self) -> None:
        """Integrals, derivative filters and the previous error cleared."""
        n = len(self.commands)
        self.integral, self.derivative = np.zeros(n), np.zeros(n)
        self._last_error: np.ndarray | None = None

    def step(self, measured: np.ndarray, dt: float) -> np.ndarray:
        """Commands for the measurements of this instant; the integral advances by dt.

        Parameters
        ----------
        measured : ndarray, shape (n_commands,)
            Measurements, in the order of ``measurements``.
        dt : float
            Time step (s).

        Returns
        -------
        ndarray, shape (n_commands,)
            Commands, clipped to ± ``limit``.
        """
        e = self.setpoint - np.asarray(measured, dtype=float)
        last = e if self._last_error is None else self._last_error
        if self.kd:
            a = math.exp(-dt / self.filter_time)
            self.derivative = a * self.derivative + self.kd * (1 - a) / dt * (e - last)
        u = self.kp * e + self.integral + self.derivative
        saturated = np.clip(u, -self.limit, self.limit)
        track = (saturated - u) / self.tracking_time if 0 < self.tracking_time < math.inf else 0.0
        self.integral = self.integral + dt * (self.ki * e + track)
        self._last_error = e
        return saturated

    def linear(self, dt: float) -> LinearForm:
        """The unsaturated controller as c' = Ac c + Bc y, u = Cc c + Dc y (r = 0);
        c = [I, D, e_prev] per channel.

        Parameters
        ----------
        dt : float
            The loop's step (s).

        Returns
        -------
        LinearForm
            Reading the measurements (its saturation left out).
        """
        a = math.exp(-dt / self.filter_time) if self.kd else 0.0
        b = self.kd * (1 - a) / dt if self.kd else 0.0
        # per channel: u = I + a D − b e_prev + (Kp + b) e,  e = −y
        Ac = np.array([[1.0, 0.0, 0.0], [0.0, a, -b], [0.0, 0.0, 0.0]])
        Bc = -np.array([[dt * self.ki], [b], [1.0]])
        Cc = np.array([[1.0, a, -b]])
        Dc = -np.array([[self.kp + b]])
        return LinearForm.per_channel(Ac, Bc, Cc, Dc, len(self.commands))

    def affine(self, dt: float) -> AffineLaw | None:
        """The law for the compiled loop: the linear form, back-calculation into the
        integral, the previous error started at the first error; None with a setpoint.

        Parameters
        ----------
        dt : float
            The loop's step (s).

        Returns
        -------
        AffineLaw or None
            The law; None with a non-zero setpoint (not a linear form of the measurements).
        """
        if self.setpoint:
            return None
        track = dt / self.tracking_time if 0 < self.tracking_time < math.inf else 0.0
        n = len(self.commands)
        Ec = np.kron(np.eye(n), np.array([[track], [0.0], [0.0]]))
        P0 = np.kron(np.eye(n), np.array([[0.0], [0.0], [-1.0]]))  # e[−1] = e[0] = −m[0]
        return AffineLaw(self.linear(dt), Ec, P0, self.limit, returns_limited=True)
