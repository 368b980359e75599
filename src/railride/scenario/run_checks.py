"""Checks before a scenario runs: its reference channel, its size against the limits, its time
step against the track input and the comfort bands, its duration against the track defects."""

from __future__ import annotations

from railride.comfort.weighting import MINIMUM_RATE
from railride.limits import bound
from railride.model.assembly import LinearModel
from railride.model.outputs import Output
from railride.scenario.run_outputs import channel_name
from railride.scenario.schema import Scenario, require

FINEST_TIME_STEP = 1e-4  # s: a finer step is named as the cause of a run too long
# Records per rail input in the memory estimate: height, rate, wheel position and speed, and
# the engine's work arrays; calibrated on the peak RSS of a seed-001 run at 1 ms, one speed:
# 535 MB at 400 s against 350 MB at 2 s, +185 MB for an estimate of 179 MB [measured].
MEMORY_RECORDS_PER_INPUT = 6
SAMPLES_PER_WAVELENGTH = 10  # finest track feature must span at least this many steps
NYQUIST_MARGIN = 2.5  # sampling rate ≥ this × the highest comfort band edge


def _check_reference(scenario: Scenario, outputs: list[Output], source: str) -> None:
    """The ``[reference]`` channel is a vertical or lateral acceleration output, whose
    Sperling Wz the run evaluates."""
    if scenario.reference is None:
        return
    rated = [
        channel_name(o)
        for o in outputs
        if o.quantity == "acceleration" and o.direction in ("y", "z")
    ]
    require(
        scenario.reference.channel in rated,
        f"channel {scenario.reference.channel!r} is not a vertical or lateral acceleration "
        f"output of this run; those are: {', '.join(rated)}",
        source,
        "reference.channel",
    )


def check_size(scenario: Scenario, model: LinearModel, n_outputs: int, source: str) -> None:
    """Refuse a run whose time steps or estimated memory exceed the limits, before any work.

    Memory: 8 bytes per record sample; records per case: the outputs, two for the motion,
    `MEMORY_RECORDS_PER_INPUT` per rail input.

    Parameters
    ----------
    scenario : Scenario
        Duration (s), time step (s), speeds and controllers.
    model : LinearModel
        The vehicle (its rail inputs).
    n_outputs : int
        Output channels recorded.
    source : str
        The scenario file, for error messages.

    Raises
    ------
    InputError
        More steps than RAILRIDE_MAX_STEPS or more MB than RAILRIDE_MAX_MEMORY_MB
        (`railride.limits.bound`), naming ``time_step`` or ``duration``.
    """
    dt = scenario.time_step
    steps = scenario.duration / dt + 1
    key = "time_step" if dt < FINEST_TIME_STEP else "duration"
    bound(
        steps,
        "RAILRIDE_MAX_STEPS",
        f"duration {scenario.duration:g} s at time_step {dt:g} s is a run of so many steps",
        source=source,
        key=key,
    )
    controllers = len(scenario.control.controllers) if scenario.control else 0
    cases = max(1, len(scenario.speeds_ms)) * (1 + controllers)
    records = n_outputs + MEMORY_RECORDS_PER_INPUT * len(model.inputs) + 2
    megabytes = 8 * steps * cases * records / 1e6
    bound(
        megabytes,
        "RAILRIDE_MAX_MEMORY_MB",
        f"{cases} case(s) × {steps:.3g} steps × {records} records need about so many MB",
        source=source,
        key=key,
    )


def _defects_end(scenario: Scenario) -> float | None:
    """Where the last discrete defect ends (m), or None when there are only random ones."""
    ends = []
    for item in scenario.irregularities:
        if item.type == "cosine_bump":
            ends.append(item.start + item.length)
        elif item.type == "dip":
            ends.append(item.start + 2 * item.ramp + item.flat)
        elif item.type == "joint":
            ends.append(item.position + item.half_length)
    return max(ends) if ends else None


def check_comfort_rate(dt: float, comfort_spec, source: str) -> None:
    """Refuse (key ``time_step``) a step that samples too coarsely for the comfort bands of
    ``comfort_spec`` (a ComfortSpec) and the ISO 8041-1 weightings.

    Parameters
    ----------
    dt : float
        Time step (s).
    comfort_spec : ComfortSpec
        The scenario's ``[comfort]``: its Sperling bands (Hz).
    source : str
        The scenario file, for error messages.

    Raises
    ------
    InputError
        A sampling rate below `NYQUIST_MARGIN` × the highest band edge or below the rate
        the ISO 8041-1 weightings need, naming ``time_step``.
    """
    top = max(comfort_spec.lines_band[1], comfort_spec.integral_band[1])
    needed = max(NYQUIST_MARGIN * top, max(MINIMUM_RATE["matched"].values()))
    require(
        1.0 / dt >= needed,
        f"{dt:g} s samples at {1 / dt:g} Hz, too coarse for the comfort evaluation (band up to "
        f"{top:g} Hz, ISO 8041-1 weightings); use time_step ≤ {1 / needed:.3g} s",
        source,
        "time_step",
    )


def _check_timing(scenario, model, profile, motions, spread, source):
    dt = scenario.time_step
    fastest = max(float(v.max()) for _, v in motions)
    finest = profile.shortest_wavelength / fastest
    require(
        finest >= SAMPLES_PER_WAVELENGTH * dt,
        f"{dt:g} s is too coarse for the track input: its shortest feature "
        f"({profile.shortest_wavelength:g} m) passes in {finest * 1e3:.3g} ms at "
        f"{fastest:g} m/s; use time_step ≤ {finest / SAMPLES_PER_WAVELENGTH:.3g} s",
        source,
        "time_step",
    )
    check_comfort_rate(dt, scenario.comfort, source)
    end = _defects_end(scenario)
    if end is not None:
        last = min(float(s[-1]) for s, _ in motions) - spread
        require(
            last > end,
            f"{scenario.duration:g} s ends before the last wheelset has passed the track "
            f"defects (it reaches s = {last:.3g} m of the {end:.3g} m needed)",
            source,
            "duration",
        )
