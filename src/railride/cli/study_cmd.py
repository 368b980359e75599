"""`railride study STUDY.toml --out DIR` — run a parameter study or Monte Carlo on Dask."""

from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from railride.cli import Output, app


@app.command()
def study(
    file: Path = typer.Argument(..., help="Study file (TOML)."),
    out: Path = typer.Option(
        ...,
        "--out",
        help="Output folder; a rerun resumes in it. "
        "Refused if it holds files railride did not write (unless --force).",
    ),
    force: bool = typer.Option(
        False, "--force", help="Write into OUT even if railride did not write it."
    ),
    scheduler: str = typer.Option(
        None,
        "--scheduler",
        help="Address of a running Dask scheduler (tcp://host:8786); default: a LocalCluster.",
    ),
    workers: int = typer.Option(
        None, "--workers", min=1, help="LocalCluster workers (default: one per core)."
    ),
    timeseries: bool = typer.Option(
        False, "--timeseries", help="Also write each case's records to OUT/timeseries/<case>.nc."
    ),
    quiet: bool = typer.Option(False, "--quiet", help="Print no progress and no summary."),
) -> None:
    """Run every case of a study: OUT/results.parquet (parameters and metrics per case),
    plots, part files per task; finished cases are skipped on a rerun.
    \f

    Parameters
    ----------
    file : Path
        FILE: the study file (TOML).
    out : Path
        ``--out``: the output folder; a rerun resumes in it.
    force : bool
        ``--force``: write into OUT even if railride did not write it.
    scheduler : str or None
        ``--scheduler``: address of a running Dask scheduler (``tcp://host:8786``); default
        a LocalCluster.
    workers : int or None
        ``--workers``: LocalCluster workers (≥ 1; default one per core).
    timeseries : bool
        ``--timeseries``: also write each case's records to ``OUT/timeseries/<case>.nc``.
    quiet : bool
        ``--quiet``: print no progress and no summary.

    Raises
    ------
    InputError
        An invalid study file, or an OUT that holds files railride did not write (without
        ``--force``).
    """
    from railride.errors import InputError
    from railride.files import check_output
    from railride.studies import execute, plan

    if scheduler and workers:
        raise InputError(
            "--workers sizes a LocalCluster; leave it out with --scheduler", key="--workers"
        )
    planned = plan(file)  # every problem of the study file is reported here, before any work
    check_output(out, inputs=[file, planned.scenario_source], force=force)
    console = Console(stderr=True, quiet=quiet)
    console.print(
        f"{planned.study.name}: {len(planned.cases)} cases in {len(planned.groups)} scenario runs"
    )
    outcome = execute(
        planned, out, scheduler=scheduler, workers=workers, timeseries=timeseries, console=console
    )
    if not quiet:
        Output().print(
            f"{outcome.cases} cases: {outcome.skipped} finished before, {outcome.ran} run "
            f"({outcome.tasks} tasks on {outcome.workers} workers), {outcome.failed} failed "
            f"(see the error column); results in {outcome.results}"
        )
