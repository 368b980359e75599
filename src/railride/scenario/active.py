"""The active-suspension study of a scenario with a [control] section: the passive run and
each controller at every speed, closed loop at the engine's step on the exact plant.

Per controller and speed it reports Wz (seed-001 per-line form) passive and active, the
improvement, the reductions of the car body's peak displacement and acceleration, the peak
applied actuator force and stroke, and whether a limit acted (force saturation, end of
stroke). A linear loop is checked for stability before it runs.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import xarray as xr

from railride.analysis.loops import active_curves, active_report
from railride.control import modes as loop_modes
from railride.control.actuator import Actuators
from railride.control.interface import run_closed_loop
from railride.control.linear import loop_stability
from railride.control.plant import build_plant
from railride.control.suspension import ActiveSuspension
from railride.engine import Simulation, simulate
from railride.engine.excitation import rail_inputs
from railride.errors import InputError
from railride.model.assembly import assemble
from railride.scenario import controllers
from railride.scenario.schema import require

CONSISTENCY_POINTS = 0.5  # % points: a published improvement further off its Wz is flagged


@dataclass(frozen=True)
class ActiveStudy:
    """The active variants of a scenario (`run_active`).

    Attributes
    ----------
    names : tuple of str
        The controllers, in the order of ``[control]``.
    data : xarray.Dataset
        Per output channel "<channel>_active" (controller, case, time) in the channel's
        unit; "actuator_force" (N) and "actuator_stroke" (m) (controller, case, actuator,
        time); "passive_actuator_stroke" (m) (case, actuator, time).
    summary : dict
        Per controller its design, stability, limits and Wz against passive per speed.
    loops : dict
        Per linear controller: (f (Hz), {actuator: L_i(f)}) for the loop plots
        (`railride.analysis.loops.active_curves`).
    """

    names: tuple[str, ...]
    data: xr.Dataset  # active records: (controller, case, time) and (…, actuator, …)
    summary: dict
    loops: (
        dict  # per linear controller: (f (Hz), {actuator: L_i(f)}), `analysis.loops.active_curves`
    )


def check_channels(scenario, outputs, source) -> None:
    """Check that the ``[control]`` channels are vertical outputs of the scenario, before any
    simulation.

    Parameters
    ----------
    scenario : Scenario
        The scenario, with a ``[control]`` section.
    outputs : list of Output
        Its output channels.
    source : str
        The scenario file, for error messages.

    Raises
    ------
    InputError
        An acceleration or displacement channel that is not a vertical output of that
        quantity, naming ``control.acceleration_channel`` or ``control.displacement_channel``.
    """
    spec = scenario.control
    channels = _channel_names(outputs)
    for key, channel, quantity in (
        ("acceleration_channel", spec.acceleration_channel, "acceleration"),
        ("displacement_channel", spec.displacement_channel, "displacement"),
    ):
        out = outputs[channels.index(channel)] if channel in channels else None
        require(
            out is not None and out.quantity == quantity and out.direction == "z",
            f"{channel!r} is not a vertical {quantity} output of this scenario; "
            f"outputs: {', '.join(channels)}",
            source,
            f"control.{key}",
        )


def _channel_names(outputs) -> list[str]:
    return [f"{o.name}_{o.quantity}" for o in outputs]


def run_active(
    scenario,
    source,
    model,
    outputs,
    motions,
    profile,
    passive: xr.Dataset,
    passive_rows,
    sperling,
    say,
) -> ActiveStudy:
    """Run every controller of ``scenario.control`` over the passive run's cases.

    Parameters
    ----------
    scenario : Scenario
        The scenario, with a ``[control]`` section.
    source : str
        The scenario file, for error messages.
    model : LinearModel
        The vehicle.
    outputs : list of Output
        The scenario's channels.
    motions : list of tuple of ndarray
        Per case (speed) the leading wheelset's motion (s (m), ṡ (m/s) per time step).
    profile : RailProfile
        The rails.
    passive : xarray.Dataset
        The passive run (its speeds and time axis).
    passive_rows : list of dict
        The passive summary rows, one per speed.
    sperling : callable
        ``sperling(series, direction)``: the scenario's Wz evaluation of a record (m/s²).
    say : callable
        ``say(text)`` is told each stage.

    Returns
    -------
    ActiveStudy
        Records, summary and loop curves.

    Raises
    ------
    InputError
        An unknown actuator, a delay below 1.5 time steps, a controller that cannot be
        designed, or an unstable closed loop, naming the key under ``control``.
    """
    spec = scenario.control
    published_passive = (
        {float(k): v for k, v in scenario.reference.wz.items()} if scenario.reference else {}
    )
    actuators = Actuators(
        spec.actuators.force_limit, spec.actuators.bandwidth_hz, spec.actuators.stroke_limit
    )
    say("building the active plant (vehicle + actuator lags, exact)")
    as_built = with_actuators(model, spec.actuators.use, False, source)
    model = with_actuators(model, spec.actuators.use, spec.actuators.replaces_damper, source)
    try:
        plant = build_plant(
            model, outputs, actuators.bandwidth_hz, scenario.time_step, spec.sensors.delay
        )
    except ValueError as exc:
        raise InputError(str(exc), source=source, key="control.sensors.delay") from None
    u = rail_inputs(model, plant.discrete.system, profile, motions)
    u = np.pad(u, ((0, 0), (0, 0), (0, passive.time.size - u.shape[-1])))  # zero past the defects
    stroke_rows, force_rows = plant.rows(plant.signal("stroke")), plant.rows(plant.signal("force"))
    # the passive vehicle (dampers in place, no force) at the actuator positions
    passive_plant = build_plant(as_built, outputs, actuators.bandwidth_hz, scenario.time_step)
    passive_stroke = simulate(
        passive_plant.discrete, u, x0=passive_plant.discrete.equilibrium(u[:, :, 0])
    )[:, stroke_rows]

    records, forces, strokes, entries, loops = [], [], [], [], {}
    for i, item in enumerate(spec.controllers):
        key = f"control.controllers.{i}"
        say(f"designing {item.name} ({item.type})")
        try:
            inner, facts = controllers.build(item, plant, actuators.force_limit, source, key)
        except ValueError as exc:
            if isinstance(exc, InputError):
                raise
            raise InputError(str(exc), source=source, key=key) from None
        suspension = ActiveSuspension(
            plant, inner, actuators, dict(spec.sensors.noise), spec.sensors.seed
        )
        stability, curves = _check_stability(plant, suspension, as_built, item.name, source, key)
        if curves:
            loops[item.name] = curves
        y_all, per_speed = [], []
        for k, speed in enumerate(passive.speed.values):
            say(f"{item.name}: closed loop at {speed:g} m/s")
            y, _ = run_closed_loop(
                Simulation(plant.discrete),
                suspension,
                u[k],
                plant.rows(suspension.measurements),
                plant.commands,
            )
            y_all.append(y)
            per_speed.append(_limits(suspension))
        y_stack = np.array(y_all)
        records.append(y_stack[:, : plant.n_recorded])
        forces.append(y_stack[:, force_rows])
        strokes.append(y_stack[:, stroke_rows])
        entries.append(
            {
                "name": item.name,
                "type": item.type,
                "design": facts,
                "stability": stability,
                "limits_per_speed": per_speed,
            }
        )

    names = tuple(c.name for c in spec.controllers)
    data = _dataset(
        passive,
        _channel_names(outputs),
        names,
        model.actuators,
        np.array(records),
        np.array(forces),
        np.array(strokes),
        passive_stroke,
    )
    summary = _summary(spec, actuators, data, entries, passive_rows, published_passive, sperling)
    return ActiveStudy(names, data, summary, loops)


def with_actuators(model, use, replaces_damper, source):
    """The model with only the named actuators and, if asked, no damper alongside them.

    Parameters
    ----------
    model : LinearModel
        The vehicle.
    use : sequence of str
        The actuators kept; all when empty.
    replaces_damper : bool
        Set the damping to zero in the elements acting between a kept actuator's ends.
    source : str
        The scenario file, for error messages.

    Returns
    -------
    LinearModel
        ``model`` itself when nothing changes, else the model assembled again.

    Raises
    ------
    InputError
        An actuator the vehicle does not have, naming ``control.actuators.use.<j>``.
    """
    if not use and not replaces_damper:
        return model
    available = model.actuators
    for j, name in enumerate(use):
        require(
            name in available,
            f"no actuator {name!r} on this vehicle; it has: {', '.join(available)}",
            source,
            f"control.actuators.use.{j}",
        )
    kept = tuple(a for a in model.description.actuators if not use or a.name in use)
    ends = {(a.a, a.b, tuple(a.direction)) for a in kept}
    elements = tuple(
        replace(e, damping=0.0) if replaces_damper and (e.a, e.b, tuple(e.direction)) in ends else e
        for e in model.description.elements
    )
    return assemble(replace(model.description, actuators=kept, elements=elements))


def _check_stability(
    plant, suspension, passive_model, name, source, key
) -> tuple[dict, tuple | None]:
    """Stability of the linear loop, its poles and damping beside the passive vehicle's, and
    its margins loop at a time (`railride.analysis.loops`); with the loop curves."""
    form = suspension.linear(plant.discrete.dt)
    if form is None:
        return {"checked": False, "why": "the control law is not linear (passive limit)"}, None
    found = loop_stability(plant.discrete, plant.commands, form)
    if not found.stable:
        raise InputError(
            f"the closed loop is unstable (limits aside): {found.describe()}; "
            "lower the gains or change the design",
            source=source,
            key=key,
        )
    compared = loop_modes.compare(passive_model, plant.discrete, plant.commands, form)
    f, curves, _ = active_curves(plant.discrete, plant.commands, form, plant.actuators)
    margins = active_report(plant.discrete, plant.commands, form, plant.actuators, f)
    return {
        "checked": True,
        "stable": True,
        "spectral_radius": found.radius,
        "largest_eigenvalue": found.describe(),
        "marginal_eigenvalues": found.marginal,
        **compared,
        "loop_margins": margins,
        "warnings": loop_modes.warnings(name, compared["versus_passive"]),
    }, (f, curves)


def _limits(suspension) -> dict:
    saturated, cut = np.array(suspension.saturated), np.array(suspension.stroke_cut)
    demand = np.abs(np.array(suspension.demanded))
    return {
        "force_saturated_fraction": float(saturated.any(axis=1).mean()),
        "stroke_cut_steps": int(cut.any(axis=1).sum()),
        "peak_demanded_force_N": float(demand.max()),
    }


def _dataset(passive, channels, names, actuators, records, forces, strokes, passive_stroke):
    variables = {}
    dims = ("controller", "case", "time")
    for j, channel in enumerate(channels):
        attrs = dict(passive[channel].attrs, long_name=f"{channel} with active suspension")
        variables[f"{channel}_active"] = (dims, records[:, :, j, :], attrs)
    dims4 = ("controller", "case", "actuator", "time")
    variables["actuator_force"] = (
        dims4,
        forces,
        {"units": "N", "long_name": "applied actuator force (+: pushes the car body up)"},
    )
    variables["actuator_stroke"] = (
        dims4,
        strokes,
        {"units": "m", "long_name": "actuator stroke (elongation from static, +: extension)"},
    )
    variables["passive_actuator_stroke"] = (
        ("case", "actuator", "time"),
        passive_stroke,
        {"units": "m", "long_name": "stroke at the actuator position, passive run"},
    )
    return xr.Dataset(
        variables,
        coords={
            "controller": ("controller", list(names)),
            "actuator": ("actuator", list(actuators)),
            "case": passive.case,
            "speed": passive.speed,
            "time": passive.time,
        },
    )


def _summary(spec, actuators, data, entries, passive_rows, published_passive, sperling) -> dict:
    acc, disp = spec.acceleration_channel, spec.displacement_channel
    reference = spec.reference
    for entry, name in zip(entries, data.controller.values, strict=True):
        rows = []
        for k, speed in enumerate(data.speed.values):
            passive = passive_rows[k]["channels"]
            wz_p = passive[acc]["sperling"]["per_line_seed001"]
            a = data[f"{acc}_active"].sel(controller=name).values[k]
            z = data[f"{disp}_active"].sel(controller=name).values[k]
            wz_a = sperling(a, "z")["per_line_seed001"]
            force = float(np.abs(data["actuator_force"].sel(controller=name).values[k]).max())
            stroke = float(np.abs(data["actuator_stroke"].sel(controller=name).values[k]).max())
            limits = entry["limits_per_speed"][k]
            row = {
                "speed_m_s": float(speed),
                "wz_passive": wz_p,
                "wz_active": wz_a,
                "improvement_percent": 100 * (wz_p - wz_a) / wz_p,
                "displacement_peak_reduction_percent": 100
                * (1 - np.abs(z).max() / passive[disp]["peak"]),
                "acceleration_peak_reduction_percent": 100
                * (1 - np.abs(a).max() / passive[acc]["peak"]),
                "peak_force_N": force,
                "peak_stroke_m": stroke,
                "passive_peak_stroke_m": float(
                    np.abs(data["passive_actuator_stroke"].values[k]).max()
                ),
                **limits,
            }
            row["limits_hit"] = bool(
                limits["force_saturated_fraction"] > 0
                or limits["stroke_cut_steps"]
                or stroke > actuators.stroke_limit
            )
            rows.append(row)
        entry["results"] = rows
        del entry["limits_per_speed"]
    summary = {
        "actuators": {
            "names": list(data.actuator.values),
            "force_limit_N": actuators.force_limit,
            "bandwidth_hz": actuators.bandwidth_hz,
            "stroke_limit_m": actuators.stroke_limit,
            "stroke_limit_acts": "commands pushing further out are cut at the limit; "
            "the suspension travel itself is not stopped",
        },
        "sensors": spec.sensors.model_dump(),
        "acceleration_channel": acc,
        "displacement_channel": disp,
        "controllers": entries,
    }
    if reference:
        summary["reference"] = _reference(
            reference, published_passive, [float(v) for v in data.speed.values]
        )
    return summary


def _reference(reference, published_passive: dict[float, float], speeds) -> dict:
    """The published active values, and the rows that disagree with their own percentages."""
    out = reference.model_dump()
    active = {float(k): v for k, v in reference.wz.items()}
    printed = {float(k): v for k, v in reference.improvement_percent.items()}
    flags = []
    for speed in speeds:
        if not {speed} <= active.keys() & printed.keys() & published_passive.keys():
            continue
        p, a = published_passive[speed], active[speed]
        implied = 100 * (p - a) / p
        if abs(implied - printed[speed]) > CONSISTENCY_POINTS:
            flags.append(
                {
                    "speed_m_s": speed,
                    "printed_percent": printed[speed],
                    "implied_percent": implied,
                    "text": f"{speed:g} m/s: ({p:g} − {a:g})/{p:g} = {implied:.1f} %, "
                    f"printed {printed[speed]:g} %",
                }
            )
    out["inconsistent_rows"] = flags
    return out
