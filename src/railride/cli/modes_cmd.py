"""`railride modes VEHICLE [--json]` — natural frequencies, damping ratios, mode labels."""

from __future__ import annotations

import typer
from rich.table import Table

from railride.cli import Output, app
from railride.files import to_json


@app.command()
def modes(
    vehicle: str = typer.Argument(..., help="A shipped vehicle name or a vehicle file path."),
    as_json: bool = typer.Option(False, "--json", help="Print a JSON list instead of a table."),
) -> None:
    """Print the modes of a vehicle: frequency, damping ratio and a label per mode.
    \f

    Parameters
    ----------
    vehicle : str
        VEHICLE: a shipped vehicle name or a vehicle file path.
    as_json : bool
        ``--json``: print a JSON list instead of the table.

    Raises
    ------
    InputError
        An unknown vehicle or an invalid vehicle file.
    """
    from railride.model.assembly import assemble
    from railride.model.modes import modes as compute
    from railride.vehicles import load

    loaded = load(vehicle)
    found = compute(assemble(loaded.description))
    if as_json:
        typer.echo(to_json([m.as_dict() for m in found], indent=2))
        return
    grid = Table(
        title=f"Modes of {loaded.name} ({loaded.title})", caption=lateral_note(loaded.description)
    )
    for column in ("#", "frequency (Hz)", "damped (Hz)", "damping ratio", "mode"):
        grid.add_column(column, justify="left" if column == "mode" else "right")
    for i, m in enumerate(found, 1):
        grid.add_row(
            str(i),
            f"{m.frequency_hz:.3f}",
            f"{m.damped_frequency_hz:.3f}",
            f"{m.damping_ratio:.3f}",
            m.label,
        )
    Output().print(grid)


def lateral_note(description) -> str | None:
    """What a model without lateral coordinates does with lateral spring components: left
    out (roll on the vertical springs alone), or acting with the lateral motion held at zero
    (a constraint that raises roll). None for a model with lateral coordinates.

    Parameters
    ----------
    description : VehicleDescription
        The vehicle as its file describes it.

    Returns
    -------
    str or None
        The note to print under the table, or None.
    """
    if any("y" in body.dofs for body in description.bodies):
        return None
    held = [e.name for e in description.elements if abs(float(e.direction[1])) > 0.0]
    if not held:
        return (
            "vertical model: lateral spring components left out, roll on the vertical "
            "springs alone (docs/validation.md)"
        )
    return (
        f"constrained roll: {len(held)} lateral spring components act with the lateral "
        "motion held at zero, which raises the roll frequencies above the vehicle's"
    )
