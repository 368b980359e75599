"""Skyhook damping (Karnopp): each actuator pushes against the absolute vertical velocity
of the car body above it, f = −c_sky v, as a damper hung from a fixed "sky" would.

With ``passive_limit`` the force is what a controllable passive damper could give
(semi-active skyhook): a damper between car body and bogie only makes forces opposing the
stroke rate ṡ, so f = −c_sky v when v·ṡ > 0 and 0 otherwise, and, with ``max_damping``
c_max, |f| ≤ c_max |ṡ|. That law is not linear, so no stability check applies to it (it
only ever dissipates energy).
"""

from __future__ import annotations

import numpy as np

from railride.control.affine_loop import AffineLaw
from railride.control.linear import LinearForm


class Skyhook:
    """Skyhook damping, f = −c_sky v per actuator (module docstring).

    Parameters
    ----------
    c_sky : float
        Skyhook damping (N·s/m), > 0.
    velocities : sequence of str
        Measurement names of the car body's absolute vertical velocity above each actuator.
    commands : sequence of str
        The actuators, one per velocity.
    passive_limit : bool, default False
        Semi-active: only forces a damper between car body and bogie could give.
    stroke_rates : sequence of str
        Measurement names of the stroke rates ṡ (with ``passive_limit``).
    max_damping : float, optional
        c_max (N·s/m) bounding |f| ≤ c_max |ṡ| (with ``passive_limit``).

    Raises
    ------
    ValueError
        c_sky or max_damping not > 0, or the measurements not one per command.

    Examples
    --------
    Semi-active: the force −c_sky v is given only when v·ṡ > 0.

    >>> import numpy as np
    >>> law = Skyhook(2e4, ["v1", "v2"], ["f1", "f2"], passive_limit=True,
    ...               stroke_rates=["s1", "s2"])
    >>> law.step(np.array([0.1, 0.1, 0.05, -0.05]), 1e-3).tolist()
    [-2000.0, 0.0]
    """

    def __init__(
        self,
        c_sky: float,
        velocities,
        commands,
        *,
        passive_limit: bool = False,
        stroke_rates=(),
        max_damping: float | None = None,
    ):
        if not c_sky > 0:
            raise ValueError(f"c_sky must be > 0 N·s/m, got {c_sky}")
        if len(velocities) != len(commands):
            raise ValueError("one velocity per command")
        if passive_limit and len(stroke_rates) != len(commands):
            raise ValueError("the passive limit needs one stroke rate per command")
        if max_damping is not None and not max_damping > 0:
            raise ValueError(f"max_damping must be > 0 N·s/m, got {max_damping}")
        self.c_sky, self.passive_limit, self.max_damping = float(c_sky), passive_limit, max_damping
        self.commands = tuple(commands)
        self.measurements = tuple(velocities) + (tuple(stroke_rates) if passive_limit else ())

    def reset(self) -> None:
        """No internal state."""

    def step(self, measured: np.ndarray, dt: float) -> np.ndarray:
        """Forces −c_sky·v from the car body velocities (module docstring).

        Parameters
        ----------
        measured : ndarray, shape (n_measurements,)
            The measurements of the previous step, in the order of ``measurements``.
        dt : float
            The loop's step (s).

        Returns
        -------
        ndarray, shape (n_commands,)
            Forces (N); with the passive limit zero where the damper could not give them, and at most max_damping·|stroke rate|.
        """
        n = len(self.commands)
        v = np.asarray(measured[:n], dtype=float)
        force = -self.c_sky * v
        if self.passive_limit:
            rate = np.asarray(measured[n:], dtype=float)
            force = np.where(v * rate > 0, force, 0.0)
            if self.max_damping is not None:
                bound = self.max_damping * np.abs(rate)
                force = np.clip(force, -bound, bound)
        return force

    def linear(self, dt: float) -> LinearForm | None:
        """u = −c_sky v; None with the passive limit (not linear).

        Parameters
        ----------
        dt : float
            The loop's step (s).

        Returns
        -------
        LinearForm or None
            The static gain −c_sky·I (N·s/m).
        """
        if self.passive_limit:
            return None
        return LinearForm.static(-self.c_sky * np.eye(len(self.commands)))

    def affine(self, dt: float) -> AffineLaw | None:
        """The law for the compiled loop; None with the passive limit (not linear).

        Parameters
        ----------
        dt : float
            The loop's step (s).

        Returns
        -------
        AffineLaw or None
            The linear form with no state and no output limit.
        """
        form = self.linear(dt)
        if form is None:
            return None
        p = len(self.commands)
        return AffineLaw(form, np.zeros((0, p)), np.zeros((0, p)), np.inf, returns_limited=False)
