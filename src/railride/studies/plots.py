"""Study plots (PNG): each metric against speed, one line per variant (the mean over random
samples); and, when the grid has exactly two numeric axes, a heat map per metric."""

from __future__ import annotations

import math
from collections import defaultdict
from pathlib import Path

import numpy as np

MAX_LINES = 12  # more variants than this: their mean and range instead of one line each


def write(rows: list[dict], plan, folder: Path) -> list[Path]:
    """Write the plots of the finished ``rows`` into ``folder``; returns the files."""
    ok = [r for r in rows if r["status"] == "ok"]
    if not ok:
        return []
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    folder.mkdir(parents=True, exist_ok=True)
    x = _x_column(plan, ok)
    labels = [
        c
        for c in plan.columns
        if c not in (x, "speed_m_s", "speed_km_h", "sample")
        and len({repr(r.get(c)) for r in ok}) > 1
    ]
    written = []
    for metric, path in plan.study.metrics.items():
        fig, ax = plt.subplots(figsize=(9, 4.5))
        if x:
            _lines(ax, ok, x, labels, metric)
            ax.set_xlabel(_unit_label(x))
        else:
            _bars(ax, ok, labels, metric)
        ax.set_ylabel(metric_label(metric, path))
        ax.set_title(
            f"{plan.study.title or plan.study.name}\n{metric_label(metric, path)}", fontsize=9
        )
        ax.grid(alpha=0.3)
        fig.tight_layout()
        path = folder / f"{metric}.png"
        fig.savefig(path, dpi=110, bbox_inches="tight")
        plt.close(fig)
        written.append(path)
    axes = _heat_axes(plan, ok)
    for metric, path in plan.study.metrics.items() if axes else []:
        written.append(
            _heat_map(
                plt,
                ok,
                axes,
                metric,
                metric_label(metric, path),
                plan.study.title or plan.study.name,
                folder,
            )
        )
    return written


def _x_column(plan, rows) -> str | None:
    for name in ("speed_km_h", "speed_kmh"):
        if name in plan.columns and len({r.get(name) for r in rows}) > 1:
            return name
    return None


# unit suffixes of metric and column names, longest first, and what the axis says
SUFFIXES = (
    ("_percent_g_s", "% g/s"),
    ("_percent_g", "% g"),
    ("_percent", "%"),
    ("_m_s2", "m/s²"),
    ("_deg_s", "°/s"),
    ("_deg", "°"),
    ("_km_h", "km/h"),
    ("_kmh", "km/h"),
    ("_m_s", "m/s"),
    ("_N", "N"),
    ("_s", "s"),
    ("_m", "m"),
)
PARAMETER_UNITS = (("damping", "N·s/m"), ("stiffness", "N/m"), ("mass", "kg"), ("inertia", "kg·m²"))
CHANNEL_UNITS = (("acceleration", "m/s²"), ("displacement", "m"), ("deflection", "m"))


def _words(name: str) -> str:
    text = name.replace("_", " ").replace("p ct", "P_CT").replace("a w", "a_w")
    return text.replace("wz", "Wz")


def metric_label(name: str, path: str) -> str:
    """An axis label with units for metric ``name`` (its record ``path``)."""
    last = path.rsplit(".", 1)[-1]
    if last in (
        "per_line_seed001",
        "per_line_original",
        "integral",
        "sperling_integral",
        "wz",
    ) or name.startswith("wz"):
        return f"Sperling {_words(name)} (–)"
    if last in ("a_w", "weighted_rms"):
        return f"weighted r.m.s. {_words(name)} (m/s²)"
    if last == "n_mv":
        return "N_MV (–)" if name.lower() in ("n_mv", "nmv") else f"N_MV {_words(name)} (–)"
    if last in ("peak", "rms") and path.startswith("channels."):
        channel = path.split(".")[1]
        unit = next((u for key, u in CHANNEL_UNITS if channel.endswith(key)), "")
        what = {"peak": "peak", "rms": "r.m.s."}[last]
        return (
            f"{what} {channel.replace('_', ' ')} ({unit})"
            if unit
            else f"{what} {channel.replace('_', ' ')}"
        )
    for suffix, unit in SUFFIXES:
        if name.endswith(suffix):
            return f"{_words(name[: -len(suffix)])} ({unit})"
    return _words(name)


