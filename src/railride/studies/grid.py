"""The combinations of a study: its varied keys checked against the base scenario, one
assignment of values per variant × grid combination × random sample, gathered into groups
of cases that differ only in speed (and controller), each hashed by `digest`.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
import math
import zlib
from collections.abc import Iterable
from typing import Any

import numpy as np

from railride.errors import InputError
from railride.scenario import spectral
from railride.studies.schema import Distribution, Study, Variant

SPEED_KEYS = ("speeds", "speeds_kmh")


def digest(obj) -> str:
    """Stable 16-hex-digit hash of a JSON-ready object.

    Parameters
    ----------
    obj : object
        JSON-ready (other values hash by str); dict keys in any order.

    Returns
    -------
    str
        The first 16 hex digits of the SHA-256 of its canonical JSON.

    Examples
    --------
    >>> digest({"b": 1, "a": [1, 2]}) == digest({"a": [1, 2], "b": 1})
    True
    """
    text = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _check_keys(study: Study, base: dict, kind: str, source: str) -> dict[str, str]:
    """Every varied key exists; returns key -> where it is given (set, variants, grid, random)."""
    places = [("set", study.set), ("grid", study.grid)]
    places += [(f"variants.{i}.set", v.set) for i, v in enumerate(study.variants)]
    places += [("random.draws", study.random.draws)] if study.random else []
    where: dict[str, str] = {}
    with_set = copy.deepcopy(base)  # the other keys may reach into what `set` puts in
    for place, table in places:
        if place == "grid":
            for key, value in study.set.items():
                if key != "controller" and not key.startswith("vehicle."):
                    _set(with_set, key, value)
        for key in table:
            if key in where and not (
                place.startswith("variants") and where[key].startswith("variants")
            ):
                raise InputError(
                    f"given in both {where[key]} and {place}", source=source, key=f"{place}.{key}"
                )
            where.setdefault(key, place)
            _check_key(key, base if place == "set" else with_set, kind, source, f"{place}.{key}")
            if (
                place == "grid"
                and key in SPEED_KEYS
                and not all(isinstance(v, (int, float)) and v > 0 for v in table[key])
            ):
                raise InputError(
                    "speeds in a grid are numbers > 0, one per case",
                    source=source,
                    key=f"{place}.{key}",
                )
    return where


def _check_key(key: str, base: dict, kind: str, source: str, name: str) -> None:
    if key == "controller":
        if kind != "scenario" or base.get("control") is None:
            raise InputError(
                "controller needs a base scenario with a [control] section", source=source, key=name
            )
        return
    if key.startswith("vehicle."):
        return  # checked when the vehicles are loaded
    node: Any = base
    for part in key.split("."):
        if isinstance(node, dict) and part in node:
            node = node[part]
        elif isinstance(node, list) and part.isdigit() and int(part) < len(node):
            node = node[int(part)]
        else:
            here = (
                ", ".join(sorted(node))
                if isinstance(node, dict)
                else f"0 … {len(node) - 1}"
                if isinstance(node, list)
                else "none (a value)"
            )
            raise InputError(
                f"no key {part!r} in the scenario at this place; keys here: {here}",
                source=source,
                key=name,
            )


def _draw(distribution: Distribution, seed: int, sample: int, key: str):
    """One value, the same for (study seed, sample, key) whatever else the study holds."""
    rng = np.random.default_rng([seed, sample, zlib.crc32(key.encode())])
    d: Any = distribution  # its validator guarantees the parameters of its distribution
    if d.distribution == "uniform":
        return float(rng.uniform(d.low, d.high))
    if d.distribution == "normal":
        return float(rng.normal(d.mean, d.std))
    if d.distribution == "lognormal":
        return float(d.median * math.exp(d.sigma * rng.standard_normal()))
    if d.distribution == "integers":
        return int(rng.integers(int(d.low), int(d.high) + 1))
    return d.values[int(rng.integers(len(d.values)))]


def _assignments(study: Study):
    """(column values, key -> value) per combination, in a fixed order."""
    variants: list[Variant | None] = [*study.variants] or [None]
    grid_keys = list(study.grid)
    samples: Iterable[int | None] = range(study.random.samples) if study.random else [None]
    distributions = study.random.draws if study.random else {}
    for variant in variants:
        for combo in itertools.product(*(study.grid[k] for k in grid_keys)):
            for sample in samples:
                values = dict(study.set)
                columns: dict[str, Any] = {}
                if variant is not None:
                    values.update(variant.set)
                    columns["variant"] = variant.name
                    columns.update(variant.set)
                values.update(zip(grid_keys, combo, strict=True))
                columns.update(
                    (k, v) for k, v in zip(grid_keys, combo, strict=True) if k not in SPEED_KEYS
                )
                if sample is not None:
                    draws = {k: _draw(d, study.seed, sample, k) for k, d in distributions.items()}
                    values.update(draws)
                    columns.update(draws)
                    columns["sample"] = sample
                yield columns, values


def _add(groups: dict, assignment, base: dict, kind: str) -> None:
    columns, values = assignment
    scenario = copy.deepcopy(base)
    overrides, speed, controller = {}, None, None
    for key, value in values.items():
        if key == "controller":
            controller = value
        elif key.startswith("vehicle."):
            overrides[key.removeprefix("vehicle.")] = value
        elif kind != "curving" and key in SPEED_KEYS and not isinstance(value, list):
            speed = float(value) / (3.6 if key == "speeds_kmh" else 1.0)
        else:
            _set(scenario, key, value)
    if kind == "spectral":  # every speed a case, given in km/h (`_group`)
        speeds = (
            [speed]
            if speed is not None
            else list(spectral.SpectralScenario.model_validate(scenario).speeds_ms)
        )
        scenario["speeds_kmh"], scenario["speed_range_kmh"] = None, None
    elif kind == "scenario" and (speed is not None or scenario["speeds"] or scenario["speeds_kmh"]):
        speeds = (
            [speed]
            if speed is not None
            else (scenario["speeds"] or [v / 3.6 for v in scenario["speeds_kmh"]])
        )
        scenario["speeds"], scenario["speeds_kmh"] = None, None
    else:
        speeds = [None]
    control = scenario.get("control")
    names = [c["name"] for c in control["controllers"]] if control else []
    controllers = [controller] if controller else (["passive", *names] if control else [None])
    key = digest({"scenario": scenario, "vehicle": overrides})
    entry = groups.setdefault(key, {"scenario": scenario, "overrides": overrides, "cases": []})
    for v in speeds:
        for c in controllers:
            speed_columns = {"speed_m_s": v, "speed_km_h": None if v is None else v * 3.6}
            entry["cases"].append(
                (
                    {
                        **columns,
                        **(speed_columns if kind != "curving" else {}),
                        **({"controller": c} if c else {}),
                    },
                    v,
                    c,
                )
            )


def _set(tree: dict, key: str, value) -> None:
    *path, leaf = key.split(".")
    node = tree
    for part in path:
        node = node[int(part)] if isinstance(node, list) else node[part]
    value = copy.deepcopy(value)  # cases never share a table that a later key changes
    if isinstance(node, list):
        node[int(leaf)] = value
    else:
        node[leaf] = value
