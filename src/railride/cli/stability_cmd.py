"""`railride stability VEHICLE [--speeds …] [--ramp/--no-ramp] [--json] [--out DIR]` —
linear and nonlinear critical speeds of a full vehicle on wheel–rail contact."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import typer
from rich.table import Table

from railride.cli import Output, app
from railride.errors import InputError
from railride.files import check_output, staged_folder, to_json

MAX_SPEEDS = 200
MAX_SPEED_KMH = 800.0


def parse_speeds(text: str) -> np.ndarray:
    """'FROM:TO:STEP' or 'A,B,C' in km/h → speeds in m/s (increasing, positive).

    Parameters
    ----------
    text : str
        ``FROM:TO:STEP`` or ``A,B,C``, in km/h.

    Returns
    -------
    numpy.ndarray
        The speeds (m/s), shape (n,), increasing and positive.

    Raises
    ------
    InputError
        Text of neither form, fewer than 2 or more than MAX_SPEEDS speeds, a speed outside
        5 km/h to MAX_SPEED_KMH, or speeds not increasing.

    Examples
    --------
    >>> parse_speeds("36:108:36") * 3.6
    array([ 36.,  72., 108.])
    """
    try:
        if ":" in text:
            lo, hi, step = (float(v) for v in text.split(":"))
            if step <= 0 or hi <= lo:
                raise ValueError
            kmh = np.arange(lo, hi + 0.5 * step, step)
        else:
            kmh = np.array([float(v) for v in text.split(",")])
    except ValueError:
        raise InputError(
            f"{text!r}: expected FROM:TO:STEP (TO > FROM, STEP > 0) or a comma list, in km/h",
            key="--speeds",
        ) from None
    if kmh.size < 2 or kmh.size > MAX_SPEEDS:
        raise InputError(f"{kmh.size} speeds, expected 2–{MAX_SPEEDS}", key="--speeds")
    if not (np.all(np.isfinite(kmh)) and kmh.min() >= 5.0 and kmh.max() <= MAX_SPEED_KMH):
        raise InputError(f"expected speeds within 5–{MAX_SPEED_KMH:g} km/h", key="--speeds")
    if np.any(np.diff(kmh) <= 0):
        raise InputError("expected increasing speeds", key="--speeds")
    return kmh / 3.6


@app.command()
def stability(
    vehicle: str = typer.Argument(..., help="A shipped full vehicle (manchester-v1) or a file."),
    speeds: str = typer.Option("40:400:20", help="Speeds (km/h): FROM:TO:STEP or A,B,C."),
    ramp: bool = typer.Option(True, help="Also find the nonlinear critical speed by a ramp-down."),
    deceleration: float = typer.Option(0.5, help="Ramp-down deceleration (m/s²)."),
    as_json: bool = typer.Option(False, "--json", help="Print the summary as JSON."),
    out: Path = typer.Option(None, help="Folder for summary.json, CSV tables and PNG plots."),
    force: bool = typer.Option(False, help="Replace an --out folder railride did not write."),
) -> None:
    """Eigenvalues against speed (the least-damped mode, linear critical speed, hunting
    frequency) and, by a speed ramp-down on straight track from a hunting limit cycle,
    the nonlinear critical speed.
    \f

    Parameters
    ----------
    vehicle : str
        VEHICLE: a shipped full vehicle (``manchester-v1``) or a vehicle file.
    speeds : str
        ``--speeds``: the speeds (km/h) of the eigenvalue sweep, ``FROM:TO:STEP`` or
        ``A,B,C``.
    ramp : bool
        ``--ramp/--no-ramp``: also find the nonlinear critical speed by a ramp-down.
    deceleration : float
        ``--deceleration``: ramp-down deceleration (m/s²).
    as_json : bool
        ``--json``: print the summary as JSON.
    out : Path or None
        ``--out``: folder for summary.json, the CSV tables and PNG plots.
    force : bool
        ``--force``: replace an ``--out`` folder railride did not write.

    Raises
    ------
    InputError
        Bad speeds or deceleration, an unknown vehicle, or an ``--out`` folder that holds
        other files (without ``--force``).
    """
    from railride.multibody.analysis import report
    from railride.multibody.analysis.linear import stability as linear_stability
    from railride.multibody.analysis.ramp import ramp_down
    from railride.multibody.vehicle.full import load

    grid = parse_speeds(speeds)
    if not 0.05 <= deceleration <= 5.0:
        raise InputError(f"{deceleration:g} m/s², expected 0.05–5", key="--deceleration")
    if out is not None:
        check_output(out, force=force)
    dynamics = load(vehicle)
    linear = linear_stability(dynamics, grid)
    found = None
    if ramp:
        start = 1.15 * linear.critical_speed if np.isfinite(linear.critical_speed) else grid[-1]
        found = ramp_down(
            dynamics, min(start, MAX_SPEED_KMH / 3.6), grid[0], deceleration=deceleration
        )
    result = report.summary(dynamics.name, linear, found)
    if out is not None:
        with staged_folder(out, "railride stability") as folder:
            result["files"] = report.write(folder, dynamics.name, linear, found)
    if as_json:
        typer.echo(to_json(result, indent=2))
        return
    table = Table(title=f"Stability of {dynamics.name}")
    for column in ("speed (km/h)", "least-damped ζ", "frequency (Hz)"):
        table.add_column(column, justify="right")
    for v, z, f in zip(
        linear.speeds * 3.6,
        linear.damping_ratios(),
        np.abs(linear.least_damped.imag) / (2 * np.pi),
        strict=True,
    ):
        table.add_row(f"{v:.0f}", f"{z:.4f}", f"{f:.2f}")
    console = Output()
    console.print(table)
    lin = result["linear"]
    console.print(
        f"linear critical speed: {_kmh(lin['linear_critical_speed_kmh'])}, hunting frequency "
        + (f"{lin['hunting_frequency_hz']:.2f} Hz" if lin["hunting_frequency_hz"] else "–")
    )
    if found is not None:
        console.print(
            f"nonlinear critical speed (ramp-down): {_kmh(result['ramp']['nonlinear_critical_speed_kmh'])}"
        )


def _kmh(value) -> str:
    return "none in the range" if value is None else f"{value:.1f} km/h"