def _unit_label(column: str) -> str:
    """An axis label with units for a case column (a speed or a dotted parameter key)."""
    if column in ("speed_km_h", "speed_kmh"):
        return "speed (km/h)"
    last = column.rsplit(".", 1)[-1]
    words = " ".join(column.split(".")[1:] if column.startswith("vehicle.") else column.split("."))
    words = words.replace("_", " ")
    unit = next((u for key, u in PARAMETER_UNITS if last.endswith(key)), None)
    return f"{words} ({unit})" if unit else words


def _mean(values) -> float:
    finite = [v for v in values if v is not None and not math.isnan(v)]
    return float(np.mean(finite)) if finite else math.nan


def _by(rows, columns):
    groups = defaultdict(list)
    for row in rows:
        groups[tuple(row.get(c) for c in columns)].append(row)
    return groups


def _lines(ax, rows, x, labels, metric) -> None:
    groups = _by(rows, labels)
    curves = {}
    for key, members in groups.items():
        at = _by(members, [x])
        xs = sorted(k[0] for k in at)
        curves[key] = (xs, [_mean(r[metric] for r in at[(v,)]) for v in xs])
    if len(curves) <= MAX_LINES:
        for key, (xs, ys) in curves.items():
            name = (
                ", ".join(
                    f"{_unit_label(c)} = {v:g}"
                    if isinstance(v, float)
                    else f"{_unit_label(c)} = {v}"
                    for c, v in zip(labels, key, strict=True)
                )
                or "all cases"
            )
            ax.plot(xs, ys, "o-", ms=3, label=name)
        ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
        return
    at = _by(rows, [x])
    xs = sorted(k[0] for k in at)
    values = [[r[metric] for r in at[(v,)]] for v in xs]
    ax.fill_between(
        xs,
        [np.nanmin(v) for v in values],
        [np.nanmax(v) for v in values],
        alpha=0.3,
        label=f"range over {len(curves)} variants",
    )
    ax.plot(xs, [_mean(v) for v in values], "k-", label="mean")
    ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))


def _bars(ax, rows, labels, metric) -> None:
    groups = _by(rows, labels)
    names = [", ".join(str(v) for v in key) or "all cases" for key in groups]
    ax.bar(range(len(groups)), [_mean(r[metric] for r in members) for members in groups.values()])
    ax.set_xticks(range(len(groups)), names, rotation=30, ha="right", fontsize=7)


def _heat_axes(plan, rows) -> tuple[str, str] | None:
    """The two numeric grid columns, when the grid has exactly two."""
    named = {"speeds": "speed_km_h", "speeds_kmh": "speed_km_h"}
    columns = [named.get(k, k) for k in plan.study.grid]
    numeric = [c for c in columns if all(isinstance(r.get(c), (int, float)) for r in rows)]
    return (numeric[0], numeric[1]) if len(numeric) == 2 and len(columns) == 2 else None


def _heat_map(plt, rows, axes, metric, label, title, folder) -> Path:
    a, b = axes
    xs = sorted({r[a] for r in rows})
    ys = sorted({r[b] for r in rows})
    cells = _by(rows, [a, b])
    grid = np.array([[_mean(r[metric] for r in cells.get((x, y), [])) for x in xs] for y in ys])
    fig, ax = plt.subplots(figsize=(7, 4.5))
    mesh = ax.pcolormesh(np.arange(len(xs) + 1), np.arange(len(ys) + 1), grid, shading="flat")
    ax.set_xticks(np.arange(len(xs)) + 0.5, [f"{x:.4g}" for x in xs], fontsize=7)
    ax.set_yticks(np.arange(len(ys)) + 0.5, [f"{y:.4g}" for y in ys], fontsize=7)
    ax.set(xlabel=_unit_label(a), ylabel=_unit_label(b))
    ax.set_title(f"{title}\n{label}", fontsize=9)
    fig.colorbar(mesh, ax=ax, label=label)
    fig.tight_layout()
    path = folder / f"{metric}_heatmap.png"
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path
