"""What every EN 12299 index shares: its result (`ComfortIndex`), the unverified points of
the methods (`UNVERIFIED`), the comfort scale, and the checks of records and durations.

The indices themselves are in `railride.comfort.en12299` (Cc, N_MV, N_VA, N_VD) and
`railride.comfort.en12299_transitions` (P_CT, P_DE); `en12299` gives every name of the
three modules.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt

from railride.errors import InputError

ZONE_BLOCKS = 60  # 5 s values per evaluation zone (5 min) [R]

UNVERIFIED: dict[str, str] = {
    "cc_step": "Cc reported every 1 s (EN 12299 practice, recalled)",
    "zone": "N zone of 5 min = 60 consecutive 5 s rms values",
    "percentile": "95th/50th percentile by linear interpolation between order statistics",
    "n_va": "N_VA coefficients 4, 2, 4 (complete method, seated)",
    "n_vd": "N_VD coefficients 3, 16, 4, 1, 5 (complete method, standing)",
    "scale": "comfort scale N < 1 very comfortable … N >= 5 very uncomfortable",
    "p_ct": "P_CT constants A, B, C, D, E (standing B recalled as 20.34 and as 20.64)",
    "p_ct_procedure": "P_CT filters and window: 0.3 Hz low-pass of y'' and roll velocity "
    "(2nd-order Butterworth, order not recalled), jerk from y'' 1 s apart, "
    "maxima from 1 s before the transition to 1.6 s after it",
    "p_de": "P_DE constants a, b, c (standing only)",
}

# Comfort scale for N: (upper bound, rating) [R: comfort.md §4.6]
COMFORT_SCALE: tuple[tuple[float, str], ...] = (
    (1.0, "very comfortable"),
    (2.0, "comfortable"),
    (4.0, "medium"),
    (5.0, "uncomfortable"),
    (math.inf, "very uncomfortable"),
)


@dataclass
class ComfortIndex:
    """One EN 12299 index: its value(s) per evaluation zone and how it was made.

    Attributes
    ----------
    name : str
        "N_MV", "N_VA", "N_VD", "P_CT …", "P_DE …".
    values : list of float
        One value per evaluation zone.
    percentiles : dict of str to list of float
        The percentiles it was made from, per zone (m/s²).
    zone_blocks : int or None
        5 s blocks per zone (None: the whole record).
    blocks_unused : int
        Blocks after the last complete zone.
    unverified : list of str
        Recalled, unverified points of the method, to report beside the value.
    """

    name: str
    values: list[float]
    percentiles: dict[str, list[float]] = field(default_factory=dict)
    zone_blocks: int | None = None
    blocks_unused: int = 0
    unverified: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable form.

        Returns
        -------
        dict
            The attributes by name.

        Examples
        --------
        >>> ComfortIndex("N_MV", [1.8]).to_dict()["values"]
        [1.8]
        """
        return asdict(self)


RECORD_EXPECTED = "expected a non-empty 1-D record of finite values"


def record_array(a_w: npt.ArrayLike, name: str) -> np.ndarray:
    """A record as a non-empty 1-D float array, its values not yet checked.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        The record (any unit).
    name : str
        Its name in the error (the ``key``).

    Returns
    -------
    ndarray, shape (n,)
        The record as float64 (not copied when it already is).

    Raises
    ------
    InputError
        A record that is not 1-D or is empty.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (the records, 5 s values and evaluation zones its methods take).

    Examples
    --------
    >>> record_array([1, 2], "a_w").dtype
    dtype('float64')
    """
    a = np.asarray(a_w, dtype=float)
    if a.ndim != 1 or a.size == 0:
        raise InputError(RECORD_EXPECTED, key=name)
    return a


def finite_record(a_w: npt.ArrayLike, name: str) -> np.ndarray:
    """A record as a non-empty 1-D float array of finite values.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        The record (any unit).
    name : str
        Its name in the error (the ``key``).

    Returns
    -------
    ndarray, shape (n,)
        The record as float64.

    Raises
    ------
    InputError
        A record that is not 1-D, is empty or holds NaN or infinite values.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (the records, 5 s values and evaluation zones its methods take).

    Examples
    --------
    >>> finite_record([0.0, float("nan")], "a_w")
    Traceback (most recent call last):
    ...
    railride.errors.InputError: a_w: expected a non-empty 1-D record of finite values
    """
    a = record_array(a_w, name)
    if not np.all(np.isfinite(a)):
        raise InputError(RECORD_EXPECTED, key=name)
    return a


