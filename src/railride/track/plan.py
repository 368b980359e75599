"""A line's pieces and its plan position: the clothoid maths of `railride.track.geometry`.

Per element, curvature κ and cant D are cubic polynomials in u = s − s_element (the
change κ0 → κ1 times the element's shape f(ξ), `railride.track.elements.SHAPES`); the
heading is their integral ψ = ψ_element + ∫₀ᵘ κ du, a quartic; the plan position is
(∫ cos ψ, ∫ sin ψ), which has no closed form on a transition (the Fresnel integrals of a
clothoid): each element is cut into pieces over which the heading turns by at most
PIECE_ANGLE, and each piece is integrated by 8-point Gauss–Legendre quadrature, exact to
round-off there.
"""

from __future__ import annotations

import math
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt

from railride.track.elements import SHAPES, Element

#: Largest heading change (rad) inside one quadrature piece; 8-point Gauss–Legendre is then
#: exact to round-off for the position integral.
PIECE_ANGLE = 0.2
_GL_U, _GL_W = np.polynomial.legendre.leggauss(8)


class Pieces(NamedTuple):
    """The pieces of a line (`pieces`), each array with one entry per piece.

    Attributes
    ----------
    starts : ndarray, shape (n,)
        Distance s at which each piece starts (m), increasing.
    origin : ndarray, shape (n,)
        Distance s at which its element starts (m): u = s − origin.
    kc, dc : list of 4 ndarray, shape (n,)
        Coefficients c0..c3 of κ(u) (1/m, 1/m², 1/m³, 1/m⁴) and D(u) (m, m/m, 1/m, 1/m²).
    psi0 : ndarray, shape (n,)
        Heading at its element's start (rad).
    x0, y0 : ndarray, shape (n,)
        Plan point at the piece's start (m).
    element_starts : list of float
        Distance s at which each element starts (m).
    length : float
        Length of the line (m).
    """

    starts: np.ndarray
    origin: np.ndarray
    kc: list[np.ndarray]
    dc: list[np.ndarray]
    psi0: np.ndarray
    x0: np.ndarray
    y0: np.ndarray
    element_starts: list[float]
    length: float

    def locate(self, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The piece of each s and the distance into its element.

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        s : ndarray
            ``s`` as floats.
        sc : ndarray
            ``s`` clipped to the line [0, length] (m).
        i : ndarray of int
            The piece of ``sc``.
        u : ndarray
            ``sc`` − its element's start (m).
        """
        s = np.asarray(s, dtype=float)
        sc = np.clip(s, 0.0, self.length)
        i = np.clip(np.searchsorted(self.starts, sc, side="right") - 1, 0, len(self.starts) - 1)
        return s, sc, i, sc - self.origin.take(i)

    def heading(self, s: np.ndarray, sc: np.ndarray, i: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The heading at s, continued beyond the ends on the end curvature.

        Parameters
        ----------
        s, sc, i, u : ndarray
            As `locate` returns them.

        Returns
        -------
        ndarray, shape of ``s``
            Heading ψ (rad), anticlockwise from x.
        """
        c0, c1, c2, c3 = (a.take(i) for a in self.kc)
        psi = self.psi0.take(i) + heading_change(u, c0, c1, c2, c3)
        return psi + poly(self.kc, i, u) * (s - sc)

    def position(self, s: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Plan position of the centreline at ``s``, (0, 0) at s = 0; beyond the ends on
        the end curvature (an exact arc or straight).

        Parameters
        ----------
        s : array_like
            Distances along the line (m).

        Returns
        -------
        x, y : ndarray, shape of ``s``
            Plan coordinates (m), x forward at s = 0, y to the left.
        """
        s, sc, i, u = self.locate(s)
        flat_s, flat_sc, flat_i, flat_u = (a.ravel() for a in np.broadcast_arrays(s, sc, i, u))
        x, y = np.empty(flat_s.shape), np.empty(flat_s.shape)
        for lo in range(0, flat_s.size, 65536):
            sl = slice(lo, lo + 65536)
            ii, uu = flat_i[sl], flat_u[sl]
            u0 = self.starts.take(ii) - self.origin.take(ii)
            dx, dy = integrate_heading(u0, uu, self.psi0.take(ii), *(a.take(ii) for a in self.kc))
            x[sl], y[sl] = self.x0.take(ii) + dx, self.y0.take(ii) + dy
        # beyond the ends: continue on the end curvature
        ds = flat_s - flat_sc
        if np.any(ds):
            psi = self.heading(flat_sc, flat_sc, flat_i, flat_u)
            k = poly(self.kc, flat_i, flat_u)
            chord = ds * np.sinc(k * ds / (2.0 * np.pi))
            x += chord * np.cos(psi + k * ds / 2.0)
            y += chord * np.sin(psi + k * ds / 2.0)
        return x.reshape(np.shape(s)), y.reshape(np.shape(s))


def pieces(elements: list[Element]) -> Pieces:
    """Split elements into pieces of small heading change: per piece the polynomial
    coefficients of κ and D in u = s − s_element, and the piece's start point (x, y) from
    the Gauss–Legendre integral of the heading.

    Parameters
    ----------
    elements : list of Element
        The elements in order from s = 0, checked (`railride.track.elements.check_elements`).

    Returns
    -------
    Pieces

    Examples
    --------
    A quarter circle of radius 100 m (π/2 rad: 8 pieces), ending 100 m ahead and 100 m
    to the left:

    >>> from railride.track.elements import arc
    >>> p = pieces([arc(50 * np.pi, 100.0, "left")])
    >>> len(p.starts), p.length == 50 * np.pi
    (8, True)
    >>> dx, dy = integrate_heading(p.starts[-1:] - p.origin[-1:], np.array([p.length]),
    ...                            p.psi0[-1:], *(c[-1:] for c in p.kc))
    >>> round(float(p.x0[-1] + dx[0]), 9), round(float(p.y0[-1] + dy[0]), 9)
    (100.0, 100.0)
    """
    starts: list[float] = []
    origin: list[float] = []
    kc: list[tuple[float, float, float, float]] = []
    dc: list[tuple[float, float, float, float]] = []
    psi0: list[float] = []
    x0: list[float] = []
    y0: list[float] = []
    s_elem, psi_elem, x, y = 0.0, 0.0, 0.0, 0.0
    element_starts: list[float] = []
    for e in elements:
        a1, a2, a3 = SHAPES[e.kind]
        L, dk, dd = e.length, e.curvature_end - e.curvature_start, e.cant_end - e.cant_start
        k = (e.curvature_start, dk * a1 / L, dk * a2 / L**2, dk * a3 / L**3)
        d = (e.cant_start, dd * a1 / L, dd * a2 / L**2, dd * a3 / L**3)
        turn = max(abs(e.curvature_start), abs(e.curvature_end)) * L
        n = max(1, math.ceil(turn / PIECE_ANGLE))
        element_starts.append(s_elem)
        for j in range(n):
            u0, u1 = L * j / n, L * (j + 1) / n
            starts.append(s_elem + u0)
            origin.append(s_elem)
            kc.append(k)
            dc.append(d)
            psi0.append(psi_elem)
            x0.append(x)
            y0.append(y)
            dx, dy = integrate_heading(
                np.array([u0]),
                np.array([u1]),
                np.array([psi_elem]),
                *(np.array([c]) for c in k),
            )
            x, y = x + dx[0], y + dy[0]
        psi_elem += heading_change(L, *k)
        s_elem += L
    return Pieces(
        np.array(starts),
        np.array(origin),
        [np.ascontiguousarray(c) for c in np.array(kc).T],
        [np.ascontiguousarray(c) for c in np.array(dc).T],
        np.array(psi0),
        np.array(x0),
        np.array(y0),
        element_starts,
        s_elem,
    )


def poly(c: list[np.ndarray], i: np.ndarray, u: np.ndarray) -> np.ndarray:
    """A quantity's cubic c0 + c1 u + c2 u² + c3 u³ on pieces ``i``.

    Parameters
    ----------
    c : list of 4 ndarray, shape (n_pieces,)
        Coefficients per piece (`Pieces.kc`, `Pieces.dc`).
    i : ndarray of int
        The piece of each point.
    u : ndarray, shape of ``i``
        Distance into the element (m).

    Returns
    -------
    ndarray, shape of ``i``
        The quantity (κ in 1/m, D in m).
    """
    c0, c1, c2, c3 = (a.take(i) for a in c)
    return ((c3 * u + c2) * u + c1) * u + c0


def poly_rate(c: list[np.ndarray], i: np.ndarray, u: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """d/du of the cubic (`poly`), zero off the line.

    Parameters
    ----------
    c, i, u
        As for `poly`.
    inside : ndarray of bool, shape of ``i``
        Whether the point is on the line (beyond its ends the quantity is constant).

    Returns
    -------
    ndarray, shape of ``i``
        The rate (dκ/ds in 1/m², dD/ds in m/m).
    """
    c1, c2, c3 = (a.take(i) for a in c[1:])
    return ((3.0 * c3 * u + 2.0 * c2) * u + c1) * inside


def poly_rate2(c: list[np.ndarray], i: np.ndarray, u: np.ndarray, inside: np.ndarray) -> np.ndarray:
    """d²/du² of the cubic (`poly`), zero off the line.

    Parameters
    ----------
    c, i, u, inside
        As for `poly_rate`.

    Returns
    -------
    ndarray, shape of ``i``
        The second derivative (d²κ/ds² in 1/m³, d²D/ds² in 1/m).
    """
    c2, c3 = (a.take(i) for a in c[2:])
    return (6.0 * c3 * u + 2.0 * c2) * inside


def heading_change(u: Any, c0: Any, c1: Any, c2: Any, c3: Any) -> Any:
    """The heading turned from the element's start, ∫₀ᵘ κ du for κ = c0 + c1 u + c2 u² + c3 u³.

    Parameters
    ----------
    u : float or ndarray
        Distance from the element's start (m).
    c0, c1, c2, c3 : float or ndarray, broadcastable with ``u``
        Coefficients of κ(u) (1/m, 1/m², 1/m³, 1/m⁴).

    Returns
    -------
    float or ndarray
        Heading change (rad), of the broadcast shape.

    Examples
    --------
    >>> heading_change(50.0, 0.0, 1 / 20_000, 0.0, 0.0)  # 50 m of clothoid to R = 400 m
    0.0625
    """
    return u * (c0 + u * (c1 / 2 + u * (c2 / 3 + u * c3 / 4)))


def integrate_heading(
    u0: np.ndarray,
    u1: np.ndarray,
    psi_elem: np.ndarray,
    c0: np.ndarray,
    c1: np.ndarray,
    c2: np.ndarray,
    c3: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(∫ cos ψ, ∫ sin ψ) from u0 to u1, ψ(u) = ψ_elem + ∫₀ᵘ κ; 8-point Gauss–Legendre.

    Parameters
    ----------
    u0, u1 : ndarray, shape (n,)
        Limits, distances from the element's start (m).
    psi_elem : ndarray, shape (n,)
        Heading at the element's start (rad).
    c0, c1, c2, c3 : ndarray, shape (n,)
        Coefficients of κ(u) (1/m, 1/m², 1/m³, 1/m⁴).

    Returns
    -------
    dx, dy : ndarray, shape (n,)
        The plan displacement from u0 to u1 (m).
    """
    half = 0.5 * (u1 - u0)
    t = (0.5 * (u1 + u0))[:, None] + half[:, None] * _GL_U[None, :]
    psi = psi_elem[:, None] + heading_change(t, c0[:, None], c1[:, None], c2[:, None], c3[:, None])
    return half * (np.cos(psi) @ _GL_W), half * (np.sin(psi) @ _GL_W)
