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

Every quantity is evaluated vectorised at any array of s by one sorted search over the
element pieces and a polynomial in u = s − s_element. Outside [0, L] the line continues with
the curvature and cant it has at its ends (their derivatives are zero there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any, NamedTuple, cast

import numpy as np
import numpy.typing as npt

from railride.errors import InputError

#: Shape polynomials f(ξ) = a1 ξ + a2 ξ² + a3 ξ³ of the change κ0 → κ1 over an element.
SHAPES = {
    "straight": (0.0, 0.0, 0.0),
    "arc": (0.0, 0.0, 0.0),
    "clothoid": (1.0, 0.0, 0.0),
    "bloss": (0.0, 3.0, -2.0),
}
TRANSITIONS = ("clothoid", "bloss")

#: Distance between rail contact points for standard gauge, 1500 mm (seed 000 Table 6,
#: "G ≈ 1500 mm between rail contact points"; 1435 mm gauge plus a rail-head width).
RAIL_SPACING = 1.5

#: Continuity tolerances between elements: curvature (1/m) and cant (m).
_KAPPA_TOL = 1e-9
_CANT_TOL = 1e-6
#: Largest heading change (rad) inside one quadrature piece; 8-point Gauss–Legendre is then
#: exact to round-off for the position integral.
_PIECE_ANGLE = 0.2
_GL_U, _GL_W = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True)
class Element:
    """One alignment element, signed by the conventions of this module.

    Attributes
    ----------
    kind : {"straight", "arc", "clothoid", "bloss"}
        Shape of the change of curvature and cant along the element (`SHAPES`).
    length : float
        Length along the centreline (m), > 0 (checked by `Line`).
    curvature_start, curvature_end : float
        Curvature κ at the two ends (1/m), positive to the left.
    cant_start, cant_end : float
        Cant D at the two ends (m), positive with the right rail higher.
    name : str
        Names the element in errors.

    Examples
    --------
    >>> straight(100.0)
    Element(kind='straight', length=100.0, curvature_start=0.0, curvature_end=0.0, cant_start=0.0, cant_end=0.0, name='straight')
    """

    kind: str
    length: float
    curvature_start: float = 0.0
    curvature_end: float = 0.0
    cant_start: float = 0.0
    cant_end: float = 0.0
    name: str = "element"


def straight(length: float, name: str = "straight") -> Element:
    """A straight without cant.

    Parameters
    ----------
    length : float
        Length (m).
    name : str, default "straight"
        Names the element in errors.

    Returns
    -------
    Element
        Kind "straight", zero curvature and cant.

    Examples
    --------
    >>> straight(250.0).length
    250.0
    """
    return Element("straight", length, name=name)


def arc(
    length: float, radius: float, direction: str, cant: float = 0.0, name: str = "arc"
) -> Element:
    """A circular arc.

    Parameters
    ----------
    length : float
        Arc length (m).
    radius : float
        Radius R (m), > 0.
    direction : {"left", "right"}
        Which way it turns.
    cant : float, default 0.0
        Unsigned cant (m), raising the outer rail.
    name : str, default "arc"
        Names the element in errors.

    Returns
    -------
    Element
        Curvature ±1/R and cant ±D, signed by the module's conventions (left positive).

    Raises
    ------
    InputError
        A radius not > 0 or a direction other than "left" or "right".

    Examples
    --------
    >>> element = arc(200.0, 400.0, "right", 0.09)
    >>> element.curvature_start, element.cant_start
    (-0.0025, -0.09)
    """
    sign = direction_sign(direction, name, "direction")
    if not radius > 0:
        raise InputError(f"radius must be > 0 m, got {radius}", key=f"{name}.radius")
    k = sign / radius
    return Element("arc", length, k, k, sign * cant, sign * cant, name=name)


def transition(
    kind: str,
    length: float,
    curvature_start: float,
    curvature_end: float,
    cant_start: float,
    cant_end: float,
    name: str = "transition",
) -> Element:
    """A clothoid or Bloss transition between signed curvatures and cants.

    Parameters
    ----------
    kind : {"clothoid", "bloss"}
        Curvature and cant linear in s (clothoid) or the Bloss cubic 3ξ² − 2ξ³.
    length : float
        Length (m).
    curvature_start, curvature_end : float
        Signed curvature at the ends (1/m), positive to the left.
    cant_start, cant_end : float
        Signed cant at the ends (m), positive with the right rail higher.
    name : str, default "transition"
        Names the element in errors.

    Returns
    -------
    Element
        The transition.

    Raises
    ------
    InputError
        A ``kind`` other than "clothoid" or "bloss", naming ``name``.

    Examples
    --------
    >>> transition("spiral", 50.0, 0.0, 1 / 400, 0.0, 0.09)
    Traceback (most recent call last):
    railride.errors.InputError: transition: unknown transition 'spiral'; expected one of ('clothoid', 'bloss')
    """
    if kind not in TRANSITIONS:
        raise InputError(f"unknown transition {kind!r}; expected one of {TRANSITIONS}", key=name)
    return Element(kind, length, curvature_start, curvature_end, cant_start, cant_end, name=name)


