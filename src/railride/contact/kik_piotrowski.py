"""Non-Hertzian normal contact by the simplified method of Kik and Piotrowski (VSD 46, 2008).

Given the undeformed separation h(x, y) = A x² + f(y) around the point of first contact
(A the curvature sum along the rolling direction x, f(y) ≥ 0 the lateral separation, from the
profiles, with f(0) = 0):

- the patch is where the bodies interpenetrate by a virtual penetration ε·δ: on each strip y,
  |x| ≤ l(y) = √((εδ − f(y)) / A);
- the pressure is semi-elliptical along x, p = p0 √((εδ − f(y) − A x²) / (εδ));
- p0 makes the elastic displacement at the point of first contact (Boussinesq, both bodies)
  equal to the approach δ: δ = (1/πE*) ∬ p / r dA; δ is the root of N(δ) = ∬ p dA.

For a quadratic f = B y² with A = B and ε = ½ this is Hertz's solution exactly; Kik and
Piotrowski recommend ε = 0.55 for wheel–rail contact.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

EPSILON = 0.55  # Kik & Piotrowski 2008: virtual penetration / approach
_G, _GW = np.polynomial.legendre.leggauss(48)  # x = l sin t on each half of (−π/2, π/2): nodes
_T = np.concatenate(
    [0.25 * np.pi * (_G - 1.0), 0.25 * np.pi * (_G + 1.0)]
)  # gather at x = 0, where
_W = np.concatenate([0.25 * np.pi * _GW, 0.25 * np.pi * _GW])  # 1/r is log-singular


@dataclass(frozen=True)
class Patch:
    """A Kik–Piotrowski patch: strip centres y and half-lengths l (m), peak pressure p0 (Pa), approach (m).

    Attributes
    ----------
    y : ndarray, shape (n,)
        Strip centres, the uniform lateral grid (m).
    half_length : ndarray, shape (n,)
        Half-length of each strip along the rolling direction (m; 0 outside the patch).
    dy : float
        Strip width, the grid step (m).
    p0 : float
        Peak pressure (Pa).
    approach : float
        Approach δ (m).
    epsilon : float
        Virtual penetration over approach (dimensionless).
    """

    y: np.ndarray
    half_length: np.ndarray
    dy: float
    p0: float
    approach: float
    epsilon: float

    @property
    def area(self) -> float:
        """Contact area (m²)."""
        return float(np.sum(2.0 * self.half_length) * self.dy)

    @property
    def width(self) -> float:
        """Lateral extent of the strips in contact (m)."""
        inside = self.half_length > 0
        return float((np.count_nonzero(inside)) * self.dy)

    def pressure(self, x: npt.ArrayLike, y: npt.ArrayLike) -> np.ndarray:
        """The pressure: semi-elliptical along x on each strip.

        Parameters
        ----------
        x, y : array_like
            Points (m): x along the rolling direction from the point of first contact, y
            across; broadcast together.

        Returns
        -------
        ndarray
            p (Pa), 0 outside the patch.
        """
        l = np.interp(np.asarray(y, dtype=float), self.y, self.half_length, left=0.0, right=0.0)
        lmax = np.max(self.half_length)
        with np.errstate(invalid="ignore", divide="ignore"):
            q = np.where(
                l > 0, (l / lmax) ** 2 * (1.0 - (np.asarray(x) / np.where(l > 0, l, 1.0)) ** 2), 0.0
            )
        return self.p0 * np.sqrt(np.maximum(q, 0.0))


def _strips(y: np.ndarray, f: np.ndarray, A: float, virtual: float) -> np.ndarray:
    """Half-lengths l(y) of the interpenetration region at virtual penetration `virtual`."""
    return np.sqrt(np.maximum(virtual - f, 0.0) / A)


def _response(
    y: np.ndarray, dy: float, l: np.ndarray, lmax: float, x0: float = 0.0
) -> tuple[float, float]:
    """∬ (p/p0)/r dA at the origin, and ∬ (p/p0) dA, for the semi-elliptical strips l(y)."""
    inside = l > 0
    yc, lc = y[inside], l[inside]
    x = lc[:, None] * np.sin(_T)[None, :]  # (strips, nodes)
    weight = (
        (lc / lmax)[:, None] * np.cos(_T)[None, :] * lc[:, None] * np.cos(_T)[None, :] * _W[None, :]
    )
    ax = np.maximum(np.abs(x - x0), 1e-12)
    y1, y2 = (yc - 0.5 * dy)[:, None], (yc + 0.5 * dy)[:, None]
    kernel = np.arcsinh(y2 / ax) - np.arcsinh(y1 / ax)  # ∫ dy / √(x² + y²) over the strip
    return float(np.sum(weight * kernel)), float(np.sum((lc / lmax) * 0.5 * np.pi * lc) * dy)


def patch(
    y: npt.ArrayLike,
    f: npt.ArrayLike,
    A: float,
    N: float,
    E_star: float,
    epsilon: float = EPSILON,
) -> Patch:
    """The Kik–Piotrowski patch of a lateral separation.

    Parameters
    ----------
    y : array_like, shape (n,)
        Uniform lateral grid (m), through 0 (the point of first contact).
    f : array_like, shape (n,)
        Lateral separation f(y) (m, ≥ 0, f(0) = 0), e.g. from
        `railride.contact.geometry.separation`.
    A : float
        Curvature sum along the rolling direction (1/m, > 0).
    N : float
        Normal force (N, > 0).
    E_star : float
        Combined modulus E* (Pa), `railride.contact.hertz.combined_modulus`.
    epsilon : float, default EPSILON
        Virtual penetration over approach (Kik & Piotrowski: 0.55; 0.5 gives Hertz for a
        quadratic f).

    Returns
    -------
    Patch
        Strips, peak pressure, approach.

    Raises
    ------
    ValueError
        A or N not positive, f negative, or y not uniform.

    Examples
    --------
    With f = A y² and ε = ½ it is Hertz's circle, a³ = 3N/(8 E* A):

    >>> y = np.linspace(-0.01, 0.01, 401)
    >>> p = patch(y, 50.0 * y**2, 50.0, 1e5, 1.15e11, epsilon=0.5)
    >>> round(float(np.max(p.half_length)) / (3 * 1e5 / (8 * 1.15e11 * 50.0)) ** (1 / 3), 2)
    1.0
    """
    y, f = np.asarray(y, dtype=float), np.asarray(f, dtype=float)
    dy = float(y[1] - y[0])
    if not (A > 0 and N > 0 and np.all(f >= -1e-12) and np.allclose(np.diff(y), dy)):
        raise ValueError("Kik–Piotrowski needs A > 0, N > 0, f ≥ 0 on a uniform grid")

    def load(delta: float) -> tuple[float, float, np.ndarray]:
        l = _strips(y, f, A, epsilon * delta)
        lmax = np.sqrt(epsilon * delta / A)
        displacement, integral = _response(y, dy, l, lmax)
        p0 = np.pi * E_star * delta / displacement
        return p0 * integral, p0, l

    hi = 1e-6
    while load(hi)[0] < N:
        hi *= 2.0
    delta = brentq(
        lambda d: load(d)[0] - N, hi / 2.0 if hi > 1e-6 else 1e-12, hi, xtol=1e-15, rtol=1e-10
    )
    _, p0, l = load(delta)
    return Patch(y, l, dy, float(p0), float(delta), epsilon)
