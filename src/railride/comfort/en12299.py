"""EN 12299 ride comfort indices (comfort.md §4): Cc, N_MV, N_VA, N_VD, P_CT, P_DE.

Formulas are the EN 12299:2009 / ENV forms. Only the Cc and N_MV formulas are confirmed,
and only through public code (comfpy, PyRidy); every other constant is unverified, recalled
[R] and listed in the `unverified` field of each result (see `UNVERIFIED`).

Inputs are weighted accelerations a_w in m/s² (floor x, y: Wd; floor z: Wb; seat back x: Wc)
sampled at `fs` Hz, or the 5 s rms sequences made from them by `block_rms`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field

import numpy as np
from scipy.signal import butter, sosfilt, sosfilt_zi

from railride.comfort.weighting import apply_weighting
from railride.errors import InputError

FLOOR_WEIGHTING = {"x": "Wd", "y": "Wd", "z": "Wb"}  # comfort.md §4.2 [V: comfpy, PyRidy]
SEAT_BACK_WEIGHTING = "Wc"
BLOCK_S = 5.0  # s, rms interval of Cc and N_MV [V: comfpy, PyRidy]
CC_STEP_S = 1.0  # s, reporting interval of Cc [R]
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

# P_CT = max(A·ÿ + B·y⃛ − C, 0) + D·φ̇^E, ÿ in m/s², y⃛ in m/s³, φ̇ in °/s [R: comfort.md §4.7]
# The P_CT and P_DE constants, filters and windows below stay [R]: a search of public pages,
# code, docs and issues (2026-12-18) found no readable text that gives them. The public
# reports that use P_CT (Lauriks et al., VTI notat 56A-2003; Förstberg, VTI rapport 449A,
# 2000; Persson, KTH licentiate thesis 2008) were reachable only by their opening pages, and
# the one public EN 12299 implementation (comfpy) lists P_CT and P_DE as not done.
P_CT_CONSTANTS = {
    "standing": {"A": 28.54, "B": 20.34, "C": 11.1, "D": 0.185, "E": 2.283},
    "seated": {"A": 8.97, "B": 9.68, "C": 5.9, "D": 0.120, "E": 1.626},
}
P_CT_STANDING_B_ALTERNATIVE = 20.64  # the other recalled value [X]
# P_DE = a·ÿ_p + b·ÿ_m − c, standing [R, low confidence: comfort.md §4.8]
P_DE_CONSTANTS = {"standing": {"a": 16.62, "b": 27.01, "c": 37.0}}
# Comfort scale for N: (upper bound, rating) [R: comfort.md §4.6]
COMFORT_SCALE = (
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

    def to_dict(self) -> dict:
        """JSON-serialisable form."""
        return asdict(self)


RECORD_EXPECTED = "expected a non-empty 1-D record of finite values"


def _array(a_w, name: str) -> np.ndarray:
    """A non-empty 1-D float array, its values not yet checked."""
    a = np.asarray(a_w, dtype=float)
    if a.ndim != 1 or a.size == 0:
        raise InputError(RECORD_EXPECTED, key=name)
    return a


def _weighted(a_w, name: str) -> np.ndarray:
    a = _array(a_w, name)
    if not np.all(np.isfinite(a)):
        raise InputError(RECORD_EXPECTED, key=name)
    return a


def _samples(duration: float, fs: float, what: str) -> int:
    fs = float(fs)
    if not math.isfinite(fs) or fs <= 0.0:
        raise InputError(f"sampling rate must be a positive number of Hz, got {fs}", key="fs")
    n = int(round(duration * fs))
    if n < 1:
        raise InputError(f"{what} of {duration} s is shorter than one sample at {fs} Hz", key=what)
    return n


def block_rms(a_w, fs: float, block: float = BLOCK_S) -> np.ndarray:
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

    Examples
    --------
    >>> import numpy as np
    >>> [round(float(v), 12) for v in block_rms(np.r_[np.full(500, 0.1), np.full(500, 0.3)], 100.0)]
    [0.1, 0.3]
    """
    a = _weighted(a_w, "a_w")
    m = _samples(block, fs, "block")
    n = a.size // m
    if n == 0:
        raise InputError(
            f"record of {a.size} samples is shorter than one {block} s block", key="a_w"
        )
    b = a[: n * m].reshape(n, m)
    return np.sqrt(np.einsum("ij,ij->i", b, b) / m)