def direction_sign(direction: str, where: str, key: str) -> float:
    """The sign of curvature and cant of a curve turning ``direction``.

    Parameters
    ----------
    direction : str
        "left" or "right".
    where, key : str
        Where the direction was read (an element, a curve) and its field: the error names
        ``where.key``.

    Returns
    -------
    float
        +1.0 for "left", −1.0 for "right".

    Raises
    ------
    InputError
        Any other direction.

    Examples
    --------
    >>> direction_sign("right", "curve 3", "direction")
    -1.0
    """
    if direction == "left":
        return 1.0
    if direction == "right":
        return -1.0
    raise InputError(
        f"direction must be 'left' or 'right', got {direction!r}", key=f"{where}.{key}"
    )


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


@dataclass(frozen=True)
class Curve:
    """A curve of the line found from its elements (`Line.curves`).

    Attributes
    ----------
    btc, bcc, ecc, etc : float
        Distances s (m) of the beginning of the first transition, of the circular curve, its
        end and the end of the last transition; bcc = ecc = btc on a curve without an arc.
    radius : float
        Smallest radius of its arcs (m, unsigned); of its transitions when it has no arc.
    direction : {"left", "right"}
        Which way it turns.
    cant : float
        Largest cant along it (m, unsigned).

    Examples
    --------
    >>> line = Line([straight(100.0), transition("clothoid", 50.0, 0.0, 1 / 400, 0.0, 0.09),
    ...              arc(200.0, 400.0, "left", 0.09),
    ...              transition("bloss", 50.0, 1 / 400, 0.0, 0.09, 0.0), straight(100.0)])
    >>> line.curves()
    [Curve(btc=100.0, bcc=150.0, ecc=350.0, etc=400.0, radius=400.0, direction='left', cant=0.09)]
    """

    btc: float
    bcc: float
    ecc: float
    etc: float
    radius: float
    direction: str
    cant: float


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
        for e in self.elements:
            if e.kind not in SHAPES:
                raise self._error(
                    f"unknown element type {e.kind!r}; expected {tuple(SHAPES)}", f"{e.name}.type"
                )
            if not (math.isfinite(e.length) and e.length > 0):
                raise self._error(f"length must be > 0 m, got {e.length}", f"{e.name}.length")
            if e.kind == "straight" and (e.curvature_start or e.curvature_end):
                raise self._error("a straight has zero curvature", f"{e.name}.radius")
            if e.kind in ("straight", "arc") and (
                e.curvature_start != e.curvature_end or e.cant_start != e.cant_end
            ):
                raise self._error(
                    "curvature and cant are constant on this element", f"{e.name}.cant"
                )
            for key, c in (("cant_start", e.cant_start), ("cant_end", e.cant_end)):
                if not abs(c) < self.rail_spacing:
                    raise self._error(
                        f"|cant| must be < rail spacing {self.rail_spacing} m, got {c}",
                        f"{e.name}.{key}",
                    )
        for a, b in pairwise(self.elements):
            if abs(a.curvature_end - b.curvature_start) > _KAPPA_TOL:
                raise self._error(
                    f"curvature jumps from {a.curvature_end:.6g} to {b.curvature_start:.6g} 1/m "
                    f"after {a.name}; insert a transition",
                    f"{b.name}.radius",
                )
            if abs(a.cant_end - b.cant_start) > _CANT_TOL:
                raise self._error(
                    f"cant jumps from {a.cant_end * 1e3:.1f} to {b.cant_start * 1e3:.1f} mm after {a.name}",
                    f"{b.name}.cant",
                )
        for table, rows in (("gradient", self.gradients), ("speed", self.speeds)):
            starts = [r[0] for r in rows]
            if any(b <= a for a, b in pairwise(starts)):
                raise self._error("positions must increase", f"{table}.from_km")
        if any(not v > 0 for _, v in self.speeds):
            raise self._error("speeds must be > 0", "speed.speed_kmh")

    def _build_pieces(self) -> None:
        """Split elements into pieces of small heading change and store, per piece, the
        polynomial coefficients in u = s − s_element of κ, D and ψ and the piece's start
        point (x, y) from Gauss–Legendre integration of the heading."""
        starts: list[float] = []
        origin: list[float] = []
        kc: list[tuple[float, float, float, float]] = []
        dc: list[tuple[float, float, float, float]] = []
        psi0: list[float] = []
        x0: list[float] = []
        y0: list[float] = []
        s_elem, psi_elem, x, y = 0.0, 0.0, 0.0, 0.0
        self.element_starts: list[float] = []
        for e in self.elements:
            a1, a2, a3 = SHAPES[e.kind]
            L, dk, dd = e.length, e.curvature_end - e.curvature_start, e.cant_end - e.cant_start
            k = (e.curvature_start, dk * a1 / L, dk * a2 / L**2, dk * a3 / L**3)
            d = (e.cant_start, dd * a1 / L, dd * a2 / L**2, dd * a3 / L**3)
            turn = max(abs(e.curvature_start), abs(e.curvature_end)) * L
            n = max(1, math.ceil(turn / _PIECE_ANGLE))
            self.element_starts.append(s_elem)
            for j in range(n):
                u0, u1 = L * j / n, L * (j + 1) / n
                starts.append(s_elem + u0)
                origin.append(s_elem)
                kc.append(k)
                dc.append(d)
                psi0.append(psi_elem)
                x0.append(x)
                y0.append(y)
                dx, dy = _integrate_heading(
                    np.array([u0]),
                    np.array([u1]),
                    np.array([psi_elem]),
                    *(np.array([c]) for c in k),
                )
                x, y = x + dx[0], y + dy[0]
            psi_elem += _heading_poly(L, *k)
            s_elem += L
        self.length = s_elem
        self._starts = np.array(starts)
        self._origin = np.array(origin)
        self._kc = [np.ascontiguousarray(c) for c in np.array(kc).T]
        self._dc = [np.ascontiguousarray(c) for c in np.array(dc).T]
        self._psi0 = np.array(psi0)
        self._x0, self._y0 = np.array(x0), np.array(y0)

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
    def _locate(self, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        s = np.asarray(s, dtype=float)
        sc = np.clip(s, 0.0, self.length)
        i = np.clip(np.searchsorted(self._starts, sc, side="right") - 1, 0, len(self._starts) - 1)
        return s, sc, i, sc - self._origin.take(i)

    @staticmethod
    def _poly(c: list[np.ndarray], i: np.ndarray, u: np.ndarray) -> np.ndarray:
        c0, c1, c2, c3 = (a.take(i) for a in c)
        return ((c3 * u + c2) * u + c1) * u + c0

    @staticmethod
    def _poly_rate(
        c: list[np.ndarray], i: np.ndarray, u: np.ndarray, inside: np.ndarray
    ) -> np.ndarray:
        c1, c2, c3 = (a.take(i) for a in c[1:])
        return ((3.0 * c3 * u + 2.0 * c2) * u + c1) * inside

    @staticmethod
    def _poly_rate2(
        c: list[np.ndarray], i: np.ndarray, u: np.ndarray, inside: np.ndarray
    ) -> np.ndarray:
        c2, c3 = (a.take(i) for a in c[2:])
        return (6.0 * c3 * u + 2.0 * c2) * inside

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
        _, _, i, u = self._locate(s)
        return self._poly(self._kc, i, u)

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
        s, sc, i, u = self._locate(s)
        return self._poly_rate(self._kc, i, u, s == sc)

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
        s, sc, i, u = self._locate(s)
        return self._poly_rate2(self._kc, i, u, s == sc)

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
        _, _, i, u = self._locate(s)
        return self._poly(self._dc, i, u)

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
        s, sc, i, u = self._locate(s)
        return self._poly_rate(self._dc, i, u, s == sc)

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
        s, sc, i, u = self._locate(s)
        return self._poly_rate2(self._dc, i, u, s == sc)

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
        s, sc, i, u = self._locate(s)
        return self._heading(s, sc, i, u)

    def _heading(self, s: np.ndarray, sc: np.ndarray, i: np.ndarray, u: np.ndarray) -> np.ndarray:
        c0, c1, c2, c3 = (a.take(i) for a in self._kc)
        psi = self._psi0.take(i) + u * (c0 + u * (c1 / 2 + u * (c2 / 3 + u * c3 / 4)))
        return psi + self._poly(self._kc, i, u) * (s - sc)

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
        s, sc, i, u = self._locate(s)
        flat_s, flat_sc, flat_i, flat_u = (a.ravel() for a in np.broadcast_arrays(s, sc, i, u))
        x, y = np.empty(flat_s.shape), np.empty(flat_s.shape)
        for lo in range(0, flat_s.size, 65536):
            sl = slice(lo, lo + 65536)
            ii, uu = flat_i[sl], flat_u[sl]
            u0 = self._starts.take(ii) - self._origin.take(ii)
            dx, dy = _integrate_heading(
                u0, uu, self._psi0.take(ii), *(a.take(ii) for a in self._kc)
            )
            x[sl], y[sl] = self._x0.take(ii) + dx, self._y0.take(ii) + dy
        # beyond the ends: continue on the end curvature
        ds = flat_s - flat_sc
        if np.any(ds):
            psi = self._heading(flat_sc, flat_sc, flat_i, flat_u)
            k = self._poly(self._kc, flat_i, flat_u)
            chord = ds * np.sinc(k * ds / (2.0 * np.pi))
            x += chord * np.cos(psi + k * ds / 2.0)
            y += chord * np.sin(psi + k * ds / 2.0)
        return x.reshape(np.shape(s)), y.reshape(np.shape(s))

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
        s, sc, i, u = self._locate(s)
        inside = s == sc
        D = self._poly(self._dc, i, u)
        G = self.rail_spacing
        return TrackState(
            self._poly(self._kc, i, u),
            self._poly_rate(self._kc, i, u, inside),
            D,
            self._poly_rate(self._dc, i, u, inside),
            np.arcsin(D / G),
            self._heading(s, sc, i, u),
            self.gradient(s),
            self._poly_rate2(self._dc, i, u, inside),
        )

    # ---- summaries ----------------------------------------------------------------
    def curves(self) -> list[Curve]:
        """The curves of the line: runs of elements with curvature turning the same way.

        Returns
        -------
        list of Curve
            In order along the line (`Curve` has an example).
        """
        out: list[Curve] = []
        run: list[tuple[float, Element, float]] = []
        for s0, e in zip(self.element_starts, self.elements, strict=True):
            k = (
                e.curvature_start
                if abs(e.curvature_start) > abs(e.curvature_end)
                else e.curvature_end
            )
            side = np.sign(k)
            if run and side != run[0][2]:
                out.append(_curve_from(run))
                run = []
            if side:  # straights and cant ramps on straight track (κ = 0) end a curve
                run.append((s0, e, side))
        if run:
            out.append(_curve_from(run))
        return out


def _curve_from(run: list[tuple[float, Element, float]]) -> Curve:
    arcs = [(s0, e) for s0, e, _ in run if e.kind == "arc"]
    first_s, last_s, last_e = run[0][0], run[-1][0], run[-1][1]
    if arcs:
        bcc, ecc = arcs[0][0], arcs[-1][0] + arcs[-1][1].length
        radius = min(1.0 / abs(e.curvature_start) for _, e in arcs)
    else:
        bcc = ecc = first_s
        radius = min(1.0 / max(abs(e.curvature_start), abs(e.curvature_end)) for _, e, _ in run)
    cant = max(max(abs(e.cant_start), abs(e.cant_end)) for _, e, _ in run)
    return Curve(
        first_s,
        bcc,
        ecc,
        last_s + last_e.length,
        radius,
        "left" if run[0][2] > 0 else "right",
        cant,
    )


def _heading_poly(u: Any, c0: Any, c1: Any, c2: Any, c3: Any) -> Any:
    """∫₀ᵘ κ du for κ = c0 + c1 u + c2 u² + c3 u³."""
    return u * (c0 + u * (c1 / 2 + u * (c2 / 3 + u * c3 / 4)))


def _integrate_heading(
    u0: np.ndarray,
    u1: np.ndarray,
    psi_elem: np.ndarray,
    c0: np.ndarray,
    c1: np.ndarray,
    c2: np.ndarray,
    c3: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(∫ cos ψ, ∫ sin ψ) from u0 to u1 (arrays), ψ(u) = ψ_elem + ∫₀ᵘ κ; 8-point Gauss–Legendre."""
    half = 0.5 * (u1 - u0)
    t = (0.5 * (u1 + u0))[:, None] + half[:, None] * _GL_U[None, :]
    psi = psi_elem[:, None] + _heading_poly(t, c0[:, None], c1[:, None], c2[:, None], c3[:, None])
    return half * (np.cos(psi) @ _GL_W), half * (np.sin(psi) @ _GL_W)
