"""What the browser needs once about a scenario: the line as a plan polyline with cant,
curvature, elevation and speed limits, its curves and transitions, and the car's
dimensions. Sent as JSON; the 3D view and the map build everything else client-side."""

from __future__ import annotations

import math

import numpy as np

from railride.track.geometry import Line

SPACING = 2.0  # m between the points sent (chord error 1.25 mm at R = 400 m)


def _rounded(values: np.ndarray, digits: int) -> list:
    return [None if not math.isfinite(v) else round(float(v), digits) for v in values]


def transitions(line: Line) -> list[dict]:
    """Each curve's entry (BTC–BCC) and exit (ECC–ETC) transition: number, which, start
    and end (m of s).

    Parameters
    ----------
    line : railride.track.geometry.Line
        The line.

    Returns
    -------
    list of dict
        ``curve`` (number from 1), ``which`` (``entry`` or ``exit``), ``start`` and ``end``
        (m of s), in curve order; a curve without transition curves has none.
    """
    out = []
    for number, c in enumerate(line.curves(), 1):
        if c.bcc > c.btc:
            out.append({"curve": number, "which": "entry", "start": c.btc, "end": c.bcc})
        if c.etc > c.ecc:
            out.append({"curve": number, "which": "exit", "start": c.ecc, "end": c.etc})
    return out


def line_payload(line: Line) -> dict:
    """The line sampled every `SPACING` m from s = 0 to its end: plan x, y (m), heading
    (rad), curvature (1/m), cant angle (rad), elevation (m), speed limit (m/s, null where
    none), kilometre posts; the curves (posts in m of s) and transitions.

    Parameters
    ----------
    line : railride.track.geometry.Line
        The line.

    Returns
    -------
    dict
        JSON-ready: the arrays (one value per point), ``speed_max`` (m/s or None),
        ``curves`` and ``transitions`` (`transitions`).
    """
    n = int(math.ceil(line.length / SPACING)) + 1
    s = np.minimum(np.arange(n) * SPACING, line.length)
    x, y = line.position(s)
    state = line.evaluate(s)
    speed = line.speed(s)
    finite = speed[np.isfinite(speed)]
    return {
        "name": line.name,
        "length": line.length,
        "start_km": line.start_km,
        "spacing": SPACING,
        "rail_spacing": line.rail_spacing,
        "speed_max": float(finite.max()) if finite.size else None,
        "s": _rounded(s, 3),
        "x": _rounded(x, 3),
        "y": _rounded(y, 3),
        "heading": _rounded(state.heading, 6),
        "curvature": _rounded(state.curvature, 7),
        "cant_angle": _rounded(state.cant_angle, 6),
        "elevation": _rounded(line.elevation(s), 3),
        "speed_limit": _rounded(speed, 3),
        "curves": [
            {
                "number": i,
                "btc": c.btc,
                "bcc": c.bcc,
                "ecc": c.ecc,
                "etc": c.etc,
                "radius": c.radius,
                "direction": c.direction,
                "cant": c.cant,
            }
            for i, c in enumerate(line.curves(), 1)
        ],
        "transitions": transitions(line),
    }


def vehicle_payload(parameters) -> dict:
    """Car dimensions for the 3D model (m): length, bogie half spacing, wheelbase half,
    car body centre-of-gravity height above rail, tilting or not.

    Parameters
    ----------
    parameters : railride.vehicles.tilting.TiltingVehicle
        The vehicle's parameters (its ``geometry``).

    Returns
    -------
    dict
        ``length``, ``bogie_half_spacing``, ``wheelbase_half``, ``body_cg_height`` and
        ``bogie_cg_height`` (m).
    """
    g = parameters.geometry
    body_cg = g.bogie_cg_height + g.secondary_above_bogie_cg + g.car_cg_above_secondary
    return {
        "length": g.car_length,
        "bogie_half_spacing": g.bogie_half_spacing,
        "wheelbase_half": g.wheelbase_half,
        "body_cg_height": body_cg,
        "bogie_cg_height": g.bogie_cg_height,
    }
