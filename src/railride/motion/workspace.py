"""Offline workspace report of a platform: leg travel at each single-axis extreme of the
envelope, the largest reachable single-axis excursion, Monte Carlo sampling of the
envelope box (stroke, joint angles, conditioning) and the leg speed and acceleration the
envelope asks for; workspace.json and workspace.png."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from railride.files import write_json
from railride.motion import stewart
from railride.motion.platform import DOFS, Platform


def _reach(g, axis: int, sign: float, limit: float) -> float:
    """Largest valid excursion along one axis up to 1.5 × the range (bisection)."""
    lo, hi = 0.0, 1.5 * limit
    for _ in range(40):
        mid = (lo + hi) / 2
        q = np.zeros(6)
        q[axis] = sign * mid
        lo, hi = (mid, hi) if stewart.valid(g, q)[0] else (lo, mid)
    return lo


def report(platform: Platform, samples: int = 20000, seed: int = 1) -> tuple[dict, dict]:
    """The platform's workspace: single-axis reach and a random box of poses.

    Parameters
    ----------
    platform : Platform
        The motion base.
    samples : int, default 20000
        Poses drawn uniformly within the ranges of all six DOF at once.
    seed : int, default 1
        Seed of the draw.

    Returns
    -------
    summary : dict
        Home leg length and stroke (mm), the condition number at neutral, per DOF and
        direction the leg changes (mm), validity and reach (mm or °) at the range, and for
        the box the valid fraction, leg lengths, joint angles, condition number and the leg
        speed and acceleration with all axes at their limits.
    arrays : dict
        "poses" (samples, 6), "valid" (samples,) and "lengths" (samples, 6) m.

    Examples
    --------
    >>> from railride.motion.platform import load_platform
    >>> summary, arrays = report(load_platform("seed-000"), samples=100)
    >>> summary["home_condition_number"], summary["single_axis"]["surge"]["plus"]["leg_change_mm"]
    (2.417, [-76.8, 100.1])
    """
    g, P = platform.geometry, platform.position
    home = stewart.lengths(g, np.zeros(6))
    unit = [1e3] * 3 + [180 / math.pi] * 3
    axes = {}
    for i, name in enumerate(DOFS):
        rows = {}
        for sign, tag in ((-1, "minus"), (1, "plus")):
            q = np.zeros(6)
            q[i] = sign * P[i]
            dL = stewart.lengths(g, q) - home
            rows[tag] = {
                "leg_change_mm": [round(1e3 * float(dL.min()), 1), round(1e3 * float(dL.max()), 1)],
                "valid": bool(stewart.valid(g, q)[0]),
                "reach": round(unit[i] * _reach(g, i, sign, P[i]), 2),
            }
        axes[name] = rows
    rng = np.random.default_rng(seed)
    poses = rng.uniform(-1.0, 1.0, (samples, 6)) * P
    L = stewart.lengths_many(g, poses)
    base, plat = stewart.joint_angles(g, poses)
    ok = stewart.valid(g, poses)
    cond = np.array([stewart.condition(g, q) for q in poses[: min(samples, 2000)]])
    speed = np.array(
        [
            (np.abs(stewart.pose_jacobian(g, q)) @ platform.velocity).max()
            for q in poses[: min(samples, 2000)]
        ]
    )
    accel = np.array(
        [
            (np.abs(stewart.pose_jacobian(g, q)) @ platform.acceleration).max()
            for q in poses[: min(samples, 2000)]
        ]
    )
    data = {
        "platform": platform.name,
        "file": platform.source,
        "home_leg_length_mm": round(1e3 * platform.home_length, 1),
        "stroke_mm": [round(1e3 * g.min_length, 1), round(1e3 * g.max_length, 1)],
        "home_condition_number": round(stewart.condition(g, np.zeros(6)), 3),
        "single_axis": axes,
        "box_samples": samples,
        "box_valid_fraction": float(ok.mean()),
        "box_leg_length_mm": [round(1e3 * float(L.min()), 1), round(1e3 * float(L.max()), 1)],
        "box_base_joint_max_deg": round(math.degrees(float(base.max())), 2),
        "box_platform_joint_max_deg": round(math.degrees(float(plat.max())), 2),
        "box_condition_max": round(float(cond.max()), 2),
        "leg_speed_all_axes_at_limit_m_s": round(float(speed.max()), 3),
        "leg_speed_limit_m_s": platform.leg_speed,
        "leg_accel_all_axes_at_limit_m_s2": round(float(accel.max()), 2),
        "leg_accel_limit_m_s2": platform.leg_acceleration,
        "not_checked": ["leg-leg clearance (segment distances)", "leg acceleration per command"],
        "notes": list(platform.notes),
    }
    return data, {"poses": poses, "valid": ok, "lengths": L}


def write(platform: Platform, out: Path, samples: int = 20000) -> dict:
    """workspace.json and workspace.png into ``out``.

    Parameters
    ----------
    platform : Platform
        The motion base.
    out : Path
        Folder to write to (created).
    samples : int, default 20000
        Poses in the random box (`report`).

    Returns
    -------
    dict
        The summary written to workspace.json.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data, arrays = report(platform, samples)
    out.mkdir(parents=True, exist_ok=True)
    write_json(out / "workspace.json", data)
    q, ok = arrays["poses"], arrays["valid"]
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.5))
    for a, (i, j) in zip(ax[:2], ((1, 3), (0, 4)), strict=True):
        a.scatter(
            q[~ok, i] * (1e3 if i < 3 else 57.3),
            np.degrees(q[~ok, j]),
            s=1,
            c="tab:red",
            label="outside stroke / joint limit",
        )
        a.scatter(
            q[ok, i] * (1e3 if i < 3 else 57.3),
            np.degrees(q[ok, j]),
            s=1,
            c="tab:green",
            label="valid",
        )
        a.set_xlabel(f"{DOFS[i]} (mm)")
        a.set_ylabel(f"{DOFS[j]} (°)")
        a.legend(fontsize=7, markerscale=6)
    g = platform.geometry
    ax[2].hist(1e3 * arrays["lengths"].ravel(), bins=80, color="grey")
    for x in (g.min_length, g.max_length):
        ax[2].axvline(1e3 * x, color="k")
    ax[2].set_xlabel("leg length over the envelope box (mm)")
    fig.suptitle(
        f"{platform.name}: {100 * data['box_valid_fraction']:.1f} % of the Table 1 box valid"
    )
    fig.tight_layout()
    fig.savefig(out / "workspace.png", dpi=110)
    plt.close(fig)
    return data
