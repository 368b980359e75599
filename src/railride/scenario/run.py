"""Running a scenario: vehicle → model → checks → discrete model → records → comfort."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from railride import comfort
from railride.comfort.report import comfort_report
from railride.engine import discretize, simulate, state_space
from railride.engine.excitation import lead_motion, lead_motion_profile, rail_inputs
from railride.errors import InputError
from railride.model.assembly import LinearModel, assemble
from railride.model.checks import check_vehicle
from railride.scenario.active import check_channels, run_active
from railride.scenario.run_checks import (
    _check_reference,
    _check_timing,
    check_comfort_rate,
    check_size,
)
from railride.scenario.run_outputs import DEFAULT_OUTPUTS, _outputs, channel_name
from railride.scenario.schema import Scenario, load_scenario, require, vehicle_for
from railride.track.irregularities import Dip, Joint, MeasuredProfile, ProfileSum, synthesise
from railride.track.profile import CosineBump
from railride.vehicles import Vehicle

# imported from here too: the checks and the channels a run applies (run_checks, run_outputs)
__all__ = [
    "DEFAULT_OUTPUTS",
    "RunResult",
    "channel_name",
    "check_comfort_rate",
    "check_size",
    "run",
    "run_file",
]


@dataclass(frozen=True)
class RunResult:
    """A scenario's run (`run`).

    Attributes
    ----------
    scenario : Scenario
        The scenario as read.
    source : str
        Its file.
    vehicle : Vehicle
        The vehicle run.
    model : LinearModel
        Its assembled model.
    data : xarray.Dataset
        The passive records (case, time) per output channel in its unit, the lead rail
        input (m), and the active records when there is a ``[control]``.
    summary : dict
        What summary.json holds: comfort per channel and speed, checks, provenance.
    controllers : tuple of str, default ()
        Names of the active variants, in order.
    loops : dict
        Per linear controller: (f (Hz), {actuator: L_i(f)}).
    """

    scenario: Scenario
    source: str
    vehicle: Vehicle
    model: LinearModel
    data: xr.Dataset  # the passive run, plus the active records when there is a [control]
    summary: dict
    controllers: tuple[str, ...] = ()  # names of the active variants, in order
    loops: dict = field(default_factory=dict)  # per linear controller: (f, {actuator: L_i(f)})


def run_file(path: Path, progress=None) -> RunResult:
    """Load and run a scenario file.

    Parameters
    ----------
    path : Path
        The scenario file (TOML).
    progress : callable, optional
        ``progress(text)`` is told each stage.

    Returns
    -------
    RunResult
        The run.

    Raises
    ------
    InputError
        A file or value the scenario cannot run with, naming the file and the key.
    """
    return run(load_scenario(path), str(path), progress)


def run(
    scenario: Scenario, source: str, progress=None, vehicle: Vehicle | None = None
) -> RunResult:
    """Run a scenario: vehicle → model → checks → discrete model → records → comfort.

    Parameters
    ----------
    scenario : Scenario
        The scenario as read.
    source : str
        The scenario file, for error messages.
    progress : callable, optional
        ``progress(text)`` is told each stage.
    vehicle : Vehicle, optional
        Used instead of loading ``scenario.vehicle`` (e.g. one loaded with parameter
        overrides).

    Returns
    -------
    RunResult
        The run.

    Raises
    ------
    InputError
        A model, output, track, timing, size or control setting the run cannot use, naming
        the key.
    """
    say = progress or (lambda text: None)
    say("loading the vehicle")
    vehicle = vehicle or vehicle_for(scenario.vehicle, source)
    model = assemble(vehicle.description)
    say("checking the model")
    check_vehicle(model, vehicle.path)
    outputs = _outputs(scenario, model, source)
    _check_reference(scenario, outputs, source)
    if scenario.control is not None:
        check_channels(scenario, outputs, source)
    check_size(scenario, model, len(outputs), source)
    n = int(round(scenario.duration / scenario.time_step)) + 1
    t = np.arange(n) * scenario.time_step
    motions = _motions(scenario, t)
    spread = max(c.x for c in model.inputs) - min(c.x for c in model.inputs)
    profile = _profile(scenario, source, spread, max(float(m[0][-1]) for m in motions))
    _check_timing(scenario, model, profile, motions, spread, source)

    say("discretising (exact, matrix exponential)")
    system = state_space(model, outputs, forces=False)
    discrete = discretize(system, scenario.time_step)
    say(f"simulating {len(motions)} case{'s' if len(motions) > 1 else ''} × {n} steps")
    u = rail_inputs(model, system, profile, motions)
    y = simulate(discrete, u, x0=discrete.equilibrium(u[:, :, 0]), n_samples=n)

    data = _dataset(scenario, outputs, motions, t, y, vehicle)
    data["rail_input"] = (
        ("case", "time"),
        _lead_rail(model, system, u, n),
        {
            "units": "m",
            "quantity": "rail input",
            "long_name": "vertical rail input under the leading wheelset, left rail",
        },
    )
    say("evaluating comfort")
    fs = 1.0 / scenario.time_step
    summary = _summary(scenario, source, vehicle, model, data, outputs)
    if scenario.control is None:
        return RunResult(scenario, source, vehicle, model, data, summary)
    study = run_active(
        scenario,
        source,
        model,
        outputs,
        motions,
        profile,
        data,
        summary["results"],
        lambda series, d: _sperling(series, fs, d, scenario),
        say,
    )
    summary["control"] = study.summary
    return RunResult(
        scenario,
        source,
        vehicle,
        model,
        xr.merge([data, study.data]),
        summary,
        study.names,
        study.loops,
    )


def _motions(scenario: Scenario, t: np.ndarray) -> list[tuple[np.ndarray, np.ndarray]]:
    """(s, v) of the leading wheelset per case: constant speeds, or one speed profile."""
    if scenario.speed_profile_kmh:
        km, kmh = np.array(scenario.speed_profile_kmh, dtype=float).T
        return [lead_motion_profile(km * 1000.0, kmh / 3.6, t)]
    return [lead_motion(v, t) for v in scenario.speeds_ms]


def _profile(scenario: Scenario, source: str, spread: float, reach: float):
    """The rail profile: the sum of the scenario's irregularities.

    ``spread`` (m) is the distance from the leading to the trailing wheelset and
    ``reach`` (m) the farthest the leading wheelset gets, so random profiles cover the run.
    """
    folder = Path(source).parent
    parts: list[Any] = []  # profiles: each has the vertical (and lateral) rail inputs
    for i, item in enumerate(scenario.irregularities):
        left, right = (
            getattr(item, "rails", "both") in ("both", side) for side in ("left", "right")
        )
        try:
            if item.type == "cosine_bump":
                parts.append(CosineBump(item.height, item.length, item.start, left, right))
            elif item.type == "dip":
                parts.append(Dip(item.depth, item.ramp, item.flat, item.start, left, right))
            elif item.type == "joint":
                parts.append(Joint(item.position, item.depth, item.half_length, left, right))
            elif item.type == "random":
                longest = item.wavelength_max or 0.0
                parts.append(
                    synthesise(
                        item.family,
                        item.level,
                        max(reach + spread, longest, 1.0),
                        wavelength_min=item.wavelength_min,
                        wavelength_max=item.wavelength_max,
                        seed=item.seed,
                        components=tuple(item.components),
                        start=-spread,
                    )
                )
            else:
                measured = MeasuredProfile.from_csv(folder / item.file)
                first, last = _measured_range(measured)
                require(
                    first <= -spread and last >= reach,
                    f"{item.file} covers s = {first:g} … {last:g} m; the run needs "
                    f"{-spread:g} … {reach:g} m (values beyond the ends would be held)",
                    source,
                    f"irregularities.{i}.file",
                )
                parts.append(measured)
        except InputError as exc:
            if exc.source and exc.source != source:
                raise
            detail = str(exc).split(": ", 1)[-1] if exc.key else str(exc)
            key = f"irregularities.{i}" + (f".{exc.key.split('.', 1)[-1]}" if exc.key else "")
            raise InputError(detail, source=source, key=key) from None
    return parts[0] if len(parts) == 1 else ProfileSum(*parts)


def _measured_range(profile) -> tuple[float, float]:
    positions = [table.s for table in profile.tables.values()]
    return float(min(p[0] for p in positions)), float(max(p[-1] for p in positions))


def _lead_rail(model: LinearModel, system, u: np.ndarray, n: int) -> np.ndarray:
    """The vertical rail input w (m) under the leading wheelset's left wheel, (cases, n):
    zero past the records' end, as `simulate` takes it."""
    inputs = model.inputs
    k = max(range(len(inputs)), key=lambda i: (inputs[i].x, inputs[i].rail == "left"))
    rail = np.zeros((u.shape[0], n))
    rail[:, : u.shape[2]] = u[:, system.columns("w")[k], :n]
    return rail


