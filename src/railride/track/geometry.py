"""Design geometry of a line: plan curvature, cant and gradient along the distance s.

Conventions (SI inside; file formats convert at the edge):

- ``s`` is the distance along the track centreline from the start of the line (m).
- Plan axes: x forward at s = 0, y to the left, z up. The heading ψ (rad) is measured
  anticlockwise from x seen from above.
- Curvature κ = dψ/ds (1/m): **κ > 0 is a curve to the left**, κ < 0 to the right.
- Cant D (m) is the height of the right rail above the left rail, so a left-hand curve
  (κ > 0) is canted with D > 0 and a right-hand curve with D < 0: cant and curvature have
  the same sign on a normally canted curve. The cant angle is φ = asin(D/G) with G the
  distance between the rail contact points (same sign as D). The track plane's roll angle
  about +x (right-handed, x forward, y left) is −φ.
- Cant rotates about the track centreline: relative to the grade line the left rail sits at
  −D/2 and the right rail at +D/2.
- Gradient i = dz/ds of the grade line (m/m), positive rising along s.

Elements are straights, circular arcs, and transitions (clothoid: curvature linear in s;
Bloss: κ0 + (κ1 − κ0)(3ξ² − 2ξ³), ξ = (s − s0)/L). Cant follows the same shape as curvature
on a transition (a linear ramp on a clothoid, the Bloss shape on a Bloss curve), so cant and
curvature stay in step. Curvature and cant must be continuous from element to element.

The elements and their checks are in `railride.track.elements`, the piecewise polynomials
and the plan-position integral (the clothoid maths) in `railride.track.plan`; their public
names are importable from here too.

Every quantity is evaluated vectorised at any array of s by one sorted search over the
element pieces and a polynomial in u = s − s_element. Outside [0, L] the line continues with
the curvature and cant it has at its ends (their derivatives are zero there).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from itertools import pairwise
from typing import NamedTuple, cast

import numpy as np
import numpy.typing as npt

from railride.errors import InputError
from railride.track.elements import (
    RAIL_SPACING,
    SHAPES,
    TRANSITIONS,
    Curve,
    Element,
    arc,
    check_elements,
    direction_sign,
    find_curves,
    straight,
    transition,
)
from railride.track.plan import pieces, poly, poly_rate, poly_rate2

__all__ = [
    "RAIL_SPACING",
    "SHAPES",
    "TRANSITIONS",
    "Curve",
    "Element",
    "Line",
    "TrackState",
    "arc",
    "direction_sign",
    "straight",
    "transition",
]


class TrackState(NamedTuple):
    """Line quantities at an array of s, each an ndarray of the shape of s (`Line.evaluate`).

    Attributes
    ----------
    curvature : ndarray
        Curvature κ (1/m), positive to the left.
    curvature_rate : ndarray
        dκ/ds (1/m²).
    cant : ndarray
        Cant D (m), positive with the right rail higher.
    cant_rate : ndarray
        dD/ds (m/m).
    cant_angle : ndarray
        φ = asin(D/G) (rad).
    heading : ndarray
        Heading ψ (rad), anticlockwise from x seen from above.
    gradient : ndarray
        Gradient i = dz/ds (m/m), positive rising.
    cant_rate2 : ndarray
        d²D/ds² (1/m).

    Examples
    --------
    Halfway along a 50 m clothoid to a 400 m radius with 90 mm cant:

    >>> line = Line([straight(100.0), transition("clothoid", 50.0, 0.0, 1 / 400, 0.0, 0.09),
    ...              arc(200.0, 400.0, "left", 0.09)])
    >>> state = line.evaluate([125.0])
    >>> state.curvature_rate.tolist(), state.cant_rate.tolist(), state.heading.tolist()
    ([5e-05], [0.0018], [0.015625])
    """

    curvature: np.ndarray  # 1/m
    curvature_rate: np.ndarray  # dκ/ds, 1/m²
    cant: np.ndarray  # m
    cant_rate: np.ndarray  # dD/ds, m/m
    cant_angle: np.ndarray  # rad
    heading: np.ndarray  # rad
    gradient: np.ndarray  # m/m
    cant_rate2: np.ndarray  # d²D/ds², 1/m


@dataclass
class Line:
    """A line: consecutive elements from s = 0, a gradient and a speed profile.

    Parameters
    ----------
    elements : list of Element
        Alignment elements in order (`straight`, `arc`, `transition`).
    start_km : float, default 0.0
        Kilometre post at s = 0 (posts increase with s, no post equations).
    gradients : list of (float, float)
        (s_from m, gradient m/m) pairs, piecewise constant, sorted by s.
    speeds : list of (float, float)
        (s_from m, speed m/s) pairs, piecewise constant; empty means no line speed.
    rail_spacing : float, default 1.5
        G, distance between the rail contact points (m).
    name : str
        Line name.
    source : str, optional
        The file it came from, for error messages.

    Raises
    ------
    InputError
        Elements whose curvature or cant do not join, or a non-positive length.

    Examples
    --------
    A straight, a 50 m clothoid and a 400 m left-hand arc with 90 mm cant: curvature and
    cant rise linearly along the clothoid.

    >>> line = Line([straight(100.0), transition("clothoid", 50.0, 0.0, 1 / 400, 0.0, 0.09),
    ...              arc(200.0, 400.0, "left", 0.09)])
    >>> line.curvature([50.0, 125.0, 250.0]).tolist(), line.cant([50.0, 125.0, 250.0]).tolist()
    ([0.0, 0.00125, 0.0025], [0.0, 0.045, 0.09])
    """

    elements: list[Element]
    start_km: float = 0.0
    gradients: list[tuple[float, float]] = field(default_factory=list)
    speeds: list[tuple[float, float]] = field(default_factory=list)
    rail_spacing: float = RAIL_SPACING
    name: str = ""
    source: str | None = None

    def __post_init__(self) -> None:
        self._check()
        self._build_pieces()
        self._build_steps()

    # ---- construction -------------------------------------------------------------
    def _error(self, message: str, key: str) -> InputError:
        return InputError(message, source=self.source, key=key)

    def _check(self) -> None:
        if not self.elements:
            raise self._error("a line needs at least one element", "element")
        if not self.rail_spacing > 0:
            raise self._error(f"must be > 0, got {self.rail_spacing}", "rail_spacing")
        check_elements(self.elements, self.rail_spacing, self.source)
        for table, rows in (("gradient", self.gradients), ("speed", self.speeds)):
            starts = [r[0] for r in rows]
            if any(b <= a for a, b in pairwise(starts)):
                raise self._error("positions must increase", f"{table}.from_km")
        if any(not v > 0 for _, v in self.speeds):
            raise self._error("speeds must be > 0", "speed.speed_kmh")

    def _build_pieces(self) -> None:
        """The pieces of the elements (`railride.track.plan.pieces`), kept as arrays."""
        self._pieces = pieces(self.elements)
        self.element_starts, self.length = self._pieces.element_starts, self._pieces.length
        self._kc, self._dc = self._pieces.kc, self._pieces.dc

    def _build_steps(self) -> None:
        grads = self.gradients or [(0.0, 0.0)]
        self._g_s = np.array([g[0] for g in grads])
        self._g_v = np.array([g[1] for g in grads])
        self._g_s[0] = min(self._g_s[0], 0.0)
        widths = np.diff(self._g_s)
        self._g_z = np.concatenate(([0.0], np.cumsum(widths * self._g_v[:-1])))
        self._v_s = np.array([v[0] for v in self.speeds]) if self.speeds else None
        self._v_v = np.array([v[1] for v in self.speeds]) if self.speeds else None

    # ---- kilometre posts ----------------------------------------------------------
    def km(self, s: npt.ArrayLike) -> np.ndarray:
        """Kilometre post at distance ``s``.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            Kilometre posts (km), `start_km` + s/1000.
        """
        return self.start_km + np.asarray(s, dtype=float) / 1000.0

    def s_at_km(self, km: npt.ArrayLike) -> np.ndarray:
        """Distance s of kilometre post ``km``.

        Parameters
        ----------
        km : array_like
            Kilometre posts (km).

        Returns
        -------
        ndarray, shape of ``km``
            Distances along the line (m).
        """
        return (np.asarray(km, dtype=float) - self.start_km) * 1000.0

    # ---- evaluation -----------------------------------------------------------------
    def curvature(self, s: npt.ArrayLike) -> np.ndarray:
        """Signed curvature κ (1/m) at ``s`` (m); > 0 turns left.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            κ (1/m), positive to the left.
        """
        _, _, i, u = self._pieces.locate(s)
        return poly(self._kc, i, u)

    def curvature_rate(self, s: npt.ArrayLike) -> np.ndarray:
        """dκ/ds (1/m²) at ``s``.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            dκ/ds (1/m²).
        """
        s, sc, i, u = self._pieces.locate(s)
        return poly_rate(self._kc, i, u, s == sc)

    def curvature_rate2(self, s: npt.ArrayLike) -> np.ndarray:
        """d²κ/ds² (1/m³) at ``s`` (zero on clothoids, a step function on Bloss curves).

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            d²κ/ds² (1/m³).
        """
        s, sc, i, u = self._pieces.locate(s)
        return poly_rate2(self._kc, i, u, s == sc)

    def radius(self, s: npt.ArrayLike) -> np.ndarray:
        """Signed radius 1/κ (m) at ``s``; ±inf on straights (+inf for κ = 0).

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            1/κ (m), signed as κ; +inf where κ = 0.
        """
        k = self.curvature(s)
        with np.errstate(divide="ignore"):
            return np.where(k == 0.0, np.inf, 1.0 / k)

    def cant(self, s: npt.ArrayLike) -> np.ndarray:
        """Cant D (m) at ``s``: height of the right rail above the left rail.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            D (m), positive with the right rail higher.
        """
        _, _, i, u = self._pieces.locate(s)
        return poly(self._dc, i, u)

    def cant_rate(self, s: npt.ArrayLike) -> np.ndarray:
        """dD/ds (m/m) at ``s``.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            dD/ds (m/m).
        """
        s, sc, i, u = self._pieces.locate(s)
        return poly_rate(self._dc, i, u, s == sc)

    def cant_rate2(self, s: npt.ArrayLike) -> np.ndarray:
        """d²D/ds² (1/m) at ``s``.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            d²D/ds² (1/m).
        """
        s, sc, i, u = self._pieces.locate(s)
        return poly_rate2(self._dc, i, u, s == sc)

    def cant_angle(self, s: npt.ArrayLike) -> np.ndarray:
        """Cant angle φ = asin(D/G) (rad) at ``s``; the track plane rolls by −φ about +x.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            φ (rad), the sign of D.
        """
        return np.arcsin(self.cant(s) / self.rail_spacing)

    def cant_angle_rate(self, s: npt.ArrayLike) -> np.ndarray:
        """dφ/ds (rad/m) at ``s``.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            dφ/ds (rad/m).
        """
        G = self.rail_spacing
        return self.cant_rate(s) / np.sqrt(G * G - self.cant(s) ** 2)

    def heading(self, s: npt.ArrayLike) -> np.ndarray:
        """Heading ψ (rad) at ``s``, anticlockwise from x (ψ = 0 at s = 0).

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            ψ (rad).
        """
        s, sc, i, u = self._pieces.locate(s)
        return self._pieces.heading(s, sc, i, u)

    def position(self, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Plan position of the centreline at ``s``; (0, 0) at s = 0.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        x, y : ndarray, shape of ``s``
            Plan coordinates (m), x forward at s = 0, y to the left.
        """
        return self._pieces.position(s)

    def gradient(self, s: npt.ArrayLike) -> np.ndarray:
        """Gradient i = dz/ds (m/m) of the grade line at ``s``; piecewise constant.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            i (m/m), positive rising.
        """
        s = np.asarray(s, dtype=float)
        j = np.clip(np.searchsorted(self._g_s, s, side="right") - 1, 0, None)
        return self._g_v.take(j)

    def elevation(self, s: npt.ArrayLike) -> np.ndarray:
        """Height (m) of the grade line at ``s`` relative to s = 0.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            Height (m) from s = 0.
        """
        s = np.asarray(s, dtype=float)
        j = np.clip(np.searchsorted(self._g_s, s, side="right") - 1, 0, None)
        return self._g_z.take(j) + self._g_v.take(j) * (s - self._g_s.take(j))

    def speed(self, s: npt.ArrayLike) -> np.ndarray:
        """Line speed (m/s) at ``s`` from the speed table; NaN where the line has none.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        ndarray, shape of ``s``
            Speed (m/s); NaN where the line has none.
        """
        s = np.asarray(s, dtype=float)
        if self._v_s is None:
            return np.full(s.shape, np.nan)
        j = np.searchsorted(self._v_s, s, side="right") - 1
        return np.where(j >= 0, cast(np.ndarray, self._v_v).take(np.clip(j, 0, None)), np.nan)

    def evaluate(self, s: npt.ArrayLike) -> TrackState:
        """Curvature, cant and heading (and their rates), gradient and d²D/ds² at ``s`` in
        one search.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        TrackState
            Each field an ndarray of the shape of ``s``.
        """
        s, sc, i, u = self._pieces.locate(s)
        inside = s == sc
        D = poly(self._dc, i, u)
        G = self.rail_spacing
        return TrackState(
            poly(self._kc, i, u),
            poly_rate(self._kc, i, u, inside),
            D,
            poly_rate(self._dc, i, u, inside),
            np.arcsin(D / G),
            self._pieces.heading(s, sc, i, u),
            self.gradient(s),
            poly_rate2(self._dc, i, u, inside),
        )

    # ---- summaries ----------------------------------------------------------------
    def curves(self) -> list[Curve]:
        """The curves of the line: runs of elements with curvature turning the same way.

        Returns
        -------
        list of Curve
            In order along the line (`Curve` has an example).
        """
        return find_curves(self.element_starts, self.elements)
