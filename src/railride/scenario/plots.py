"""PNG plots of a run: each channel against time for every speed; acceleration spectra;
with a [control] section, passive vs each controller (time, spectra) and actuator forces."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from railride.analysis.plots import loop as loop_plot
from railride.comfort import amplitude_spectrum, weighting_b


def write_all(result, folder: Path) -> list[Path]:
    """One time plot per channel and one spectrum per vertical/lateral acceleration.

    Parameters
    ----------
    result : RunResult
        The run; with controllers, their comparison plots too.
    folder : Path
        Existing folder the PNG files are written to.

    Returns
    -------
    list of Path
        The files written.
    """
    written = []
    data = result.data
    if "rail_input" in data:
        written.append(_rail_input(data, folder / "rail_input.png"))
    for name, var in data.data_vars.items():
        if name.startswith("lead_") or name == "rail_input" or var.dims != ("case", "time"):
            continue
        written.append(_time_plot(data, name, var, folder / f"{name}.png"))
        if var.attrs.get("quantity") == "acceleration" and var.attrs.get("direction") in "yz":
            written.append(_spectrum_plot(result, name, var, folder / f"{name}_spectrum.png"))
    if result.controllers:
        written += _active_plots(result, folder)
    return written


def _active_plots(result, folder: Path) -> list[Path]:
    control = result.summary["control"]
    data = result.data
    acc, disp = control["acceleration_channel"], control["displacement_channel"]
    written = [
        _versus(data, disp, folder / f"active_{disp}.png", "time"),
        _versus(data, acc, folder / f"active_{acc}.png", "time"),
        _versus(
            data,
            acc,
            folder / f"active_{acc}_spectrum.png",
            "spectrum",
            result.scenario.comfort.lines_band,
        ),
    ]
    for name in result.controllers:
        written.append(
            _forces(
                data,
                name,
                control["actuators"]["force_limit_N"],
                folder / f"actuator_forces_{name}.png",
            )
        )
    written.append(_wz_against_speed(result, folder / "wz_against_speed.png"))
    for name, (f, loops) in result.loops.items():
        written.append(
            loop_plot(
                folder / f"loop_{name}.png",
                f,
                loops,
                f"{result.scenario.name}: {name}, loop at a time broken at "
                "each actuator (lags and sensor delay included)",
            )
        )
    return written


STYLES = ("-", "--", "-.", ":")  # one line style per trace: overlapping traces stay apart


def style(k: int) -> dict:
    """Line style and width of the k-th trace of a plot: the first widest and solid, so a
    later one drawn on top of it leaves it showing at both edges.

    Parameters
    ----------
    k : int
        Index of the trace, from 0.

    Returns
    -------
    dict
        Matplotlib keywords "ls" (`STYLES`, cycling) and "lw" (points, 2 down to 0.8).

    Examples
    --------
    >>> style(0), style(1), style(3)
    ({'ls': '-', 'lw': 2.0}, {'ls': '--', 'lw': 1.5}, {'ls': ':', 'lw': 0.8})
    """
    return {"ls": STYLES[k % len(STYLES)], "lw": max(2.0 - 0.5 * k, 0.8)}


COLUMNS = 2000  # pixel columns a trace is decimated to: wider than any plot here (12 in × 110 dpi)


def envelope(
    x: np.ndarray, y: np.ndarray, columns: int | None = None
) -> tuple[np.ndarray, np.ndarray]:
    """The points of a trace a plot can show: of each of ``columns`` equal spans of ``x``, the
    samples of its minimum and maximum, in their order.

    The line drawn through them covers the same pixels as the whole trace — every peak and
    trough stays, which striding (every n-th sample) would drop.

    Parameters
    ----------
    x : ndarray, shape (n,)
        Abscissae, ascending (e.g. time, s).
    y : ndarray, shape (n,)
        The trace, in its unit.
    columns : int, optional
        Number of spans; `COLUMNS` if omitted. A trace of at most 2·columns samples is
        returned whole.

    Returns
    -------
    x, y : ndarray, shape (m,) each
        The samples kept, m ≤ 2·columns, in the order of ``x``.

    Examples
    --------
    >>> import numpy as np
    >>> x, y = envelope(np.arange(10.0), np.array([0, 3, 1, 2, -4, 0, 1, 5, 2, 0.0]), columns=2)
    >>> x.tolist(), y.tolist()
    ([1.0, 4.0, 5.0, 7.0], [3.0, -4.0, 0.0, 5.0])
    """
    columns = columns or COLUMNS
    if y.size <= 2 * columns:
        return x, y
    span = (x[-1] - x[0]) / columns or 1.0
    column = np.minimum(((x - x[0]) / span).astype(np.intp), columns - 1)
    starts = np.flatnonzero(np.r_[True, column[1:] != column[:-1]])
    counts = np.diff(np.r_[starts, y.size])
    keep = []
    for extreme in (np.minimum, np.maximum):
        hits = np.flatnonzero(y == np.repeat(extreme.reduceat(y, starts), counts))
        keep.append(
            hits[np.unique(np.searchsorted(starts, hits, side="right"), return_index=True)[1]]
        )
    index = np.union1d(*keep)
    return x[index], y[index]


def _pretty(unit: str) -> str:
    """A unit as an axis shows it: m/s^2 → m/s²."""
    return unit.replace("^2", "²").replace("^3", "³")


def _outside_legend(ax, **kwargs) -> None:
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), **kwargs)


def _rail_input(data, path: Path) -> Path:
    """The rail input under the leading wheelset against time, one line per speed (seed
    001, Fig. 3)."""
    fig, ax = plt.subplots(figsize=(9, 4.2), constrained_layout=True)
    rail = data["rail_input"]
    for k, v in enumerate(data.speed.values):
        ax.plot(*envelope(data.time.values, 1e3 * rail.values[k]), lw=1.0, label=f"{v:.4g} m/s")
    t = data.time.values
    active = t[np.any(rail.values != 0.0, axis=0)]
    if active.size and active[-1] < 0.3 * t[-1]:  # a short defect: show it, not the decay after
        ax.set_xlim(t[0], min(t[-1], 1.5 * active[-1]))
    ax.set_xlabel("time (s)")
    ax.set_ylabel("vertical rail input (mm)")
    ax.set_title(f"{data.attrs['scenario']}: rail input under the leading wheelset (left rail)")
    ax.grid(alpha=0.3)
    _outside_legend(ax, title="speed")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _wz_against_speed(result, path: Path) -> Path:
    """Sperling Wz of the car body against speed: passive and every controller on one plot,
    with the paper's values where the summary carries them (seed 001, Fig. 12)."""
    control = result.summary["control"]
    fig, ax = plt.subplots(figsize=(9, 4.8), constrained_layout=True)
    first = control["controllers"][0]["results"]
    speeds = [r["speed_m_s"] for r in first]
    ax.plot(speeds, [r["wz_passive"] for r in first], "ko-", lw=1.6, label="passive")
    for k, c in enumerate(control["controllers"]):
        ax.plot(
            speeds,
            [r["wz_active"] for r in c["results"]],
            marker="osd^v<>"[(k + 1) % 7],
            ls=("--", "-.", ":", "-")[k % 4],
            lw=1.2,
            label=c["name"],
        )
    passive = result.summary.get("reference", {})
    if passive.get("rows"):
        ax.plot(
            [r["speed_m_s"] for r in passive["rows"]],
            [r["reference"] for r in passive["rows"]],
            "kx",
            ms=9,
            mew=1.5,
            label=f"passive, {passive['source']}",
        )
    active = control.get("reference", {})
    if active.get("wz"):
        ax.plot(
            [float(v) for v in active["wz"]],
            list(active["wz"].values()),
            "r+",
            ms=11,
            mew=1.5,
            label=f"active, {active['source']}",
        )
    ax.set_xlabel("speed (m/s)")
    ax.set_ylabel("Sperling ride index Wz (–)")
    ax.set_title(
        f"{result.data.attrs['vehicle']}: car body centre Wz against speed, passive and active"
    )
    ax.grid(alpha=0.3)
    _outside_legend(ax)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _grid(n: int):
    cols = 2 if n > 1 else 1
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(
        rows, cols, figsize=(11, 3.2 * rows), constrained_layout=True, squeeze=False
    )
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    return fig, axes.flat


