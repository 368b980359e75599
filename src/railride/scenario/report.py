"""Writing a run: summary.json, timeseries.nc (NetCDF, labelled, with units), PNG plots.

The folder is written beside its destination and moved into place at the end, so a
failed run leaves nothing half-written.
"""

from __future__ import annotations

from pathlib import Path

from rich.console import Group
from rich.table import Table
from rich.text import Text

from railride.files import staged_folder, write_json
from railride.scenario import plots
from railride.scenario.run import RunResult


def write(result: RunResult, out: Path) -> Path:
    """Write all files of ``result`` into the folder ``out`` (replaced if it exists).

    summary.json, timeseries.nc and the plots, written to a staging folder that replaces
    ``out`` only when complete (`railride.files.staged_folder`).

    Parameters
    ----------
    result : RunResult
        The run.
    out : Path
        The output folder.

    Returns
    -------
    Path
        ``out``.
    """
    with staged_folder(out) as staging:
        write_json(staging / "summary.json", result.summary)
        result.data.to_netcdf(staging / "timeseries.nc", engine="scipy")
        plots.write_all(result, staging)
    return Path(out)


def table(result: RunResult) -> Table | Group:
    """The passive table; with a [control] section, the active study after it.

    Parameters
    ----------
    result : RunResult
        The run.

    Returns
    -------
    rich.table.Table or rich.console.Group
        What the terminal shows.
    """
    passive = _passive_table(result)
    if "control" not in result.summary:
        return passive
    return Group(passive, *_active(result.summary["control"]))


def _passive_table(result: RunResult) -> Table:
    """Per speed: Wz of the main acceleration channel in both families, beside any
    reference, and the peaks of that channel (all channels are in summary.json)."""
    summary = result.summary
    reference = summary.get("reference")
    first = summary["results"][0]["channels"]
    main = (
        reference["channel"]
        if reference
        else next((name for name, entry in first.items() if "sperling" in entry), None)
    )
    grid = Table(title=f"{result.scenario.name} ({result.vehicle.name}): {main}")
    grid.add_column("speed (m/s)", justify="right")
    if main:
        grid.add_column("Wz seed-001 form", justify="right")
    if reference:
        grid.add_column(reference["source"], justify="right")
        grid.add_column("difference", justify="right")
    if main:
        grid.add_column("Wz integral", justify="right")
        grid.add_column("Wz original", justify="right")
        grid.add_column("peak (m/s²)", justify="right")
    for k, row in enumerate(summary["results"]):
        cells = [f"{row['speed_m_s']:g}"]
        entry = row["channels"].get(main, {})
        if main:
            cells.append(f"{entry['sperling']['per_line_seed001']:.2f}")
        if reference:
            ref = reference["rows"][k]
            cells += [
                "–" if ref["reference"] is None else f"{ref['reference']:.2f}",
                "–" if ref["difference"] is None else f"{ref['difference']:+.2f}",
            ]
        if main:
            cells += [
                f"{entry['sperling']['integral']:.2f}",
                f"{entry['sperling']['per_line_original']:.2f}",
                f"{entry['peak']:.3f}",
            ]
        grid.add_row(*cells)
    return grid


def _design_lines(entry: dict) -> list[str]:
    design = entry["design"]
    lines = []
    found = design.get("identified", {})
    if "delay_L_s" in found:
        gain = next(v for k, v in found.items() if k.startswith("gain_"))
        unit = next(k for k in found if k.startswith("gain_"))[5:].replace("_per_", "/")
        lines.append(
            f"{entry['name']}: Ziegler–Nichols step response ({found['step_N']:g} N on "
            f"{'its own actuator' if found['step_on'] == 'own' else 'all actuators'}): "
            f"K = {gain:.4g} {unit}, L = {found['delay_L_s']:.4g} s, "
            f"T = {found['time_constant_T_s']:.4g} s"
        )
    elif found:
        ku = next(v for k, v in found.items() if k.startswith("ultimate_gain"))
        lines.append(
            f"{entry['name']}: Ziegler–Nichols ultimate gain: Ku = {ku:.4g}, "
            f"Tu = {found['ultimate_period_Tu_s']:.4g} s"
        )
    if "gains" in design:
        g = design["gains"]
        lines.append(
            f"{entry['name']}: {design['rule'].upper()} on {design['measure']}: "
            f"Kp = {g['kp']:.4g}, Ki = {g['ki']:.4g}, Kd = {g['kd']:.4g} ({g['units']})"
        )
    stability = entry["stability"]
    lines.append(
        f"{entry['name']}: closed loop "
        + (
            f"stable, largest {stability['largest_eigenvalue']}"
            if stability["checked"]
            else f"not checked ({stability['why']})"
        )
    )
    if stability["checked"]:
        weakest = stability["least_damped"]
        lines.append(
            f"{entry['name']}: closed-loop modes (passive → active, Hz / ζ): "
            + ", ".join(
                f"{r['mode']} {r['passive_hz']:.3g}/{r['passive_damping_ratio']:.3f} → "
                + (
                    f"{r['closed_loop_hz']:.3g}/{r['closed_loop_damping_ratio']:.3f}"
                    if r["closed_loop_hz"] is not None
                    else f"no mode alike (MAC {r['mac']:.2f})"
                )
                for r in stability["versus_passive"]
            )
            + (
                f"; least damped pole below 100 Hz: {weakest['hz']:.3g} Hz, "
                f"ζ = {weakest['damping_ratio']:.3f}"
                if weakest
                else ""
            )
        )
        lines += [f"(!) {w}" for w in stability["warnings"]]
        lines += _margin_lines(entry["name"], stability["loop_margins"])
    return lines


