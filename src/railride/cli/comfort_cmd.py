"""`railride comfort FILE.csv --rate HZ` — ISO 2631-1 / EN 12299 evaluation of a recording."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import typer
from rich.console import Console
from rich.progress import BarColumn, DownloadColumn, Progress, TimeRemainingColumn
from rich.table import Table

from railride.cli import Output, app
from railride.comfort.recording import (
    GAP_POLICIES,
    WZ_FAMILIES,
    WZ_RECORD_S,
    RecordingResult,
    evaluate_recording,
)
from railride.comfort.weighting import VARIANTS, weighting_factor
from railride.errors import InputError
from railride.files import check_output, staged_folder, to_json


def _fmt(value, digits: int = 3) -> str:
    return "–" if value is None else f"{value:.{digits}g}"


def _table(report: dict) -> Table:
    table = Table(title=f"Ride comfort: {report.get('source', '')} ({report['fs']:g} Hz)")
    for col in (
        "channel",
        "axis",
        "W",
        "a_w m/s²",
        "MTVV m/s²",
        "VDV m/s^1.75",
        "CF",
        "Cc max",
        "Cc P95",
        "MSDV m/s^1.5",
    ):
        table.add_column(col, justify="right" if "/" in col or col in ("CF",) else "left")
    for name, c in report["channels"].items():
        table.add_row(
            name,
            c["axis"],
            c["weighting"],
            _fmt(c["a_w"]),
            _fmt(c["mtvv_linear"]),
            _fmt(c["vdv"]),
            _fmt(c["crest_factor"], 3),
            _fmt(c["cc_max"]),
            _fmt(c["cc_p95"]),
            _fmt(c.get("msdv_z")),
        )
    return table


def _wz_table(report: dict) -> Table | None:
    """Sperling Wz per y/z channel: max and mean over the records of each family."""
    rows = {n: c["sperling"] for n, c in report["channels"].items() if "sperling" in c}
    if not rows:
        return None
    first = next(iter(rows.values()))
    bands = first["bands_hz"]
    table = Table(
        title=f"Sperling Wz, records of {first['record_s']:g} s "
        f"(line spacing {first['line_spacing_hz']:.3g} Hz), max / mean"
    )
    table.add_column("channel")
    table.add_column("direction")
    for family in WZ_FAMILIES:
        low, high = bands[family]
        table.add_column(f"{family.replace('_', ' ')} {low:g}–{high:g} Hz", justify="right")
    table.add_column("records", justify="right")
    for name, w in rows.items():
        table.add_row(
            name,
            w["direction"],
            *(f"{w[f]['max']:.2f} / {w[f]['mean']:.2f}" for f in WZ_FAMILIES),
            f"{w['records']}" + (f" (+{w['unused_s']:.3g} s unused)" if w["unused_s"] else ""),
        )
    return table


def _plots(result: RecordingResult, out: Path) -> list[str]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    report = result.report
    files = []
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, (f, p) in result.psd.items():
        ax.loglog(f[1:], p[1:], label=name)
    ax.set(xlabel="frequency (Hz)", ylabel="PSD ((m/s²)²/Hz)", title="Acceleration spectra")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    files.append(out / "spectra.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for name, (t, cc) in result.cc.items():
        ax.plot(t, cc, label=f"{name} ({report['channels'][name]['weighting']})")
    ax.set(xlabel="time (s)", ylabel="Cc (m/s²)", title="Continuous comfort Cc (5 s rms)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    files.append(out / "continuous_comfort.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(8, 4.5))
    f = np.geomspace(0.05, min(400.0, report["fs"] / 2), 600)
    variant = report["conventions"]["wb_variant"]
    for name in sorted({c["weighting"] for c in report["channels"].values()} | {"Wf"}):
        ax.loglog(f, weighting_factor(name, f, variant if name == "Wb" else "iso8041"), label=name)
    ax.set(
        xlabel="frequency (Hz)",
        ylabel="|W(f)|",
        title="Frequency weightings (ISO 8041-1)",
        ylim=(1e-3, 2),
    )
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    files.append(out / "weightings.png")
    fig.savefig(files[-1], dpi=120)
    plt.close(fig)
    return [p.name for p in files]


@app.command()
def comfort(
    file: str = typer.Argument(
        ..., help="CSV recording: accelerations in m/s², optional time (s)."
    ),
    rate: float = typer.Option(
        None, "--rate", help="Sampling rate in Hz (needed without a time column)."
    ),
    columns: str = typer.Option(
        None, "--columns", help="Columns to evaluate, x,y,z order or name=axis."
    ),
    time_column: str = typer.Option(None, "--time-column", help="Name of the time column (s)."),
    gaps: str = typer.Option("error", "--gaps", help=f"Gap policy: {' or '.join(GAP_POLICIES)}."),
    max_gap: float = typer.Option(
        1.0, "--max-gap", help="Longest gap (s) the 'interpolate' policy fills."
    ),
    wb_variant: str = typer.Option(
        "iso8041", "--wb-variant", help=f"Wb parameters: {', '.join(VARIANTS)}."
    ),
    as_json: bool = typer.Option(False, "--json", help="Print the report as JSON."),
    plot: Path = typer.Option(
        None,
        "--plot",
        help="Folder for PNG plots: replaced if railride "
        "wrote it, refused if it holds other files (unless --force).",
    ),
    force: bool = typer.Option(
        False, "--force", help="Replace the --plot folder even if railride did not write it."
    ),
    chunk_rows: int = typer.Option(100_000, "--chunk-rows", help="Rows read per chunk."),
    wz_record: float = typer.Option(
        WZ_RECORD_S, "--wz-record", help="Record length (s) of each Sperling Wz."
    ),
) -> None:
    """Evaluate ride comfort (ISO 2631-1, EN 12299) of an acceleration recording.
    \f

    Parameters
    ----------
    file : str
        FILE: the CSV recording, accelerations in m/s², an optional time column (s).
    rate : float or None
        ``--rate``: sampling rate (Hz), needed when the file has no time column.
    columns : str or None
        ``--columns``: the columns to evaluate, in x,y,z order or as ``name=axis`` pairs.
    time_column : str or None
        ``--time-column``: the name of the time column (s).
    gaps : str
        ``--gaps``: what to do with gaps in the time column (one of GAP_POLICIES).
    max_gap : float
        ``--max-gap``: the longest gap (s) that the ``interpolate`` policy fills.
    wb_variant : str
        ``--wb-variant``: the parameter set of the Wb weighting (one of VARIANTS).
    as_json : bool
        ``--json``: print the report as JSON instead of tables.
    plot : Path or None
        ``--plot``: folder for the PNG plots, replaced if railride wrote it.
    force : bool
        ``--force``: replace the ``--plot`` folder even if railride did not write it.
    chunk_rows : int
        ``--chunk-rows``: rows of the CSV read per chunk.
    wz_record : float
        ``--wz-record``: record length (s) of each Sperling Wz value.

    Raises
    ------
    InputError
        An unreadable recording, an unknown column, variant or gap policy, a gap the policy
        refuses, or a ``--plot`` folder railride did not write (without ``--force``).
    """
    if chunk_rows < 1:
        raise InputError(f"--chunk-rows must be at least 1, got {chunk_rows}", key="--chunk-rows")
    if plot is not None:
        check_output(plot, inputs=[file], force=force, key="--plot")
    err = Console(stderr=True)
    size = os.path.getsize(file) if os.path.isfile(file) else 0
    with Progress(
        "[progress.description]{task.description}",
        BarColumn(),
        DownloadColumn(),
        TimeRemainingColumn(),
        console=err,
        transient=True,
        disable=not err.is_terminal,
    ) as bar:
        task = bar.add_task("reading", total=size)
        result = evaluate_recording(
            file,
            rate,
            columns,
            time_column=time_column,
            gaps=gaps,
            max_gap=max_gap,
            wb_variant=wb_variant,
            chunk_rows=chunk_rows,
            wz_record_s=wz_record,
            progress=lambda done: bar.update(task, completed=done),
        )
    report = result.report
    if plot is not None:
        with staged_folder(plot, "railride comfort --plot") as staging:
            report["plots"] = [str(plot / name) for name in _plots(result, staging)]
    if as_json:
        typer.echo(to_json(report, indent=2))
        return
    out = Output()
    out.print(_table(report))
    wz_table = _wz_table(report)
    if wz_table is not None:
        out.print(wz_table)
    n_mv = report["n_mv"]
    if "values" in n_mv:
        values = ", ".join(
            f"{v:.3g} ({r})" for v, r in zip(n_mv["values"], n_mv["rating"], strict=True)
        )
        out.print(f"N_MV ({n_mv['zone']}): {values}")
    else:
        out.print(f"N_MV: not evaluated — {n_mv['reason']}")
    vtv = report.get("vibration_total_value")
    if vtv:
        out.print(
            f"vibration total value a_v = {vtv['a_v']:.4g} m/s² ({', '.join(vtv['reaction'])})"
        )
    if any(report["gaps_filled"].values()):
        out.print(f"gaps filled by interpolation: {report['gaps_filled']}")
    out.print("[bold]unverified constants used[/bold] (flagged; see docs/comfort.md):")
    for item in report["unverified"]:
        out.print(f"  • {item}")
    for path in report.get("plots", []):
        out.print(f"plot: {path}")
