"""The curving scenario file (``kind = "curving"``): its sections, defaults and checks.

``contact`` chooses the wheelsets' model: "follow" (the default: they follow the track and
its irregularities, `railride.scenario.curving`) or "wheel-rail" (lateral and yaw freedom
on the contact package's guidance, `railride.scenario.curving_contact`).
"""

from __future__ import annotations

from pathlib import Path

from pydantic import Field

from railride.control.tilt import STRATEGIES
from railride.errors import InputError
from railride.files import Strict, read_toml, validate
from railride.scenario.schema import MAX_SPEED_KMH

CONTACTS = ("follow", "wheel-rail")  # the wheelsets' models, the first the default

# Coarsest step: P_CT of examples/jungang-tilting.toml (precedence tilt) differs from its
# value at 0.001 s by at most 0.97 points at 0.01 s, 4.8 at 0.02 s, 16 at 0.05 s, 48 at 0.1 s
# [measured, docs/files.md].
COARSEST_DT = 0.01  # s
FINEST_DT = 1e-4  # s: a finer step is named as the cause of a run too long


class TiltSection(Strict):
    strategy: str = "precedence"
    compensation: float = 0.65
    filter_hz: float = Field(default=0.5, gt=0)
    loop_rate: float = Field(
        default=0.4, gt=0
    )  # 1/s, nulling integral loop (docs/tilt.md: margins)
    precedence_m: float | None = None  # m, default: this car's front bogie from the leading one
    preview_s: float | None = None  # s, default: the servo's lag 2ζ/ω_a
    position_error_m: float = 0.0  # preview: track-database position error
    deadband_deg: float = Field(default=0.2, ge=0)
    max_angle_deg: float | None = None  # default: the vehicle's tilt.max_angle_deg
    assess: list[str] = []  # strategies to run again for the assessment table


class Train(Strict):
    cars: int = Field(default=6, ge=1)  # TTX: 6-car prototype
    position: int = Field(default=1, ge=1)  # this car, 1 = leading


class Irregularity(Strict):
    enabled: bool = True
    family: str = "german"
    level: str | int = "low"
    seed: int = 1
    wavelength_min: float | None = None
    wavelength_max: float | None = None


class CurvingScenario(Strict):
    kind: str
    name: str = "curving"
    vehicle: str
    line: str
    speed_kmh: float | None = Field(default=None, gt=0, le=MAX_SPEED_KMH)  # default: the line speed
    start_km: float | None = None
    end_km: float | None = None
    dt: float = Field(default=0.001, gt=0)
    contact: str = CONTACTS[0]  # the wheelsets' model: "follow" or "wheel-rail"
    tilt: TiltSection = TiltSection()
    train: Train = Train()
    irregularity: Irregularity = Irregularity()


def load_scenario(path: Path) -> tuple[CurvingScenario, str]:
    source = str(path)
    scenario = validate(CurvingScenario, read_toml(path), source)
    if scenario.dt > COARSEST_DT:
        raise InputError(
            f"{scenario.dt:g} s is too coarse for the tilt loop and P_CT (at 0.02 s "
            "P_CT moves 4.8 points from its value at 0.001 s, at 0.05 s 16); use "
            f"dt <= {COARSEST_DT:g} s",
            source=source,
            key="dt",
        )
    if scenario.contact not in CONTACTS:
        raise InputError(
            f"unknown contact model {scenario.contact!r}; expected one of: {', '.join(CONTACTS)}",
            source=source,
            key="contact",
        )
    t = scenario.tilt
    if not 0.0 <= t.compensation <= 1.0:
        raise InputError(
            f"must be between 0 and 1, got {t.compensation}", source=source, key="tilt.compensation"
        )
    for key, value in (
        ("tilt.strategy", t.strategy),
        *((f"tilt.assess[{i}]", s) for i, s in enumerate(t.assess)),
    ):
        if value not in STRATEGIES:
            raise InputError(
                f"unknown strategy {value!r}; expected one of: {', '.join(STRATEGIES)}",
                source=source,
                key=key,
            )
    if t.max_angle_deg is not None and not t.max_angle_deg > 0:
        raise InputError(
            f"tilt limit must be > 0 degrees, got {t.max_angle_deg}",
            source=source,
            key="tilt.max_angle_deg",
        )
    if scenario.train.position > scenario.train.cars:
        raise InputError(
            f"car {scenario.train.position} of a {scenario.train.cars}-car train",
            source=source,
            key="train.position",
        )
    return scenario, source
