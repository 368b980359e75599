"""Metrics: dotted paths into one case's record, checked before a study runs.

A scenario case's record is its row of the run summary (``summary["results"][k]``: keys
``speed_m_s``, ``channels.<channel>.{peak, max, min, sperling.<form>, iso2631_en12299.<key>}``,
``comfort.…``) and, for a controller case, ``control.<key>``: that controller's row at the
case's speed (``wz_active``, ``improvement_percent``, ``peak_force_N``, ``peak_stroke_m``, …).
A curving case's record is its strategy's run of `curving_report.summary`:
``curves.<curve number | max>.<key>``, ``assessment.<key>``, ``table_6.<key>``,
``sperling_lateral.wz``. A spectral case's record is its speed's row of the spectral summary:
``speed_m_s``, ``speed_km_h``, ``channels.<channel>.{rms, weighted_rms, sperling_integral,
n_mv}`` (`railride.scenario.spectral.INDICES`). A value that the record lacks (N_MV
without three axes) is NaN.
"""

from __future__ import annotations

import math
from typing import Any

from railride.errors import InputError
from railride.scenario.spectral import INDICES

SPERLING = {"per_line_seed001", "per_line_original", "integral"}
ISO = {
    "samples",
    "duration_s",
    "a_w",
    "mtvv_exponential",
    "mtvv_linear",
    "vdv",
    "peak",
    "crest_factor",
    "cc_max",
    "cc_p95",
    "blocks_5s",
    "msdv_z",
    "vomiting_incidence_percent",
}
COMFORT = {"n_mv", "vibration_total_value"}
CONTROL = {
    "wz_passive",
    "wz_active",
    "improvement_percent",
    "displacement_peak_reduction_percent",
    "acceleration_peak_reduction_percent",
    "peak_force_N",
    "peak_stroke_m",
    "passive_peak_stroke_m",
    "force_saturated_fraction",
    "stroke_cut_steps",
    "peak_demanded_force_N",
    "limits_hit",
}
CURVE = {
    "radius_m",
    "cant_mm",
    "track_plane_m_s2",
    "floor_steady_m_s2",
    "floor_peak_m_s2",
    "tilt_deg",
    "roll_rate_deg_s",
    "jerk_m_s3",
    "p_ct_percent",
}
ASSESSMENT = {
    "rms_deviation_percent_g",
    "peak_jerk_percent_g_s",
    "roll_velocity_deviation_deg_s",
    "latency_s",
    "limits_hit_steps",
}
TABLE_6 = {"curve", "track_plane_m_s2", "floor_steady_m_s2"}


def check(
    metrics: dict[str, str], kind: str, channels: list[str] | None, control: bool, source: str
) -> None:
    """Raise InputError naming ``metrics.<name>`` for a path no case record can have.

    Parameters
    ----------
    metrics : dict of str to str
        Column name → path in the case record.
    kind : {"scenario", "curving", "spectral"}
        The kind of the base scenario.
    channels : list of str or None
        The scenario's channel names (None for a curving scenario).
    control : bool
        Whether the scenario has a [control] section.
    source : str
        The study file, for error messages.

    Raises
    ------
    InputError
        A path no record of that kind has, naming ``metrics.<name>``.
    """
    for name, path in metrics.items():
        parts = path.split(".")
        problem = (
            _curving_problem(parts)
            if kind == "curving"
            else _spectral_problem(parts, channels or [])
            if kind == "spectral"
            else _scenario_problem(parts, channels or [], control)
        )
        if problem:
            raise InputError(
                f"unknown metric {path!r}: {problem}", source=source, key=f"metrics.{name}"
            )


def _choose(part: str | None, allowed: set[str], what: str) -> str | None:
    if part in allowed:
        return None
    return f"{what} is one of: {', '.join(sorted(allowed))}"