def continuous_comfort(
    a_w, fs: float, window: float = BLOCK_S, step: float = CC_STEP_S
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

    Examples
    --------
    >>> import numpy as np
    >>> t, cc = continuous_comfort(np.full(2000, 0.2), 100.0)  # 20 s at 0.2 m/s²
    >>> t[:3].tolist(), bool(np.allclose(cc, 0.2)), t.size
    ([5.0, 6.0, 7.0], True, 16)
    """
    a = _weighted(a_w, "a_w")
    m = _samples(window, fs, "window")
    k = _samples(step, fs, "step")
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


def _zones(rms_values: dict[str, np.ndarray], zone_blocks: int | None):
    lengths = {len(v) for v in rms_values.values()}
    if len(lengths) != 1:
        raise InputError(
            f"5 s rms sequences differ in length: { {k: len(v) for k, v in rms_values.items()} }",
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
    shaped = {
        k: np.asarray(v, float)[: zones * size].reshape(zones, size) for k, v in rms_values.items()
    }
    return shaped, n - zones * size


def _percentile(values: np.ndarray, q: float) -> np.ndarray:
    return np.percentile(values, q, axis=1, method="linear")


def _flags(*keys: str) -> list[str]:
    return [UNVERIFIED[k] for k in keys]


def n_mv(rms_x, rms_y, rms_z, zone_blocks: int | None = ZONE_BLOCKS) -> ComfortIndex:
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

    Examples
    --------
    Constant rms 0.1, 0.2, 0.2 m/s² for 5 min: 6·√(0.01 + 0.04 + 0.04) = 1.8.

    >>> import numpy as np
    >>> index = n_mv(np.full(60, 0.1), np.full(60, 0.2), np.full(60, 0.2))
    >>> [round(v, 12) for v in index.values], comfort_scale(index.values[0])
    ([1.8], 'comfortable')
    """
    shaped, unused = _zones({"x": rms_x, "y": rms_y, "z": rms_z}, zone_blocks)
    p95 = {k: _percentile(v, 95.0) for k, v in shaped.items()}
    values = 6.0 * np.sqrt(p95["x"] ** 2 + p95["y"] ** 2 + p95["z"] ** 2)
    flags = _flags("percentile") + (_flags("zone") if zone_blocks == ZONE_BLOCKS else [])
    return ComfortIndex(
        "N_MV",
        values.tolist(),
        {f"{k}P95": v.tolist() for k, v in p95.items()},
        zone_blocks,
        unused,
        flags,
    )


def mean_comfort(
    ax,
    ay,
    az,
    fs: float,
    variant: str = "iso8041",
    method: str = "iir",
    zone_blocks: int | None = ZONE_BLOCKS,
) -> ComfortIndex:
    """N_MV from unweighted floor accelerations x, y, z (m/s²) sampled at `fs` Hz.

    `variant` selects the Wb parameter set ("iso8041" default, or "en12299-coded").
    """
    result = floor_comfort(ax, ay, az, fs, variant, method, zone_blocks).n_mv
    result.name = f"N_MV (Wb {variant})"
    return result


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
    ax,
    ay,
    az,
    fs: float,
    variant: str = "iso8041",
    method: str = "iir",
    zone_blocks: int | None = ZONE_BLOCKS,
) -> FloorComfort:
    """a_w, Cc and N_MV of unweighted floor accelerations, each record weighted once.

    The same numbers as `apply_weighting`, then `continuous_comfort`, `block_rms` and
    `n_mv`, to rounding; when the 5 s window is whole 1 s steps (an integer rate) the
    squares are summed once per step, and a_w, Cc and the 5 s rms are all made from
    those sums.
    """
    m = _samples(BLOCK_S, fs, "block")
    k = _samples(CC_STEP_S, fs, "step")
    records = {axis: _array(a, f"a{axis}") for axis, a in (("x", ax), ("y", ay), ("z", az))}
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
    return FloorComfort(a_w, cc_t, cc, blocks, n_mv(*blocks.values(), zone_blocks=zone_blocks))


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


