"""The integrator's step: classical RK4 at a fixed step inside its stability region.

Explicit RK4 is used (not an implicit method) because rigid contact leaves the model only
mildly stiff: its stiffest modes are the creep-damped wheelset modes, λ ≈ −2f22/(mV) and
the primary yaw stiffness, a few hundred 1/s; RK4 is stable for |λ·dt| up to about 2.8
there, so a step of a few milliseconds is stable and 1 ms is accurate, with four cheap
compiled right-hand sides per step and no Jacobian to factor.
"""

from __future__ import annotations

import numpy as np

from railride.multibody.dynamics.system import Dynamics

DEFAULT_STEP = 1e-3  # s: accurate for the hunting modes (below 10 Hz) and the creep modes
SAFETY = 0.5  # of the stability limit


def rk4_gain(z: np.ndarray) -> np.ndarray:
    """|R(z)| of classical RK4, R = 1 + z + z²/2 + z³/6 + z⁴/24.

    Parameters
    ----------
    z : ndarray of complex
        λ·dt (dimensionless), any shape.

    Returns
    -------
    ndarray
        |R(z)|, the same shape: the step is stable for the mode where it is ≤ 1.
    """
    return np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24)


def stability_limit(eigenvalues: np.ndarray) -> float:
    """Largest step (s) at which every eigenvalue λ has |R(λ dt)| ≤ 1 (bisection).

    Parameters
    ----------
    eigenvalues : ndarray of complex, shape (m,)
        Eigenvalues λ (1/s) of the linearisation; those with λ.real ≥ 0 are left out.

    Returns
    -------
    float
        The stability limit of the step (s).
    """
    ev = eigenvalues[eigenvalues.real < 0]
    lo, hi = 0.0, 10.0 / np.abs(ev).max()
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if np.all(rk4_gain(ev * mid) <= 1 + 1e-12) else (lo, mid)
    return lo


def choose_step(dynamics: Dynamics, speed: float) -> float:
    """DEFAULT_STEP, or SAFETY × the stability limit at ``speed`` (m/s) if that is smaller.

    Parameters
    ----------
    dynamics : Dynamics
        The compiled vehicle.
    speed : float
        Speed (m/s) of the linearisation.

    Returns
    -------
    float
        The step (s).
    """
    limit = stability_limit(np.linalg.eigvals(dynamics.jacobian(speed)))
    return min(DEFAULT_STEP, SAFETY * limit)