def _versus(data, channel: str, path: Path, kind: str, band=(0.0, 25.0)) -> Path:
    """Passive and every controller, one panel per speed: against time or its spectrum."""
    speeds = data.speed.values
    fig, axes = _grid(len(speeds))
    fs = 1.0 / float(data.time.values[1] - data.time.values[0])
    series = [("passive", data[channel].values)] + [
        (str(c), data[f"{channel}_active"].sel(controller=c).values) for c in data.controller.values
    ]
    unit, quantity = _pretty(data[channel].attrs["units"]), data[channel].attrs.get("quantity", "")
    for k, (ax, v) in enumerate(zip(axes, speeds, strict=False)):  # a hidden spare panel when odd
        for j, (label, values) in enumerate(series):
            if kind == "time":
                ax.plot(*envelope(data.time.values, values[k]), **style(j), label=label)
            else:
                f, amp = amplitude_spectrum(values[k], fs)
                sel = (f >= band[0]) & (f <= band[1])
                ax.plot(f[sel], amp[sel], **style(j), label=label)
        ax.set_title(f"{v:g} m/s")
        ax.set_xlabel("time (s)" if kind == "time" else "frequency (Hz)")
        ax.set_ylabel(f"{quantity} ({unit})" if kind == "time" else f"peak amplitude ({unit})")
        ax.grid(alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside right upper", fontsize=8)
    what = "" if kind == "time" else " spectrum (boxcar, whole record)"
    fig.suptitle(f"{data.attrs['vehicle']}: {channel.replace('_', ' ')}{what}, passive vs active")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def _forces(data, name: str, limit: float, path: Path) -> Path:
    """Applied force of every actuator against time, one panel per speed, with the limit."""
    speeds = data.speed.values
    fig, axes = _grid(len(speeds))
    force = data["actuator_force"].sel(controller=name).values
    for k, (ax, v) in enumerate(zip(axes, speeds, strict=False)):  # a hidden spare panel when odd
        for j, actuator in enumerate(data.actuator.values):
            ax.plot(*envelope(data.time.values, force[k, j] / 1e3), **style(j), label=str(actuator))
        for sign in (1, -1):
            ax.axhline(sign * limit / 1e3, color="k", ls="--", lw=0.7)
        ax.set_title(f"{v:g} m/s")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("force (kN)")
        ax.grid(alpha=0.3)
    fig.legend(*axes[0].get_legend_handles_labels(), loc="outside right upper", fontsize=8)
    fig.suptitle(f"{data.attrs['vehicle']}: actuator forces, {name} (dashed: force limit)")
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)
    return path


