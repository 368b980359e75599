"""Offline replay: a `railride run` result of a curving scenario through the motion base.

Inputs from ``timeseries.nc`` (100 Hz), one tilt strategy of its ``strategy`` dimension:
``floor_ay`` — the car body floor lateral specific force at 1.1 m above rail, car centre
(the nearest recorded quantity to the driver's seat; the cab offset is not recorded) — and
``car_roll_rate``, the roll rate relative to the track. The absolute roll rate adds the track's roll rate −v·φ_t',
taken from the scenario's line when ``summary.json`` names a scenario file that can be
read; the yaw rate is v·κ from the same line. Without the line the roll rate is the
relative one and the yaw rate zero (said in the summary). Vertical: f_z = g.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from railride.errors import InputError
from railride.motion.platform import GRAVITY, Platform
from railride.motion.safety import MotionBase, State
from railride.motion.washout import WashoutFile, platform_specific_force


def read_inputs(result: Path, strategy: str | None = None) -> dict:
    """The seat's specific force and angular rates from a curving result folder.

    Parameters
    ----------
    result : Path
        A `railride run` output folder of a curving scenario (timeseries.nc, summary.json).
    strategy : str, optional
        One of the run's tilt strategies; the scenario's own (first in summary.json) if
        omitted.

    Returns
    -------
    dict
        "t" (n,) s; "f" (n, 3) m/s² and "omega" (n, 3) rad/s in package axes; "strategy";
        "rates": where the track's roll and yaw rates came from.

    Raises
    ------
    InputError
        A folder without timeseries.nc, a result that is not a curving one, or an unknown
        strategy.
    """
    import xarray as xr

    nc = result / "timeseries.nc"
    if not nc.exists():
        raise InputError("no timeseries.nc: not a `railride run` output folder", source=str(result))
    with xr.open_dataset(nc) as ds:
        if "floor_ay" not in ds or "strategy" not in ds["floor_ay"].dims:
            raise InputError(
                "no floor_ay variable along a strategy dimension: not a curving result",
                source=str(nc),
            )
        runs = [str(name) for name in ds["strategy"].values]
        strategy = strategy or _first_run(result) or runs[0]
        if strategy not in runs:
            raise InputError(
                f"unknown strategy {strategy!r}; expected one of: {', '.join(runs)}",
                source=str(nc),
                key="--strategy",
            )
        run = ds.sel(strategy=strategy)
        t = ds["time"].values.astype(float)
        fy = run["floor_ay"].values.astype(float)
        roll_rel = run["car_roll_rate"].values.astype(float)
        s = ds["s_car"].values.astype(float)
    roll_track, yaw, note = _line_rates(result, s, t)
    f = np.column_stack([np.zeros_like(fy), fy, np.full_like(fy, GRAVITY)])
    omega = np.column_stack([roll_rel + roll_track, np.zeros_like(fy), yaw])
    return {"t": t, "f": f, "omega": omega, "strategy": strategy, "rates": note}


def _first_run(result: Path) -> str | None:
    """The main strategy of the run (first in summary.json), if it says."""
    try:
        return json.loads((result / "summary.json").read_text())["runs"][0]["strategy"]
    except (OSError, KeyError, IndexError, ValueError):
        return None


def _line_rates(result: Path, s: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, str]:
    zero = np.zeros_like(s)
    try:
        summary = json.loads((result / "summary.json").read_text())
        from railride.scenario.curving import load_scenario
        from railride.track.linefile import resolve_line

        scenario, _ = load_scenario(Path(summary["file"]))
        line = resolve_line(scenario.line)
    except (OSError, KeyError, ValueError):
        return (
            zero,
            zero,
            "roll rate relative to the track (the line could not be read); yaw rate 0",
        )
    v = float(np.median(np.gradient(s, t))) if s.size > 1 else 0.0
    phi = np.arcsin(line.cant(s) / line.rail_spacing)
    roll_track = -v * line.cant_rate(s) / (line.rail_spacing * np.cos(phi))
    return (
        roll_track,
        v * line.curvature(s),
        f"absolute roll rate and yaw rate v·κ from line {line.name!r}",
    )


def replay(platform: Platform, spec: WashoutFile, inputs: dict) -> dict:
    """Run the motion base over the record at the washout rate (engaged and at neutral first).

    Parameters
    ----------
    platform : Platform
        The motion base.
    spec : WashoutFile
        The washout.
    inputs : dict
        "t", "f", "omega" as `read_inputs` returns them.

    Returns
    -------
    dict
        At the washout rate (n samples): "t" (n,) s, "f" and "omega" (n, 3) resampled,
        "pose" (n, 6) m and rad, "lengths" (n, 6) m, "envelope" (n, 6) and "actuator" (n,)
        usage, "states" (list of str), "cue" (n, 3): the platform's specific force (m/s²).
    """
    base = MotionBase(platform, spec)
    dt = base.dt
    base.engage()
    t_in, f_in, w_in = inputs["t"], inputs["f"], inputs["omega"]
    lead = 0.0
    while base.state != State.RUNNING:  # engage before the record starts
        base.feed(lead, f_in[0], w_in[0])
        base.step(lead)
        lead += dt
    t = t_in[0] + np.arange(0.0, t_in[-1] - t_in[0], dt)
    f = np.column_stack([np.interp(t, t_in, f_in[:, i]) for i in range(3)])
    w = np.column_stack([np.interp(t, t_in, w_in[:, i]) for i in range(3)])
    poses, lengths, env, act, states = [], [], [], [], []
    for k, _tk in enumerate(t):
        base.feed(lead + k * dt, f[k], w[k])
        c = base.step(lead + k * dt)
        poses.append(c.pose)
        lengths.append(c.lengths)
        env.append(c.envelope)
        act.append(c.actuator_usage)
        states.append(c.state.value)
    pose = np.array(poses)
    accel = np.gradient(np.gradient(pose[:, :3], dt, axis=0), dt, axis=0)
    cue = np.array([platform_specific_force(q, a) for q, a in zip(pose, accel, strict=True)])
    return {
        "t": t,
        "f": f,
        "omega": w,
        "pose": pose,
        "lengths": np.array(lengths),
        "envelope": np.array(env),
        "actuator": np.array(act),
        "states": states,
        "cue": cue,
    }


def summary(run: dict, inputs: dict, platform: Platform, washout_source: str) -> dict:
    """The JSON summary of a replay.

    Parameters
    ----------
    run : dict
        What `replay` returned.
    inputs : dict
        What `read_inputs` returned.
    platform : Platform
        The motion base.
    washout_source : str
        The washout file.

    Returns
    -------
    dict
        Provenance, duration (s), peak pose per DOF (mm, °), peak envelope and actuator
        usage, leg length range (m), the lateral cue's RMS error and peaks (m/s²) and the
        states visited.
    """
    pose, env = run["pose"], run["envelope"]
    err = run["cue"][:, 1] - run["f"][:, 1]
    dofs = ("surge", "sway", "heave", "roll", "pitch", "yaw")
    unit = [1e3, 1e3, 1e3, 180 / math.pi, 180 / math.pi, 180 / math.pi]
    return {
        "platform": platform.name,
        "platform_file": platform.source,
        "washout_file": washout_source,
        "strategy": inputs["strategy"],
        "rates": inputs["rates"],
        "duration_s": float(run["t"][-1] - run["t"][0]),
        "peak_pose": {
            f"{d}_{'mm' if i < 3 else 'deg'}": float(unit[i] * np.abs(pose[:, i]).max())
            for i, d in enumerate(dofs)
        },
        "peak_envelope_usage": {d: float(env[:, i].max()) for i, d in enumerate(dofs)},
        "peak_actuator_usage": float(run["actuator"].max()),
        "leg_length_range_m": [float(run["lengths"].min()), float(run["lengths"].max())],
        "lateral_cue_rms_error_m_s2": float(np.sqrt(np.mean(err**2))),
        "lateral_vehicle_peak_m_s2": float(np.abs(run["f"][:, 1]).max()),
        "lateral_cue_peak_m_s2": float(np.abs(run["cue"][:, 1]).max()),
        "states": sorted(set(run["states"])),
    }


def plot(run: dict, out: Path, strategy: str = "") -> None:
    """replay.png: cue vs vehicle specific force, platform translations and rotations,
    leg lengths, envelope usage per degree of freedom and actuator travel.

    Parameters
    ----------
    run : dict
        What `replay` returned.
    out : Path
        Folder the figure is written to.
    strategy : str, default ""
        Tilt strategy named in the title.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = run["t"]
    fig, ax = plt.subplots(5, 1, sharex=True, figsize=(11, 12))
    fig.suptitle(f"Motion base replay{f' — tilt strategy {strategy}' if strategy else ''}")
    ax[0].plot(t, run["f"][:, 1], "k", lw=0.7, label="vehicle (car body floor)")
    ax[0].plot(t, run["cue"][:, 1], lw=0.8, label="platform cue")
    ax[0].set_ylabel("lateral specific\nforce f_y (m/s²)")
    for i, name in enumerate(("surge x", "sway y", "heave z")):
        ax[1].plot(t, 1e3 * run["pose"][:, i], lw=0.8, label=name)
    ax[1].set_ylabel("platform\ntranslation (mm)")
    for i, name in enumerate(("roll", "pitch", "yaw")):
        ax[2].plot(t, np.degrees(run["pose"][:, 3 + i]), lw=0.8, label=name)
    ax[2].set_ylabel("platform\nrotation (°)")
    for i in range(run["lengths"].shape[1]):
        ax[3].plot(t, 1e3 * run["lengths"][:, i], lw=0.7, label=f"leg {i + 1}")
    ax[3].set_ylabel("leg length (mm)")
    for i, name in enumerate(("surge", "sway", "heave", "roll", "pitch", "yaw")):
        ax[4].plot(t, 100 * run["envelope"][:, i], lw=0.7, label=name)
    ax[4].plot(t, 100 * run["actuator"], "k", lw=1.0, label="actuator travel")
    ax[4].set_ylabel("usage of the\nenvelope (%)")
    ax[4].set_xlabel("time (s)")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(out / "replay.png", dpi=110, bbox_inches="tight")
    plt.close(fig)
