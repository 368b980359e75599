"""What the pages need about the running scenario: the line geometry, the car's
dimensions, the quasi-static floor gain and where the run ends (built off the event loop)."""

from __future__ import annotations

from dataclasses import dataclass

from railride.errors import InputError, ModelError
from railride.files import to_json
from railride.gui.commands import CommandError, Settings
from railride.gui.geometry import line_payload, vehicle_payload
from railride.model.assembly import assemble
from railride.scenario.curving import gains, outputs_for
from railride.track.linefile import resolve_line
from railride.vehicles import load


@dataclass
class Context:
    """What the pages need about the running scenario (built off the event loop).

    Attributes
    ----------
    line_json : str
        The line's geometry for the pages, JSON text (`railride.gui.geometry.line_payload`).
    vehicle : dict
        The car's dimensions for the pages (`railride.gui.geometry.vehicle_payload`).
    floor_gain : float
        Quasi-static floor gain: the floor's lateral acceleration per unit of the
        non-compensated acceleration a_t in the track plane (dimensionless).
    speed_max : float or None
        The line's speed limit (m/s), or None.
    generation : int
        Which scenario (counted up at each change) the context is of.
    run_end : float
        Where the run ends (m along the line): the scenario's ``end_km``, else the line's
        end.
    """

    line_json: str
    vehicle: dict
    floor_gain: float
    speed_max: float | None
    generation: int
    run_end: float  # m: where the run ends (the scenario's end_km, else the line's end)


def build_context(settings: Settings, generation: int) -> Context:
    """Line geometry, car dimensions and quasi-static floor gain for ``settings``;
    `CommandError` naming the field when the line or vehicle is not usable.

    Parameters
    ----------
    settings : Settings
        The operator's settings (line and vehicle).
    generation : int
        The scenario's generation number.

    Returns
    -------
    Context
        The context.

    Raises
    ------
    CommandError
        A line or vehicle that does not load, or a vehicle not of layout
        ``tilting-lateral`` (fields ``line``, ``vehicle``).
    """
    try:
        line = resolve_line(settings.line)
    except InputError as exc:
        raise CommandError("line", str(exc)) from None
    try:
        vehicle = load(settings.vehicle)
        if vehicle.description.frame != ("y", "roll", "yaw"):
            raise CommandError(
                "vehicle",
                f"{settings.vehicle!r} is not of layout "
                "'tilting-lateral', which the simulator needs",
            )
        model = assemble(vehicle.description)
    except (InputError, ModelError) as exc:
        raise CommandError("vehicle", str(exc)) from None
    payload = line_payload(line)
    floor = gains(model, outputs_for(model)).floor
    run_end = line.length if settings.end_km is None else float(line.s_at_km(settings.end_km))
    return Context(
        to_json(payload, separators=(",", ":")),
        vehicle_payload(vehicle.parameters),
        floor,
        payload["speed_max"],
        generation,
        run_end,
    )