def n_va(z_floor, y_seat, z_seat, x_back, zone_blocks: int | None = ZONE_BLOCKS) -> ComfortIndex:
    """Complete method, seated: N_VA = 4·a_ZP95 + 2·√(a_YA95² + a_ZA95²) + 4·a_XD95 [R].

    Parameters
    ----------
    z_floor, y_seat, z_seat, x_back : array_like, shape (n_blocks,)
        5 s rms sequences (m/s²) of floor z (Wb), seat pan y (Wd) and z (Wb), seat back
        x (Wc).
    zone_blocks : int or None, default 60
        Blocks per evaluation zone; None: the whole record.

    Returns
    -------
    ComfortIndex
        N_VA per zone.

    Raises
    ------
    InputError
        Sequences of different lengths, or fewer blocks than one zone.

    Examples
    --------
    >>> import numpy as np
    >>> index = n_va(*(np.full(60, v) for v in (0.1, 0.3, 0.4, 0.05)))
    >>> round(index.values[0], 12)  # 4·0.1 + 2·0.5 + 4·0.05
    1.6
    """
    shaped, unused = _zones({"ZP": z_floor, "YA": y_seat, "ZA": z_seat, "XD": x_back}, zone_blocks)
    p = {k: _percentile(v, 95.0) for k, v in shaped.items()}
    values = 4.0 * p["ZP"] + 2.0 * np.sqrt(p["YA"] ** 2 + p["ZA"] ** 2) + 4.0 * p["XD"]
    return ComfortIndex(
        "N_VA",
        values.tolist(),
        {f"{k}95": v.tolist() for k, v in p.items()},
        zone_blocks,
        unused,
        _flags("n_va", "percentile", "zone"),
    )


def n_vd(x_floor, y_floor, z_floor, zone_blocks: int | None = ZONE_BLOCKS) -> ComfortIndex:
    """Complete method, standing: N_VD = 3·√(16·a_XP50² + 4·a_YP50² + a_ZP50²) + 5·a_YP95 [R].

    Parameters
    ----------
    x_floor, y_floor, z_floor : array_like, shape (n_blocks,)
        5 s rms sequences (m/s²) of floor x, y (Wd) and z (Wb).
    zone_blocks : int or None, default 60
        Blocks per evaluation zone; None: the whole record.

    Returns
    -------
    ComfortIndex
        N_VD per zone.

    Raises
    ------
    InputError
        Sequences of different lengths, or fewer blocks than one zone.

    Examples
    --------
    >>> import numpy as np
    >>> index = n_vd(np.full(60, 0.0), np.full(60, 0.1), np.full(60, 0.0))
    >>> round(index.values[0], 12)  # 3·√(4·0.01) + 5·0.1
    1.1
    """
    shaped, unused = _zones({"XP": x_floor, "YP": y_floor, "ZP": z_floor}, zone_blocks)
    p50 = {k: _percentile(v, 50.0) for k, v in shaped.items()}
    y95 = _percentile(shaped["YP"], 95.0)
    values = (
        3.0 * np.sqrt(16.0 * p50["XP"] ** 2 + 4.0 * p50["YP"] ** 2 + p50["ZP"] ** 2) + 5.0 * y95
    )
    pct = {f"{k}50": v.tolist() for k, v in p50.items()} | {"YP95": y95.tolist()}
    return ComfortIndex(
        "N_VD", values.tolist(), pct, zone_blocks, unused, _flags("n_vd", "percentile", "zone")
    )


def comfort_scale(n: float) -> str:
    """Verbal rating of a comfort index N (unverified scale [R]).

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

    Examples
    --------
    >>> comfort_scale(1.5)
    'comfortable'
    """
    n = float(n)
    if not math.isfinite(n) or n < 0.0:
        raise InputError(f"comfort index must be a non-negative number, got {n}", key="N")
    return next(label for upper, label in COMFORT_SCALE if n < upper)


