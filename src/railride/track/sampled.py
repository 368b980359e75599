"""Sampled rails: a signal sampled along s and read back by cubic Hermite interpolation
of its values and slopes (`_Table`), and rails built from the four two-rail components
(`_TwoRail`, the sign conventions of `railride.track.irregularities`), which the random
(`railride.track.irregularities.RandomIrregularity`) and the measured
(`railride.track.measured.MeasuredProfile`) irregularities share.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from railride.track.profile import Pair


class _Table:
    """A sampled signal read back by cubic Hermite interpolation of values and slopes.

    Each interval stores its cubic in t = (s − s_i)/h (monomial form, one gather per
    coefficient). Uniform with ``period``: periodic, index arithmetic. Otherwise a sorted
    search; outside the samples the end value is held with zero slope."""

    def __init__(
        self, s: np.ndarray, values: np.ndarray, slopes: np.ndarray, period: float | None = None
    ):
        self.s, self.v, self.period = s, values, period
        h = np.diff(s)
        z0, z1, d0, d1 = values[:-1], values[1:], slopes[:-1] * h, slopes[1:] * h
        self.c = (z0, d0, 3 * (z1 - z0) - 2 * d0 - d1, 2 * (z0 - z1) + d0 + d1)
        self.inv_h = 1.0 / h
        self.dx = float(h[0])  # the spacing, when uniform (``period``)

    def _locate(self, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
        """Interval index, t in it, and (not periodic) whether s lies inside the samples."""
        s = np.asarray(s, dtype=float)
        if self.period:
            q = (s - self.s[0]) / self.dx
            fl = np.floor(q)
            return (fl.astype(np.int64) % len(self.inv_h)), q - fl, None
        i = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, len(self.inv_h) - 1)
        x = (s - self.s.take(i)) * self.inv_h.take(i)
        return i, np.clip(x, 0.0, 1.0), (x >= 0.0) & (x <= 1.0)

    def value(self, s: npt.ArrayLike) -> np.ndarray:
        """The signal at ``s``."""
        i, t, _ = self._locate(s)
        c0, c1, c2, c3 = (c.take(i) for c in self.c)
        return ((c3 * t + c2) * t + c1) * t + c0

    def slope(self, s: npt.ArrayLike) -> np.ndarray:
        """Its slope at ``s``; zero outside the samples (not periodic)."""
        return self.value_and_slope(s)[1]

    def value_and_slope(self, s: npt.ArrayLike) -> Pair:
        """Value and slope at ``s`` from one search."""
        i, t, inside = self._locate(s)
        c0, c1, c2, c3 = (c.take(i) for c in self.c)
        rate = (((3.0 * c3) * t + 2.0 * c2) * t + c1) * self.inv_h.take(i)
        value = ((c3 * t + c2) * t + c1) * t + c0
        return value, (rate if inside is None else rate * inside)


class _TwoRail:
    """Rails built from the four components (vertical, alignment, cross_level, gauge)."""

    tables: dict[str, _Table]  # component name → its table (set by each subclass)

    def _get(self, name: str, s: npt.ArrayLike, kind: str) -> np.ndarray:
        table = self.tables.get(name)
        if table is None:
            return np.zeros(np.shape(s))
        return table.value(s) if kind == "value" else table.slope(s)

    def component(self, name: str, s: npt.ArrayLike) -> np.ndarray:
        """The named component (m) at ``s`` (m); zero if not synthesised or measured."""
        return self._get(name, s, "value")

    def component_slope(self, name: str, s: npt.ArrayLike) -> np.ndarray:
        """d(component)/ds (m/m) at ``s``."""
        return self._get(name, s, "slope")

    def component_and_slope(self, name: str, s: npt.ArrayLike) -> Pair:
        """The named component (m) and its slope (m/m) at ``s``, from one search."""
        table = self.tables.get(name)
        if table is None:
            return np.zeros(np.shape(s)), np.zeros(np.shape(s))
        return table.value_and_slope(s)

    def _pair(self, mean: str, diff: str, s: npt.ArrayLike, kind: str, sign: float) -> Pair:
        a = self._get(mean, s, kind)
        b = 0.5 * sign * self._get(diff, s, kind)
        return a + b, a - b

    def vertical(self, s: npt.ArrayLike) -> Pair:
        """Rail heights (m) at ``s`` (m): z_v ∓ c/2, (left, right)."""
        return self._pair("vertical", "cross_level", s, "value", -1.0)

    def vertical_slope(self, s: npt.ArrayLike) -> Pair:
        """Their slopes dz/ds (m/m)."""
        return self._pair("vertical", "cross_level", s, "slope", -1.0)

    def lateral(self, s: npt.ArrayLike) -> Pair:
        """Rail lateral positions (m, y left) at ``s`` (m): y_a ± g/2, (left, right)."""
        return self._pair("alignment", "gauge", s, "value", 1.0)

    def lateral_slope(self, s: npt.ArrayLike) -> Pair:
        """Their slopes dy/ds (m/m)."""
        return self._pair("alignment", "gauge", s, "slope", 1.0)
