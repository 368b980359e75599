"""Discrete rail defects: a smooth dip and a dipped joint, vertical profiles in the sense of
``railride.track.profile`` (``vertical(s) -> (z_left, z_right)``, m, z up; slopes m/m).
Also reached from `railride.track.irregularities`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from railride.errors import InputError
from railride.track.profile import DiscreteDefect, Pair


@dataclass(frozen=True)
class Dip(DiscreteDefect):
    """A smooth dip: half-cosine descent, a flat bottom, half-cosine ascent.

    Parameters
    ----------
    depth : float
        Depth (m), > 0 goes down.
    ramp : float
        Length of the descent and of the ascent (m), > 0.
    flat : float, default 0.0
        Length of the flat bottom (m), ≥ 0.
    start : float, default 0.0
        Where the descent begins (m).
    left, right : bool, default True
        Which rails carry it.

    Raises
    ------
    InputError
        A ramp not > 0 or a negative flat.

    Examples
    --------
    >>> dip = Dip(depth=0.01, ramp=2.0, flat=1.0, start=10.0)
    >>> z, _ = dip.vertical([9.0, 11.0, 12.5, 15.0])
    >>> [round(float(v), 12) + 0.0 for v in z], dip.extent  # (+ 0.0: no "-0.0")
    ([0.0, -0.005, -0.01, 0.0], (10.0, 15.0))
    """

    depth: float
    ramp: float
    flat: float = 0.0
    start: float = 0.0
    left: bool = True
    right: bool = True

    def __post_init__(self) -> None:
        if not self.ramp > 0:
            raise InputError(f"must be > 0 m, got {self.ramp}", key="dip.ramp")
        if not self.flat >= 0:
            raise InputError(f"must be >= 0 m, got {self.flat}", key="dip.flat")

    def _shape(self, s: npt.ArrayLike) -> Pair:
        x = np.asarray(s, dtype=float) - self.start
        r, f, d = self.ramp, self.flat, self.depth
        down = np.clip(x / r, 0.0, 1.0)
        up = np.clip((x - r - f) / r, 0.0, 1.0)
        z = -0.5 * d * ((1 - np.cos(np.pi * down)) - (1 - np.cos(np.pi * up)))
        k = np.pi / r
        dz = -0.5 * d * k * (np.sin(np.pi * down) - np.sin(np.pi * up))
        return z, dz

    @property
    def shortest_wavelength(self) -> float:
        """Twice the ramp (m): the half-cosine's wavelength."""
        return 2.0 * self.ramp

    @property
    def extent(self) -> tuple[float, float]:
        """Interval of s (m) outside which the rails are level."""
        return (self.start, self.start + 2.0 * self.ramp + self.flat)


@dataclass(frozen=True)
class Joint(DiscreteDefect):
    """A dipped rail joint: the rail ends droop linearly towards the joint.

    The slope changes sign at the joint; ``shortest_wavelength`` is the ramp length, the
    kink itself is broadband.

    Parameters
    ----------
    position : float
        Where the joint is (m).
    depth : float
        Droop at the joint (m), > 0 goes down.
    half_length : float
        Length of the droop on each side (m), > 0.
    left, right : bool, default True
        Which rails carry it.

    Raises
    ------
    InputError
        A half length not > 0.

    Examples
    --------
    >>> joint = Joint(position=5.0, depth=0.002, half_length=1.0)
    >>> z, slope = joint.vertical([4.5, 5.5]), joint.vertical_slope([4.5, 5.5])
    >>> [round(float(v), 12) for v in z[0]], [round(float(v), 12) for v in slope[0]]
    ([-0.001, -0.001], [-0.002, 0.002])
    """

    position: float
    depth: float
    half_length: float
    left: bool = True
    right: bool = True

    def __post_init__(self) -> None:
        if not self.half_length > 0:
            raise InputError(f"must be > 0 m, got {self.half_length}", key="joint.half_length")

    def _shape(self, s: npt.ArrayLike) -> Pair:
        x = np.asarray(s, dtype=float) - self.position
        inside = np.abs(x) < self.half_length
        z = np.where(inside, -self.depth * (1.0 - np.abs(x) / self.half_length), 0.0)
        dz = np.where(inside, self.depth * np.sign(x) / self.half_length, 0.0)
        return z, dz

    @property
    def shortest_wavelength(self) -> float:
        """The ramp length (m); the kink itself is broadband."""
        return self.half_length

    @property
    def extent(self) -> tuple[float, float]:
        """Interval of s (m) outside which the rails are level."""
        return (self.position - self.half_length, self.position + self.half_length)
