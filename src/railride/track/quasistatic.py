"""Quasi-static curving: track-plane lateral acceleration, cant deficiency, equilibrium.

Signs follow ``railride.track.geometry``: curvature κ > 0 to the left, cant D > 0 raises the
right rail, so both are positive on a canted left-hand curve and negative on a right-hand
one. All functions take SI values (speed m/s, curvature 1/m, cant m) and arrays broadcast.

G is the distance between the rail contact points; the default 1.5 m is the seed's
"G ≈ 1500 mm between rail contact points" (seed 000, Table 6) — 1435 mm gauge plus a
rail-head width. With G = 1435 mm the cant term changes by 4.5 %.

Two forms of the track-plane acceleration, named and tested:

- ``"linear"``: a = v²κ − g·D/G — the seed's Table 6 formula, small angles;
- ``"exact"``: a = v²κ·cos φ − g·sin φ with sin φ = D/G (φ the cant angle, plus any
  carbody ``tilt`` towards the curve centre, in rad, same sign as D).

a is the lateral acceleration in the track (or carbody) plane that the running gear must
provide towards the curve centre, positive to the left; a passenger feels −a. The
equilibrium cant and the cant deficiency use the linear definitions of practice,
D_eq = G·v²κ/g (11.8·V²/R mm with V in km/h, R in m) and I = D_eq − D.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from railride.constants import G as G_ACC
from railride.track.geometry import RAIL_SPACING


def plane_acceleration(
    speed: npt.ArrayLike, curvature: npt.ArrayLike, angle: npt.ArrayLike
) -> np.ndarray:
    """Lateral acceleration in a plane rolled by ``angle``: v²κ·cos φ − g·sin φ. The one
    place this formula is written; the curving scenario and the TCU's preview use it.

    Parameters
    ----------
    speed : array_like
        v (m/s).
    curvature : array_like
        κ (1/m), > 0 to the left.
    angle : array_like
        φ (rad): cant angle plus any tilt, positive raising the right rail.

    Returns
    -------
    ndarray
        a (m/s², y left), broadcast over the inputs.

    Examples
    --------
    On a level plane it is v²κ; rolled by φ = atan(v²κ/g) it is zero:

    >>> float(plane_acceleration(20.0, 1 / 400, 0.0))
    1.0
    >>> abs(float(plane_acceleration(20.0, 1 / 400, np.arctan(1.0 / G_ACC)))) < 1e-15
    True
    """
    phi = np.asarray(angle, dtype=float)
    v = np.asarray(speed, dtype=float)
    return v * v * np.asarray(curvature, dtype=float) * np.cos(phi) - G_ACC * np.sin(phi)


def lateral_acceleration(
    speed: npt.ArrayLike,
    curvature: npt.ArrayLike,
    cant: npt.ArrayLike,
    rail_spacing: float = RAIL_SPACING,
    *,
    tilt: npt.ArrayLike = 0.0,
    form: str = "linear",
) -> np.ndarray:
    """Track-plane (or, with ``tilt``, carbody-plane) lateral acceleration.

    Parameters
    ----------
    speed : array_like
        v (m/s).
    curvature : array_like
        κ (1/m), > 0 to the left.
    cant : array_like
        D (m), > 0 raising the right rail.
    rail_spacing : float, default 1.5
        G (m).
    tilt : array_like, default 0.0
        Carbody tilt towards the curve centre (rad, the sign of D).
    form : {"linear", "exact"}, default "linear"
        v²κ − g(D/G + tilt), or v²κ·cos φ − g·sin φ (module docstring).

    Returns
    -------
    ndarray
        a (m/s², y left), broadcast over the inputs.

    Raises
    ------
    ValueError
        An unknown ``form``.

    Examples
    --------
    Seed 000 Table 6: R = 400 m, D = 90 mm, 115 km/h gives 1.96 m/s².

    >>> round(float(lateral_acceleration(ms(115.0), 1 / 400, 0.09)), 2)
    1.96
    """
    v, k, d = (np.asarray(a, dtype=float) for a in (speed, curvature, cant))
    if form == "linear":
        return v * v * k - G_ACC * (d / rail_spacing + np.asarray(tilt, dtype=float))
    if form == "exact":
        return plane_acceleration(v, k, np.arcsin(d / rail_spacing) + np.asarray(tilt, dtype=float))
    raise ValueError(f"form must be 'linear' or 'exact', got {form!r}")


def equilibrium_cant(
    speed: npt.ArrayLike, curvature: npt.ArrayLike, rail_spacing: float = RAIL_SPACING
) -> np.ndarray:
    """Cant that balances the curve at a speed: G·v²κ/g.

    Parameters
    ----------
    speed : array_like
        v (m/s).
    curvature : array_like
        κ (1/m).
    rail_spacing : float, default 1.5
        G (m).

    Returns
    -------
    ndarray
        D_eq (m).

    Examples
    --------
    With G = 1.5 m this is the practice's 11.8·V²/R mm (V in km/h, R in m):

    >>> round(float(equilibrium_cant(ms(115.0), 1 / 400)) * 1000, 0), round(11.8 * 115**2 / 400, 0)
    (390.0, 390.0)
    """
    v = np.asarray(speed, dtype=float)
    return rail_spacing * v * v * np.asarray(curvature, dtype=float) / G_ACC


def cant_deficiency(
    speed: npt.ArrayLike,
    curvature: npt.ArrayLike,
    cant: npt.ArrayLike,
    rail_spacing: float = RAIL_SPACING,
) -> np.ndarray:
    """Cant deficiency I = D_eq − D; negative is cant excess.

    Parameters
    ----------
    speed : array_like
        v (m/s).
    curvature : array_like
        κ (1/m).
    cant : array_like
        D (m).
    rail_spacing : float, default 1.5
        G (m).

    Returns
    -------
    ndarray
        I (m).

    Examples
    --------
    At the equilibrium speed it is zero:

    >>> abs(float(cant_deficiency(equilibrium_speed(1 / 400, 0.09), 1 / 400, 0.09))) < 1e-15
    True
    """
    return equilibrium_cant(speed, curvature, rail_spacing) - np.asarray(cant, dtype=float)


def equilibrium_speed(
    curvature: npt.ArrayLike, cant: npt.ArrayLike, rail_spacing: float = RAIL_SPACING
) -> np.ndarray:
    """Speed at which a cant balances the curve: √(g·D/(G·κ)).

    Parameters
    ----------
    curvature : array_like
        κ (1/m).
    cant : array_like
        D (m).
    rail_spacing : float, default 1.5
        G (m).

    Returns
    -------
    ndarray
        v_eq (m/s): 0 without cant, inf on straight track, NaN if the cant leans away
        from the curve.

    Examples
    --------
    >>> round(float(kmh(equilibrium_speed(1 / 400, 0.09))), 1)  # √(90·400/11.8) km/h
    55.2
    """
    k, d = np.asarray(curvature, dtype=float), np.asarray(cant, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(G_ACC * d / (rail_spacing * k))


def max_speed(
    curvature: npt.ArrayLike,
    cant: npt.ArrayLike,
    deficiency_limit: float,
    rail_spacing: float = RAIL_SPACING,
) -> np.ndarray:
    """Highest speed with cant deficiency ≤ ``deficiency_limit``:
    √(g·(|D| + I_lim)/(G·|κ|)) with D counted positive when it leans into the curve.

    Parameters
    ----------
    curvature : array_like
        κ (1/m).
    cant : array_like
        D (m).
    deficiency_limit : float
        I_lim (m, unsigned).
    rail_spacing : float, default 1.5
        G (m).

    Returns
    -------
    ndarray
        v_max (m/s): inf on straight track, 0 where the cant leans away from the curve by
        more than the limit.

    Examples
    --------
    With no deficiency allowed it is the equilibrium speed:

    >>> bool(np.isclose(max_speed(1 / 400, 0.09, 0.0), equilibrium_speed(1 / 400, 0.09)))
    True
    """
    k, d = np.asarray(curvature, dtype=float), np.asarray(cant, dtype=float)
    leaning = np.where(np.sign(d) == np.sign(k), np.abs(d), -np.abs(d))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.sqrt(
            G_ACC * np.maximum(leaning + deficiency_limit, 0.0) / (rail_spacing * np.abs(k))
        )


def kmh(v: npt.ArrayLike) -> np.ndarray:
    """m/s → km/h.

    Parameters
    ----------
    v : array_like
        Speed (m/s).

    Returns
    -------
    ndarray
        The same speed (km/h).

    Examples
    --------
    >>> float(kmh(10.0))
    36.0
    """
    return np.asarray(v, dtype=float) * 3.6


def ms(v_kmh: npt.ArrayLike) -> np.ndarray:
    """km/h → m/s.

    Parameters
    ----------
    v_kmh : array_like
        Speed (km/h).

    Returns
    -------
    ndarray
        The same speed (m/s).

    Examples
    --------
    >>> float(ms(36.0))
    10.0
    """
    return np.asarray(v_kmh, dtype=float) / 3.6