def _time_plot(data, name, var, path: Path) -> Path:
    fig, ax = plt.subplots(figsize=(8, 4.2), constrained_layout=True)
    for k, v in enumerate(data.speed.values):
        ax.plot(*envelope(data.time.values, var.values[k]), lw=0.9, label=f"{v:.4g} m/s")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(f"{var.attrs['quantity']} ({_pretty(var.attrs['units'])})")
    ax.set_title(f"{data.attrs['vehicle']}: {var.attrs.get('long_name', name).replace('_', ' ')}")
    ax.grid(alpha=0.3)
    _outside_legend(ax, title="speed")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path


def _spectrum_plot(result, name, var, path: Path) -> Path:
    data = result.data
    fs = 1.0 / float(data.time.values[1] - data.time.values[0])
    low, high = result.scenario.comfort.lines_band
    direction = "vertical" if var.attrs["direction"] == "z" else "lateral"
    fig, ax = plt.subplots(figsize=(8, 4.2), constrained_layout=True)
    for k, v in enumerate(data.speed.values):
        f, amp = amplitude_spectrum(var.values[k], fs)
        sel = (f >= low) & (f <= high)
        ax.plot(f[sel], amp[sel], lw=0.9, label=f"{v:g} m/s")
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("peak amplitude (m/s²)")
    ax.set_title(
        f"{data.attrs['vehicle']}: {name.replace('_', ' ')} spectrum (boxcar, whole record)"
    )
    ax.grid(alpha=0.3)
    weight = ax.twinx()
    f = np.linspace(max(low, 0.01), high, 400)
    weight.plot(f, weighting_b(f, direction), "k--", lw=0.8)
    weight.set_ylabel(f"Sperling B(f), {direction} (dashed)")
    ax.legend(title="speed", fontsize=8, loc="upper left", bbox_to_anchor=(1.12, 1.0))
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
    return path