# P_CT evaluation, the first of the two recalled forms of comfort.md §4.7 [R]: ÿ and φ̇
# low-passed at 0.3 Hz, the jerk the difference of the low-passed ÿ 1 s apart, all three
# maxima from 1 s before the transition's start to 1.6 s after its end.
P_CT_FILTER_HZ = 0.3  # Hz, low-pass of the lateral acceleration and roll velocity [R]
P_CT_FILTER_ORDER = 2  # Butterworth order of that low-pass, causal [R: not recalled; chosen]
P_CT_JERK_SPAN_S = 1.0  # s between the two accelerations whose difference is the jerk [R]
P_CT_BEFORE_S = 1.0  # s of the window before the transition's start [R]
P_CT_AFTER_S = 1.6  # s of the window after the transition's end [R]
P_CT_MARGIN = 100.0  # m of track a caller keeps around a transition: the filter's history
#                      and 1.6 s after its end up to 62 m/s (this package's choice)
PERCENT_RANGE = (0.0, 100.0)  # P_CT and P_DE are percentages of passengers
P_CT_CASE_NOTES = ("window cut", "formula gives")  # how the notes of one case begin


@dataclass(frozen=True)
class TransitionInputs:
    """The three maxima P_CT is made of: ÿ (m/s²), y⃛ (m/s³), φ̇ (°/s)."""

    acceleration: float
    jerk: float
    roll_velocity: float


def p_ct(
    lateral_acceleration: float,
    lateral_jerk: float,
    roll_velocity: float,
    posture: str = "standing",
    standing_b: float | None = None,
) -> ComfortIndex:
    """Comfort on curve transitions, % of passengers disturbed [R], from its three maxima.

    P_CT = max(A·ÿ + B·y⃛ − C, 0) + D·φ̇^E with ÿ the maximum lateral carbody acceleration
    (m/s²), y⃛ the maximum lateral jerk (m/s³) and φ̇ the maximum roll velocity (°/s) over
    the transition, made as `p_ct_transition` makes them. A value above 100 % is outside
    the index's range: it is reported as 100 and flagged with the formula's value.
    `standing_b` overrides the standing B (20.34 by default; 20.64 is the other recalled value).
    """
    if posture not in P_CT_CONSTANTS:
        raise InputError(
            f"unknown posture {posture!r}; expected one of {sorted(P_CT_CONSTANTS)}", key="posture"
        )
    c = dict(P_CT_CONSTANTS[posture])
    if standing_b is not None:
        if posture != "standing":
            raise InputError("standing_b applies to posture 'standing' only", key="standing_b")
        c["B"] = float(standing_b)
    inputs = (lateral_acceleration, lateral_jerk, roll_velocity)
    if any(not math.isfinite(float(v)) or float(v) < 0.0 for v in inputs):
        raise InputError(
            f"P_CT inputs are maxima of magnitudes and must be >= 0, got {inputs}", key="p_ct"
        )
    value = (
        max(c["A"] * lateral_acceleration + c["B"] * lateral_jerk - c["C"], 0.0)
        + c["D"] * float(roll_velocity) ** c["E"]
    )
    return _percentage(
        f"P_CT ({posture})", value, _flags("p_ct", "p_ct_procedure") + [f"constants used: {c}"]
    )


def p_ct_signals(lateral_acceleration, roll_velocity, fs: float):
    """(ÿ, y⃛, φ̇) for P_CT from records sampled at ``fs`` Hz: the lateral acceleration
    (m/s²) and roll velocity (any unit) low-passed by a causal Butterworth of order
    `P_CT_FILTER_ORDER` at `P_CT_FILTER_HZ` (started at rest on the first sample), and the
    jerk (m/s³) = (ÿ(t) − ÿ(t − 1 s))/1 s (zero for the first second)."""
    fs = float(fs)
    lag = _samples(P_CT_JERK_SPAN_S, fs, "jerk span")
    if fs <= 2 * P_CT_FILTER_HZ:
        raise InputError(
            f"sampling rate of {fs} Hz is too low for the {P_CT_FILTER_HZ} Hz low-pass of "
            f"P_CT (above {2 * P_CT_FILTER_HZ:g} Hz needed)",
            key="fs",
        )
    sos = butter(P_CT_FILTER_ORDER, P_CT_FILTER_HZ, fs=fs, output="sos")
    a, r = (
        _weighted(x, name)
        for x, name in (
            (lateral_acceleration, "lateral_acceleration"),
            (roll_velocity, "roll_velocity"),
        )
    )
    a_f, r_f = (sosfilt(sos, x, zi=sosfilt_zi(sos) * x[0])[0] for x in (a, r))
    jerk = np.zeros_like(a_f)
    jerk[lag:] = (a_f[lag:] - a_f[:-lag]) / (lag / fs)
    return a_f, jerk, r_f