def _dataset(scenario, outputs, motions, t, y, vehicle) -> xr.Dataset:
    profile = bool(scenario.speed_profile_kmh)
    variables = {}
    for i, out in enumerate(outputs):
        attrs = {
            "units": out.unit,
            "quantity": out.quantity,
            "long_name": f"{out.name} {out.quantity}",
        }
        if out.body:
            attrs.update(body=out.body, point_m=list(out.at), direction=out.direction)
        else:
            attrs.update(element=out.element)
        variables[channel_name(out)] = (("case", "time"), y[:, i, :], attrs)
    variables["lead_position"] = (
        ("case", "time"),
        np.array([m[0] for m in motions]),
        {"units": "m", "long_name": "position of the leading wheelset"},
    )
    variables["lead_speed"] = (
        ("case", "time"),
        np.array([m[1] for m in motions]),
        {"units": "m/s", "long_name": "vehicle speed"},
    )
    speed = [float(np.mean(v)) for _, v in motions]
    return xr.Dataset(
        variables,
        coords={
            "case": ("case", np.arange(len(motions))),
            "speed": (
                "case",
                speed,
                {
                    "units": "m/s",
                    "long_name": "mean speed of the profile" if profile else "vehicle speed",
                },
            ),
            "time": ("time", t, {"units": "s", "long_name": "time"}),
        },
        attrs={
            "scenario": scenario.name,
            "vehicle": vehicle.name,
            "engine": "exact discretisation (matrix exponential), cubic Hermite hold on "
            f"rail inputs, time step {scenario.time_step:g} s",
            "axes": "x forward, y left, z up; s = 0 at the leading wheelset at t = 0",
        },
    )


