"""ISO 2631-1 vibration total value, comfort reactions and motion sickness incidence.

The combinations of the per-axis quantities of `railride.comfort.iso2631`: the vibration
total value a_v with its multiplying factors k (comfort.md §3), the Annex C comfort
reactions in public transport and the vomiting incidence from MSDV_z. Every factor is
marked verified "V" or recalled, unverified "R"; `unverified_factors` names the latter.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from railride.errors import InputError

# Multiplying factors k for the vibration total value (comfort.md §3). Each entry:
# (factor, status). "V" verified in the source named in comfort.md, "R" unverified, recalled.
MULTIPLYING_FACTORS: dict[str, dict[str, tuple[float, str]]] = {
    "health": {"x": (1.4, "V"), "y": (1.4, "V"), "z": (1.0, "V")},
    "comfort-seat": {"x": (1.0, "R"), "y": (1.0, "R"), "z": (1.0, "R")},
    "comfort-seat-back": {"x": (0.8, "V"), "y": (0.5, "R"), "z": (0.4, "R")},
    "comfort-feet": {"x": (0.25, "R"), "y": (0.25, "R"), "z": (0.25, "R")},
    "comfort-rotational": {"roll": (0.63, "R"), "pitch": (0.4, "R"), "yaw": (0.2, "R")},
}

# ISO 2631-1 Annex C comfort reactions in public transport: (low, high, reaction), m/s².
# The ranges overlap on purpose; `comfort_reaction` returns every matching one. The first four
# rows are quoted in two public codes [V partial]; the whole table is flagged "R" here.
COMFORT_REACTIONS: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)
VOMITING_KM = 1.0 / 3.0  # %/(m/s^1.5), mixed population of unadapted adults; unverified [R]


def vomiting_incidence(msdv_z: float) -> float:
    """Percentage who may vomit, K_m·MSDV_z with K_m = 1/3 (unverified, recalled [R]).

    Parameters
    ----------
    msdv_z : float
        Motion sickness dose value (m/s^1.5), `msdv`.

    Returns
    -------
    float
        Percentage of a mixed population of unadapted adults.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements (motion sickness).

    Examples
    --------
    >>> round(vomiting_incidence(30.0), 12)
    10.0
    """
    return VOMITING_KM * float(msdv_z)


def vibration_total_value(
    a_w: Mapping[str, float], factors: Mapping[str, float] | str = "comfort-seat"
) -> float:
    """Vibration total value a_v = (Σ k_j² a_wj²)^½.

    Parameters
    ----------
    a_w : mapping of str to float
        Axis ("x", "y", "z", or "roll"/"pitch"/"yaw") → its weighted rms (m/s², rad/s²).
    factors : mapping of str to float, or str, default "comfort-seat"
        Axis → multiplying factor k, or the name of a set in `MULTIPLYING_FACTORS`.

    Returns
    -------
    float
        a_v (m/s²).

    Raises
    ------
    InputError
        An unknown factor set, or an axis without a factor.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6.5 (the vibration total value).

    Examples
    --------
    >>> vibration_total_value({"x": 0.3, "y": 0.4}, {"x": 1.0, "y": 1.0})
    0.5
    """
    if isinstance(factors, str):
        if factors not in MULTIPLYING_FACTORS:
            raise InputError(
                f"unknown multiplying-factor set {factors!r}; expected one of "
                f"{sorted(MULTIPLYING_FACTORS)}",
                key="factors",
            )
        factors = {axis: k for axis, (k, _) in MULTIPLYING_FACTORS[factors].items()}
    total = 0.0
    for axis, value in a_w.items():
        if axis not in factors:
            raise InputError(
                f"no multiplying factor for axis {axis!r}; have {sorted(factors)}", key="factors"
            )
        total += (factors[axis] * float(value)) ** 2
    return math.sqrt(total)


def unverified_factors(factors: str) -> list[str]:
    """Names of the unverified [R] factors in a `MULTIPLYING_FACTORS` set.

    Parameters
    ----------
    factors : str
        A set's name ("comfort-seat", …); an unknown name gives an empty list.

    Returns
    -------
    list of str
        One entry per recalled, unverified factor, to report beside the result.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements (the multiplying factors k).

    Examples
    --------
    >>> unverified_factors("comfort-seat")[0]
    'ISO 2631-1 multiplying factor k_x (comfort-seat)'
    """
    return [
        f"ISO 2631-1 multiplying factor k_{axis} ({factors})"
        for axis, (_, status) in MULTIPLYING_FACTORS.get(factors, {}).items()
        if status == "R"
    ]


def comfort_reaction(a_v: float) -> list[str]:
    """Every ISO 2631-1 Annex C reaction whose range holds ``a_v``; ranges overlap.

    A range includes its lower bound and excludes its upper bound.

    Parameters
    ----------
    a_v : float
        Vibration total value (m/s²), ≥ 0.

    Returns
    -------
    list of str
        The reactions, mildest first.

    Raises
    ------
    InputError
        A negative or non-finite ``a_v``.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, Annex C (comfort reactions in public
    transport).

    Examples
    --------
    >>> comfort_reaction(0.4)
    ['a little uncomfortable']
    """
    a_v = float(a_v)
    if not math.isfinite(a_v) or a_v < 0.0:
        raise InputError(
            f"vibration total value must be a non-negative number, got {a_v}", key="a_v"
        )
    return [label for lo, hi, label in COMFORT_REACTIONS if lo <= a_v < hi]
