"""Controllers of a scenario's [control] section, built (and tuned) on the active plant.

Each builder returns the controller and what its design found (Ziegler–Nichols
identification, LQR eigenvalues, …) for the report. Errors name the key at fault.
"""

from __future__ import annotations

import numpy as np

from railride.control import lqr
from railride.control import ziegler_nichols as zn
from railride.control.pid import PID
from railride.control.plant import Plant
from railride.control.skyhook import Skyhook
from railride.errors import InputError

ULTIMATE_GAIN_RANGE = (1e-2, 1e13)  # proportional gains searched (N per measured SI unit)
UNITS = {
    "car_body_displacement": "m",
    "car_body_velocity": "m/s",
    "car_body_acceleration": "m/s^2",
    "stroke": "m",
    "stroke_rate": "m/s",
}


def build(spec, plant: Plant, force_limit: float, source: str, key: str):
    """Design one controller of a scenario's ``[control]`` for the plant.

    Parameters
    ----------
    spec : PIDSpec or SkyhookSpec or LQRSpec
        One ``[[control.controllers]]`` entry (`railride.scenario.schema`).
    plant : Plant
        The active-suspension plant.
    force_limit : float
        The actuators' force limit (N).
    source : str
        The scenario file, for error messages.
    key : str
        The entry's key ("control.controllers.<i>"), for error messages.

    Returns
    -------
    controller : Controller
        The PID, skyhook or LQR controller.
    facts : dict
        Its design facts for the summary (gains, tuning, weights).

    Raises
    ------
    InputError
        A design that cannot be made, naming ``key``.
    """
    commands = tuple(plant.discrete.system.inputs[i] for i in plant.commands)
    if spec.type == "pid":
        return _pid(spec, plant, commands, force_limit, source, key)
    if spec.type == "skyhook":
        controller = Skyhook(
            spec.c_sky,
            plant.signal("car_body_velocity"),
            commands,
            passive_limit=spec.passive_limit,
            stroke_rates=plant.signal("stroke_rate"),
            max_damping=spec.max_damping,
        )
        return controller, {"c_sky_N_s_per_m": spec.c_sky, "passive_limit": spec.passive_limit}
    return _lqr(spec, plant, commands, force_limit, source, key)


def _pid(spec, plant, commands, force_limit, source, key):
    names = plant.signal(spec.measure)
    rows = plant.rows(names)
    unit = UNITS[spec.measure]
    facts = {"measure": spec.measure, "tuning": spec.tuning, "rule": spec.rule}
    if spec.tuning == "given":
        gains = zn.Gains(spec.kp, spec.ki, spec.kd)
    elif spec.tuning == "step_response":
        stepped = plant.commands[:1] if spec.step_on == "own" else plant.commands
        t, y = zn.step_response(
            plant.discrete, stepped, rows[:1], spec.step_force, spec.step_duration
        )
        try:
            found = zn.identify_step(t, y[0], spec.step_force)
        except ValueError as exc:
            raise InputError(
                f"Ziegler–Nichols step response of {names[0]}: {exc}",
                source=source,
                key=f"{key}.measure",
            ) from None
        gains = zn.step_rules(found, spec.rule)
        facts["identified"] = {
            "step_on": spec.step_on,
            "step_N": spec.step_force,
            f"gain_{unit}_per_N": found.gain,
            "delay_L_s": found.delay,
            "time_constant_T_s": found.time_constant,
        }
    else:
        found = zn.ultimate_gain(
            plant.discrete, plant.commands, rows, ULTIMATE_GAIN_RANGE[1], ULTIMATE_GAIN_RANGE[0]
        )
        if found is None:
            raise InputError(
                f"no ultimate gain: proportional feedback on {spec.measure} stays "
                f"stable up to {ULTIMATE_GAIN_RANGE[1]:g} N/{unit}; use "
                "tuning = 'step_response' or 'given'",
                source=source,
                key=f"{key}.tuning",
            )
        gains = zn.ultimate_rules(found, spec.rule)
        facts["identified"] = {
            f"ultimate_gain_Ku_N_per_{unit}": found.gain,
            "ultimate_period_Tu_s": found.period,
        }
    per = f"({unit})" if "/" in unit else unit
    facts["gains"] = {
        "kp": gains.kp,
        "ki": gains.ki,
        "kd": gains.kd,
        "units": f"N/{per}, N/({unit}·s), N·s/{per}",
    }
    controller = PID(
        gains.kp,
        gains.ki,
        gains.kd,
        names,
        commands,
        derivative_filter_hz=spec.derivative_filter_hz,
        limit=force_limit,
        tracking_time=spec.tracking_time,
    )
    # no integral (P, PD): no anti-windup tracking; JSON has no infinity
    facts["tracking_time_s"] = (
        controller.tracking_time if np.isfinite(controller.tracking_time) else None
    )
    return controller, facts


def _per_actuator(value, n: int, source: str, key: str) -> np.ndarray:
    values = np.atleast_1d(np.asarray(value, dtype=float))
    if values.size not in (1, n):
        raise InputError(
            f"give one weight for all actuators or one per actuator ({n}); got {values.size}",
            source=source,
            key=key,
        )
    return np.broadcast_to(values, (n,)).copy()


def _lqr(spec, plant, commands, force_limit, source, key):
    n = len(plant.actuators)
    w = spec.weights
    weights = np.concatenate(
        [
            _per_actuator(w.acceleration, n, source, f"{key}.weights.acceleration"),
            _per_actuator(w.stroke, n, source, f"{key}.weights.stroke"),
        ]
    )
    force = _per_actuator(w.force, n, source, f"{key}.weights.force")
    rows = plant.rows(plant.signal("car_body_acceleration") + plant.signal("stroke"))
    system, d = plant.discrete.system, plant.discrete
    f = plant.commands
    design = lqr.design(
        system.A,
        system.B[:, f],
        system.C[rows],
        system.D[rows][:, f],
        np.diag(weights),
        np.diag(force),
        d.dt,
        d.Phi,
        d.Gamma[:, f],
    )
    controller = lqr.LQR(design, d.Phi, d.Gamma[:, f], plant.states, commands, force_limit)
    slowest = np.max(np.abs(design.eigenvalues))
    return controller, {
        "measure": "full state (idealised, noise-free), predicted one step",
        "states": len(plant.states),
        "slowest_closed_loop_time_constant_s": float(-d.dt / np.log(slowest)),
    }
