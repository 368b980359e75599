"""`railride curving VEHICLE --radius M --cant MM --speed KMH [--json]` — steady curving of a
full vehicle on wheel–rail contact: Y, Q, Y/Q, ΔQ/Q0 per wheel, ΣY against Prud'homme."""

from __future__ import annotations

import numpy as np
import typer
from rich.table import Table

from railride.cli import Output, app
from railride.errors import InputError
from railride.files import to_json


def _check(value: float, lo: float, hi: float, unit: str, key: str) -> None:
    if not (np.isfinite(value) and lo <= value <= hi):
        raise InputError(f"{value:g} {unit}, expected {lo:g}–{hi:g} {unit}", key=key)


@app.command()
def curving(
    vehicle: str = typer.Argument(..., help="A shipped full vehicle (manchester-v1) or a file."),
    radius: float = typer.Option(..., help="Curve radius (m), a left curve."),
    cant: float = typer.Option(0.0, help="Cant (mm over 1500 mm)."),
    speed: float = typer.Option(..., help="Vehicle speed (km/h)."),
    as_json: bool = typer.Option(False, "--json", help="Print JSON."),
) -> None:
    """Steady curving with flange contact: per wheel the lateral force Y on the rail, the
    load Q, Y/Q and the unloading ΔQ/Q0; per wheelset ΣY against Prud'homme's limit and
    the angle of attack.
    \f

    Parameters
    ----------
    vehicle : str
        VEHICLE: a shipped full vehicle (``manchester-v1``) or a vehicle file.
    radius : float
        ``--radius``: curve radius (m), 100 m to 1e6 m; the curve turns left.
    cant : float
        ``--cant``: cant (mm over 1500 mm), 0 to 200 mm.
    speed : float
        ``--speed``: vehicle speed (km/h), 5 to 400 km/h.
    as_json : bool
        ``--json``: print the result as JSON instead of the table.

    Raises
    ------
    InputError
        A radius, cant or speed outside its range, or a vehicle that does not load.
    """
    from railride.multibody.analysis.curving import steady_curving
    from railride.multibody.vehicle.full import load

    _check(radius, 100.0, 1e6, "m", "--radius")
    _check(cant, 0.0, 200.0, "mm", "--cant")
    _check(speed, 5.0, 400.0, "km/h", "--speed")
    dynamics = load(vehicle)
    r = steady_curving(dynamics, radius, cant * 1e-3, speed / 3.6)
    result = {
        "vehicle": dynamics.name,
        "radius_m": radius,
        "cant_mm": cant,
        "speed_kmh": speed,
        "non_compensated_m_s2": r.non_compensated,
        "steady": r.steady,
        "settled_after_s": r.settled_after,
        "slowest_mode": r.slowest_mode(),
        "wheelsets": [
            {
                "name": name,
                "lateral_on_rails_mm": float(r.lateral[k] * 1e3),
                "angle_of_attack_mrad": float(r.angle_of_attack[k] * 1e3),
                "Y_kN": (r.y[k] / 1e3).tolist(),
                "Q_kN": (r.q[k] / 1e3).tolist(),
                "Y_over_Q": r.y_over_q()[k].tolist(),
                "unloading": r.unloading()[k].tolist(),
                "sum_Y_kN": float(r.sum_y[k] / 1e3),
            }
            for k, name in enumerate(dynamics.wheelsets)
        ],
        "prudhomme_limit_kN": r.prudhomme / 1e3,
        "wheels": "[left (inner), right (outer)]",
    }
    if as_json:
        typer.echo(to_json(result, indent=2))
        return
    table = Table(
        title=f"Steady curving of {dynamics.name}: R {radius:g} m, {cant:g} mm, {speed:g} km/h"
    )
    for column in (
        "wheelset",
        "y (mm)",
        "attack (mrad)",
        "Y in/out (kN)",
        "Q in/out (kN)",
        "Y/Q out",
        "ΔQ/Q0 in",
        "ΣY (kN)",
    ):
        table.add_column(column, justify="right")
    yq, unloading = r.y_over_q(), r.unloading()
    for k, name in enumerate(dynamics.wheelsets):
        table.add_row(
            name,
            f"{r.lateral[k] * 1e3:.2f}",
            f"{r.angle_of_attack[k] * 1e3:.2f}",
            f"{r.y[k, 0] / 1e3:.2f} / {r.y[k, 1] / 1e3:.2f}",
            f"{r.q[k, 0] / 1e3:.2f} / {r.q[k, 1] / 1e3:.2f}",
            f"{yq[k, 1]:.3f}",
            f"{unloading[k, 0]:.3f}",
            f"{r.sum_y[k] / 1e3:.2f}",
        )
    console = Output()
    console.print(table)
    mode = r.slowest_mode()
    console.print(
        f"non-compensated {r.non_compensated:.3f} m/s²; Prud'homme limit {r.prudhomme / 1e3:.1f} kN"
    )
    console.print(
        (f"steady after {r.settled_after:g} s" if r.steady else "NOT STEADY")
        + f"; least-damped mode about this state: {mode['frequency_hz']:.2f} Hz,"
        f" ζ {mode['damping_ratio']:.3f} ({mode['dominant_coordinate']})"
        + (
            ""
            if r.steady
            else " — the vehicle hunts in the curve"
            if r.slowest.real >= 0
            else " — still settling: that mode decays too slowly"
        )
    )
