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
    """The ``[tilt]`` section: the tilt controller (`railride.control.tilt.TiltSettings`).

    Attributes
    ----------
    strategy : str, default "precedence"
        One of `railride.control.tilt.STRATEGIES`.
    compensation : float, default 0.65
        Compensation ratio C (0–1) of the non-compensated acceleration; 0: no tilt.
    filter_hz : float, default 0.5
        Corner of the second-order Butterworth low-pass (Hz).
    loop_rate : float, default 0.4
        Integral rate of the nulling loop (1/s; docs/tilt.md: margins).
    precedence_m : float or None
        Distance of the precedence sensor ahead of this car (m); None: this car's front
        bogie from the leading one.
    preview_s : float or None
        Preview time (s); None: the servo's lag 2ζ/ω_a.
    position_error_m : float, default 0.0
        Track-database position error of the preview (m).
    deadband_deg : float, default 0.2
        Commands below it are zeroed (degrees).
    max_angle_deg : float or None
        Tilt limit (degrees); None: the vehicle's ``tilt.max_angle_deg``.
    assess : list of str
        Strategies to run again for the assessment table.
    """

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
    """The ``[train]`` section.

    Attributes
    ----------
    cars : int, default 6
        Cars in the train (TTX: the 6-car prototype).
    position : int, default 1
        This car's place in the train, 1 = leading.
    """

    cars: int = Field(default=6, ge=1)  # TTX: 6-car prototype
    position: int = Field(default=1, ge=1)  # this car, 1 = leading


class Irregularity(Strict):
    """The ``[irregularity]`` section: random vertical, alignment and cross-level
    irregularities synthesised from a standard spectrum (`railride.track.irregularities`).

    Attributes
    ----------
    enabled : bool, default True
        False: the ideal track.
    family : str, default "german"
        Spectrum family, "fra" or "german".
    level : str or int, default "low"
        FRA class 1–6 or German "low"/"high".
    seed : int, default 1
        Seed of the random phases.
    wavelength_min, wavelength_max : float or None
        Wavelength band (m); None: the family's band.
    """

    enabled: bool = True
    family: str = "german"
    level: str | int = "low"
    seed: int = 1
    wavelength_min: float | None = None
    wavelength_max: float | None = None


class CurvingScenario(Strict):
    """A curving scenario file (``kind = "curving"``; docs/files.md).

    Attributes
    ----------
    kind : str
        "curving".
    name : str, default "curving"
        The run's name.
    vehicle : str
        Vehicle, shipped name or path.
    line : str
        Line, shipped name or path.
    speed_kmh : float or None
        Speed (km/h); None: the line speed.
    start_km, end_km : float or None
        Section of the line run (km); None: its start, its end.
    dt : float, default 0.001
        Time step (s), at most COARSEST_DT.
    contact : str, default "follow"
        The wheelsets' model, one of CONTACTS.
    tilt : TiltSection
        The tilt controller.
    train : Train
        The train and this car's place in it.
    irregularity : Irregularity
        The track irregularities.
    """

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
    """Read and check a curving scenario file.

    Parameters
    ----------
    path : Path
        The scenario file (TOML).

    Returns
    -------
    scenario : CurvingScenario
        The checked scenario.
    source : str
        ``path`` as the errors name it.

    Raises
    ------
    InputError
        A field out of range or unknown: ``dt`` above COARSEST_DT, ``contact``,
        ``tilt.compensation`` outside 0–1, ``tilt.strategy`` / ``tilt.assess``,
        ``tilt.max_angle_deg`` ≤ 0, ``train.position`` beyond ``train.cars``.
    """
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
