"""Linearised stability against speed: eigenvalues of the Jacobian of the compiled
right-hand side at the centred state on straight track.

The linear critical speed is where the least-damped oscillating mode's real part crosses
zero (bracketed on the speed grid, then refined by Brent's method); the hunting frequency
is that mode's frequency there.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from railride.multibody.dynamics.system import Dynamics

OSCILLATING = 1e-3  # rad/s: imaginary parts below this count as real roots


@dataclass(frozen=True)
class Stability:
    """Per speed (m/s): the least-damped oscillating mode's eigenvalue; the crossing.

    Attributes
    ----------
    speeds : ndarray, shape (m,)
        Speeds of the grid (m/s).
    least_damped : ndarray of complex, shape (m,)
        The least-damped oscillating eigenvalue at each speed (1/s).
    critical_speed : float
        Linear critical speed (m/s), NaN if none in the range.
    hunting_frequency : float
        Frequency (Hz) of that mode at the critical speed, NaN if none.
    """

    speeds: np.ndarray
    least_damped: np.ndarray  # complex, 1/s
    critical_speed: float  # m/s, NaN if none in the range
    hunting_frequency: float  # Hz at the critical speed, NaN if none

    def damping_ratios(self) -> np.ndarray:
        """Damping ratio −Re λ/|λ| of the least-damped mode at each speed.

        Returns
        -------
        ndarray, shape (m,)
            The ratios (negative: unstable).
        """
        return -self.least_damped.real / np.abs(self.least_damped)

    def as_dict(self) -> dict:
        """The result JSON-ready.

        Returns
        -------
        dict
            Speeds (km/h), real parts (1/s), frequencies (Hz), damping ratios, the critical
            speed (km/h) and hunting frequency (Hz), NaN as None.
        """
        return {
            "speeds_kmh": (self.speeds * 3.6).tolist(),
            "least_damped_real_per_s": self.least_damped.real.tolist(),
            "least_damped_frequency_hz": (np.abs(self.least_damped.imag) / (2 * np.pi)).tolist(),
            "least_damped_damping_ratio": self.damping_ratios().tolist(),
            "linear_critical_speed_kmh": _finite(self.critical_speed * 3.6),
            "hunting_frequency_hz": _finite(self.hunting_frequency),
        }


def eigenvalues(dynamics: Dynamics, speed: float) -> np.ndarray:
    """All eigenvalues (1/s) of the linearisation at ``speed`` (m/s).

    Parameters
    ----------
    dynamics : Dynamics
        The compiled vehicle.
    speed : float
        Speed (m/s).

    Returns
    -------
    ndarray of complex, shape (len(state),)
        Eigenvalues of the Jacobian at the centred state on straight track (1/s).
    """
    return np.linalg.eigvals(dynamics.jacobian(speed))


def least_damped(dynamics: Dynamics, speed: float) -> complex:
    """The oscillating eigenvalue with the largest real part (positive imaginary part).

    Parameters
    ----------
    dynamics : Dynamics
        The compiled vehicle.
    speed : float
        Speed (m/s).

    Returns
    -------
    complex
        That eigenvalue (1/s).
    """
    ev = eigenvalues(dynamics, speed)
    ev = ev[ev.imag > OSCILLATING]
    return complex(ev[np.argmax(ev.real)])


def stability(dynamics: Dynamics, speeds) -> Stability:
    """The least-damped mode at each speed (m/s) and where it becomes unstable.

    Parameters
    ----------
    dynamics : Dynamics
        The compiled vehicle.
    speeds : array_like, shape (m,)
        Increasing speeds (m/s).

    Returns
    -------
    Stability
        The modes and the linear critical speed (refined between grid speeds).
    """
    speeds = np.asarray(speeds, dtype=float)
    modes = np.array([least_damped(dynamics, v) for v in speeds])
    critical, frequency = float("nan"), float("nan")
    up = np.flatnonzero((modes.real[:-1] < 0) & (modes.real[1:] >= 0))
    if up.size:
        k = up[0]
        critical = brentq(
            lambda v: least_damped(dynamics, v).real, speeds[k], speeds[k + 1], xtol=1e-3
        )
        frequency = least_damped(dynamics, critical).imag / (2 * np.pi)
    return Stability(speeds, modes, critical, frequency)


def _finite(value: float):
    return None if not np.isfinite(value) else float(value)
