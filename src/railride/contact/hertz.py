"""Hertz normal contact of two bodies from their principal relative curvatures.

A = ½(1/R1x + 1/R2x) along the rolling direction x, B = ½(1/R1y + 1/R2y) across it (1/m,
convex positive). The contact ellipse has semi-axes a (along x) and b (across), with
(Johnson, Contact Mechanics, §4.2), for a ≥ b and e² = 1 − (b/a)²:

    B/A = ((a/b)² E(e) − K(e)) / (K(e) − E(e)),   a³ = 3N (K − E) / (2π E* e² A),
    p0 = 3N / (2π a b),   approach δ = p0 b K(e) / E*,

K, E the complete elliptic integrals; the Hertz coefficients m, n are a, b over
(3N / (4E*(A + B)))^(1/3) (both 1 for a circle).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy.special import ellipe, ellipk

_K = np.geomspace(1e-3, 1.0, 4001)[:-1]  # b/a < 1: the table B/A(b/a)
_M = 1.0 - _K**2
_RATIO = (ellipe(_M) / _K**2 - ellipk(_M)) / (ellipk(_M) - ellipe(_M))


@dataclass(frozen=True)
class Ellipse:
    """Hertz contact: semi-axes a (rolling direction), b (m), peak pressure p0 (Pa), approach (m).

    Attributes
    ----------
    a, b : ndarray
        Semi-axes along the rolling direction and across it (m).
    p0 : ndarray
        Peak pressure (Pa).
    approach : ndarray
        Approach δ of the two bodies (m).
    m, n : ndarray
        Hertz coefficients: a and b over (3N / (4E*(A + B)))^(1/3) (dimensionless; both 1
        for a circle).
    """

    a: np.ndarray
    b: np.ndarray
    p0: np.ndarray
    approach: np.ndarray
    m: np.ndarray
    n: np.ndarray


def combined_modulus(
    E1: float, nu1: float, E2: float | None = None, nu2: float | None = None
) -> float:
    """Combined modulus of two elastic bodies: 1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2.

    Parameters
    ----------
    E1 : float
        Young's modulus of the first body (Pa).
    nu1 : float
        Its Poisson's ratio.
    E2, nu2 : float, optional
        Those of the second body (each by default the first's).

    Returns
    -------
    float
        E* (Pa).

    Examples
    --------
    Steel on steel, E = 210 GPa, ν = 0.3: E* = E / (2(1 − ν²)).

    >>> round(combined_modulus(210e9, 0.3) / 1e9, 2)
    115.38
    """
    E2 = E1 if E2 is None else E2
    nu2 = nu1 if nu2 is None else nu2
    return 1.0 / ((1 - nu1**2) / E1 + (1 - nu2**2) / E2)


def ellipse(A: npt.ArrayLike, B: npt.ArrayLike, N: npt.ArrayLike, E_star: float) -> Ellipse:
    """The Hertz contact ellipse.

    Parameters
    ----------
    A : array_like
        Curvature sum along the rolling direction (1/m, > 0).
    B : array_like
        Curvature sum across it (1/m, > 0).
    N : array_like
        Normal force (N); broadcast with A and B.
    E_star : float
        Combined modulus E* (Pa), `combined_modulus`.

    Returns
    -------
    Ellipse
        Semi-axes a, b (m), peak pressure p0 (Pa), approach (m), Hertz coefficients m, n,
        broadcast over the inputs.

    Raises
    ------
    ValueError
        A or B not positive.

    Examples
    --------
    Equal sums give a circle, a³ = 3N/(8E*A), with p0 = 3N/(2πa²):

    >>> e = ellipse(50.0, 50.0, 1e5, 1.15e11)
    >>> a = (3 * 1e5 / (8 * 1.15e11 * 50.0)) ** (1 / 3)
    >>> round(float(e.a / a), 6), round(float(e.b / a), 6), round(float(e.p0 * 2 * np.pi * a**2 / 3e5), 6)
    (1.0, 1.0, 1.0)
    """
    A, B, N = (np.asarray(v, dtype=float) for v in (A, B, N))
    if np.any(A <= 0) or np.any(B <= 0):
        raise ValueError("Hertz contact needs positive curvature sums A and B")
    swap = A > B  # the major axis lies along the smaller sum
    lo, hi = np.where(swap, B, A), np.where(swap, A, B)
    ratio = hi / lo
    k = np.where(ratio <= 1.0 + 1e-12, 1.0, np.interp(-ratio, -_RATIO, _K))  # _RATIO falls with k
    m = 1.0 - k**2
    Kk, Ek = ellipk(m), ellipe(m)
    gap = np.where(m > 1e-9, (Kk - Ek) / np.maximum(m, 1e-300), np.pi / 4.0)  # (K − E)/e² → π/4
    major = np.cbrt(3.0 * N * gap / (2.0 * np.pi * E_star * lo))
    minor = k * major
    p0 = 3.0 * N / (2.0 * np.pi * major * minor)
    approach = p0 * minor * Kk / E_star
    scale = np.cbrt(3.0 * N / (4.0 * E_star * (A + B)))
    a, b = np.where(swap, minor, major), np.where(swap, major, minor)
    return Ellipse(a, b, p0, approach, a / scale, b / scale)
