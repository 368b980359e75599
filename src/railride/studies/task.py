"""One Dask task: its groups run through the batched engine, one results row per case.

A group is one scenario run (all its speeds and controllers at once). If the run fails,
each of its cases runs alone, so one failing case is recorded with its error and the others
still finish. Runs in the worker; returns plain data (rows, optional NetCDF bytes).
"""

from __future__ import annotations

import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import xarray as xr

from railride.scenario import curving, curving_report, spectral
from railride.scenario.run import run
from railride.scenario.schema import Scenario
from railride.studies.expand import Case, Group, speeds_keys
from railride.studies.metrics import extract
from railride.vehicles import load


def run_task(
    groups: list[Group], kind: str, source: str, metrics: dict[str, str], timeseries: bool = False
) -> dict:
    """Run the cases of some groups: one Dask task.

    Parameters
    ----------
    groups : list of Group
        The groups of the task.
    kind : {"scenario", "curving", "spectral"}
        The kind of the base scenario.
    source : str
        The base scenario file (relative paths resolve from it).
    metrics : dict of str to str
        Column name → path in the case record (`railride.studies.metrics.extract`).
    timeseries : bool, default False
        Keep each case's records as NetCDF bytes.

    Returns
    -------
    dict
        "rows": one dict per case (case, group, parameters, metrics, status, error,
        finished_unix_s); "timeseries": NetCDF bytes per case hash; "compute_s" (s);
        "worker_pid".
    """
    start = time.perf_counter()
    rows, series = [], {}
    for group in groups:
        for case, record, data, error in _outcomes(group, kind, source, timeseries):
            row = {"case": case.hash, "group": group.hash, **case.params}
            row.update(
                {
                    name: extract(record, path) if record else np.nan
                    for name, path in metrics.items()
                }
            )
            row.update(status="failed" if error else "ok", error=error, finished_unix_s=time.time())
            rows.append(row)
            if timeseries and data is not None:
                series[case.hash] = bytes(data.to_netcdf(engine="scipy"))
    return {
        "rows": rows,
        "timeseries": series,
        "compute_s": time.perf_counter() - start,
        "worker_pid": os.getpid(),
    }


def _outcomes(group: Group, kind: str, source: str, timeseries: bool):
    """(case, record, dataset or None unless ``timeseries``, error) per case of the group."""
    try:
        yield from RUNNERS[kind](group, source, timeseries)
    except Exception as exc:
        if len(group.cases) == 1:
            yield group.cases[0], None, None, f"{type(exc).__name__}: {exc}"
            return
        for case in group.cases:
            yield from _outcomes(_alone(group, case, kind), kind, source, timeseries)


def _alone(group: Group, case: Case, kind: str) -> Group:
    """The group cut down to one case: its speed and controller only."""
    scenario = dict(group.scenario)
    if case.speed is not None:
        scenario.update(speeds_keys(kind, [case.speed]))
    if scenario.get("control") and case.controller is not None:
        kept = [c for c in scenario["control"]["controllers"] if c["name"] == case.controller]
        scenario["control"] = {**scenario["control"], "controllers": kept} if kept else None
    return replace(group, scenario=scenario, cases=(case,))


def _run_scenario(group: Group, source: str, timeseries: bool):
    spec = Scenario.model_validate(group.scenario)
    vehicle = (
        load(spec.vehicle, Path(source).parent, group.vehicle_overrides)
        if group.vehicle_overrides
        else None
    )
    result = run(spec, source, vehicle=vehicle)
    control = result.summary.get("control")
    entries = {e["name"]: e for e in control["controllers"]} if control else {}
    done = []
    for case in group.cases:
        k = spec.speeds_ms.index(case.speed) if case.speed is not None else 0
        record = dict(result.summary["results"][k])
        active = case.controller in entries
        if active:
            record["control"] = entries[case.controller]["results"][k]
        data = None
        if timeseries:  # selecting a case out of the dataset costs more than its metrics
            data = result.data.isel(case=k)
            if "controller" in data.dims:
                data = (
                    data.sel(controller=case.controller) if active else data.drop_dims("controller")
                )
        done.append((case, record, data, ""))
    return done


def _run_curving(group: Group, source: str, timeseries: bool):
    spec = curving.CurvingScenario.model_validate(group.scenario)
    vehicle = (
        load(spec.vehicle, Path(source).parent, group.vehicle_overrides)
        if group.vehicle_overrides
        else None
    )
    result = curving.run(spec, source, vehicle=vehicle)
    summary = curving_report.summary(result)
    record = {
        **summary["runs"][0],
        "speed_kmh": summary["speed_kmh"],
        "suspension_roll_coefficient": summary["suspension_roll_coefficient"],
    }
    main, data = result.runs[0], None
    if timeseries:
        data = xr.Dataset(
            {
                name: ("time", np.asarray(values), {"units": curving_report.UNITS.get(name, "")})
                for name, values in main.outputs.items()
            }
            | {
                "s_car": ("time", result.s_car, {"units": "m"}),
                "a_track": ("time", result.a_track, {"units": "m/s^2"}),
            },
            coords={"time": ("time", result.t, {"units": "s"})},
            attrs={"strategy": main.strategy},
        )
    return [(case, record, data, "") for case in group.cases]


def _run_spectral(group: Group, source: str, timeseries: bool):
    """The spectral route over the group's speeds (`railride.scenario.spectral`); a case's
    record is its speed's row. No time series: the route has no time record."""
    spec = spectral.SpectralScenario.model_validate(group.scenario)
    vehicle = (
        load(spec.vehicle, Path(source).parent, group.vehicle_overrides)
        if group.vehicle_overrides
        else None
    )
    rows = spectral.run(spec, source, vehicle=vehicle)["results"]
    speeds = np.array([r["speed_m_s"] for r in rows])
    return [
        (case, rows[int(np.argmin(np.abs(speeds - case.speed)))], None, "") for case in group.cases
    ]


RUNNERS = {"scenario": _run_scenario, "curving": _run_curving, "spectral": _run_spectral}
