"""`railride curve --radius M --cant MM --speed KMH` — quasi-static curving of one curve."""

from __future__ import annotations

import math

import typer

from railride.cli import app
from railride.errors import InputError
from railride.track import quasistatic as qs


@app.command()
def curve(
    radius: float = typer.Option(..., help="Curve radius (m)."),
    cant: float = typer.Option(..., help="Applied cant (mm), raising the outer rail."),
    speed: float = typer.Option(..., help="Speed (km/h)."),
    rail_spacing: float = typer.Option(1500.0, help="Distance between rail contact points G (mm)."),
    tilt: float = typer.Option(0.0, help="Carbody tilt towards the curve centre (deg)."),
    cant_deficiency_limit: float = typer.Option(
        150.0, help="Cant-deficiency limit (mm) for the maximum speed."
    ),
    old_limit: float = typer.Option(
        None, "--deficiency-limit", hidden=True, help="Old name of --cant-deficiency-limit."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print JSON."),
) -> None:
    """Track-plane lateral acceleration, equilibrium cant, cant deficiency, speeds.
    \f

    Parameters
    ----------
    radius : float
        ``--radius``: curve radius (m).
    cant : float
        ``--cant``: applied cant (mm), raising the outer rail.
    speed : float
        ``--speed``: vehicle speed (km/h).
    rail_spacing : float
        ``--rail-spacing``: distance G between the rail contact points (mm).
    tilt : float
        ``--tilt``: carbody tilt towards the curve centre (deg).
    cant_deficiency_limit : float
        ``--cant-deficiency-limit``: cant-deficiency limit (mm) that sets the maximum speed.
    old_limit : float or None
        ``--deficiency-limit``: the old, hidden name of ``--cant-deficiency-limit``.
    as_json : bool
        ``--json``: print JSON instead of the table.

    Raises
    ------
    InputError
        A radius, cant, speed or spacing out of its range.
    """
    deficiency_limit = cant_deficiency_limit if old_limit is None else old_limit
    if not (math.isfinite(deficiency_limit) and deficiency_limit >= 0):
        raise InputError(f"must be >= 0 mm, got {deficiency_limit}", key="--cant-deficiency-limit")
    for key, value in (("--radius", radius), ("--rail-spacing", rail_spacing), ("--speed", speed)):
        if not (math.isfinite(value) and value > 0):
            raise InputError(f"must be > 0, got {value}", key=key)
    if not (math.isfinite(tilt) and abs(tilt) < 90):
        raise InputError(f"must be a finite angle below 90°, got {tilt}", key="--tilt")
    G = rail_spacing / 1e3
    if not abs(cant) / 1e3 < G:
        raise InputError(
            f"|cant| must be below the rail spacing {rail_spacing} mm, got {cant}", key="--cant"
        )
    k, D, v = 1.0 / radius, cant / 1e3, float(qs.ms(speed))
    tilt_rad = math.radians(tilt)
    out = {
        "radius_m": radius,
        "cant_mm": cant,
        "speed_kmh": speed,
        "rail_spacing_mm": rail_spacing,
        "tilt_deg": tilt,
        "lateral_acceleration_linear_ms2": float(
            qs.lateral_acceleration(v, k, D, G, tilt=tilt_rad, form="linear")
        ),
        "lateral_acceleration_exact_ms2": float(
            qs.lateral_acceleration(v, k, D, G, tilt=tilt_rad, form="exact")
        ),
        "equilibrium_cant_mm": float(qs.equilibrium_cant(v, k, G)) * 1e3,
        "cant_deficiency_mm": float(qs.cant_deficiency(v, k, D, G)) * 1e3,
        "equilibrium_speed_kmh": float(qs.kmh(qs.equilibrium_speed(k, D, G))),
        "deficiency_limit_mm": deficiency_limit,
        "max_speed_kmh": float(qs.kmh(qs.max_speed(k, D, deficiency_limit / 1e3, G))),
    }
    if as_json:
        from railride.files import to_json  # pydantic's schemas: only for --json

        typer.echo(to_json(out, indent=2))
        return
    plane = "carbody" if tilt else "track-plane"
    typer.echo(
        f"R = {radius:g} m, cant D = {cant:g} mm, V = {speed:g} km/h, G = {rail_spacing:g} mm"
        + (f", tilt {tilt:g}°" if tilt else "")
    )
    typer.echo(
        f"  {plane} lateral acceleration  {out['lateral_acceleration_linear_ms2']:.2f} m/s²"
        "  (v²/R − g·D/G, seed 000 Table 6 form)"
    )
    typer.echo(
        f"  {plane} lateral acceleration  {out['lateral_acceleration_exact_ms2']:.2f} m/s²"
        "  (exact: v²/R·cos φ − g·sin φ, sin φ = D/G)"
    )
    typer.echo(f"  equilibrium cant               {out['equilibrium_cant_mm']:.0f} mm")
    typer.echo(f"  cant deficiency                {out['cant_deficiency_mm']:.0f} mm")
    typer.echo(f"  equilibrium speed              {out['equilibrium_speed_kmh']:.0f} km/h")
    typer.echo(f"  max speed for I ≤ {deficiency_limit:g} mm      {out['max_speed_kmh']:.0f} km/h")
