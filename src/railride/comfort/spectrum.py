"""Spectral lines of a record: the peak-amplitude spectrum, and the lines inside a band.

Sperling's per-line forms (`railride.comfort.sperling`) combine these lines; the line
spacing is fs/n, so it is set by the record length.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy import fft as scipy_fft
from scipy import signal

from railride.errors import InputError


def amplitude_spectrum(
    a: npt.ArrayLike, fs: float, window: str = "boxcar"
) -> tuple[np.ndarray, np.ndarray]:
    """Single-sided peak-amplitude spectrum of the whole record.

    The window's coherent gain is divided out, so a sine on a line shows its peak
    amplitude. Use "boxcar" for transients that start and end inside the record (a
    tapering window would suppress them), "hann" for stationary records.

    Parameters
    ----------
    a : array_like, shape (n,)
        Acceleration record (m/s²).
    fs : float
        Sampling rate (Hz).
    window : str, default "boxcar"
        A `scipy.signal.get_window` name.

    Returns
    -------
    f : ndarray, shape (n // 2 + 1,)
        Line frequencies (Hz), spacing fs/n.
    A : ndarray, shape (n // 2 + 1,)
        Peak amplitude of each line (m/s²).

    Raises
    ------
    ValueError
        A window that `scipy.signal.get_window` does not know.

    References
    ----------
    "Modeling and control for Rail Vehicle with Comfort Evaluation" (seed 001): Wz on the lines
    of the FFT of the record.

    Examples
    --------
    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz, on a spectral line
    >>> f, amplitude = amplitude_spectrum(a, fs)
    >>> float(f[20]), round(float(amplitude[20]), 12)
    (2.0, 0.1)
    """
    spectrum, gain = _spectrum(a, window)
    n = np.size(a)
    amplitude = np.abs(spectrum) / gain
    amplitude[1:] *= 2.0
    if n % 2 == 0:
        amplitude[-1] /= 2.0
    return np.fft.rfftfreq(n, 1.0 / fs), amplitude


def _spectrum(a: npt.ArrayLike, window: str) -> tuple[np.ndarray, float]:
    """rfft of the windowed record and the window's sum (its coherent gain times n).

    scipy.fft's rfft: the pocketfft of numpy.fft (the same lines to the bit) with less
    wrapping per call.
    """
    a = np.asarray(a, dtype=float)
    if window == "boxcar":  # the rectangular window: no product, its sum is n
        return scipy_fft.rfft(a), float(a.size)
    w = signal.get_window(window, a.size, fftbins=True)
    return scipy_fft.rfft(a * w), float(w.sum())


def band_lines(
    a: npt.ArrayLike, fs: float, window: str, band: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies and squared peak amplitudes of the lines of `amplitude_spectrum` in a band.

    Only the lines kept are squared (no modulus of every line of the record).

    Parameters
    ----------
    a : array_like, shape (n,)
        Acceleration record (m/s²).
    fs : float
        Sampling rate (Hz).
    window : str
        A `scipy.signal.get_window` name.
    band : tuple of 2 floats
        (low, high) in Hz, 0 ≤ low < high; both ends included.

    Returns
    -------
    f : ndarray, shape (n_lines,)
        Line frequencies (Hz), exactly those of `numpy.fft.rfftfreq`.
    power : ndarray, shape (n_lines,)
        Squared peak amplitude of each line ((m/s²)²).

    Raises
    ------
    InputError
        A band that is not 0 ≤ low < high.

    References
    ----------
    E. Sperling and C. Betzhold, Beitrag zur Beurteilung des Fahrkomforts in
    Schienenfahrzeugen, Glasers Annalen 80 (1956) 314–320 (Sperling's original, as the
    secondary literature cites it; not read here): the per-line forms combine these lines.

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(2000) / 200.0
    >>> f, power = band_lines(0.1 * np.sin(2 * np.pi * 2.0 * t), 200.0, "boxcar", (1.9, 2.1))
    >>> f.round(12).tolist(), power.round(12).tolist()
    ([1.9, 2.0, 2.1], [0.0, 0.01, 0.0])
    """
    spectrum, gain = _spectrum(a, window)
    n = np.size(a)
    step = 1.0 / (n * (1.0 / fs))  # the line spacing exactly as numpy.fft.rfftfreq makes it
    lo, hi = _line_range(step, spectrum.size, band)
    f = np.arange(lo, hi) * step
    power = np.abs(spectrum[lo:hi])
    power *= power
    power *= (2.0 / gain) ** 2
    if lo == 0 and hi > lo:  # the 0 Hz line is not doubled
        power[0] /= 4.0
    if n % 2 == 0 and hi == spectrum.size and hi > lo:  # nor the Nyquist line of an even record
        power[-1] /= 4.0
    return f, power


def _line_range(step: float, count: int, band: tuple[float, float]) -> tuple[int, int]:
    """First and one-past-last line k (of ``count``, at k·step Hz) with low ≤ k·step ≤ high."""
    low, high = checked_band(band)
    lo, hi = max(math.ceil(low / step) - 1, 0), min(math.floor(high / step) + 2, count)
    while lo < count and lo * step < low:
        lo += 1
    while hi > lo and (hi - 1) * step > high:
        hi -= 1
    return lo, max(hi, lo)


def checked_band(band: tuple[float, float]) -> tuple[float, float]:
    """A frequency band, checked.

    Parameters
    ----------
    band : tuple of 2 floats
        (low, high) in Hz.

    Returns
    -------
    tuple of 2 floats
        (low, high) in Hz.

    Raises
    ------
    InputError
        Unless 0 ≤ low < high.

    Examples
    --------
    >>> checked_band((0.5, 30.0))
    (0.5, 30.0)
    """
    low, high = band
    if not 0.0 <= low < high:
        raise InputError(f"band must be 0 ≤ low < high Hz, got {band}", key="band")
    return low, high


def band_mask(f: np.ndarray, band: tuple[float, float]) -> np.ndarray:
    """Which frequencies lie in a closed band.

    Parameters
    ----------
    f : ndarray, shape (n,)
        Frequencies (Hz).
    band : tuple of 2 floats
        (low, high) in Hz, both included.

    Returns
    -------
    ndarray of bool, shape (n,)
        True where low ≤ f ≤ high.

    Raises
    ------
    InputError
        A band that is not 0 ≤ low < high.

    Examples
    --------
    >>> import numpy as np
    >>> band_mask(np.array([0.4, 0.5, 30.0, 30.1]), (0.5, 30.0)).tolist()
    [False, True, True, False]
    """
    low, high = checked_band(band)
    return (f >= low) & (f <= high)
