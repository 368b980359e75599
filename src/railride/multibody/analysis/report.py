"""Files of a stability study: summary.json, eigenvalues.csv, ramp.csv and two PNG plots."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np

from railride.files import write_json
from railride.multibody.analysis.linear import Stability
from railride.multibody.analysis.ramp import Ramp

FILES = ("summary.json", "eigenvalues.csv", "ramp.csv", "least_damped.png", "bifurcation.png")


def summary(name: str, linear: Stability, ramp: Ramp | None) -> dict:
    """The study as one JSON-ready dict (km/h, Hz, mm).

    Parameters
    ----------
    name : str
        Vehicle name.
    linear : Stability
        Linearised stability against speed.
    ramp : Ramp or None
        The ramp-down, if one was run.

    Returns
    -------
    dict
        Keys "vehicle", "linear", "ramp".
    """
    return {
        "vehicle": name,
        "linear": linear.as_dict(),
        "ramp": None if ramp is None else ramp.as_dict(),
    }


def write(folder: Path, name: str, linear: Stability, ramp: Ramp | None) -> list[str]:
    """Write the study's files into ``folder``; their names.

    Parameters
    ----------
    folder : Path
        An existing folder.
    name : str
        Vehicle name (plot titles, summary).
    linear : Stability
        Linearised stability against speed.
    ramp : Ramp or None
        The ramp-down, if one was run (ramp.csv then holds the header only).

    Returns
    -------
    list of str
        The names of the files written (FILES).
    """
    write_json(folder / "summary.json", {**summary(name, linear, ramp), "files": list(FILES)})
    d = linear.as_dict()
    _csv(
        folder / "eigenvalues.csv",
        ("speed_kmh", "real_per_s", "frequency_hz", "damping_ratio"),
        zip(
            d["speeds_kmh"],
            d["least_damped_real_per_s"],
            d["least_damped_frequency_hz"],
            d["least_damped_damping_ratio"],
            strict=True,
        ),
    )
    rows = [] if ramp is None else zip(ramp.speeds * 3.6, ramp.amplitudes * 1e3, strict=True)
    _csv(folder / "ramp.csv", ("speed_kmh", "amplitude_mm"), rows)
    _plots(folder, name, linear, ramp)
    return list(FILES)


def _csv(path: Path, header, rows) -> None:
    with path.open("w", newline="", encoding="utf-8") as handle:
        out = csv.writer(handle)
        out.writerow(header)
        out.writerows([f"{v:.6g}" for v in row] for row in rows)


def _plots(folder: Path, name: str, linear: Stability, ramp: Ramp | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.plot(linear.speeds * 3.6, linear.damping_ratios(), "o-")
    ax.axhline(0.0, color="k", lw=0.8)
    if np.isfinite(linear.critical_speed):
        ax.axvline(linear.critical_speed * 3.6, color="r", ls="--", label="linear critical speed")
        ax.legend()
    ax.set(xlabel="speed (km/h)", ylabel="damping ratio of the least-damped mode", title=name)
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(folder / "least_damped.png", dpi=110)
    plt.close(fig)

    fig, ax = plt.subplots(figsize=(7, 4.5))
    if ramp is not None:
        ax.plot(ramp.speeds * 3.6, ramp.amplitudes * 1e3, ".-", label="ramp-down")
        if np.isfinite(ramp.critical_speed):
            ax.axvline(
                ramp.critical_speed * 3.6, color="g", ls="--", label="nonlinear critical speed"
            )
    if np.isfinite(linear.critical_speed):
        ax.axvline(linear.critical_speed * 3.6, color="r", ls="--", label="linear critical speed")
    ax.set(xlabel="speed (km/h)", ylabel="largest wheelset lateral amplitude (mm)", title=name)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(folder / "bifurcation.png", dpi=110)
    plt.close(fig)
