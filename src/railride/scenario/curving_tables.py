"""The terminal's tables of a curving run (`railride.scenario.curving_report.summary`):
per strategy the per-curve table, then Table 6, the tilt assessment, the tilt loop margins
and, on contact, the safety table (`railride.scenario.curving_safety.table`).
"""

from __future__ import annotations

from rich.table import Table

from railride.scenario import curving_safety


def tables(data: dict) -> list[Table]:
    """Per strategy, the per-curve table; then Table 6 and the tilt assessment.

    Parameters
    ----------
    data : dict
        `railride.scenario.curving_report.summary` of a run.

    Returns
    -------
    list of rich.table.Table
        The tables, then the tilt loop margins and (on contact) the safety table.
    """
    title = (
        f"{data['scenario']}: {data['vehicle']} at {data['speed_kmh']:.0f} km/h, "
        f"suspension roll coefficient {data['suspension_roll_coefficient']:.3f}"
    )
    out = []
    for run in data["runs"]:
        grid = Table(title=f"{title} — {run['strategy']}")
        for col in (
            "curve",
            "R (m)",
            "cant (mm)",
            "a track (m/s²)",
            "floor steady",
            "floor peak",
            "tilt (°)",
            "roll rate (°/s)",
            "jerk (m/s³)",
            "P_CT % [R]",
        ):
            grid.add_column(col, justify="right")
        for r in run["curves"]:
            grid.add_row(
                str(r["curve"]),
                f"{r['radius_m']:.0f}",
                f"{r['cant_mm']:.0f}",
                f"{r['track_plane_m_s2']:+.3f}",
                f"{r['floor_steady_m_s2']:+.3f}",
                f"{r['floor_peak_m_s2']:.3f}",
                f"{r['tilt_deg']:.2f}",
                f"{r['roll_rate_deg_s']:.2f}",
                f"{r['jerk_m_s3']:.3f}",
                f"{r['p_ct_percent']:.1f}",
            )
        out.append(grid)
    compare = Table(
        title="Seed 000 Table 6: R = 400 m, cant 90 mm, floor lateral acceleration (m/s²)"
    )
    for col in (
        "run",
        "track plane",
        "floor steady",
        "paper: non-tilting (formula)",
        "paper: tilting",
        "paper: non-tilting (simulated)",
    ):
        compare.add_column(col, justify="right")
    for run in data["runs"]:
        t6 = run["table_6"]
        if t6:
            paper = t6["table_6_m_s2"]
            compare.add_row(
                run["strategy"],
                f"{t6['track_plane_m_s2']:.3f}",
                f"{t6['floor_steady_m_s2']:.3f}",
                f"{paper['non-tilting (formula)']:.2f}",
                f"{paper['tilting']:.2f}",
                f"{paper['non-tilting (simulated)']:.2f}",
            )
    out.append(compare)
    assess = Table(title="Tilt assessment against the ideal tilt (C·a_q/g, no lag)")
    for col in (
        "run",
        "rms deviation (%g)",
        "peak jerk (%g/s)",
        "roll-velocity dev. (°/s)",
        "latency (s)",
        "angle / rate limit (steps)",
        "lateral Wz, straight",
    ):
        assess.add_column(col, justify="right")
    for run in data["runs"]:
        a, wz = run["assessment"], run["sperling_lateral"]
        hits = a.get("limits_hit_steps", {})
        assess.add_row(
            run["strategy"],
            f"{a['rms_deviation_percent_g']:.2f}",
            f"{a['peak_jerk_percent_g_s']:.1f}",
            f"{a['roll_velocity_deviation_deg_s']:.2f}",
            f"{a['latency_s']:.2f}",
            f"{hits.get('angle', 0)} / {hits.get('rate', 0)}",
            "–" if wz is None else f"{wz['wz']:.2f}",
        )
    out.append(assess)
    out.append(_margins_table(data["runs"]))
    safety = curving_safety.table(data)
    if safety is not None:
        out.append(safety)
    return out


def _margins_table(runs) -> Table:
    """Gain and phase margins of each tilt loop, linearised on straight track."""
    grid = Table(
        title="Tilt loop margins, linearised on straight track (railride.control.tilt_margins)"
    )
    for col in (
        "run",
        "gain margin (dB) at Hz",
        "phase margin (°) at Hz",
        "M_s at Hz",
        "closed loop",
        "note",
    ):
        grid.add_column(col, justify="left" if col in ("run", "note") else "right")
    for run in runs:
        m = run.get("loop_margins")
        if not m:
            continue
        if not m["feedback"]:
            grid.add_row(
                run["strategy"], "–", "–", "–", "–", "open loop: no feedback from this car"
            )
            continue
        gm = (
            "none"
            if m["gain_margin_dB"] is None
            else f"{m['gain_margin_dB']:.1f} at {m['phase_crossover_hz']:.3g}"
        )
        pm = (
            "none"
            if m["phase_margin_deg"] is None
            else f"{m['phase_margin_deg']:.0f} at {m['gain_crossover_hz']:.3g}"
        )
        ms = f"{m['sensitivity_peak']:.2f} at {m['sensitivity_peak_hz']:.3g}"
        verdict = "stable" if m["stable"] else "(!) UNSTABLE"
        grid.add_row(
            run["strategy"],
            gm,
            pm,
            ms,
            verdict + f" (|μ| max {m['spectral_radius']:.6f})",
            f"(!) {m['warning']}" if m["warning"] else "",
        )
    return grid
