"""Closed-loop modes of a linear active suspension beside the passive vehicle's modes.

The closed loop's eigenvalues μ (`railride.control.linear.closed_loop`) are turned into
continuous rates s = ln(μ)/dt: frequency |s|/2π (Hz), damping ratio ζ = −Re s/|s|. Each
mode of the passive vehicle (`railride.model.modes`, dampers in place, no force) is paired
with the closed-loop mode nearest in frequency among those whose shape in the generalised
coordinates q is alike, by the modal assurance criterion MAC = |φ_pᴴ φ_c|² / (|φ_p|² |φ_c|²)
≥ `MAC_MIN` (1: the same shape; φ = √m q, mass-weighted, so that a light bogie's share of
the shape does not outweigh the car body's); an overdamped pair (real poles, ζ ≥ 1) counts too. A
closed-loop mode less damped than its passive mode is flagged: the controller may improve
Wz while that mode rings longer (e.g. a car body bounce the actuators no longer damp).
"""

from __future__ import annotations

import numpy as np

from railride.control.linear import LinearForm, closed_loop
from railride.model.modes import first_order_matrix, modes

BODY_MODES_HZ = 30.0  # the passive modes compared: those in the Wz band (seed 001: 0–25 Hz)
POLES_HZ = 100.0  # poles listed: above the actuator loops' crossover (ZN: ≈ 56 Hz), below the
# wheelset-on-track modes (≈ 200 Hz at ζ ≈ 0.01 in seed 001) that no controller here moves
MAC_MIN = 0.5  # a closed-loop mode of a shape less alike than this is not the passive one