def p_ct_transition(
    lateral_acceleration,
    roll_velocity_deg_s,
    fs: float,
    start_s: float,
    end_s: float,
    posture: str = "standing",
    standing_b: float | None = None,
) -> tuple[ComfortIndex, TransitionInputs]:
    """P_CT of one transition from whole records (sample 0 at t = 0, ``fs`` Hz): lateral
    carbody floor acceleration (m/s²) and roll velocity (°/s); the transition runs from
    ``start_s`` to ``end_s`` (s). Maxima of |`p_ct_signals`| from `P_CT_BEFORE_S` before
    the start to `P_CT_AFTER_S` after the end; a window the record does not cover is cut
    to it and flagged. Returns the index and its three inputs."""
    a_f, jerk, r_f = p_ct_signals(lateral_acceleration, roll_velocity_deg_s, fs)
    first, last = (start_s - P_CT_BEFORE_S) * fs, (end_s + P_CT_AFTER_S) * fs
    lo, hi = max(int(math.ceil(first)), 0), min(int(math.floor(last)), a_f.size - 1)
    if hi < lo:
        raise InputError(
            f"the P_CT window {first / fs:.3f}–{last / fs:.3f} s lies outside the "
            f"record of {a_f.size / fs:.3f} s",
            key="p_ct",
        )
    maxima = TransitionInputs(*(float(np.abs(x[lo : hi + 1]).max()) for x in (a_f, jerk, r_f)))
    result = p_ct(maxima.acceleration, maxima.jerk, maxima.roll_velocity, posture, standing_b)
    if first < 0 or last > a_f.size - 1:
        result.unverified.append(
            f"{P_CT_CASE_NOTES[0]} to the record: {lo / fs:.3f}–{hi / fs:.3f} s "
            f"instead of {first / fs:.3f}–{last / fs:.3f} s"
        )
    return result, maxima


def _percentage(name: str, value: float, flags: list[str]) -> ComfortIndex:
    """A P_CT or P_DE value limited to `PERCENT_RANGE`, a flag saying so when it was cut."""
    low, high = PERCENT_RANGE
    kept = min(max(value, low), high)
    if kept != value:
        flags = flags + [
            f"{P_CT_CASE_NOTES[1]} {value:.4g} %, outside {low:g}–{high:g} %: "
            f"reported as {kept:g} %"
        ]
    return ComfortIndex(name, [float(kept)], {}, None, 0, flags)


def p_de(peak_to_peak: float, mean_max: float, posture: str = "standing") -> ComfortIndex:
    """Comfort on discrete events, % [R, low confidence]: P_DE = a·ÿ_p + b·ÿ_m − c, limited
    to 0–100 % (flagged when the formula leaves that range).

    Parameters
    ----------
    peak_to_peak : float
        ÿ_p, peak-to-peak lateral acceleration in a window of about 2 s (m/s²), ≥ 0.
    mean_max : float
        ÿ_m, maximum |mean lateral acceleration| (m/s²), ≥ 0.
    posture : str, default "standing"
        Only the standing constants are known.

    Returns
    -------
    ComfortIndex
        P_DE (%), its constants flagged unverified.

    Raises
    ------
    InputError
        Another posture, or negative or non-finite inputs.
    """
    if posture not in P_DE_CONSTANTS:
        raise InputError(
            f"P_DE constants are known for {sorted(P_DE_CONSTANTS)} only, not {posture!r}",
            key="posture",
        )
    inputs = (peak_to_peak, mean_max)
    if any(not math.isfinite(float(v)) or float(v) < 0.0 for v in inputs):
        raise InputError(f"P_DE inputs are magnitudes and must be >= 0, got {inputs}", key="p_de")
    c = P_DE_CONSTANTS[posture]
    value = c["a"] * float(peak_to_peak) + c["b"] * float(mean_max) - c["c"]
    return _percentage(f"P_DE ({posture})", value, _flags("p_de"))