def _summary(scenario, source, vehicle, model, data, outputs) -> dict:
    fs = 1.0 / scenario.time_step
    accelerations = {channel_name(o): o.direction for o in outputs if o.quantity == "acceleration"}
    rows = []
    for k, v in enumerate(data.speed.values):
        records = {name: data[name].values[k] for name in accelerations}
        iso = comfort_report(records, fs, accelerations) if records else {"channels": {}}
        channels = {}
        for out in outputs:
            name = channel_name(out)
            series = data[name].values[k]
            entry = {
                "units": out.unit,
                "peak": float(np.abs(series).max()),
                "max": float(series.max()),
                "min": float(series.min()),
            }
            if name in accelerations and out.direction in ("y", "z"):
                entry["sperling"] = _sperling(series, fs, out.direction, scenario)
            if name in iso["channels"]:
                entry["iso2631_en12299"] = iso["channels"][name]
            channels[name] = entry
        row = {"speed_m_s": float(v), "speed_km_h": float(v * 3.6), "channels": channels}
        if records:
            row["comfort"] = {key: iso[key] for key in iso if key != "channels"}
        rows.append(row)
    summary = {
        "scenario": {
            "name": scenario.name,
            "title": scenario.title,
            "file": source,
            "settings": scenario.model_dump(mode="json"),
        },
        "vehicle": {
            "name": vehicle.name,
            "title": vehicle.title,
            "file": vehicle.path,
            "dofs": len(model.dofs),
            "notes": list(vehicle.notes),
        },
        "engine": data.attrs["engine"],
        "sperling_conventions": {
            "per_line_seed001": "seed 001 eqs. 16-18: FFT of the whole record, boxcar window, "
            "peak amplitudes in cm/s², B(f) per line, 10th-power sum, band "
            f"{list(scenario.comfort.lines_band)} Hz",
            "per_line_original": "Sperling 0.896·(A³F/f)^0.1 per FFT line, same spectrum, band "
            f"{list(scenario.comfort.integral_band)} Hz",
            "integral": "2·10⁴·Σ G·B²·Δf on a boxcar periodogram of the whole record, band "
            f"{list(scenario.comfort.integral_band)} Hz",
            "record_s": float(data.time.values[-1] + scenario.time_step),
            "line_spacing_hz": fs / data.time.size,
            "rating_scale": "comfort.md §1.7, recalled and unverified",
        },
        "results": rows,
    }
    if scenario.reference:
        summary["reference"] = _compare(scenario.reference, rows)
    return summary


def _sperling(series, fs, direction, scenario) -> dict:
    return comfort.wz_families(
        series,
        fs,
        "vertical" if direction == "z" else "lateral",
        scenario.comfort.lines_band,
        scenario.comfort.integral_band,
    )


def _compare(reference, rows) -> dict:
    channel = reference.channel
    published = {float(k): v for k, v in reference.wz.items()}
    table = []
    for row in rows:
        ours = row["channels"][channel]["sperling"]["per_line_seed001"]
        paper = published.get(row["speed_m_s"])
        table.append(
            {
                "speed_m_s": row["speed_m_s"],
                "reference": paper,
                "railride": ours,
                "difference": None if paper is None else ours - paper,
            }
        )
    return {"source": reference.source, "channel": channel, "rows": table}
