"""ISO 2631-1 evaluation quantities of weighted accelerations (comfort.md §3).

Pure functions in the style of scipy.signal: a 1-D weighted acceleration `a_w` in m/s² and
the sampling rate `fs` in Hz in; numbers (or arrays) out. Integrals are sums times 1/fs.
`weighted_rms` and `evaluate` take the unweighted acceleration and weight it first
(railride.comfort.weighting). The vibration total value, the comfort reactions and the
vomiting incidence are in `railride.comfort.iso2631_total`; this module gives their names too.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
from scipy import signal

from railride.comfort.iso2631_total import (
    COMFORT_REACTIONS,
    MULTIPLYING_FACTORS,
    VOMITING_KM,
    comfort_reaction,
    unverified_factors,
    vibration_total_value,
    vomiting_incidence,
)
from railride.comfort.weighting import apply_weighting
from railride.errors import InputError

__all__ = [
    "COMFORT_REACTIONS",
    "MULTIPLYING_FACTORS",
    "RUNNING_RMS_TAU",
    "VOMITING_KM",
    "comfort_reaction",
    "crest_factor",
    "evaluate",
    "msdv",
    "mtvv",
    "rms",
    "running_rms",
    "unverified_factors",
    "vdv",
    "vibration_total_value",
    "vomiting_incidence",
    "weighted_rms",
    "window_samples",
]

RUNNING_RMS_TAU = 1.0  # s, ISO 2631-1 integration time for the running rms [V: phonometry]


def _record(a_w: npt.ArrayLike, name: str = "a_w") -> np.ndarray:
    a = np.asarray(a_w, dtype=float)
    if a.ndim != 1 or a.size == 0:
        raise InputError(f"expected a non-empty 1-D record, got shape {a.shape}", key=name)
    if not np.all(np.isfinite(a)):
        raise InputError(
            f"record contains NaN or infinite values at sample "
            f"{int(np.flatnonzero(~np.isfinite(a))[0])}",
            key=name,
        )
    return a


def _rate(fs: float) -> float:
    fs = float(fs)
    if not math.isfinite(fs) or fs <= 0.0:
        raise InputError(f"sampling rate must be a positive number of Hz, got {fs}", key="fs")
    return fs


def rms(a_w: npt.ArrayLike) -> float:
    """Overall rms of a weighted acceleration.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        Weighted acceleration (m/s²).

    Returns
    -------
    float
        rms (m/s²).

    Raises
    ------
    InputError
        A record that is not 1-D and non-empty, or holds NaN or infinite values; a
        sampling rate that is not a positive number.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6.1 (the basic evaluation method, the
    rms).

    Examples
    --------
    A sine of amplitude A over whole periods: rms = A/√2.

    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a_w = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz
    >>> bool(np.isclose(rms(a_w), 0.1 / np.sqrt(2)))
    True
    """
    a = _record(a_w)
    return float(np.sqrt(np.mean(a * a)))


def window_samples(duration: float, fs: float) -> int:
    """Number of samples in a duration, at least 1.

    Parameters
    ----------
    duration : float
        Duration (s).
    fs : float
        Sampling rate (Hz), > 0.

    Returns
    -------
    int
        round(duration·fs), at least 1.

    Raises
    ------
    InputError
        A sampling rate that is not a positive number.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6.3 (the windows of the running rms).

    Examples
    --------
    >>> window_samples(1.0, 200.0), window_samples(0.001, 200.0)
    (200, 1)
    """
    return max(1, int(round(duration * _rate(fs))))


def running_rms(
    a_w: npt.ArrayLike, fs: float, tau: float = RUNNING_RMS_TAU, kind: str = "linear"
) -> np.ndarray:
    """Running rms (ISO 2631-1 §6.3.1), one value per sample.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        Weighted acceleration (m/s²).
    fs : float
        Sampling rate (Hz).
    tau : float, default 1.0
        Integration time τ (s).
    kind : {"linear", "exponential"}, default "linear"
        "linear": rms over the trailing τ seconds; only full windows are returned, so the
        output has n − M + 1 values (M = round(τ·fs)), the first ending at sample M − 1.
        "exponential": one-pole smoother of a_w², y[n] = (1−α)y[n−1] + α a_w[n]², with
        α = 1 − exp(−1/(τ·fs)), starting from rest; n values.

    Returns
    -------
    ndarray
        The running rms (m/s²).

    Raises
    ------
    InputError
        A record that is not 1-D and non-empty, or holds NaN or infinite values; a
        sampling rate that is not a positive number.
        A record shorter than the linear window, or an unknown ``kind``.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6.3.1 (the running rms method).

    Examples
    --------
    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a_w = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz
    >>> r = running_rms(a_w, fs)  # 1 s windows hold two whole periods
    >>> r.shape, bool(np.allclose(r, 0.1 / np.sqrt(2)))
    ((1801,), True)
    """
    a = _record(a_w)
    fs = _rate(fs)
    if kind == "linear":
        m = window_samples(tau, fs)
        if a.size < m:
            raise InputError(
                f"record of {a.size} samples is shorter than the running-rms window "
                f"of {m} samples ({tau} s)",
                key="a_w",
            )
        c = np.concatenate(([0.0], np.cumsum(a * a)))
        return np.sqrt(np.maximum(c[m:] - c[:-m], 0.0) / m)
    if kind == "exponential":
        alpha = 1.0 - math.exp(-1.0 / (tau * fs))
        return np.sqrt(signal.lfilter([alpha], [1.0, alpha - 1.0], a * a))
    raise InputError(
        f"unknown running-rms kind {kind!r}; expected 'linear' or 'exponential'", key="kind"
    )


def mtvv(
    a_w: npt.ArrayLike, fs: float, tau: float = RUNNING_RMS_TAU, kind: str = "linear"
) -> float:
    """Maximum transient vibration value: the maximum of the running rms.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        Weighted acceleration (m/s²).
    fs : float
        Sampling rate (Hz).
    tau : float, default 1.0
        Integration time (s).
    kind : {"linear", "exponential"}, default "linear"
        As in `running_rms`.

    Returns
    -------
    float
        MTVV (m/s²).

    Raises
    ------
    InputError
        A record that is not 1-D and non-empty, or holds NaN or infinite values; a
        sampling rate that is not a positive number.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6.3.1 (MTVV).

    Examples
    --------
    One 0.5 m/s² sample in a quiet 10 s record, 1 s linear window: √(0.5²/200).

    >>> import numpy as np
    >>> a_w = np.zeros(2000)
    >>> a_w[1000] = 0.5
    >>> bool(np.isclose(mtvv(a_w, 200.0), np.sqrt(0.25 / 200)))
    True
    """
    return float(np.max(running_rms(a_w, fs, tau, kind)))


def vdv(a_w: npt.ArrayLike, fs: float) -> float:
    """Vibration dose value (∫ a_w⁴ dt)^¼.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        Weighted acceleration (m/s²).
    fs : float
        Sampling rate (Hz).

    Returns
    -------
    float
        VDV (m/s^1.75).

    Raises
    ------
    InputError
        A record that is not 1-D and non-empty, or holds NaN or infinite values; a
        sampling rate that is not a positive number.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6.3.2 (the fourth power vibration
    dose method).

    Examples
    --------
    A sine of amplitude A over T seconds: VDV = A·(3T/8)^¼.

    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a_w = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz
    >>> bool(np.isclose(vdv(a_w, fs), 0.1 * (3 * 10.0 / 8) ** 0.25))
    True
    """
    a = _record(a_w)
    return float((np.sum(a**4) / _rate(fs)) ** 0.25)


def crest_factor(a_w: npt.ArrayLike) -> float:
    """Crest factor max|a_w| / rms(a_w); the rms method suits values up to 9.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        Weighted acceleration (m/s²).

    Returns
    -------
    float
        The crest factor (dimensionless).

    Raises
    ------
    InputError
        A record that is not 1-D and non-empty, or holds NaN or infinite values; a
        sampling rate that is not a positive number.
        A record of zeros.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6.2.1 (the crest factor).

    Examples
    --------
    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(2000) / fs  # 10 s
    >>> a_w = 0.1 * np.sin(2 * np.pi * 2.0 * t)  # 0.1 m/s² at 2 Hz
    >>> bool(np.isclose(crest_factor(a_w), np.sqrt(2)))
    True
    """
    a = _record(a_w)
    r = rms(a)
    if r == 0.0:
        raise InputError("crest factor is undefined for a record of zeros", key="a_w")
    return float(np.max(np.abs(a)) / r)


def msdv(a_wf: npt.ArrayLike, fs: float) -> float:
    """Motion sickness dose value (∫ a_wf² dt)^½.

    Parameters
    ----------
    a_wf : array_like, shape (n,)
        Wf-weighted vertical acceleration (m/s²).
    fs : float
        Sampling rate (Hz).

    Returns
    -------
    float
        MSDV_z (m/s^1.5).

    Raises
    ------
    InputError
        A record that is not 1-D and non-empty, or holds NaN or infinite values; a
        sampling rate that is not a positive number.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements (motion sickness dose value).

    Examples
    --------
    0.1 m/s² held for 100 s: 0.1·√100 = 1 m/s^1.5.

    >>> import numpy as np
    >>> round(msdv(np.full(1000, 0.1), 10.0), 12)
    1.0
    """
    a = _record(a_wf, "a_wf")
    return float(np.sqrt(np.sum(a * a) / _rate(fs)))


def weighted_rms(
    a: npt.ArrayLike, fs: float, weighting: str, variant: str = "iso8041", method: str = "iir"
) -> float:
    """rms of an acceleration after a frequency weighting.

    Parameters
    ----------
    a : array_like, shape (n,)
        Unweighted acceleration (m/s²).
    fs : float
        Sampling rate (Hz).
    weighting : str
        ISO 8041-1 weighting ("Wb", "Wc", "Wd", "Wk", …; `railride.comfort.weighting`).
    variant : str, default "iso8041"
        Weighting parameter set.
    method : {"iir", "fft"}, default "iir"
        As in `apply_weighting`.

    Returns
    -------
    float
        a_w (m/s²).

    Raises
    ------
    InputError
        A record that is not 1-D and non-empty or holds NaN or infinite values, an unknown
        weighting, variant or method, or a rate below the weighting's minimum.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6 (the evaluation methods); ISO
    8041-1:2017, Human response to vibration — Measuring instrumentation — Part 1: General
    purpose vibration meters (the weightings).

    Examples
    --------
    A sine over whole periods, weighted exactly (fft): |W(f)|·A/√2.

    >>> import numpy as np
    >>> from railride.comfort.weighting import weighting_factor
    >>> t = np.arange(2000) / 200.0
    >>> a_w = weighted_rms(np.sin(2 * np.pi * 4.0 * t), 200.0, "Wk", method="fft")
    >>> bool(np.isclose(a_w, weighting_factor("Wk", 4.0) / np.sqrt(2)))
    True
    """
    return rms(apply_weighting(_record(a, "a"), fs, weighting, variant, method))


def evaluate(
    a: npt.ArrayLike,
    fs: float,
    weighting: str,
    variant: str = "iso8041",
    method: str = "iir",
    tau: float = RUNNING_RMS_TAU,
) -> dict[str, float | None]:
    """All ISO 2631-1 quantities of one unweighted acceleration record.

    Parameters
    ----------
    a : array_like, shape (n,)
        Unweighted acceleration (m/s²).
    fs : float
        Sampling rate (Hz).
    weighting : str
        ISO 8041-1 weighting ("Wb", "Wd", "Wk", …).
    variant : str, default "iso8041"
        Parameter set.
    method : {"iir", "fft"}, default "iir"
        As in `apply_weighting`.
    tau : float, default 1.0
        Running-rms integration time (s).

    Returns
    -------
    dict
        "a_w" (m/s²), "mtvv_linear" and "mtvv_exponential" (m/s²), "vdv" (m/s^1.75),
        "peak" (m/s²) and "crest_factor" (None for a record of zeros).

    Raises
    ------
    InputError
        A bad record or rate, an unknown weighting or method.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements, §6 (the evaluation methods); ISO
    8041-1:2017, Human response to vibration — Measuring instrumentation — Part 1: General
    purpose vibration meters (the weightings).

    Examples
    --------
    >>> import numpy as np
    >>> t = np.arange(2000) / 200.0
    >>> result = evaluate(np.sin(2 * np.pi * 4.0 * t), 200.0, "Wk", method="fft")
    >>> sorted(result)
    ['a_w', 'crest_factor', 'mtvv_exponential', 'mtvv_linear', 'peak', 'vdv']
    >>> bool(np.isclose(result["crest_factor"], np.sqrt(2), rtol=1e-3))  # a sine's
    True
    """
    a_w = apply_weighting(_record(a, "a"), fs, weighting, variant, method)
    r = rms(a_w)
    return {
        "a_w": r,
        "mtvv_linear": mtvv(a_w, fs, tau, "linear"),
        "mtvv_exponential": mtvv(a_w, fs, tau, "exponential"),
        "vdv": vdv(a_w, fs),
        "peak": float(np.max(np.abs(a_w))),
        "crest_factor": float(np.max(np.abs(a_w)) / r) if r > 0.0 else None,
    }
