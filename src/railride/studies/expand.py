"""From a study file to its cases, groups and tasks, all checked before any case runs.

A case is one vehicle at one speed (with one controller, or one tilt strategy on a line);
its hash is the SHA-256 of the validated scenario it amounts to, its vehicle overrides and
its parameter columns, so it is the same on every run of the same study file. Cases that differ only in speed (and
controller) form a group: one scenario run through the batched engine. Groups are packed
into tasks of about ``task_cases`` cases.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from railride.control.tilt import STRATEGIES
from railride.errors import InputError
from railride.files import read_toml, validate
from railride.limits import bound
from railride.model.assembly import assemble
from railride.scenario import curving, spectral
from railride.scenario.run import DEFAULT_OUTPUTS, check_size
from railride.scenario.schema import Scenario, load_scenario, vehicle_for
from railride.studies import metrics
from railride.studies.grid import SPEED_KEYS, _add, _assignments, _check_keys, digest
from railride.studies.schema import Study, load_study
from railride.vehicles import load

TASKS_PER_WORKER = 4  # default packing: about this many tasks per worker, for balance

# digest is grid's, imported from here too
__all__ = ["Case", "Group", "Plan", "digest", "plan", "speeds_keys", "tasks"]


@dataclass(frozen=True)
class Case:
    """One case of a study: one vehicle at one speed (module docstring).

    Attributes
    ----------
    hash : str
        16 hex digits (`digest`), the same on every run of the same study file.
    params : dict of str to any
        The parameter columns of the results table.
    speed : float or None
        Speed (m/s); None for a speed profile or a curving case.
    controller : str or None
        "passive" or a controller name; None without [control].
    """

    hash: str
    params: dict[str, Any]  # the parameter columns of the results table
    speed: float | None  # m/s; None for a speed profile or a curving case
    controller: str | None  # "passive" or a controller name; None without [control]


@dataclass(frozen=True)
class Group:
    """Cases that differ only in speed (and controller): one scenario run.

    Attributes
    ----------
    hash : str
        16 hex digits of the group's scenario and overrides.
    scenario : dict
        The validated scenario, JSON-ready, with every speed and controller of its cases.
    vehicle_overrides : dict of str to float
        Vehicle parameters set by the study (dotted keys, SI).
    cases : tuple of Case
        Its cases.
    """

    hash: str
    scenario: dict  # validated, JSON-ready: every speed and controller of its cases
    vehicle_overrides: dict[str, float]
    cases: tuple[Case, ...]


@dataclass(frozen=True)
class Plan:
    """A study expanded and checked (`plan`).

    Attributes
    ----------
    study : Study
        The study file as read.
    source : str
        The study file.
    scenario_source : str
        The base scenario file; vehicle and data paths are relative to it.
    kind : {"scenario", "curving", "spectral"}
        The kind of the base scenario.
    columns : tuple of str
        Parameter columns, in order.
    groups : tuple of Group
        The groups; ``cases`` lists their cases in order.
    """

    study: Study
    source: str  # the study file
    scenario_source: str  # the base scenario file; vehicle and data paths are relative to it
    kind: str  # "scenario", "curving" or "spectral"
    columns: tuple[str, ...]  # parameter columns, in order
    groups: tuple[Group, ...]

    @property
    def cases(self) -> list[Case]:
        return [c for g in self.groups for c in g.cases]


def plan(path: Path) -> Plan:
    """Read a study file and expand it into checked groups and cases.

    Parameters
    ----------
    path : Path
        The study file (TOML).

    Returns
    -------
    Plan
        Every case, hashed.

    Raises
    ------
    InputError
        Any problem with the study, its keys, values, base scenario, vehicle or metrics,
        or a plan beyond the limits, naming the file and the key.
    """
    source = str(path)
    study = load_study(path)
    scenario_path = Path(path).parent / study.scenario
    kind = read_toml(scenario_path).get("kind")
    kind = kind if kind in ("curving", "spectral") else "scenario"
    spec: curving.CurvingScenario | spectral.SpectralScenario | Scenario
    if kind == "curving":
        spec, _ = curving.load_scenario(scenario_path)
    elif kind == "spectral":
        spec, _ = spectral.load_scenario(scenario_path)
    else:
        spec = load_scenario(scenario_path)
    base = spec.model_dump(mode="json")
    keys = _check_keys(study, base, kind, source)
    channels = (
        None
        if isinstance(spec, curving.CurvingScenario)
        else _spectral_channels(spec, scenario_path)
        if isinstance(spec, spectral.SpectralScenario)
        else _channels(spec)
    )
    control = isinstance(spec, Scenario) and spec.control is not None
    metrics.check(study.metrics, kind, channels, control, source)
    _bound_cases(study, source)
    groups: dict[str, dict] = {}
    for assignment in _assignments(study):
        _add(groups, assignment, base, kind)
    built = tuple(_group(items, kind, source, scenario_path, keys) for items in groups.values())
    columns = ["variant"] if study.variants else []
    columns += [k for k in keys if k not in (*SPEED_KEYS, "controller") and keys[k] != "set"]
    columns += ["sample"] if study.random else []
    columns += ["controller"] if control else []
    columns += ["speed_m_s", "speed_km_h"] if kind != "curving" else []
    return Plan(study, source, str(scenario_path), kind, tuple(columns), built)


def _bound_cases(study: Study, source: str) -> None:
    """Refuse a study of more cases than RAILRIDE_MAX_CASES before expanding it."""
    grid = math.prod(len(values) for values in study.grid.values())
    samples = study.random.samples if study.random else 1
    count = max(len(study.variants), 1) * grid * samples
    key = "random.samples" if samples > grid else "grid"
    bound(
        count,
        "RAILRIDE_MAX_CASES",
        f"{max(len(study.variants), 1)} variant(s) × {grid} grid "
        f"combination(s) × {samples} sample(s) is a study of so many cases",
        source=source,
        key=key,
    )


def tasks(groups: list[Group], workers: int, task_cases: int | None = None) -> list[list[Group]]:
    """Groups packed into tasks of about ``task_cases`` cases; a group is never split.

    Parameters
    ----------
    groups : list of Group
        In order.
    workers : int
        Workers of the cluster.
    task_cases : int, optional
        Cases per task; about `TASKS_PER_WORKER` tasks per worker if omitted.

    Returns
    -------
    list of list of Group
        The tasks: a task closes once it holds ``task_cases`` cases or more.

    Examples
    --------
    Groups of 3, 1, 2 and 4 cases, 3 cases per task:

    >>> groups = [Group(str(i), {}, {}, tuple(Case(f"{i}.{j}", {}, 10.0, None) for j in range(n)))
    ...           for i, n in enumerate([3, 1, 2, 4])]
    >>> [[g.hash for g in task] for task in tasks(groups, workers=1, task_cases=3)]
    [['0'], ['1', '2'], ['3']]
    """
    total = sum(len(g.cases) for g in groups)
    target = task_cases or max(1, math.ceil(total / (TASKS_PER_WORKER * max(workers, 1))))
    packed, current = [], []
    for group in groups:
        current.append(group)
        if sum(len(g.cases) for g in current) >= target:
            packed.append(current)
            current = []
    return packed + ([current] if current else [])


def _channels(spec: Scenario) -> list[str]:
    if spec.outputs:
        return [f"{o.name}_{q}" for o in spec.outputs for q in o.quantities]
    return [f"{name}_{q}" for name, _, _, quantities in DEFAULT_OUTPUTS for q in quantities]


def _spectral_channels(spec, scenario_path: Path) -> list[str]:
    model = assemble(vehicle_for(spec.vehicle, str(scenario_path)).description)
    return [f"{o.name}_{o.quantity}" for o in spectral.channels(spec, model, str(scenario_path))]


def _bound_run(spec: Scenario, vehicle, scenario_path: Path) -> None:
    """The run of one group within the limits of time steps and memory (`check_size`)."""
    source = str(scenario_path)
    vehicle = vehicle or vehicle_for(spec.vehicle, source)
    check_size(spec, assemble(vehicle.description), len(_channels(spec)), source)


def speeds_keys(kind: str, speeds: list[float]) -> dict:
    """The scenario keys that give ``speeds``: a spectral scenario's are in km/h.

    Parameters
    ----------
    kind : {"scenario", "curving", "spectral"}
        The kind of scenario.
    speeds : list of float
        Speeds (m/s).

    Returns
    -------
    dict
        {"speeds_kmh": [km/h, …]} for a spectral scenario, else {"speeds": [m/s, …]}.

    Examples
    --------
    >>> speeds_keys("spectral", [10.0, 20.0]), speeds_keys("scenario", [10.0])
    ({'speeds_kmh': [36.0, 72.0]}, {'speeds': [10.0]})
    """
    return {"speeds_kmh": [v * 3.6 for v in speeds]} if kind == "spectral" else {"speeds": speeds}


def _group(items: dict, kind: str, source: str, scenario_path: Path, where: dict) -> Group:
    """Validate the group's scenario and vehicle; hash its cases."""
    raw, overrides = items["scenario"], items["overrides"]
    label = ", ".join(
        f"{k} = {v!r}"
        for k, v in items["cases"][0][0].items()
        if k not in ("speed_m_s", "speed_km_h", "controller")
    )
    speeds = sorted({v for _, v, _ in items["cases"] if v is not None})
    if speeds:
        raw = {**raw, **speeds_keys(kind, speeds)}
    wanted = {c for _, _, c in items["cases"]}
    control = raw.get("control")
    if control:
        kept = [c for c in control["controllers"] if c["name"] in wanted]
        missing = sorted(wanted - {c["name"] for c in kept} - {"passive"})
        if missing:
            raise InputError(
                f"no controller {missing[0]!r} in the scenario; it has: passive, "
                + ", ".join(c["name"] for c in control["controllers"]),
                source=source,
                key=f"{where['controller']}.controller",
            )
        raw = {**raw, "control": {**control, "controllers": kept} if kept else None}
    spec: curving.CurvingScenario | spectral.SpectralScenario | Scenario
    try:
        if kind == "spectral":
            spec = spectral.checked(
                validate(spectral.SpectralScenario, raw, str(scenario_path)), str(scenario_path)
            )
        elif kind == "curving":
            spec = validate(curving.CurvingScenario, raw, str(scenario_path))
            for strategy in (spec.tilt.strategy, *spec.tilt.assess):
                if strategy not in STRATEGIES:
                    raise InputError(
                        f"unknown strategy {strategy!r}; expected one of: {', '.join(STRATEGIES)}",
                        key="tilt.strategy",
                    )
        else:
            spec = validate(Scenario, raw, str(scenario_path))
        vehicle = load(spec.vehicle, scenario_path.parent, overrides) if overrides else None
        if isinstance(spec, Scenario):
            _bound_run(spec, vehicle, scenario_path)
        elif isinstance(spec, curving.CurvingScenario):
            curving.prepare(spec, str(scenario_path), vehicle)
        else:
            spectral.channels(
                spec,
                assemble((vehicle or vehicle_for(spec.vehicle, str(scenario_path))).description),
                str(scenario_path),
            )
    except InputError as exc:
        key = exc.key or ""
        origin = where.get(key) or where.get(f"vehicle.{key}")
        name = f"{origin}.{'vehicle.' if f'vehicle.{key}' in where else ''}{key}" if origin else key
        prefix = ": ".join(p for p in (exc.source, exc.key) if p)
        detail = str(exc)[len(prefix) + 2 :] if prefix else str(exc)
        raise InputError(
            f"case {label or '(base)'}: {detail}", source=source, key=name or None
        ) from None
    dumped = spec.model_dump(mode="json")
    overrides = {
        k: float(v) if isinstance(v, int) and not isinstance(v, bool) else v
        for k, v in sorted(overrides.items())
    }
    cases = []
    for columns, v, c in items["cases"]:
        one = dict(dumped)
        if v is not None:
            one.update(speeds_keys(kind, [v]))
        if c is not None:
            one["control"] = (
                None
                if c == "passive"
                else {
                    **dumped["control"],
                    "controllers": [x for x in dumped["control"]["controllers"] if x["name"] == c],
                }
            )
        cases.append(
            Case(
                digest({"kind": kind, "scenario": one, "vehicle": overrides, "columns": columns}),
                columns,
                v,
                c,
            )
        )
    return Group(
        digest({"kind": kind, "scenario": dumped, "vehicle": overrides}),
        dumped,
        overrides,
        tuple(cases),
    )
