"""ISO 8041-1 frequency weightings Wk, Wd, Wf, Wc, We, Wj, Wb: analog and digital forms.

The weightings' parameters and analog responses are in `railride.comfort.weighting_analog`,
the digital designs and their tolerance check in `railride.comfort.weighting_design`; this
module re-exports both and holds what a user filters with (`digital_sos`,
`WeightingFilter`, `apply_weighting`).

Every accepted rate is checked against the ISO 8041-1 Table 5 tolerances (`tolerance_check`):
a rate is accepted when fs/2 reaches the top of the central region (ft3) and the digital
magnitude stays within tolerance at every frequency up to fs/2. `MINIMUM_RATE` holds the
lowest accepted rates, found by scanning fs (see docs/comfort.md); lower rates raise
`InputError`.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy import fft as scipy_fft
from scipy import signal

from railride.comfort.weighting_analog import (
    BUTTERWORTH_Q,
    TRANSITION_FREQUENCIES,
    TWO_PI,
    VARIANTS,
    WB_EN12299_CODED,
    WEIGHTINGS,
    WeightingParameters,
    analog_ba,
    analog_response,
    analog_zpk,
    canonical_name,
    parameters,
    weighting_factor,
)
from railride.comfort.weighting_design import (
    DESIGNS,
    TOLERANCE_CENTRAL,
    TOLERANCE_SKIRTS,
    TOLERANCE_TAILS,
    _design,
    check_design,
    checked_frequencies,
    tolerance_check,
)
from railride.errors import InputError

__all__ = [
    "BUTTERWORTH_Q",
    "DESIGNS",
    "MINIMUM_RATE",
    "TOLERANCE_CENTRAL",
    "TOLERANCE_SKIRTS",
    "TOLERANCE_TAILS",
    "TRANSITION_FREQUENCIES",
    "TWO_PI",
    "VARIANTS",
    "WB_EN12299_CODED",
    "WEIGHTINGS",
    "WeightingFilter",
    "WeightingParameters",
    "analog_ba",
    "analog_response",
    "analog_zpk",
    "apply_weighting",
    "canonical_name",
    "check_design",
    "checked_frequencies",
    "digital_sos",
    "minimum_rate",
    "parameters",
    "tolerance_check",
    "weighting_factor",
]

# Lowest accepted sampling rate per weighting and design, Hz, found by `tolerance_check` over
# a scan of fs (docs/comfort.md). For "matched" the limit is fs/2 >= ft3 (2·10^1.8 = 126.2 Hz
# and 2·10^-0.4 = 0.80 Hz), the magnitude being within tolerance from there up.
MINIMUM_RATE: dict[str, dict[str, float]] = {
    "matched": {
        "Wk": 127.0,
        "Wd": 127.0,
        "Wc": 127.0,
        "We": 127.0,
        "Wj": 127.0,
        "Wb": 127.0,
        "Wf": 0.8,
    },
    "bilinear": {
        "Wk": 890.0,
        "Wd": 890.0,
        "Wc": 890.0,
        "We": 890.0,
        "Wj": 676.0,
        "Wb": 890.0,
        "Wf": 6.8,
    },
}


def minimum_rate(name: str, design: str = "matched") -> float:
    """Lowest sampling rate at which the digital weighting is accepted.

    Found with `tolerance_check`: the lowest rate whose digital response stays within
    ISO 8041-1's tolerances.

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    design : {"matched", "bilinear"}, default "matched"
        Analog-to-digital design.

    Returns
    -------
    float
        The rate (Hz).

    Raises
    ------
    InputError
        An unknown weighting or design.

    Examples
    --------
    >>> minimum_rate("Wb")
    127.0
    """
    return MINIMUM_RATE[check_design(design)][canonical_name(name)]


def _check_rate(name: str, fs: float, design: str) -> float:
    fs = float(fs)
    if not math.isfinite(fs) or fs <= 0.0:
        raise InputError(f"sampling rate must be a positive number of Hz, got {fs}", key="fs")
    lowest = minimum_rate(name, design)
    if fs < lowest:
        raise InputError(
            f"{canonical_name(name)} ({design}) needs a sampling rate of at least {lowest:g} Hz "
            f"to stay within the ISO 8041-1 tolerances; got {fs:g} Hz",
            key="fs",
        )
    return fs


def digital_sos(
    name: str, fs: float, variant: str = "iso8041", design: str = "matched"
) -> np.ndarray:
    """Second-order sections of the digital weighting.

    Designs are cached; each call returns a fresh copy.

    Parameters
    ----------
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    fs : float
        Sampling rate (Hz), at least `minimum_rate` of the design.
    variant : str, default "iso8041"
        Parameter set (`parameters`).
    design : {"matched", "bilinear"}, default "matched"
        Analog-to-digital design.

    Returns
    -------
    ndarray, shape (n_sections, 6)
        scipy.signal's sos format.

    Raises
    ------
    InputError
        An unknown weighting, variant or design, or a rate below the minimum.

    Examples
    --------
    At 1 kHz the digital Wk matches the analog factor to 10⁻⁴ at 1 and 4 Hz:

    >>> import numpy as np
    >>> from scipy import signal
    >>> f = np.array([1.0, 4.0])
    >>> _, h = signal.sosfreqz(digital_sos("Wk", 1000.0), worN=f, fs=1000.0)
    >>> bool(np.allclose(np.abs(h), weighting_factor("Wk", f), rtol=1e-4))
    True
    """
    fs = _check_rate(name, fs, design)
    return _design(canonical_name(name), fs, variant, design).copy()


class WeightingFilter:
    """Causal digital weighting that carries its state between chunks.

    The first sample initialises the state to the steady state of a constant input equal to
    it, so a DC offset (gravity on a z accelerometer) causes no start-up transient. Feeding a
    record in chunks gives the same output as feeding it at once.

    Parameters
    ----------
    name : str
        ISO 8041-1 weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk").
    fs : float
        Sampling rate (Hz), at least `minimum_rate` of the design.
    variant : str, default "iso8041"
        Parameter set (`parameters`).
    design : str, default "matched"
        Analog-to-digital design (`digital_sos`).

    Raises
    ------
    InputError
        An unknown weighting, variant or design, or a rate below the design's minimum.

    Examples
    --------
    Chunks give what the whole record gives, and a constant (gravity) passes through Wk
    without a start-up transient (its gain at 0 Hz is 0):

    >>> import numpy as np
    >>> from railride.constants import G
    >>> t = np.arange(4000) / 400.0
    >>> a = G + np.sin(2 * np.pi * 5.0 * t)
    >>> whole = WeightingFilter("Wk", 400.0).process(a)
    >>> chunked = WeightingFilter("Wk", 400.0)
    >>> parts = np.concatenate([chunked.process(a[:1234]), chunked.process(a[1234:])])
    >>> bool(np.allclose(parts, whole, rtol=0, atol=1e-12)), bool(abs(whole[0]) < 1e-9)
    (True, True)
    """

    def __init__(self, name: str, fs: float, variant: str = "iso8041", design: str = "matched"):
        self.name = canonical_name(name)
        self.variant = variant
        self.fs = float(fs)
        self.sos = digital_sos(self.name, self.fs, variant, design)
        self._zi: np.ndarray | None = None

    def process(self, x: npt.ArrayLike) -> np.ndarray:
        """Weight the next chunk of a record, carrying the filter state across chunks.

        Parameters
        ----------
        x : array_like, shape (n,)
            The next samples (any unit, e.g. m/s²); the first chunk sets the initial state
            to the steady state of its first sample.

        Returns
        -------
        ndarray, shape (n,)
            The weighted samples, in the unit of `x`.
        """
        x = np.asarray(x, dtype=float)
        if x.size == 0:
            return x.copy()
        if self._zi is None:
            self._zi = signal.sosfilt_zi(self.sos) * x[0]
        y, self._zi = signal.sosfilt(self.sos, x, zi=self._zi)
        return y


def apply_weighting(
    x: npt.ArrayLike,
    fs: float,
    name: str,
    variant: str = "iso8041",
    method: str = "iir",
    pad: bool = False,
) -> np.ndarray:
    """Weighted acceleration of a record.

    Parameters
    ----------
    x : array_like, shape (n,)
        Acceleration (m/s², or any unit: the output has it).
    fs : float
        Sampling rate (Hz), at least the "matched" design's `minimum_rate`.
    name : str
        Weighting ("Wb", "Wc", "Wd", "We", "Wf", "Wj" or "Wk"; any case).
    variant : str, default "iso8041"
        Parameter set (`parameters`).
    method : {"iir", "fft"}, default "iir"
        "iir": the causal digital filter (`WeightingFilter`), as used for streaming.
        "fft": multiplication by the exact analog response on the FFT grid — circular over
        the record (exact for a record holding whole periods), or zero-state linear with
        ``pad=True``.
    pad : bool, default False
        With "fft": zero-pad for the linear (not circular) response.

    Returns
    -------
    ndarray, shape (n,)
        The weighted record.

    Raises
    ------
    InputError
        A record that is not 1-D, an unknown method or weighting, a rate below the minimum.

    Examples
    --------
    A sine over whole periods, exactly weighted: its amplitude times |W(f)|.

    >>> import numpy as np
    >>> t = np.arange(2000) / 200.0
    >>> y = apply_weighting(np.sin(2 * np.pi * 4.0 * t), 200.0, "Wk", method="fft")
    >>> bool(np.isclose(np.abs(y).max(), weighting_factor("Wk", 4.0), rtol=1e-3))
    True
    """
    x = np.asarray(x, dtype=float)
    if x.ndim != 1:
        raise InputError(f"expected a 1-D record, got shape {x.shape}", key="x")
    if method == "iir":
        return WeightingFilter(name, fs, variant).process(x)
    if method != "fft":
        raise InputError(f"unknown method {method!r}; expected 'iir' or 'fft'", key="method")
    fs = _check_rate(name, fs, "matched")
    n = x.size
    nfft = scipy_fft.next_fast_len(2 * n) if pad else n
    freqs = np.fft.rfftfreq(nfft, 1.0 / fs)
    h = np.zeros(freqs.size, dtype=complex)
    h[1:] = analog_response(name, freqs[1:], variant)
    return np.fft.irfft(np.fft.rfft(x, nfft) * h, nfft)[:n]
