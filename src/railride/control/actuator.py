"""Actuator model: force limit, bandwidth (first-order lag) and stroke limit.

- The bandwidth is a first-order lag τ ḟ = f_c − f with τ = 1/(2π f_b); it is part of the
  exact plant (`railride.control.plant`).
- The force limit saturates the command before the lag, so the applied force never exceeds
  it either (a first-order lag of a bounded input stays within the same bound).
- The stroke limit is the actuator's end of travel: once the measured stroke (elongation
  between its ends, from the static position) has reached ±limit, a command that would push
  it further out is cut to zero; commands back towards the centre pass. The suspension's
  own travel is not stopped (no bump-stop element is modelled), so the report gives the
  peak stroke and how often the cut acted; a result with the cut active is flagged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Actuators:
    """Limits shared by all actuators.

    Parameters
    ----------
    force_limit : float
        Largest force magnitude (N), > 0.
    bandwidth_hz : float
        Corner frequency f_b of the first-order lag (Hz), > 0.
    stroke_limit : float
        End of travel (m, ± from the static position), > 0.

    Raises
    ------
    ValueError
        A limit that is not > 0.

    Examples
    --------
    Commands of 3 kN and −1 kN with the strokes at +0.03 m and +0.05 m (limit 0.04 m): the
    first saturates at 2 kN, the second pushes back towards the centre and passes.

    >>> import numpy as np
    >>> a = Actuators(force_limit=2000.0, bandwidth_hz=10.0, stroke_limit=0.04)
    >>> round(a.time_constant, 6)
    0.015915
    >>> applied, saturated, cut = a.limit(np.array([3000.0, -1000.0]), np.array([0.03, 0.05]))
    >>> applied.tolist(), saturated.tolist(), cut.tolist()
    ([2000.0, -1000.0], [True, False], [False, False])
    """

    force_limit: float
    bandwidth_hz: float
    stroke_limit: float

    def __post_init__(self):
        for name in ("force_limit", "bandwidth_hz", "stroke_limit"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, got {getattr(self, name)}")

    @property
    def time_constant(self) -> float:
        """τ (s) of the first-order lag."""
        return 1.0 / (2 * np.pi * self.bandwidth_hz)

    def limit(self, command: np.ndarray, stroke: np.ndarray):
        """Applied commands and which ones were saturated or cut at the end of travel.

        Parameters
        ----------
        command : ndarray, shape (n,)
            Commanded forces (N).
        stroke : ndarray, shape (n,)
            Measured strokes (m, from static).

        Returns
        -------
        applied : ndarray, shape (n,)
            Forces (N), outward commands at an end cut to zero, then clipped to the limit.
        saturated : ndarray of bool, shape (n,)
            Where |command| reached the force limit (after the cut).
        cut : ndarray of bool, shape (n,)
            Where the end-of-travel cut acted.
        """
        outward = ((stroke >= self.stroke_limit) & (command > 0)) | (
            (stroke <= -self.stroke_limit) & (command < 0)
        )
        cut = np.where(outward, 0.0, command)
        saturated = np.abs(cut) >= self.force_limit  # also when the controller clipped itself
        return np.clip(cut, -self.force_limit, self.force_limit), saturated, outward
