"""ISO 8041-1 frequency weightings, the analog form: parameter tables and responses.

The analog weighting is the cascade of ISO 8041-1 (comfort.md §2.1)::

    H(s) = K · H_h(s) · H_l(s) · H_t(s) · H_s(s),   s = j·2πf

with a Butterworth high-pass at f1, a Butterworth low-pass at f2, the acceleration-velocity
transition (f3, f4, Q4) and the upward step (f5, Q5, f6, Q6). Frequencies are in Hz. The
stages (`_stages`) are what the digital designs of `railride.comfort.weighting_design` map
to second-order sections. `railride.comfort.weighting` re-exports every public name.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import cast

import numpy as np
import numpy.typing as npt
from scipy import signal

from railride.errors import InputError

TWO_PI = 2.0 * math.pi
BUTTERWORTH_Q = 1.0 / math.sqrt(2.0)


@dataclass(frozen=True)
class WeightingParameters:
    """Corner frequencies (Hz), quality factors and gain of one weighting (ISO 8041-1 Table 3
    form: high pass, low pass, acceleration–velocity transition, upward step).

    Attributes
    ----------
    f1, f2 : float
        Band-limiting high-pass and low-pass corners (Hz), Butterworth (Q = 1/√2).
    f3, f4 : float or None
        Acceleration–velocity transition: numerator and denominator corners (Hz); None = ∞
        (the stage is absent).
    q4 : float or None
        Quality factor of the transition's denominator.
    f5, q5, f6, q6 : float or None
        Upward step: numerator and denominator corners (Hz) and their quality factors; None
        where the weighting has no step.
    k : float
        Gain (1).
    source : str
        Where the values come from.
    """

    f1: float
    f2: float
    f3: float | None
    f4: float | None
    q4: float | None
    f5: float | None
    q5: float | None
    f6: float | None
    q6: float | None
    k: float
    source: str


_ISO = "ISO 8041-1:2017 Table 3 as transcribed in jmrplens/phonometry (comfort.md §2.2) [V]"
# "EN 12299 as coded" Wb (janiex env12299.m, comfpy filters.py, PyRidy comfort.py): written there
# with K = 0.4 and no (ω5/ω6)² factor, which is the same gain as K = 1.024 with it (comfort.md §2.3).
_EN_CODED = "EN 12299 Wb as coded in comfpy, PyRidy and janiex (comfort.md §2.3) [X]"

WEIGHTINGS: dict[str, WeightingParameters] = {
    "Wk": WeightingParameters(0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0, _ISO),
    "Wd": WeightingParameters(0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0, _ISO),
    "Wf": WeightingParameters(0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0, _ISO),
    "Wc": WeightingParameters(0.4, 100.0, 8.0, 8.0, 0.63, None, None, None, None, 1.0, _ISO),
    "We": WeightingParameters(0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None, 1.0, _ISO),
    "Wj": WeightingParameters(0.4, 100.0, None, None, None, 3.75, 0.91, 5.32, 0.91, 1.0, _ISO),
    "Wb": WeightingParameters(0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024, _ISO),
}
WB_EN12299_CODED = WeightingParameters(
    0.4, 100.0, 16.0, 16.0, 0.63, 2.5, 0.80, 4.0, 0.80, 1.024, _EN_CODED
)
VARIANTS = ("iso8041", "en12299-coded")

# ISO 8041-1 Table 4 transition frequencies ft1..ft4 in Hz [V: phonometry instrumentation.py].
_WHOLE_BODY_FT = (10**-0.6, 10**-0.2, 10**1.8, 10**2.2)
TRANSITION_FREQUENCIES: dict[str, tuple[float, float, float, float]] = dict.fromkeys(
    ("Wk", "Wd", "Wc", "We", "Wj", "Wb"), _WHOLE_BODY_FT
)
TRANSITION_FREQUENCIES["Wf"] = (10**-1.3, 10**-0.9, 10**-0.4, 1.0)


def parameters(name: str, variant: str = "iso8041") -> WeightingParameters:
    """The parameter set of a weighting.

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    variant : {"iso8041", "en12299-coded"}, default "iso8041"
        ISO 8041-1's table, or EN 12299's coded Wb (Wc and Wd are identical there).

    Returns
    -------
    WeightingParameters
        Corner frequencies (Hz), Q factors and gain of the stages.

    Raises
    ------
    InputError
        An unknown weighting or variant, or "en12299-coded" for another weighting.
    """
    key = canonical_name(name)
    if variant not in VARIANTS:
        raise InputError(
            f"unknown weighting variant {variant!r}; expected one of {VARIANTS}", key="variant"
        )
    if variant == "en12299-coded":
        if key == "Wb":
            return WB_EN12299_CODED
        if key not in ("Wc", "Wd"):
            raise InputError(
                f"variant 'en12299-coded' exists for Wb (Wc, Wd are identical), not for {key}",
                key="variant",
            )
    return WEIGHTINGS[key]


def canonical_name(name: str) -> str:
    """The canonical spelling of a weighting name.

    Parameters
    ----------
    name : str
        "wb", "WB", "Wb", …

    Returns
    -------
    str
        "Wb", …

    Raises
    ------
    InputError
        An unknown weighting.

    Examples
    --------
    >>> canonical_name("wk"), canonical_name(" WB ")
    ('Wk', 'Wb')
    """
    key = str(name).strip().capitalize()
    if key not in WEIGHTINGS:
        raise InputError(
            f"unknown weighting {name!r}; expected one of {sorted(WEIGHTINGS)}", key="weighting"
        )
    return key


def analog_response(name: str, f: npt.ArrayLike, variant: str = "iso8041") -> np.ndarray:
    """Complex analog response H(j2πf) of a weighting.

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    f : array_like
        Frequencies (Hz), > 0.
    variant : str, default "iso8041"
        Parameter set (`parameters`).

    Returns
    -------
    ndarray of complex
        H, the shape of ``f``; its modulus is `weighting_factor`.
    """
    p = parameters(name, variant)
    f = np.asarray(f, dtype=float)
    s = 1j * TWO_PI * f
    w1, w2 = TWO_PI * p.f1, TWO_PI * p.f2
    h = 1.0 / (1.0 + w1 / (BUTTERWORTH_Q * s) + (w1 / s) ** 2)
    h = h / (1.0 + s / (BUTTERWORTH_Q * w2) + (s / w2) ** 2)
    if p.f4 is not None:
        w4 = TWO_PI * p.f4
        numerator = 1.0 + s / (TWO_PI * p.f3) if p.f3 is not None else 1.0
        h = h * numerator / (1.0 + s / (_given(p.q4) * w4) + (s / w4) ** 2)
    if p.f5 is not None:
        w5, w6 = TWO_PI * p.f5, TWO_PI * _given(p.f6)
        h = h * (
            (1.0 + s / (_given(p.q5) * w5) + (s / w5) ** 2)
            / (1.0 + s / (_given(p.q6) * w6) + (s / w6) ** 2)
            * (w5 / w6) ** 2
        )
    return p.k * h


def weighting_factor(name: str, f: npt.ArrayLike, variant: str = "iso8041") -> np.ndarray:
    """The weighting factor |H(j2πf)| of an ISO 8041-1 weighting.

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; `canonical_name`).
    f : array_like
        Frequencies (Hz).
    variant : str, default "iso8041"
        Parameter set (`parameters`).

    Returns
    -------
    ndarray
        |H| (dimensionless), the shape of ``f``.

    Raises
    ------
    InputError
        An unknown weighting or variant.

    Examples
    --------
    ISO 8041-1 Annex B design goals, Wk at 1 Hz and Wb at 10^0.8 Hz:

    >>> round(float(weighting_factor("Wk", 1.0)), 4), round(float(weighting_factor("Wb", 10**0.8)), 3)
    (0.4825, 1.054)
    """
    return np.abs(analog_response(name, f, variant))


def _given(value: float | None) -> float:
    """A stage parameter the table gives whenever its stage exists (f4 → q4; f5 → q5, f6, q6)."""
    return cast(float, value)


def _stages(p: WeightingParameters) -> list[tuple[str, np.ndarray, np.ndarray, float]]:
    """Analog stages as (kind, numerator, denominator, corner Hz), polynomials in s (rad/s)."""
    w1, w2 = TWO_PI * p.f1, TWO_PI * p.f2
    stages = [
        ("highpass", np.array([1.0, 0.0, 0.0]), np.array([1.0, w1 / BUTTERWORTH_Q, w1**2]), p.f1),
        ("lowpass", np.array([w2**2]), np.array([1.0, w2 / BUTTERWORTH_Q, w2**2]), p.f2),
    ]
    if p.f4 is not None:
        w4 = TWO_PI * p.f4
        num = np.array([w4**2 / (TWO_PI * p.f3), w4**2]) if p.f3 is not None else np.array([w4**2])
        stages.append(("lowpass", num, np.array([1.0, w4 / _given(p.q4), w4**2]), p.f4))
    if p.f5 is not None:
        f6 = _given(p.f6)
        w5, w6 = TWO_PI * p.f5, TWO_PI * f6
        stages.append(
            (
                "step",
                np.array([1.0, w5 / _given(p.q5), w5**2]),
                np.array([1.0, w6 / _given(p.q6), w6**2]),
                math.sqrt(p.f5 * f6),
            )
        )
    return stages


def analog_zpk(name: str, variant: str = "iso8041") -> tuple[np.ndarray, np.ndarray, float]:
    """Zeros, poles and gain of the analog weighting, as scipy.signal zpk.

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    variant : {"iso8041", "en12299-coded"}, default "iso8041"
        As in `parameters`.

    Returns
    -------
    zeros, poles : ndarray of complex
        In rad/s.
    gain : float
        So that H(s) = gain · Π(s − zeros) / Π(s − poles).

    Raises
    ------
    InputError
        An unknown weighting or variant.
    """
    p = parameters(name, variant)
    zeros: list[complex] = []
    poles: list[complex] = []
    gain = p.k
    for _, num, den, _ in _stages(p):
        zeros.extend(np.roots(num))
        poles.extend(np.roots(den))
        gain *= num[0] / den[0]
    return np.array(zeros, dtype=complex), np.array(poles, dtype=complex), float(gain)


def analog_ba(name: str, variant: str = "iso8041") -> tuple[np.ndarray, np.ndarray]:
    """Numerator and denominator polynomials in s (rad/s) of the analog weighting.

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    variant : {"iso8041", "en12299-coded"}, default "iso8041"
        As in `parameters`.

    Returns
    -------
    b, a : ndarray
        Coefficients in descending powers of s, as scipy.signal.freqs takes them.

    Raises
    ------
    InputError
        An unknown weighting or variant.
    """
    b, a = signal.zpk2tf(*analog_zpk(name, variant))
    return np.real(b), np.real(a)