def duration_samples(duration: float, fs: float, what: str) -> int:
    """Samples in a duration, round(duration·fs), refused when fewer than one.

    Parameters
    ----------
    duration : float
        Duration (s).
    fs : float
        Sampling rate (Hz), > 0.
    what : str
        What the duration is ("block", "window", …): the ``key`` of an error.

    Returns
    -------
    int
        The number of samples, ≥ 1.

    Raises
    ------
    InputError
        A rate that is not a positive number, or a duration shorter than one sample.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (the records, 5 s values and evaluation zones its methods take).

    Examples
    --------
    >>> duration_samples(5.0, 200.0, "block")
    1000
    """
    fs = float(fs)
    if not math.isfinite(fs) or fs <= 0.0:
        raise InputError(f"sampling rate must be a positive number of Hz, got {fs}", key="fs")
    n = int(round(duration * fs))
    if n < 1:
        raise InputError(f"{what} of {duration} s is shorter than one sample at {fs} Hz", key=what)
    return n


def zones(
    rms_values: dict[str, npt.ArrayLike], zone_blocks: int | None
) -> tuple[dict[str, np.ndarray], int]:
    """5 s rms sequences cut into evaluation zones, and the blocks left over.

    Parameters
    ----------
    rms_values : dict of str to array_like, shape (n_blocks,)
        Name → 5 s rms sequence (m/s²); all of one length.
    zone_blocks : int or None
        Blocks per zone; None: the whole record as one zone.

    Returns
    -------
    shaped : dict of str to ndarray, shape (n_zones, zone_blocks)
        Each sequence's complete zones, one a row.
    unused : int
        Blocks after the last complete zone.

    Raises
    ------
    InputError
        Sequences of different lengths, or fewer blocks than one zone.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (the records, 5 s values and evaluation zones its methods take).

    Examples
    --------
    >>> shaped, unused = zones({"x": [0.1] * 7}, 3)
    >>> shaped["x"].shape, unused
    ((2, 3), 1)
    """
    arrays = {k: np.asarray(v, float) for k, v in rms_values.items()}
    lengths = {len(v) for v in arrays.values()}
    if len(lengths) != 1:
        raise InputError(
            f"5 s rms sequences differ in length: { {k: len(v) for k, v in arrays.items()} }",
            key="rms",
        )
    n = lengths.pop()
    size = n if zone_blocks is None else int(zone_blocks)
    if size < 1 or n < size:
        raise InputError(
            f"{n} blocks of 5 s do not fill one evaluation zone of {size} blocks; "
            f"pass zone_blocks=None to use the whole record as one zone",
            key="zone_blocks",
        )
    zones = n // size
    shaped = {k: v[: zones * size].reshape(zones, size) for k, v in arrays.items()}
    return shaped, n - zones * size


def percentile(values: np.ndarray, q: float) -> np.ndarray:
    """The ``q``-th percentile of each zone, by linear interpolation [R].

    Parameters
    ----------
    values : ndarray, shape (n_zones, zone_blocks)
        5 s rms values (m/s²), one zone a row (`zones`).
    q : float
        Percentile, 0–100.

    Returns
    -------
    ndarray, shape (n_zones,)
        The percentile of each zone (m/s²).

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (the 95th and 50th percentiles; the interpolation recalled [R]).

    Examples
    --------
    >>> import numpy as np
    >>> percentile(np.arange(1.0, 61.0)[None, :], 95.0).round(2).tolist()  # 1 + 0.95·59
    [57.05]
    """
    return np.percentile(values, q, axis=1, method="linear")


def flags(*keys: str) -> list[str]:
    """The `UNVERIFIED` texts of ``keys``, for a result's ``unverified`` field.

    Parameters
    ----------
    *keys : str
        Keys of `UNVERIFIED`.

    Returns
    -------
    list of str
        The texts, in the order of ``keys``.

    Raises
    ------
    KeyError
        A key not in `UNVERIFIED` (a fault in the calling code, not in the input).

    Examples
    --------
    >>> flags("zone")
    ['N zone of 5 min = 60 consecutive 5 s rms values']
    """
    return [UNVERIFIED[k] for k in keys]


def comfort_scale(n: float) -> str:
    """Verbal rating of a comfort index N (unverified scale [R], comfort.md §4.6).

    Parameters
    ----------
    n : float
        N_MV, N_VA or N_VD, ≥ 0.

    Returns
    -------
    str
        The scale's wording.

    Raises
    ------
    InputError
        A negative or non-finite index.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation: the scale of the mean comfort indices (recalled, not checked in the text).

    Examples
    --------
    >>> comfort_scale(1.5)
    'comfortable'
    """
    n = float(n)
    if not math.isfinite(n) or n < 0.0:
        raise InputError(f"comfort index must be a non-negative number, got {n}", key="N")
    return next(label for upper, label in COMFORT_SCALE if n < upper)
