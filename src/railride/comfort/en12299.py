"""EN 12299 ride comfort indices (comfort.md §4): Cc, N_MV, N_VA, N_VD, and P_CT, P_DE.

Formulas are the EN 12299:2009 / ENV forms. Only the Cc and N_MV formulas are confirmed,
and only through public code (comfpy, PyRidy); every other constant is unverified, recalled
[R] and listed in the `unverified` field of each result (see `UNVERIFIED`).

Inputs are weighted accelerations a_w in m/s² (floor x, y: Wd; floor z: Wb; seat back x: Wc)
sampled at `fs` Hz, or the 5 s rms sequences made from them by `block_rms`; `floor_comfort`
and `mean_comfort` take the unweighted floor accelerations. The result type, the unverified
points and the comfort scale are in `railride.comfort.en12299_index`, P_CT and P_DE in
`railride.comfort.en12299_transitions`; this module gives their names too.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from railride.comfort.en12299_complete import n_va, n_vd
from railride.comfort.en12299_index import (
    COMFORT_SCALE,
    RECORD_EXPECTED,
    UNVERIFIED,
    ZONE_BLOCKS,
    ComfortIndex,
    comfort_scale,
    duration_samples,
    finite_record,
    flags,
    percentile,
    record_array,
    zones,
)
from railride.comfort.en12299_transitions import (
    P_CT_AFTER_S,
    P_CT_BEFORE_S,
    P_CT_CASE_NOTES,
    P_CT_CONSTANTS,
    P_CT_FILTER_HZ,
    P_CT_FILTER_ORDER,
    P_CT_JERK_SPAN_S,
    P_CT_MARGIN,
    P_CT_STANDING_B_ALTERNATIVE,
    P_DE_CONSTANTS,
    PERCENT_RANGE,
    TransitionInputs,
    p_ct,
    p_ct_signals,
    p_ct_transition,
    p_de,
)
from railride.comfort.weighting import apply_weighting
from railride.errors import InputError

__all__ = [
    "BLOCK_S",
    "CC_STEP_S",
    "COMFORT_SCALE",
    "RECORD_EXPECTED",
    "FLOOR_WEIGHTING",
    "P_CT_AFTER_S",
    "P_CT_BEFORE_S",
    "P_CT_CASE_NOTES",
    "P_CT_CONSTANTS",
    "P_CT_FILTER_HZ",
    "P_CT_FILTER_ORDER",
    "P_CT_JERK_SPAN_S",
    "P_CT_MARGIN",
    "P_CT_STANDING_B_ALTERNATIVE",
    "P_DE_CONSTANTS",
    "PERCENT_RANGE",
    "SEAT_BACK_WEIGHTING",
    "UNVERIFIED",
    "ZONE_BLOCKS",
    "ComfortIndex",
    "FloorComfort",
    "TransitionInputs",
    "block_rms",
    "comfort_scale",
    "continuous_comfort",
    "floor_comfort",
    "mean_comfort",
    "n_mv",
    "n_va",
    "n_vd",
    "p_ct",
    "p_ct_signals",
    "p_ct_transition",
    "p_de",
]

FLOOR_WEIGHTING = {"x": "Wd", "y": "Wd", "z": "Wb"}  # comfort.md §4.2 [V: comfpy, PyRidy]
SEAT_BACK_WEIGHTING = "Wc"
BLOCK_S = 5.0  # s, rms interval of Cc and N_MV [V: comfpy, PyRidy]
CC_STEP_S = 1.0  # s, reporting interval of Cc [R]


def block_rms(a_w: npt.ArrayLike, fs: float, block: float = BLOCK_S) -> np.ndarray:
    """rms of consecutive, non-overlapping blocks; complete blocks only.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        Weighted acceleration (m/s²).
    fs : float
        Sampling rate (Hz).
    block : float, default 5.0
        Block length (s).

    Returns
    -------
    ndarray, shape (n // round(block·fs),)
        rms of each block (m/s²).

    Raises
    ------
    InputError
        A record that is not finite, 1-D and non-empty, a bad rate, or one shorter than a
        block.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (5 s rms values of the mean comfort methods).

    Examples
    --------
    >>> import numpy as np
    >>> [round(float(v), 12) for v in block_rms(np.r_[np.full(500, 0.1), np.full(500, 0.3)], 100.0)]
    [0.1, 0.3]
    """
    a = finite_record(a_w, "a_w")
    m = duration_samples(block, fs, "block")
    n = a.size // m
    if n == 0:
        raise InputError(
            f"record of {a.size} samples is shorter than one {block} s block", key="a_w"
        )
    b = a[: n * m].reshape(n, m)
    return np.sqrt(np.einsum("ij,ij->i", b, b) / m)


def continuous_comfort(
    a_w: npt.ArrayLike, fs: float, window: float = BLOCK_S, step: float = CC_STEP_S
) -> tuple[np.ndarray, np.ndarray]:
    """Continuous comfort Cc(t): the trailing ``window`` s rms, every ``step`` s.

    Parameters
    ----------
    a_w : array_like, shape (n,)
        Weighted acceleration (m/s²).
    fs : float
        Sampling rate (Hz).
    window : float, default 5.0
        rms window (s).
    step : float, default 1.0
        Time between values (s).

    Returns
    -------
    t : ndarray
        End of each window (s), the first at t = window, measured from the first sample
        (t = 0 at sample 0, so a window ending at t holds samples up to t·fs − 1).
    cc : ndarray
        Cc (m/s²).

    Raises
    ------
    InputError
        A bad record or rate, or a record shorter than the window.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (continuous comfort Cc).

    Examples
    --------
    >>> import numpy as np
    >>> t, cc = continuous_comfort(np.full(2000, 0.2), 100.0)  # 20 s at 0.2 m/s²
    >>> t[:3].tolist(), bool(np.allclose(cc, 0.2)), t.size
    ([5.0, 6.0, 7.0], True, 16)
    """
    a = finite_record(a_w, "a_w")
    m = duration_samples(window, fs, "window")
    k = duration_samples(step, fs, "step")
    if a.size < m:
        raise InputError(
            f"record of {a.size} samples is shorter than the Cc window of {m} samples ({window} s)",
            key="a_w",
        )
    ends = np.arange(m, a.size + 1, k)
    if m % k == 0:  # a window of whole steps: sums of squares per step, then per window
        return ends / float(fs), _cc_of_steps(_step_sums(a, k), m, k, ends.size)
    c = np.concatenate(([0.0], np.cumsum(a * a)))
    cc = np.sqrt(np.maximum(c[ends] - c[ends - m], 0.0) / m)
    return ends / float(fs), cc


def _step_sums(a: np.ndarray, k: int) -> np.ndarray:
    """Sum of squares of each whole step of ``k`` samples."""
    steps = a[: (a.size // k) * k].reshape(-1, k)
    return np.einsum("ij,ij->i", steps, steps)


def _cc_of_steps(per_step: np.ndarray, m: int, k: int, count: int) -> np.ndarray:
    """Cc of the first ``count`` windows of ``m`` samples (whole steps) from the step sums."""
    sums = np.lib.stride_tricks.sliding_window_view(per_step, m // k).sum(axis=1)
    return np.sqrt(sums[:count] / m)


def n_mv(
    rms_x: npt.ArrayLike,
    rms_y: npt.ArrayLike,
    rms_z: npt.ArrayLike,
    zone_blocks: int | None = ZONE_BLOCKS,
) -> ComfortIndex:
    """Mean comfort, standard method: N_MV = 6·√(a_XP95² + a_YP95² + a_ZP95²) per zone.

    Parameters
    ----------
    rms_x, rms_y, rms_z : array_like, shape (n_blocks,)
        5 s rms sequences (m/s²) of the floor's x, y (Wd-weighted) and z (Wb-weighted)
        accelerations (`block_rms`).
    zone_blocks : int or None, default 60
        Blocks per evaluation zone (60: 5 min); None makes the whole record one zone.

    Returns
    -------
    ComfortIndex
        N_MV per zone, the a_P95 percentiles, the blocks left unused and the unverified
        points flagged.

    Raises
    ------
    InputError
        Sequences of different lengths, or fewer blocks than one zone.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (mean comfort, standard method N_MV).

    Examples
    --------
    Constant rms 0.1, 0.2, 0.2 m/s² for 5 min: 6·√(0.01 + 0.04 + 0.04) = 1.8.

    >>> import numpy as np
    >>> index = n_mv(np.full(60, 0.1), np.full(60, 0.2), np.full(60, 0.2))
    >>> [round(v, 12) for v in index.values], comfort_scale(index.values[0])
    ([1.8], 'comfortable')
    """
    shaped, unused = zones({"x": rms_x, "y": rms_y, "z": rms_z}, zone_blocks)
    p95 = {k: percentile(v, 95.0) for k, v in shaped.items()}
    values = 6.0 * np.sqrt(p95["x"] ** 2 + p95["y"] ** 2 + p95["z"] ** 2)
    notes = flags("percentile") + (flags("zone") if zone_blocks == ZONE_BLOCKS else [])
    return ComfortIndex(
        "N_MV",
        values.tolist(),
        {f"{k}P95": v.tolist() for k, v in p95.items()},
        zone_blocks,
        unused,
        notes,
    )


@dataclass
class FloorComfort:
    """The EN 12299 standard-method quantities of one floor record, x, y and z.

    Attributes
    ----------
    a_w : dict of str to float
        Axis → overall weighted rms (m/s²): x, y Wd; z Wb.
    cc_t : ndarray, shape (n_cc,)
        End of each Cc window (s), as in `continuous_comfort`.
    cc : dict of str to ndarray, shape (n_cc,)
        Axis → Cc (m/s²).
    blocks : dict of str to ndarray, shape (n_blocks,)
        Axis → 5 s rms sequence (m/s²), as in `block_rms`.
    n_mv : ComfortIndex
        N_MV of the three sequences (`n_mv`).
    """

    a_w: dict[str, float]
    cc_t: np.ndarray
    cc: dict[str, np.ndarray]
    blocks: dict[str, np.ndarray]
    n_mv: ComfortIndex


def floor_comfort(
    ax: npt.ArrayLike,
    ay: npt.ArrayLike,
    az: npt.ArrayLike,
    fs: float,
    variant: str = "iso8041",
    method: str = "iir",
    zone_blocks: int | None = ZONE_BLOCKS,
) -> FloorComfort:
    """a_w, Cc and N_MV of unweighted floor accelerations, each record weighted once.

    The numbers of `railride.comfort.weighting.apply_weighting`, then the rms,
    `continuous_comfort`, `block_rms` and `n_mv`, to rounding (tested to 1e-12). When the
    5 s window is whole 1 s steps (an integer rate) the squares are summed once per step,
    and a_w, Cc and the 5 s rms are all made from those sums.

    Parameters
    ----------
    ax, ay, az : array_like, shape (n,)
        Unweighted floor accelerations x, y, z (m/s²), one length, at least 5 s.
    fs : float
        Sampling rate (Hz), at least the weightings' minimum (127 Hz).
    variant : {"iso8041", "en12299-coded"}, default "iso8041"
        The Wb parameter set of z (x and y are Wd in both).
    method : {"iir", "fft"}, default "iir"
        As in `railride.comfort.weighting.apply_weighting`.
    zone_blocks : int or None, default 60
        5 s blocks per evaluation zone of N_MV; None: the whole record as one zone.

    Returns
    -------
    FloorComfort
        a_w per axis, Cc (times and values) per axis, the 5 s rms sequences and N_MV.

    Raises
    ------
    InputError
        Records of other lengths, not 1-D, empty, shorter than 5 s or holding NaN or
        infinite values (named by ``ax``, ``ay``, ``az``); a rate below the weightings'
        minimum; fewer blocks than one zone.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (continuous comfort, mean comfort standard method). ISO 8041-1:2017, Human
    response to vibration — Measuring instrumentation — Part 1: General purpose vibration
    meters (Wb, Wd).

    Examples
    --------
    Whole-period sines through the exact (FFT) weighting: a_w = |W(f)|·A/√2.

    >>> import numpy as np
    >>> from railride.comfort.weighting import weighting_factor
    >>> fs = 200.0
    >>> t = np.arange(int(300 * fs)) / fs  # 5 min
    >>> ax, ay, az = (a * np.sin(2 * np.pi * f * t) for a, f in ((0.2, 1.0), (0.3, 2.0), (0.4, 5.0)))
    >>> result = floor_comfort(ax, ay, az, fs, method="fft")
    >>> bool(np.isclose(result.a_w["z"], 0.4 * weighting_factor("Wb", 5.0) / np.sqrt(2)))
    True
    >>> result.cc_t.size, result.blocks["x"].size, round(result.n_mv.values[0], 4)
    (296, 60, 2.2467)
    """
    m = duration_samples(BLOCK_S, fs, "block")
    k = duration_samples(CC_STEP_S, fs, "step")
    records = {axis: record_array(a, f"a{axis}") for axis, a in (("x", ax), ("y", ay), ("z", az))}
    sizes = {f"a{axis}": x.size for axis, x in records.items()}
    if len(set(sizes.values())) != 1:
        raise InputError(f"the three records differ in length: {sizes}", key="a")
    a_w, cc, blocks = {}, {}, {}
    cc_t = np.zeros(0)
    for axis, x in records.items():
        if x.size < m:
            raise InputError(
                f"record of {x.size} samples is shorter than one {BLOCK_S} s block", key=f"a{axis}"
            )
        with np.errstate(invalid="ignore", over="ignore"):  # a non-finite record is refused
            weighted = apply_weighting(  # on its sum of squares, just below, without warnings
                x, fs, FLOOR_WEIGHTING[axis], variant if axis == "z" else "iso8041", method
            )
            total, cc_t, cc[axis], blocks[axis] = _standard_sums(weighted, fs, m, k, f"a{axis}")
        a_w[axis] = math.sqrt(total / x.size)
    return FloorComfort(
        a_w, cc_t, cc, blocks, n_mv(blocks["x"], blocks["y"], blocks["z"], zone_blocks)
    )


def _standard_sums(
    weighted: np.ndarray, fs: float, m: int, k: int, name: str
) -> tuple[float, np.ndarray, np.ndarray, np.ndarray]:
    """Sum of squares, Cc times and values, and 5 s rms of one weighted record.

    A NaN or infinite sample of the unweighted record makes every later weighted sample,
    and so the sum of squares, non-finite: the record is refused on that sum (one number)
    instead of on every sample.
    """
    per_step = _step_sums(weighted, k) if m % k == 0 else np.zeros(0)
    rest = weighted[per_step.size * k :]
    total = float(per_step.sum() + rest @ rest)
    if not math.isfinite(total):
        raise InputError(RECORD_EXPECTED, key=name)
    if m % k:  # windows that are not whole steps: from the samples
        t, cc = continuous_comfort(weighted, fs)
        return total, t, cc, block_rms(weighted, fs)
    ends = np.arange(m, weighted.size + 1, k)
    r = m // k
    blocks = np.sqrt(per_step[: (weighted.size // m) * r].reshape(-1, r).sum(axis=1) / m)
    return total, ends / float(fs), _cc_of_steps(per_step, m, k, ends.size), blocks


def mean_comfort(
    ax: npt.ArrayLike,
    ay: npt.ArrayLike,
    az: npt.ArrayLike,
    fs: float,
    variant: str = "iso8041",
    method: str = "iir",
    zone_blocks: int | None = ZONE_BLOCKS,
) -> ComfortIndex:
    """N_MV from unweighted floor accelerations: `floor_comfort`'s index, named by its Wb.

    Parameters
    ----------
    ax, ay, az : array_like, shape (n,)
        Unweighted floor accelerations x, y, z (m/s²), one length.
    fs : float
        Sampling rate (Hz), at least the weightings' minimum (127 Hz).
    variant : {"iso8041", "en12299-coded"}, default "iso8041"
        The Wb parameter set of z (x and y are Wd in both).
    method : {"iir", "fft"}, default "iir"
        As in `railride.comfort.weighting.apply_weighting`.
    zone_blocks : int or None, default 60
        5 s blocks per evaluation zone; None: the whole record as one zone.

    Returns
    -------
    ComfortIndex
        N_MV per zone, named "N_MV (Wb <variant>)".

    Raises
    ------
    InputError
        As `floor_comfort`.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (mean comfort, standard method). ISO 8041-1:2017, Human response to vibration —
    Measuring instrumentation — Part 1: General purpose vibration meters (Wb, Wd).

    Examples
    --------
    Three floor sines for 5 min, one zone:

    >>> import numpy as np
    >>> fs = 200.0
    >>> t = np.arange(int(300 * fs)) / fs
    >>> ax, ay, az = (a * np.sin(2 * np.pi * f * t) for a, f in ((0.2, 1.0), (0.3, 2.0), (0.4, 5.0)))
    >>> index = mean_comfort(ax, ay, az, fs)
    >>> index.name, round(index.values[0], 2), comfort_scale(index.values[0])
    ('N_MV (Wb iso8041)', 2.25, 'medium')
    """
    result = floor_comfort(ax, ay, az, fs, variant, method, zone_blocks).n_mv
    result.name = f"N_MV (Wb {variant})"
    return result
