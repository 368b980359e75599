"""`railride fmu VEHICLE [--outputs a,b] [--time-step S] --out model.fmu` — a vehicle's
linear model as an FMI 2.0 co-simulation FMU (docs/fmu.md)."""

from __future__ import annotations

from pathlib import Path

import typer

from railride.cli import Output, app


@app.command()
def fmu(
    vehicle: str = typer.Argument(..., help="A shipped vehicle name or a vehicle file path."),
    out: Path = typer.Option(..., "--out", help="The FMU file to write (name ending in .fmu)."),
    outputs: str = typer.Option(
        "",
        "--outputs",
        help="Output channels, comma-separated, as `railride frf --output` names them "
        "(default: the car-body and bogie accelerations).",
    ),
    time_step: float = typer.Option(
        1e-3, "--time-step", help="Fixed communication step of the FMU (s)."
    ),
    force: bool = typer.Option(False, "--force", help="Replace OUT if it exists."),
) -> None:
    """Export a vehicle as an FMI 2.0 co-simulation FMU: rail inputs (with their rates),
    frame inputs and actuator forces in, the chosen channels out, SI units.
    \f

    Parameters
    ----------
    vehicle : str
        VEHICLE: a shipped vehicle name or a vehicle file path.
    out : Path
        ``--out``: the FMU file to write, a name ending in ``.fmu``.
    outputs : str
        ``--outputs``: output channels, comma-separated, named as ``railride frf --output``
        names them; empty for the car-body and bogie accelerations.
    time_step : float
        ``--time-step``: fixed communication step of the FMU (s).
    force : bool
        ``--force``: replace OUT if it exists.

    Raises
    ------
    InputError
        An unknown vehicle or channel, a bad step, or an OUT that exists (without
        ``--force``).
    """
    from railride.fmu.export import export

    names = [n.strip() for n in outputs.split(",") if n.strip()]
    path, discrete = export(vehicle, out, names or None, time_step, force)
    system = discrete.system
    Output().print(
        f"{path}: FMI 2.0 co-simulation, {len(system.inputs)} inputs, "
        f"{len(system.outputs)} outputs ({', '.join(o.name + '_' + o.quantity for o in system.outputs)}), "
        f"step {discrete.dt:g} s"
    )
