"""Sperling ride index Wz, both formula families (see docs/comfort-sperling.md).

Per-line family (combines spectral lines with a 10th-power sum):
  * `wz_lines_weighted` — eqs. (16)–(18) of seed 001: W_i = (A_i²·B(f_i)²)^(1/6.67),
    Wz = (Σ W_i^10)^(1/10), A_i the peak amplitude (cm/s²) of line i of the FFT.
  * `wz_lines_original` — Sperling's own per-line form, W_i = C·(A_i³·F(f_i)/f_i)^(1/10).

Integral family (integrates a weighted peak-amplitude density):
  * `wz_integral` — Wz = (2·10⁴·Σ G(f)·B(f)²·Δf)^(1/6.67) on a one-sided PSD G in
    (m/s²)²/Hz. The 2 makes a² a peak-amplitude density (a sine of peak A has ∫G = A²/2).

Accelerations are in m/s², the sampling rate ``fs`` in Hz. The per-line results depend
on the line spacing, i.e. on the record length: fix it and report it (every function
returns the settings it used). The spectral lines are made in `railride.comfort.spectrum`
(`amplitude_spectrum` is given here too).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import signal

from railride.comfort.spectrum import amplitude_spectrum, band_lines, band_mask
from railride.errors import InputError

__all__ = [
    "EXPONENT",
    "INTEGRAL_BAND",
    "K_LATERAL",
    "K_VERTICAL",
    "LINES_BAND",
    "ORIGINAL_C_CM",
    "RATINGS",
    "SperlingResult",
    "amplitude_spectrum",
    "correction_f",
    "rating",
    "weighting_b",
    "wz_families",
    "wz_integral",
    "wz_lines_original",
    "wz_lines_weighted",
]

K_VERTICAL = 0.588  # Sperling B(f) gain, vertical (seed 001 eq. 18; comfort.md §1.2)
K_LATERAL = 0.737  # lateral (seed 001 eq. 18; janiex; comfpy uses 1.25·0.588 = 0.735)
EXPONENT = 1.0 / 6.67  # seed 001 eq. (17)
ORIGINAL_C_CM = 0.896  # Sperling constant for A in cm/s² (comfort.md §1.1)

RATINGS = (  # Wz upper bound → passenger comfort wording (comfort.md §1.7, unverified)
    (1.0, "just noticeable"),
    (2.0, "clearly noticeable"),
    (2.5, "more pronounced but not unpleasant"),
    (3.0, "strong, irregular, but still tolerable"),
    (3.25, "very irregular"),
    (3.5, "extremely irregular, unpleasant, annoying"),
    (4.0, "extremely unpleasant; prolonged exposure harmful"),
)


@dataclass(frozen=True)
class SperlingResult:
    """Wz with the settings that produced it.

    Attributes
    ----------
    wz : float
        The ride index (dimensionless).
    family : str
        "per-line (B-weighted, seed 001)", "per-line (original)" or "integral".
    direction : str
        "vertical" or "lateral".
    band_hz : tuple of 2 floats
        Frequency band (Hz) of the lines or the integral.
    record_s : float
        Record length (s): it sets the line spacing of the per-line forms.
    window : str
        Window (and segments) of the spectrum.
    line_spacing_hz : float
        Spectral line spacing (Hz).
    """

    wz: float
    family: str  # "per-line (B-weighted, seed 001)", "per-line (original)", "integral"
    direction: str
    band_hz: tuple[float, float]
    record_s: float
    window: str
    line_spacing_hz: float

    def as_dict(self) -> dict[str, Any]:
        """The result as a JSON-ready dict.

        Returns
        -------
        dict
        """
        return asdict(self)


def weighting_b(f: npt.ArrayLike, direction: str = "vertical") -> np.ndarray:
    """Sperling frequency weighting B(f) (seed 001 eq. 18).

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).
    direction : {"vertical", "lateral", "z", "y"}, default "vertical"
        Sets the gain k: 0.588 vertical, 0.737 lateral.

    Returns
    -------
    ndarray
        B(f) (dimensionless), the shape of ``f``.

    Raises
    ------
    InputError
        An unknown ``direction``.

    References
    ----------
    "Modeling and control for Rail Vehicle with Comfort Evaluation" (seed 001), eqs. (16)–(18).

    Examples
    --------
    Eq. (18) written out at 1 Hz:

    >>> f = 1.0
    >>> by_hand = 0.588 * ((1.911 * f**2 + (0.25 * f**2) ** 2)
    ...                    / ((1 - 0.277 * f**2) ** 2 + (1.563 * f - 0.0368 * f**3) ** 2)) ** 0.5
    >>> bool(abs(weighting_b(1.0) - by_hand) < 1e-15), float(weighting_b(0.0))
    (True, 0.0)
    """
    return _gain(direction) * np.sqrt(_b_ratio(np.asarray(f, dtype=float)))


def _b_ratio(f: np.ndarray) -> np.ndarray:
    """(B(f)/k)² of eq. (18): (1.911 f² + (0.25 f²)²) / ((1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²),
    in Horner form with f² formed once."""
    f2 = f * f
    num = 0.0625 * f2
    num += 1.911
    num *= f2
    low = -0.277 * f2
    low += 1.0
    low *= low
    high = -0.0368 * f2
    high += 1.563
    high *= high
    high *= f2
    low += high
    num /= low
    return num


def correction_f(f: npt.ArrayLike, direction: str = "vertical") -> np.ndarray:
    """Sperling's frequency correction F(f) of the original per-line form (comfort.md §1.1).

    Parameters
    ----------
    f : array_like
        Frequencies (Hz).
    direction : {"vertical", "lateral", "z", "y"}, default "vertical"
        Vertical: 0.325 f² below 5.9 Hz, 400/f² to 20 Hz, 1 above; lateral: 0.8 f² below
        5.4 Hz, 650/f² to 26 Hz, 1 above.

    Returns
    -------
    ndarray
        F(f), the shape of ``f``.

    Raises
    ------
    InputError
        An unknown ``direction``.

    References
    ----------
    E. Sperling and C. Betzhold, Beitrag zur Beurteilung des Fahrkomforts in
    Schienenfahrzeugen, Glasers Annalen 80 (1956) 314–320 (Sperling's original, as the
    secondary literature cites it; not read here).

    Examples
    --------
    >>> correction_f([2.0, 10.0, 30.0]).tolist()
    [1.3, 4.0, 1.0]
    """
    f = np.asarray(f, dtype=float)
    if _gain(direction) == K_VERTICAL:
        return np.where(f < 5.9, 0.325 * f**2, np.where(f < 20.0, 400.0 / f**2, 1.0))
    return np.where(f < 5.4, 0.8 * f**2, np.where(f < 26.0, 650.0 / f**2, 1.0))


def wz_lines_weighted(
    a: npt.ArrayLike,
    fs: float,
    direction: str = "vertical",
    band: tuple[float, float] = (0.0, 25.0),
    window: str = "boxcar",
) -> SperlingResult:
    """B-weighted per-line Wz of seed 001 (eqs. 16–18) over the whole record.

    W_i = ((100·A_i)²·B(f_i)²)^(1/6.67) per line (A_i in m/s², so 100·A_i in cm/s²),
    Wz = (Σ W_i¹⁰)^(1/10) over the lines in ``band``.

    Parameters
    ----------
    a : array_like, shape (n,)
        Acceleration record (m/s²).
    fs : float
        Sampling rate (Hz).
    direction : {"vertical", "lateral", "z", "y"}, default "vertical"
        The weighting's gain.
    band : tuple of 2 floats, default (0, 25)
        Lines kept (Hz).
    window : str, default "boxcar"
        Window of `amplitude_spectrum`.

    Returns
    -------
    SperlingResult
        Wz and the settings (record length and line spacing included).

    Raises
    ------
    InputError
        An unknown ``direction``, or a band that is not 0 ≤ low < high.

    References
    ----------
    "Modeling and control for Rail Vehicle with Comfort Evaluation" (seed 001), eqs. (16)–(18).

    Examples
    --------
    One sine on a line: Wz = (100·A·B(f))^(2/6.67).

    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz, on a spectral line
    >>> result = wz_lines_weighted(a, fs)
    >>> bool(np.isclose(result.wz, (100 * 0.1 * weighting_b(2.0)) ** (2 / 6.67)))
    True
    >>> result.record_s, result.line_spacing_hz
    (10.0, 0.1)
    """
    f, power = band_lines(a, fs, window, band)
    power *= 1.0e4 * _gain(direction) ** 2  # (100·A_i)²·k²: cm/s², B's gain
    wi10 = (power * _b_ratio(f)) ** (10.0 * EXPONENT)  # W_i¹⁰ = ((100·A_i)²·B(f_i)²)^(10/6.67)
    return SperlingResult(
        float(np.sum(wi10) ** 0.1),
        "per-line (B-weighted, seed 001)",
        direction,
        (band[0], band[1]),
        np.size(a) / fs,
        window,
        fs / np.size(a),
    )


def wz_lines_original(
    a: npt.ArrayLike,
    fs: float,
    direction: str = "vertical",
    band: tuple[float, float] = (0.5, 40.0),
    window: str = "boxcar",
) -> SperlingResult:
    """Sperling's original per-line form, W_i = 0.896·(A_i³·F(f_i)/f_i)^(1/10).

    A_i in cm/s² (100 × the m/s² amplitude), Wz = (Σ W_i¹⁰)^(1/10) over ``band``.

    Parameters
    ----------
    a : array_like, shape (n,)
        Acceleration record (m/s²).
    fs : float
        Sampling rate (Hz).
    direction : {"vertical", "lateral", "z", "y"}, default "vertical"
        Selects F(f) (`correction_f`).
    band : tuple of 2 floats, default (0.5, 40)
        Lines kept (Hz); the line at 0 Hz never is.
    window : str, default "boxcar"
        Window of `amplitude_spectrum`.

    Returns
    -------
    SperlingResult
        Wz and the settings.

    Raises
    ------
    InputError
        An unknown ``direction``, or a band that is not 0 ≤ low < high.

    References
    ----------
    E. Sperling and C. Betzhold, Beitrag zur Beurteilung des Fahrkomforts in
    Schienenfahrzeugen, Glasers Annalen 80 (1956) 314–320 (Sperling's original, as the
    secondary literature cites it; not read here).

    Examples
    --------
    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz, on a spectral line
    >>> by_hand = 0.896 * (10.0**3 * 1.3 / 2.0) ** 0.1  # A = 10 cm/s², F(2 Hz) = 1.3
    >>> bool(np.isclose(wz_lines_original(a, fs).wz, by_hand))
    True
    """
    f, power = band_lines(a, fs, window, band)
    f, power = (f[1:], power[1:]) if f.size and f[0] == 0.0 else (f, power)
    wi10 = ORIGINAL_C_CM**10 * (1.0e4 * power) ** 1.5 * correction_f(f, direction) / f  # W_i¹⁰
    return SperlingResult(
        float(np.sum(wi10) ** 0.1),
        "per-line (original)",
        direction,
        (band[0], band[1]),
        np.size(a) / fs,
        window,
        fs / np.size(a),
    )


def wz_integral(
    a: npt.ArrayLike,
    fs: float,
    direction: str = "vertical",
    band: tuple[float, float] = (0.5, 30.0),
    segment: float | None = 5.0,
) -> SperlingResult:
    """Integral form, Wz = (2·10⁴·Σ G(f)·B(f)²·Δf)^(1/6.67), on a one-sided PSD.

    Parameters
    ----------
    a : array_like, shape (n,)
        Acceleration record (m/s²).
    fs : float
        Sampling rate (Hz).
    direction : {"vertical", "lateral", "z", "y"}, default "vertical"
        The weighting's gain.
    band : tuple of 2 floats, default (0.5, 30)
        Integration band (Hz).
    segment : float or None, default 5.0
        Welch segment length (s; Hann window, half overlap), or None for one boxcar
        periodogram of the whole record (for transients that lie inside the record).

    Returns
    -------
    SperlingResult
        Wz and the settings.

    Raises
    ------
    InputError
        An unknown ``direction``, or a band that is not 0 ≤ low < high.

    References
    ----------
    "Modeling and control for Rail Vehicle with Comfort Evaluation" (seed 001), eqs. (16)–(18).
    J. Förstberg, Ride comfort and motion sickness in tilting trains, VTI rapport 449A (2000):
    the integral form on a PSD (as comfort.md §1 cites it).

    Examples
    --------
    For a sine on a line the integral form equals the B-weighted per-line form
    (∫G = A²/2, and the 2·10⁴ makes it (100·A)²):

    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz, on a spectral line
    >>> bool(np.isclose(wz_integral(a, fs, segment=None).wz, wz_lines_weighted(a, fs).wz))
    True
    """
    a = np.asarray(a, dtype=float)
    if segment is None:
        f, psd = signal.periodogram(a, fs, window="boxcar", detrend=False)
        window, nper = "boxcar", a.size
    else:
        nper = min(a.size, int(round(segment * fs)))
        f, psd = signal.welch(a, fs, window="hann", nperseg=nper, detrend=False)
        window = f"hann, {nper / fs:g} s segments, 50 % overlap"
    sel = band_mask(f, band)
    df = fs / nper
    total = 2.0 * 1.0e4 * np.sum(psd[sel] * weighting_b(f[sel], direction) ** 2) * df
    return SperlingResult(
        float(total**EXPONENT), "integral", direction, (band[0], band[1]), a.size / fs, window, df
    )


LINES_BAND = (0.0, 25.0)  # Hz, seed 001's per-line form (eqs. 16-18)
INTEGRAL_BAND = (0.5, 30.0)  # Hz, the integral and the original per-line forms


def wz_families(
    a: npt.ArrayLike,
    fs: float,
    direction: str,
    lines_band: tuple[float, float] = LINES_BAND,
    integral_band: tuple[float, float] = INTEGRAL_BAND,
) -> dict[str, Any]:
    """Wz of one record in the three families, as `railride run` reports them.

    Parameters
    ----------
    a : array_like, shape (n,)
        Acceleration record (m/s²).
    fs : float
        Sampling rate (Hz).
    direction : {"vertical", "lateral", "z", "y"}
        The weighting's direction.
    lines_band : tuple of 2 floats, default (0, 25)
        Band (Hz) of seed 001's per-line form.
    integral_band : tuple of 2 floats, default (0.5, 30)
        Band (Hz) of Sperling's original per-line form and of the integral form (one
        boxcar periodogram).

    Returns
    -------
    dict
        "direction", "per_line_seed001", "per_line_original", "integral" (Wz values)
        and "rating" (`rating` of the seed-001 value).

    Raises
    ------
    InputError
        An unknown ``direction``, or a band that is not 0 ≤ low < high.

    References
    ----------
    "Modeling and control for Rail Vehicle with Comfort Evaluation" (seed 001), eqs. (16)–(18).
    E. Sperling and C. Betzhold, Beitrag zur Beurteilung des Fahrkomforts in
    Schienenfahrzeugen, Glasers Annalen 80 (1956) 314–320 (Sperling's original, as the
    secondary literature cites it; not read here).

    Examples
    --------
    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz, on a spectral line
    >>> sorted(wz_families(a, fs, "vertical"))
    ['direction', 'integral', 'per_line_original', 'per_line_seed001', 'rating']
    """
    seed = wz_lines_weighted(a, fs, direction, band=lines_band)
    return {
        "direction": direction,
        "per_line_seed001": seed.wz,
        "per_line_original": wz_lines_original(a, fs, direction, band=integral_band).wz,
        "integral": wz_integral(a, fs, direction, band=integral_band, segment=None).wz,
        "rating": rating(seed.wz),
    }


def rating(wz: float) -> str:
    """Passenger comfort wording of a Wz value (scale recalled, unverified: comfort.md §1.7).

    Parameters
    ----------
    wz : float
        Sperling's ride index.

    Returns
    -------
    str
        The band's wording.

    References
    ----------
    E. Sperling and C. Betzhold, Beitrag zur Beurteilung des Fahrkomforts in
    Schienenfahrzeugen, Glasers Annalen 80 (1956) 314–320 (Sperling's original, as the
    secondary literature cites it; not read here) (the scale's wording, recalled [R]).

    Examples
    --------
    >>> rating(2.0)
    'clearly noticeable'
    """
    for upper, words in RATINGS:
        if wz <= upper:
            return words
    return "extremely unpleasant; prolonged exposure harmful"


def _gain(direction: str) -> float:
    try:
        return {"vertical": K_VERTICAL, "z": K_VERTICAL, "lateral": K_LATERAL, "y": K_LATERAL}[
            direction
        ]
    except KeyError:
        raise InputError(
            f"direction must be vertical or lateral (or z, y), got {direction!r}", key="direction"
        ) from None
