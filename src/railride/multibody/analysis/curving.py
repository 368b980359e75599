"""Steady curving with flange contact: the vehicle run at constant speed in a constant curve
until it settles, then the safety quantities of every wheel.

Per wheel: the lateral force Y of the wheel on its rail (N, towards that rail's field side,
so a flange pressing the outer rail gives Y > 0 there), the vertical load Q (N), Y/Q and the
unloading ΔQ/Q0; per wheelset: ΣY (N, towards the curve's outside) against Prud'homme's
limit 10 kN + P/3 (P the static axle load) and the angle of attack (wheelset yaw against the
local track tangent, rad). Q carries the load transfer of the suspension's roll moment (in
the dynamics) and, quasi-statically here, that of the contact's lateral force at rail level
r0·ΣF/(2e0), which the dynamics leave out.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railride.constants import G
from railride.multibody.dynamics import kernel
from railride.multibody.dynamics.system import Dynamics
from railride.track.geometry import RAIL_SPACING

SETTLE = 30.0  # s of running before the forces are read (car body sway ζ ≈ 0.12 at 0.6 Hz)
STEADY = 1e-5  # m: largest wheelset lateral change over the last second that counts as steady


@dataclass(frozen=True)
class Curving:
    """Steady curving results (SI), one row per wheelset, columns (left, right) where paired."""

    radius: float
    cant: float  # rad
    speed: float
    y: np.ndarray  # (nw, 2) N
    q: np.ndarray  # (nw, 2) N
    q0: float
    sum_y: np.ndarray  # (nw,) N
    prudhomme: float  # N
    angle_of_attack: np.ndarray  # (nw,) rad
    lateral: np.ndarray  # (nw,) wheelset lateral displacement on its rails (m)
    steady: bool
    total_lateral: float  # N: the rails' lateral force on the vehicle, towards the centre
    non_compensated: float  # m/s², V²/R − g sin θ (small angles)

    def y_over_q(self) -> np.ndarray:
        return self.y / self.q

    def unloading(self) -> np.ndarray:
        return (self.q0 - self.q) / self.q0


def steady_curving(dynamics: Dynamics, radius: float, cant: float, speed: float) -> Curving:
    """Steady curving of ``dynamics`` in a left curve of ``radius`` (m) with ``cant`` (m of
    rail height difference over RAIL_SPACING) at ``speed`` (m/s)."""
    kappa = 1.0 / radius
    theta = float(np.arcsin(cant / RAIL_SPACING))
    args = dynamics.args(speed, 0.0, kappa, theta)
    dt = 1e-3
    out = kernel.rk4(np.zeros(dynamics.nstate), dt, int(SETTLE / dt), 10, *args)
    x = out[-1]
    ys = [dynamics.index(f"{w}.y") for w in dynamics.wheelsets]
    steady = bool(np.abs(out[-100:, ys] - x[ys]).max() < STEADY)
    safety = wheel_safety(dynamics, x, dynamics.wheel_forces(x, speed, kappa, theta), kappa)
    return Curving(
        radius=radius,
        cant=theta,
        speed=speed,
        y=safety["y"],
        q=safety["q"],
        q0=safety["q0"],
        sum_y=safety["sum_y"],
        prudhomme=safety["prudhomme"],
        angle_of_attack=safety["angle_of_attack"],
        lateral=x[ys] - 0.5 * kappa * (dynamics.lead_x - dynamics.wx) ** 2,
        steady=steady,
        total_lateral=float(np.sum(safety["sum_y"])),
        non_compensated=speed**2 * kappa - G * theta,
    )


def wheel_safety(dynamics: Dynamics, x: np.ndarray, forces: np.ndarray, kappa: float) -> dict:
    """The safety quantities of every wheel at one state (the module's docstring defines them).

    Parameters
    ----------
    dynamics : Dynamics
        The vehicle.
    x : ndarray, shape (nstate,)
        Its state in the frame that follows the track at the car centre.
    forces : ndarray, shape (nw, 4)
        ``Dynamics.wheel_forces`` at ``x``: lateral forces of the rails on the left and
        right wheels (N, +y) and the wheel loads Q (N).
    kappa : float
        The frame's curvature (1/m, > 0 to the left).

    Returns
    -------
    dict
        "y", "q" (nw, 2) N, columns (left, right); "sum_y" (nw,) N; "angle_of_attack" (nw,)
        rad; "q0" (static wheel load) and "prudhomme" (10 kN + P/3) N.

    Examples
    --------
    >>> from railride.multibody.vehicle.full import load
    >>> d = load("manchester-v1")
    >>> import numpy as np
    >>> x = np.zeros(d.nstate)
    >>> out = wheel_safety(d, x, d.wheel_forces(x, 30.0), 0.0)
    >>> bool(np.allclose(out["q"], out["q0"]))
    True
    """
    left, right, QL, QR = forces.T
    g = dynamics.guidance
    transfer = g.r0 * (left + right) / (2 * g.e0)
    yaw = np.array([x[dynamics.index(f"{w}.yaw")] for w in dynamics.wheelsets])
    axle = float(dynamics.load[0])
    return {
        "y": np.stack([-left, right], axis=1),
        "q": np.stack([QL - transfer, QR + transfer], axis=1),
        "q0": 0.5 * axle,
        "sum_y": left + right,
        "prudhomme": 10e3 + axle / 3.0,
        "angle_of_attack": yaw - kappa * (dynamics.lead_x - dynamics.wx),
    }