def _scenario_problem(parts: list[str], channels: list[str], control: bool) -> str | None:
    head, rest = parts[0], parts[1:]
    if head in ("speed_m_s", "speed_km_h"):
        return None if not rest else f"{head} has no fields"
    if head == "comfort":
        return _choose(rest[0] if rest else None, COMFORT, "comfort.<key>")
    if head == "control":
        if not control:
            return "the scenario has no [control] section"
        return _choose(rest[0] if len(rest) == 1 else None, CONTROL, "control.<key>")
    if head != "channels":
        return "starts with channels, comfort, control, speed_m_s or speed_km_h"
    if not rest or rest[0] not in channels:
        return f"channels.<channel> is one of: {', '.join(channels)}"
    field = rest[1:]
    if field in (["peak"], ["max"], ["min"]):
        return None
    acceleration = rest[0].endswith("_acceleration")
    if field[:1] == ["sperling"] and acceleration:
        return _choose(field[1] if len(field) == 2 else None, SPERLING, "sperling.<form>")
    if field[:1] == ["iso2631_en12299"] and acceleration:
        return _choose(field[1] if len(field) == 2 else None, ISO, "iso2631_en12299.<key>")
    return "after the channel: peak, max, min" + (
        ", sperling.<form> or iso2631_en12299.<key>"
        if acceleration
        else " (Sperling and ISO 2631 values are for acceleration channels)"
    )


def _spectral_problem(parts: list[str], channels: list[str]) -> str | None:
    head, rest = parts[0], parts[1:]
    if head in ("speed_m_s", "speed_km_h"):
        return None if not rest else f"{head} has no fields"
    if head != "channels":
        return "starts with channels, speed_m_s or speed_km_h"
    if not rest or rest[0] not in channels:
        return f"channels.<channel> is one of: {', '.join(channels)}"
    return _choose(rest[1] if len(rest) == 2 else None, set(INDICES), "after the channel")


def _curving_problem(parts: list[str]) -> str | None:
    head, rest = parts[0], parts[1:]
    if head in ("speed_kmh", "suspension_roll_coefficient"):
        return None if not rest else f"{head} has no fields"
    if head == "curves":
        if len(rest) != 2 or not (rest[0] == "max" or rest[0].isdigit()):
            return "curves.<curve number or max>.<key>"
        return _choose(rest[1], CURVE, "the curve key")
    if head == "assessment":
        return _choose(rest[0] if rest else None, ASSESSMENT, "assessment.<key>")
    if head == "table_6":
        return _choose(rest[0] if len(rest) == 1 else None, TABLE_6, "table_6.<key>")
    if head == "sperling_lateral":
        return None if rest == ["wz"] else "sperling_lateral.wz"
    return "starts with curves, assessment, table_6, sperling_lateral or speed_kmh"


def extract(record: dict, path: str) -> float:
    """The number at ``path`` in ``record``; NaN where the record has none.

    A "max" part takes the largest magnitude over a list of rows.

    Parameters
    ----------
    record : dict
        A case record (its summary).
    path : str
        Dotted path: keys, list indices, "max".

    Returns
    -------
    float
        The value, in its record's unit.

    Examples
    --------
    >>> record = {"results": [{"channels": {"a": {"wz": 2.1}}}, {"channels": {"a": {"wz": -2.6}}}]}
    >>> extract(record, "results.1.channels.a.wz"), extract(record, "results.max.channels.a.wz")
    (-2.6, 2.6)
    >>> extract(record, "results.5.channels")
    nan
    """
    value: Any = record
    parts = path.split(".")
    for i, part in enumerate(parts):
        if isinstance(value, list) and part == "max" and value and isinstance(value[0], dict):
            numbers = [extract(row, ".".join(parts[i + 1 :])) for row in value]
            return max((abs(x) for x in numbers if not math.isnan(x)), default=math.nan)
        if isinstance(value, list) and part.isdigit():
            rows = bool(value) and isinstance(value[0], dict) and "curve" in value[0]
            value = (
                _curve(value, int(part))
                if rows
                else (value[int(part)] if int(part) < len(value) else None)
            )
        elif isinstance(value, dict):
            value = value.get(part)
        else:
            value = None
        if value is None:
            return math.nan
    if isinstance(value, dict):  # e.g. limits_hit_steps: their sum
        value = sum(v for v in value.values() if isinstance(v, (int, float)))
    return float(value) if isinstance(value, (int, float)) else math.nan


def _curve(rows: list[dict], number: int):
    return next((row for row in rows if row.get("curve") == number), None)