def _margin_lines(name: str, margins: dict) -> list[str]:
    """Loop at a time, per actuator: gain margin, phase margin, crossovers, M_s."""

    def at(value, hz, form):
        return "none" if value is None else f"{value:{form}} at {hz:.3g} Hz"

    lines = [
        f"{name}: loop at a time (broken at one actuator, the others closed): GM dB, PM °, M_s"
    ]
    for actuator, r in margins["channels"].items():
        lines.append(
            f"  {actuator}: GM {at(r['gain_margin_dB'], r['phase_crossover_hz'], '.1f')}, "
            f"PM {at(r['phase_margin_deg'], r['gain_crossover_hz'], '.0f')}, "
            f"M_s {r['sensitivity_peak']:.2f} at {r['sensitivity_peak_hz']:.3g} Hz"
            + (f"  (!) {r['warning']}" if r["warning"] else "")
        )
    s = margins["input_sensitivity"]
    lines.append(
        f"  all loops: σ_max(S) peak {s['sensitivity_peak']:.2f} at "
        f"{s['sensitivity_peak_hz']:.3g} Hz"
    )
    return lines


def _active(control: dict) -> list:
    """Design facts, then two tables per speed and controller: comfort beside the paper,
    and peaks and limits."""
    reference = control.get("reference")
    parts: list[Text | Table] = [
        Text("\n".join(line for e in control["controllers"] for line in _design_lines(e)))
    ]
    a = control["actuators"]
    comfort = Table(
        title=f"Wz (seed-001 form) of {control['acceleration_channel']}, passive vs active"
    )
    peaks = Table(
        title=f"peaks and limits: actuators ±{a['force_limit_N'] / 1e3:g} kN, "
        f"{a['bandwidth_hz']:g} Hz, ±{a['stroke_limit_m'] * 1e3:g} mm"
    )
    columns = ["speed (m/s)", "controller", "Wz passive", "Wz active", "improv. %"]
    if reference:
        columns += ["paper Wz active", "paper improv. %"]
    width = max(len(e["name"]) for e in control["controllers"])
    for grid, names in (
        (comfort, columns),
        (
            peaks,
            [
                "speed (m/s)",
                "controller",
                "displ. peak −%",
                "accel. peak −%",
                "force peak (kN)",
                "stroke peak (mm)",
                "limits hit",
            ],
        ),
    ):
        for column in names:
            wide = column in ("controller", "limits hit", "paper improv. %")
            grid.add_column(
                column,
                justify="right",
                no_wrap=wide,
                min_width=(width if column == "controller" else 9) if wide else None,
            )
    flagged = {f["speed_m_s"] for f in (reference or {}).get("inconsistent_rows", [])}
    for k, first in enumerate(control["controllers"][0]["results"]):
        speed = first["speed_m_s"]
        for entry in control["controllers"]:
            row = entry["results"][k]
            cells = [
                f"{speed:g}",
                entry["name"],
                f"{row['wz_passive']:.2f}",
                f"{row['wz_active']:.2f}",
                f"{row['improvement_percent']:+.1f}",
            ]
            if reference:
                key = next((s for s in reference["wz"] if float(s) == speed), None)
                paper = reference["wz"].get(key) if key else None
                percent = reference["improvement_percent"].get(key) if key else None
                cells += [
                    "–" if paper is None else f"{paper:.2f}",
                    "–"
                    if percent is None
                    else f"{percent:.2f}" + (" (!)" if speed in flagged else ""),
                ]
            comfort.add_row(*cells)
            peaks.add_row(
                f"{speed:g}",
                entry["name"],
                f"{row['displacement_peak_reduction_percent']:+.1f}",
                f"{row['acceleration_peak_reduction_percent']:+.1f}",
                f"{row['peak_force_N'] / 1e3:.2f}",
                f"{row['peak_stroke_m'] * 1e3:.1f}",
                _limits(row),
            )
    parts += [comfort, peaks]
    notes = []
    given = reference or {}
    for flag in given.get("inconsistent_rows", []):
        notes.append(f"(!) {given['source']} is inconsistent at {flag['text']}")
    if reference and reference.get("displacement_peak_reduction_percent"):
        notes.append(
            f"{reference['source']}: peak reductions "
            + ", ".join(
                f"at {s} m/s displacement −{v:g} %"
                for s, v in reference["displacement_peak_reduction_percent"].items()
            )
            + ", "
            + ", ".join(
                f"acceleration −{v:g} %"
                for v in reference["acceleration_peak_reduction_percent"].values()
            )
        )
    notes.append(
        "Wz passive is this model's (the paper's is in the passive table); the paper's "
        "active Wz depends on masses and gains it does not give (docs/control.md)."
    )
    parts.append(Text("\n".join(notes)))
    return parts


def _limits(row: dict) -> str:
    """Which limits acted: force saturation (% of steps), end of stroke (steps cut)."""
    hit = []
    if row["force_saturated_fraction"] > 0:
        hit.append(f"F {100 * row['force_saturated_fraction']:.1f} %")
    if row["stroke_cut_steps"]:
        hit.append(f"stroke {row['stroke_cut_steps']}")
    return ", ".join(hit) or "none"
