"""Spectral scenarios (``kind = "spectral"``): ride indices of a vehicle on a track
spectrum over a sweep of speeds, by the frequency-domain route (`railride.analysis`).

File keys: ``vehicle``; ``spectrum`` ("fra:5", "german:low"); the speeds as
``speeds_kmh = [...]`` or ``speed_range_kmh = [first, last, count]`` (evenly spaced);
``outputs`` (channel names as `railride frf --output`; default: every floor and bogie
acceleration); optional ``wavelength_min``/``wavelength_max`` (m) inside the spectrum's
band. Results: summary.json (per speed and channel: rms, weighted rms, Sperling Wz
(integral), N_MV) and spectral.png (the indices against speed).
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
from pydantic import Field, model_validator
from rich.table import Table

from railride.analysis.sweep import (
    FREQUENCY_STEP,
    components_for,
    direction_of,
    resolve_outputs,
    sweep,
    vehicle_outputs,
)
from railride.errors import InputError
from railride.files import Strict, read_toml, staged_folder, validate
from railride.model.assembly import assemble
from railride.model.checks import check
from railride.track.spectra import parse_spectrum, spectrum
from railride.vehicles import load

INDICES = ("rms", "weighted_rms", "sperling_integral", "n_mv")


class SpectralScenario(Strict):
    """A spectral scenario file as read (module docstring).

    Attributes
    ----------
    kind : str
        "spectral".
    name : str, default "spectral"
        The scenario's name.
    title : str, default ""
        One line for reports.
    vehicle : str
        A shipped vehicle's name or a vehicle file.
    spectrum : str
        "family:level", e.g. "fra:5" or "german:low".
    speeds_kmh : list of float, optional
        The speeds (km/h), > 0; or
    speed_range_kmh : tuple of (float, float, int), optional
        First and last speed (km/h) and how many, evenly spaced (exactly one of the two).
    outputs : list of str
        Channel names as `railride frf --output`; default every floor and bogie acceleration.
    wavelength_min, wavelength_max : float, optional
        The band (m), inside the spectrum's validity band; the whole band if omitted.
    speeds_ms : ndarray
        Property: the speeds in m/s.
    """

    kind: str
    name: str = Field(default="spectral", min_length=1)
    title: str = ""
    vehicle: str
    spectrum: str
    speeds_kmh: list[Annotated[float, Field(gt=0)]] | None = Field(default=None, min_length=1)
    speed_range_kmh: (
        tuple[
            Annotated[float, Field(gt=0)],
            Annotated[float, Field(gt=0)],
            Annotated[int, Field(ge=1)],
        ]
        | None
    ) = None
    outputs: list[str] = []
    wavelength_min: float | None = Field(default=None, gt=0)  # m
    wavelength_max: float | None = Field(default=None, gt=0)  # m

    @model_validator(mode="after")
    def _speeds(self):
        if (self.speeds_kmh is None) == (self.speed_range_kmh is None):
            raise ValueError(
                "give exactly one of speeds_kmh ([km/h, …]) or speed_range_kmh "
                "([first, last, count])"
            )
        return self

    @property
    def speeds_ms(self) -> np.ndarray:
        if self.speeds_kmh or self.speed_range_kmh is None:  # the validator gives one
            return np.array(self.speeds_kmh) / 3.6
        first, last, count = self.speed_range_kmh
        return np.linspace(first, last, count) / 3.6


def load_scenario(path: Path) -> tuple[SpectralScenario, str]:
    """Read and check a spectral scenario file.

    Parameters
    ----------
    path : Path
        The file (TOML).

    Returns
    -------
    scenario : SpectralScenario
        As read, spectrum and band checked (`checked`).
    source : str
        Its path.

    Raises
    ------
    InputError
        An unreadable file, a key missing or out of range, an unknown spectrum or a band
        outside its validity, naming the file and the key.
    """
    source = str(path)
    return checked(validate(SpectralScenario, read_toml(path), source), source), source


def checked(scenario: SpectralScenario, source: str) -> SpectralScenario:
    """``scenario`` with its spectrum and wavelength band checked.

    Parameters
    ----------
    scenario : SpectralScenario
        As read.
    source : str
        The scenario file, for error messages.

    Returns
    -------
    SpectralScenario
        ``scenario`` itself.

    Raises
    ------
    InputError
        An unknown spectrum or a band outside its validity, naming ``source`` and the key.
    """
    try:
        family, level = parse_spectrum(scenario.spectrum, key="spectrum")
        spec = spectrum(family, level)
        lo, hi = spec.band
        spec.check_band(
            scenario.wavelength_min or lo,
            scenario.wavelength_max or hi,
            key="wavelength_min" if scenario.wavelength_min else "wavelength_max",
        )
    except InputError as exc:
        raise InputError(str(exc).split(": ", 1)[-1], source=source, key=exc.key) from None
    return scenario


def channels(scenario: SpectralScenario, model, source: str) -> list:
    """The outputs of the run.

    Parameters
    ----------
    scenario : SpectralScenario
        Its ``outputs`` (default every floor and bogie acceleration).
    model : LinearModel
        The vehicle.
    source : str
        The scenario file, for error messages.

    Returns
    -------
    list of Output
        The channels.

    Raises
    ------
    InputError
        An unknown channel name, naming ``source`` and ``outputs``.
    """
    names = scenario.outputs or [n for n, o in vehicle_outputs(model).items() if direction_of(o)]
    try:
        return resolve_outputs(model, names, key="outputs")
    except InputError as exc:
        raise InputError(str(exc).split(": ", 1)[-1], source=source, key="outputs") from None


def run(scenario: SpectralScenario, source: str, vehicle=None) -> dict:
    """Run a spectral scenario by the frequency-domain route.

    Parameters
    ----------
    scenario : SpectralScenario
        The scenario, checked.
    source : str
        The scenario file, for error messages.
    vehicle : Vehicle, optional
        Used instead of loading ``scenario.vehicle`` (a study's overrides).

    Returns
    -------
    dict
        The summary: scenario settings, vehicle, method, spectrum (family, level, band m,
        frequency step Hz, the unverified components) and "results": per speed and
        channel rms (m/s²), weighted rms (m/s²), Sperling Wz (integral) and N_MV.

    Raises
    ------
    ModelError
        A vehicle that fails its checks (`railride.model.checks.check`).
    InputError
        A vehicle file that cannot be read, or an unknown channel.
    """
    vehicle = vehicle or load(scenario.vehicle, Path(source).parent)
    model = assemble(vehicle.description)
    check(model)
    outputs = channels(scenario, model, source)
    family, level = parse_spectrum(scenario.spectrum)
    spec = spectrum(family, level)
    band = (scenario.wavelength_min or spec.band[0], scenario.wavelength_max or spec.band[1])
    rows = sweep(model, outputs, family, level, scenario.speeds_ms, band)
    return {
        "scenario": {
            "name": scenario.name,
            "title": scenario.title,
            "file": source,
            "settings": scenario.model_dump(mode="json"),
        },
        "vehicle": {"name": vehicle.name, "title": vehicle.title, "dofs": len(model.dofs)},
        "method": "frequency domain (docs/frequency.md): S_y = Σ H_c S_c H_cᴴ over the track "
        "components, wheelbase delays included; weighted rms and Sperling Wz by "
        "integration; N_MV from the 5 s rms distribution over 60-block zones",
        "spectrum": {
            "family": family,
            "level": level,
            "band_m": list(band),
            "frequency_step_hz": FREQUENCY_STEP,
            "unverified": [
                s.label
                for s in (spectrum(family, level, c) for c in components_for(model))
                if not s.verified
            ],
        },
        "results": rows,
    }


def write(summary: dict, out: Path) -> Path:
    """summary.json and spectral.png into ``out`` (replaced; nothing half-written).

    Parameters
    ----------
    summary : dict
        What `run` returned.
    out : Path
        The output folder.

    Returns
    -------
    Path
        ``out``.
    """
    from railride.analysis.plots import _pyplot

    with staged_folder(out) as staging:
        (staging / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        plt = _pyplot()
        rows = summary["results"]
        v = [r["speed_km_h"] for r in rows]
        fig, axes = plt.subplots(2, 2, figsize=(10, 7), sharex=True)
        for ax, index in zip(axes.flat, INDICES, strict=True):
            for name in rows[0]["channels"]:
                if index in rows[0]["channels"][name]:
                    ax.plot(v, [r["channels"][name][index] for r in rows], label=name)
            ax.set_title(index)
            ax.grid(True, alpha=0.3)
        for ax in axes[1]:
            ax.set_xlabel("speed (km/h)")
        axes[0, 0].legend(fontsize=7)
        fig.suptitle(
            f"{summary['vehicle']['name']} on {summary['spectrum']['family']}:"
            f"{summary['spectrum']['level']}"
        )
        fig.tight_layout()
        fig.savefig(staging / "spectral.png", dpi=110)
        plt.close(fig)
    return Path(out)


def table(summary: dict) -> Table:
    """Per speed, the indices of the first channel with ride indices.

    Parameters
    ----------
    summary : dict
        What `run` returned.

    Returns
    -------
    rich.table.Table
        What the terminal shows.
    """
    rows = summary["results"]
    name = next(iter(rows[0]["channels"]))
    grid = Table(
        title=f"{summary['scenario']['name']} ({summary['vehicle']['name']}, "
        f"{summary['spectrum']['family']}:{summary['spectrum']['level']}): {name}"
    )
    for column in ("speed (km/h)",) + INDICES:
        grid.add_column(column, justify="right")
    for r in rows:
        entry = r["channels"][name]
        grid.add_row(
            f"{r['speed_km_h']:g}", *(f"{entry[k]:.4g}" if k in entry else "–" for k in INDICES)
        )
    return grid
