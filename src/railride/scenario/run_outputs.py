"""The output channels of a scenario run: those the scenario lists, or the default ones."""

from __future__ import annotations

from collections.abc import Sequence

from railride.model.assembly import LinearModel
from railride.model.outputs import Output
from railride.scenario.schema import Scenario, require

# Outputs when a scenario lists none: (name, body, point from the CG of this body, quantities)
DEFAULT_OUTPUTS = (
    ("car_body_centre", "car_body", "car_body", ("displacement", "acceleration")),
    ("floor_above_bogie_1", "car_body", "bogie_1", ("acceleration",)),
    ("floor_above_bogie_2", "car_body", "bogie_2", ("acceleration",)),
    ("bogie_1", "bogie_1", "bogie_1", ("acceleration",)),
    ("bogie_2", "bogie_2", "bogie_2", ("acceleration",)),
)


def channel_name(output: Output) -> str:
    """The record's name of an output channel, "<name>_<quantity>".

    Parameters
    ----------
    output : Output
        The output.

    Returns
    -------
    str
        Its variable name in the dataset.

    Examples
    --------
    >>> channel_name(Output("car_body_centre", "acceleration", "car_body"))
    'car_body_centre_acceleration'
    """
    return f"{output.name}_{output.quantity}"


def _outputs(scenario: Scenario, model: LinearModel, source: str) -> list[Output]:
    body_names = [b.name for b in model.description.bodies]
    element_names = [e.name for e in model.description.elements]
    specs: list[tuple[str, str, tuple[float, ...], str, str, Sequence[str], str]] = [
        (
            s.name,
            s.body,
            tuple(s.at) + (0.0,) * (3 - len(s.at)),
            s.direction,
            s.element,
            s.quantities,
            f"outputs.{i}",
        )
        for i, s in enumerate(scenario.outputs)
    ]
    if not specs:
        for name, body, above, kinds in DEFAULT_OUTPUTS:
            specs.append((name, body, model.description.body(above).cg, "z", "", kinds, "outputs"))
    result = []
    for name, body, at, direction, element, quantities, key in specs:
        require(
            not body or body in body_names,
            f"unknown body {body!r}; the vehicle has: {', '.join(body_names)}",
            source,
            f"{key}.body",
        )
        require(
            not element or element in element_names,
            f"unknown element {element!r}; e.g. {', '.join(element_names[:4])}, …",
            source,
            f"{key}.element",
        )
        x, y, z = at
        for quantity in quantities:
            result.append(Output(name, quantity, body, (x, y, z), direction, element))
    names = [channel_name(o) for o in result]
    duplicate = next((x for x in names if names.count(x) > 1), None)
    require(duplicate is None, f"two outputs give the channel {duplicate!r}", source, "outputs")
    return result
