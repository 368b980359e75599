"""Equivalent conicity (EN 15302) and the Klingel wavelength of a free wheelset.

EN 15302 (Annex B) defines the equivalent conicity at amplitude ŷ from the wavelength λ of
the kinematic motion of a wheelset with the given rolling radius difference function:

    y'' = −Δr(y) / (2 e0 r0),        tan γe = (2π / λ)² e0 r0,

integrated in closed form by the first integral ψ² = (S(y₂) − S(y)) / (e0 r0) with
S = ∫Δr dy between the turning points y₁ = m − ŷ and y₂ = m + ŷ (S(y₁) = S(y₂); m ≠ 0 for an
asymmetric Δr). The product e0·r0 cancels: γe depends on Δr(y) alone. For a cone,
Δr = 2λy gives γe = λ at every amplitude.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
from scipy.optimize import brentq

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(400)
_THETA = 0.5 * np.pi * _NODES  # y = m + ŷ sin θ, θ in (−π/2, π/2)


def klingel_wavelength(conicity: npt.ArrayLike, r0: float, e0: float) -> np.ndarray:
    """Klingel wavelength of a free conical wheelset, 2π √(r0 e0 / λ).

    Parameters
    ----------
    conicity : array_like
        Equivalent conicity λ = tan γe (dimensionless), > 0.
    r0 : float
        Rolling radius (m).
    e0 : float
        Half the distance between the contact points (m).

    Returns
    -------
    ndarray
        Wavelength (m).

    Examples
    --------
    >>> round(float(klingel_wavelength(0.2, 0.46, 0.75)), 3)  # 2π √(0.46·0.75/0.2)
    8.252
    """
    return 2.0 * np.pi * np.sqrt(r0 * e0 / np.asarray(conicity, dtype=float))


def equivalent_conicity(
    y: npt.ArrayLike, delta_r: npt.ArrayLike, amplitudes: npt.ArrayLike
) -> np.ndarray:
    """Equivalent conicity tan γe (EN 15302) from a rolling radius difference function.

    Parameters
    ----------
    y : array_like, shape (n,)
        Lateral displacements (m), increasing.
    delta_r : array_like, shape (n,)
        Δr(y) = r_left − r_right (m).
    amplitudes : array_like
        Amplitudes ŷ of the kinematic motion (m).

    Returns
    -------
    ndarray, shape (len(amplitudes),)
        tan γe (dimensionless) per amplitude; NaN where the motion leaves the grid.

    Examples
    --------
    A cone of conicity λ, Δr = 2λy, gives λ at every amplitude:

    >>> y = np.linspace(-0.01, 0.01, 2001)
    >>> [round(float(c), 3) for c in equivalent_conicity(y, 2 * 0.15 * y, [0.002, 0.006])]
    [0.15, 0.15]
    """
    y, dr = np.asarray(y, dtype=float), np.asarray(delta_r, dtype=float)
    S = np.concatenate([[0.0], np.cumsum(0.5 * (dr[1:] + dr[:-1]) * np.diff(y))])

    def Sat(v: npt.ArrayLike) -> np.ndarray:
        return np.interp(np.asarray(v, dtype=float), y, S)

    out: list[float] = []
    for amp in np.atleast_1d(np.asarray(amplitudes, dtype=float)):
        lo, hi = y[0] + amp, y[-1] - amp

        def balance(m: float, amp: float = amp) -> float:
            return float(Sat(m + amp) - Sat(m - amp))

        if not (amp > 0 and lo < hi and balance(lo) <= 0.0 <= balance(hi)):
            out.append(np.nan)
            continue
        m = (
            brentq(balance, lo, hi, xtol=1e-12)
            if balance(lo) < 0.0 < balance(hi)
            else (lo if balance(lo) == 0 else hi)
        )
        yy = m + amp * np.sin(_THETA)
        head = np.maximum(Sat(m + amp) - Sat(yy), 1e-30)
        half = 0.5 * np.pi * np.sum(_WEIGHTS * amp * np.cos(_THETA) / np.sqrt(head))
        out.append(float((np.pi / half) ** 2))  # λ = 2·half (e0 r0 = 1): tan γe = 4π²/λ²
    return np.array(out)