def _mac(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """MAC of the column ``a`` against every column of ``b``."""
    return np.abs(a.conj() @ b) ** 2 / ((np.abs(a) ** 2).sum() * (np.abs(b) ** 2).sum(axis=0))


def poles(s: np.ndarray, max_hz: float) -> list[dict]:
    """The oscillatory poles (Im s > 0) below ``max_hz``, by frequency.

    Parameters
    ----------
    s : ndarray of complex, shape (n,)
        Continuous rates s = ln(μ)/dt (1/s).
    max_hz : float
        Highest natural frequency |s|/2π kept (Hz).

    Returns
    -------
    list of dict
        Per pole, ascending in frequency: "hz" (|s|/2π, Hz) and "damping_ratio"
        (ζ = −Re s/|s|).

    Examples
    --------
    A 1 Hz pole at ζ = 0.1, its conjugate, a real pole and a 200 Hz pole:

    >>> import numpy as np
    >>> w = 2 * np.pi
    >>> s = np.array([w * (-0.1 + 1j * 0.99**0.5), w * (-0.1 - 1j * 0.99**0.5), -5.0, 400j * np.pi])
    >>> [{k: round(v, 9) for k, v in p.items()} for p in poles(s, 100.0)]
    [{'hz': 1.0, 'damping_ratio': 0.1}]
    """
    s = s[(s.imag > 0) & (np.abs(s) <= 2 * np.pi * max_hz)]
    return [
        {"hz": float(abs(x) / (2 * np.pi)), "damping_ratio": float(-x.real / abs(x))}
        for x in sorted(s, key=abs)
    ]


def compare(passive_model, d, commands: np.ndarray, form: LinearForm) -> dict:
    """The closed loop's modes beside the passive vehicle's (module docstring).

    Parameters
    ----------
    passive_model : LinearModel
        The passive vehicle (dampers in place, no actuator force).
    d : DiscreteModel
        The discrete plant with the actuators.
    commands : ndarray of int, shape (n_u,)
        The input columns the controller sets.
    form : LinearForm
        The controller, reading all of ``d``'s output rows.

    Returns
    -------
    dict
        "poles": the closed loop's oscillatory poles below `POLES_HZ` (`poles`);
        "least_damped": the one of smallest ζ (None if none); "versus_passive": per passive
        mode below `BODY_MODES_HZ`, a dict of "mode" (label), "passive_hz",
        "passive_damping_ratio", "closed_loop_hz" and "closed_loop_damping_ratio" (None
        when no closed-loop mode has MAC ≥ `MAC_MIN`), "mac" and "less_damped".

    References
    ----------
    R. J. Allemang and D. L. Brown, "A correlation coefficient for modal vector analysis",
    Proceedings of the 1st International Modal Analysis Conference, 110–116, 1982 (MAC).
    """
    n = passive_model.ndof
    mu, vectors = np.linalg.eig(closed_loop(d, commands, form))
    keep = (mu.imag >= 0) & ~((mu.imag == 0) & (mu.real <= 0)) & (np.abs(mu) > 0)
    s = np.log(mu[keep]) / d.dt
    weight = np.sqrt(np.diag(passive_model.M))[:, None]  # mass-weighted: the car body counts most
    shapes = weight * vectors[:n, keep]
    frequency = np.abs(s) / (2 * np.pi)
    damping = np.where(s.imag > 0, -s.real / np.maximum(np.abs(s), 1e-300), 1.0)
    lam, passive_vectors = np.linalg.eig(first_order_matrix(passive_model))
    rows = []
    for mode in modes(passive_model):
        if mode.frequency_hz > BODY_MODES_HZ or mode.eigenvalue.imag <= 0:
            continue
        shape = weight[:, 0] * passive_vectors[:n, int(np.argmin(np.abs(lam - mode.eigenvalue)))]
        mac = _mac(shape, shapes)
        alike = np.flatnonzero(mac >= MAC_MIN)
        row = {
            "mode": mode.label,
            "passive_hz": mode.frequency_hz,
            "passive_damping_ratio": mode.damping_ratio,
        }
        if alike.size == 0:
            rows.append(
                {
                    **row,
                    "closed_loop_hz": None,
                    "closed_loop_damping_ratio": None,
                    "mac": float(mac.max()),
                    "less_damped": False,
                }
            )
            continue
        j = alike[
            np.argmin(np.abs(np.log(np.maximum(frequency[alike], 1e-300) / mode.frequency_hz)))
        ]
        rows.append(
            {
                **row,
                "closed_loop_hz": float(frequency[j]),
                "closed_loop_damping_ratio": float(damping[j]),
                "mac": float(mac[j]),
                "less_damped": bool(damping[j] < mode.damping_ratio),
            }
        )
    found = poles(s, POLES_HZ)
    return {
        "poles": found,
        "least_damped": min(found, key=lambda p: p["damping_ratio"], default=None),
        "versus_passive": rows,
    }


def warnings(name: str, rows: list[dict]) -> list[str]:
    """One line per closed-loop mode less damped than the passive one.

    Parameters
    ----------
    name : str
        The controller's name, starting each line.
    rows : list of dict
        The "versus_passive" rows of `compare`.

    Returns
    -------
    list of str
        A warning per row with "less_damped" true.

    Examples
    --------
    >>> row = {"mode": "car body bounce", "closed_loop_hz": 1.1, "closed_loop_damping_ratio": 0.05,
    ...        "passive_hz": 1.0, "passive_damping_ratio": 0.2, "mac": 0.98, "less_damped": True}
    >>> print(warnings("skyhook", [row])[0])
    skyhook: the closed-loop car body bounce mode (1.1 Hz) has ζ = 0.050, less than passive (1 Hz, ζ = 0.200, MAC 0.98): it rings longer than on the passive vehicle
    """
    return [
        f"{name}: the closed-loop {r['mode']} mode ({r['closed_loop_hz']:.3g} Hz) has "
        f"ζ = {r['closed_loop_damping_ratio']:.3f}, less than passive "
        f"({r['passive_hz']:.3g} Hz, ζ = {r['passive_damping_ratio']:.3f}, MAC {r['mac']:.2f}): "
        "it rings longer than on the passive vehicle"
        for r in rows
        if r["less_damped"]
    ]
