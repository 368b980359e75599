"""Ride-comfort report of weighted channels: one JSON-serialisable dict for runs and recordings.

`comfort_report` evaluates accelerations held in memory (for `railride run`). `StreamingChannel`
accumulates the same quantities chunk by chunk (railride.comfort.recording), its filters and
running windows carrying their state, so both paths give the same numbers. `report["unverified"]`
lists every unverified constant that entered a report.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import signal

from railride.comfort import en12299, iso2631
from railride.comfort.en12299_index import duration_samples
from railride.comfort.weighting import WeightingFilter, apply_weighting, canonical_name
from railride.errors import InputError

AXES = ("x", "y", "z")


def _axis_weighting(axis: str, weightings: dict[str, str] | None, name: str) -> str:
    if weightings and name in weightings:
        return canonical_name(weightings[name])
    return en12299.FLOOR_WEIGHTING[axis]


@dataclass
class ChannelStats:
    """Sums and maxima of one weighted channel, filled in one go or chunk by chunk.

    Attributes
    ----------
    axis : {"x", "y", "z"}
        Floor axis.
    weighting : str
        ISO 8041-1 weighting of the channel ("Wd", "Wb", …).
    n : int
        Samples so far.
    sum2, sum4 : float
        Σ a_w² ((m/s²)²) and Σ a_w⁴ ((m/s²)⁴).
    peak : float
        max |a_w| (m/s²).
    mtvv_lin, mtvv_exp : float
        Maximum of the linear and the exponential 1 s running rms (m/s²).
    msdv_sum2 : float
        Σ a_wf² of the Wf-weighted channel ((m/s²)², z only).
    cc_t, cc : list of float
        Cc window end times (s) and values (m/s²).
    blocks : list of float
        5 s rms values (m/s²).
    """

    axis: str
    weighting: str
    n: int = 0
    sum2: float = 0.0
    sum4: float = 0.0
    peak: float = 0.0
    mtvv_lin: float = 0.0
    mtvv_exp: float = 0.0
    msdv_sum2: float = 0.0
    cc_t: list[float] = field(default_factory=list)
    cc: list[float] = field(default_factory=list)
    blocks: list[float] = field(default_factory=list)


def _summary(st: ChannelStats, fs: float, variant: str) -> dict[str, Any]:
    a_w = math.sqrt(st.sum2 / st.n)
    out: dict[str, Any] = {
        "axis": st.axis,
        "weighting": st.weighting,
        "variant": variant if st.weighting == "Wb" else "iso8041",
        "samples": st.n,
        "duration_s": st.n / fs,
        "a_w": a_w,
        "mtvv_exponential": st.mtvv_exp,
        "mtvv_linear": (
            st.mtvv_lin if st.n >= iso2631.window_samples(iso2631.RUNNING_RMS_TAU, fs) else None
        ),
        "vdv": (st.sum4 / fs) ** 0.25,
        "peak": st.peak,
        "crest_factor": st.peak / a_w if a_w > 0 else None,
        "cc_max": float(np.max(st.cc)) if st.cc else None,
        "cc_p95": float(np.percentile(st.cc, 95)) if st.cc else None,
        "blocks_5s": len(st.blocks),
    }
    if st.axis == "z":
        out["msdv_z"] = math.sqrt(st.msdv_sum2 / fs)
        out["vomiting_incidence_percent"] = iso2631.vomiting_incidence(out["msdv_z"])
    return out


def assemble(
    stats: dict[str, ChannelStats], fs: float, variant: str, zone_blocks: int | None
) -> dict[str, Any]:
    """The report of filled channel statistics: per channel, and across the axes.

    Parameters
    ----------
    stats : dict of str to ChannelStats
        Channel name → its sums and maxima (`comfort_report`, `StreamingChannel`).
    fs : float
        Sampling rate (Hz).
    variant : str
        Wb parameter set used ("iso8041" or "en12299-coded").
    zone_blocks : int or None
        5 s blocks per N_MV zone; a record shorter than one zone is one zone.

    Returns
    -------
    dict
        "fs", "channels" (per channel: a_w, MTVV, VDV, peak, crest factor, Cc max and
        95th percentile, blocks; for z MSDV and vomiting incidence), "conventions",
        "vibration_total_value" (one channel per axis at most), "n_mv" (or the reason it
        is absent) and "unverified".

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements (a_w, MTVV, VDV, crest factor, MSDV,
    vibration total value). EN 12299:2009, Railway applications — Ride comfort for passengers
    — Measurement and evaluation (Cc, N_MV). ISO 8041-1:2017, Human response to vibration —
    Measuring instrumentation — Part 1: General purpose vibration meters (the weightings).

    Examples
    --------
    >>> st = ChannelStats("z", "Wb", n=200, sum2=200 * 0.01, sum4=200 * 1e-4, peak=0.15)
    >>> report = assemble({"floor_z": st}, 200.0, "iso8041", 60)
    >>> report["channels"]["floor_z"]["a_w"], report["n_mv"]["reason"]
    (0.1, 'needs exactly one channel on each of x, y, z')
    """
    channels = {name: _summary(st, fs, variant) for name, st in stats.items()}
    unverified = [en12299.UNVERIFIED["cc_step"]]
    report: dict[str, Any] = {
        "fs": fs,
        "channels": channels,
        "conventions": {
            "weightings": "floor x, y: Wd; z: Wb (EN 12299, ISO 2631-4); override per channel",
            "wb_variant": variant,
            "running_rms_tau_s": iso2631.RUNNING_RMS_TAU,
            "cc_window_s": en12299.BLOCK_S,
            "cc_step_s": en12299.CC_STEP_S,
            "filter": "causal IIR (ISO 8041-1 matched design), steady state at the first sample",
        },
    }
    by_axis: dict[str, list[str]] = {a: [n for n, s in stats.items() if s.axis == a] for a in AXES}
    if any(by_axis[a] for a in AXES) and all(len(v) <= 1 for v in by_axis.values()):
        a_w = {a: channels[v[0]]["a_w"] for a, v in by_axis.items() if v}
        a_v = iso2631.vibration_total_value(a_w, "comfort-seat")
        report["vibration_total_value"] = {
            "a_v": a_v,
            "factors": "comfort-seat",
            "reaction": iso2631.comfort_reaction(a_v),
        }
        unverified += iso2631.unverified_factors("comfort-seat")
        unverified.append("ISO 2631-1 Annex C comfort-reaction table (rows 5-6)")
    if all(len(by_axis[a]) == 1 for a in AXES):
        blocks = [stats[by_axis[a][0]].blocks for a in AXES]
        n_blocks = min(len(b) for b in blocks)
        zones = zone_blocks if zone_blocks is None or n_blocks >= zone_blocks else None
        if n_blocks == 0:
            report["n_mv"] = {"reason": "record shorter than one 5 s block"}
        else:
            x, y, z = (b[:n_blocks] for b in blocks)
            index = en12299.n_mv(x, y, z, zones)
            report["n_mv"] = index.to_dict() | {
                "rating": [en12299.comfort_scale(v) for v in index.values],
                "zone": "5 min zones" if zones else "whole record as one zone",
            }
            unverified += index.unverified + [en12299.UNVERIFIED["scale"]]
    else:
        report["n_mv"] = {"reason": "needs exactly one channel on each of x, y, z"}
    if any(s.axis == "z" for s in stats.values()):
        unverified.append("vomiting incidence K_m = 1/3")
    if variant == "en12299-coded" and by_axis["z"]:
        unverified.append("Wb 'EN 12299 as coded' parameters (Q4 0.63, Q5 0.80, Q6 0.80)")
    report["unverified"] = sorted(set(unverified))
    return report


def _check_axes(names: Iterable[str], axes: Mapping[str, str]) -> None:
    for name in names:
        if name not in axes:
            raise InputError(
                f"channel {name!r} has no axis; give axes={{name: 'x'|'y'|'z'}}", key=name
            )
        if axes[name] not in AXES:
            raise InputError(
                f"axis {axes[name]!r} of channel {name!r} is not one of {AXES}", key=name
            )


def comfort_report(
    channels: Mapping[str, npt.ArrayLike],
    fs: float,
    axes: Mapping[str, str],
    *,
    wb_variant: str = "iso8041",
    weightings: dict[str, str] | None = None,
    method: str = "iir",
    zone_blocks: int | None = en12299.ZONE_BLOCKS,
) -> dict[str, Any]:
    """Ride-comfort report of accelerations held in memory; JSON-serialisable dict.

    Per channel: a_w, MTVV (linear and exponential, τ = 1 s), VDV, peak, crest factor,
    Cc max and 95th percentile (5 s window every 1 s), and for z MSDV (Wf). With one channel
    on each of x, y, z: the vibration total value and comfort reaction (ISO 2631-1) and N_MV
    per 5 min zone (the whole record as one zone if shorter).

    Parameters
    ----------
    channels : mapping of str to array_like, shape (n,)
        Channel name → unweighted acceleration (m/s²), all sampled at ``fs``.
    fs : float
        Sampling rate (Hz), at least the weightings' minimum (127 Hz).
    axes : mapping of str to {"x", "y", "z"}
        Channel name → floor axis: longitudinal, lateral, vertical.
    wb_variant : {"iso8041", "en12299-coded"}, default "iso8041"
        The Wb parameter set.
    weightings : dict of str to str, optional
        Channel name → weighting ("Wk", …) instead of the axis's (x, y Wd; z Wb).
    method : {"iir", "fft"}, default "iir"
        As in `railride.comfort.weighting.apply_weighting`.
    zone_blocks : int or None, default 60
        5 s blocks per N_MV zone.

    Returns
    -------
    dict
        As `assemble`; ``report["unverified"]`` lists the unverified constants used.

    Raises
    ------
    InputError
        A channel without an axis or with another axis, a record that is not finite, 1-D
        and non-empty, an unknown weighting, or a rate below the weightings' minimum.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements (a_w, MTVV, VDV, crest factor, MSDV,
    vibration total value). EN 12299:2009, Railway applications — Ride comfort for passengers
    — Measurement and evaluation (Cc, N_MV). ISO 8041-1:2017, Human response to vibration —
    Measuring instrumentation — Part 1: General purpose vibration meters (the weightings).

    Examples
    --------
    A 5 Hz vertical sine for a minute: a_w = |Wb(5 Hz)|·A/√2, to the filter's accuracy.

    >>> import numpy as np
    >>> from railride.comfort.weighting import weighting_factor
    >>> fs = 200.0
    >>> t = np.arange(int(60 * fs)) / fs
    >>> report = comfort_report({"floor_z": 0.3 * np.sin(2 * np.pi * 5.0 * t)}, fs, {"floor_z": "z"})
    >>> a_w = report["channels"]["floor_z"]["a_w"]
    >>> bool(np.isclose(a_w, 0.3 * weighting_factor("Wb", 5.0) / np.sqrt(2), rtol=1e-3))
    True
    """
    _check_axes(channels, axes)
    stats: dict[str, ChannelStats] = {}
    for name, a in channels.items():
        axis = axes[name]
        st = ChannelStats(axis, _axis_weighting(axis, weightings, name))
        x = np.asarray(a, dtype=float)
        if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)):
            raise InputError("expected a non-empty 1-D record of finite values", key=name)
        a_w = apply_weighting(
            x, fs, st.weighting, wb_variant if st.weighting == "Wb" else "iso8041", method
        )
        st.n, st.sum2, st.sum4 = x.size, float(np.sum(a_w**2)), float(np.sum(a_w**4))
        st.peak = float(np.max(np.abs(a_w)))
        if x.size >= iso2631.window_samples(iso2631.RUNNING_RMS_TAU, fs):
            st.mtvv_lin = iso2631.mtvv(a_w, fs, kind="linear")
        st.mtvv_exp = iso2631.mtvv(a_w, fs, kind="exponential")
        if x.size >= iso2631.window_samples(en12299.BLOCK_S, fs):
            t, cc = en12299.continuous_comfort(a_w, fs)
            st.cc_t, st.cc = t.tolist(), cc.tolist()
            st.blocks = en12299.block_rms(a_w, fs).tolist()
        if axis == "z":
            st.msdv_sum2 = float(np.sum(apply_weighting(x, fs, "Wf", method=method) ** 2))
        stats[name] = st
    return assemble(stats, float(fs), wb_variant, zone_blocks)


class StreamingChannel:
    """One channel's weighting filters and running windows, carrying state across chunks.

    Fed chunk by chunk (`process`), it fills its `ChannelStats` with the numbers
    `comfort_report` gives on the whole record, to rounding.

    Parameters
    ----------
    st : ChannelStats
        The statistics to fill (its axis and weighting choose the filters).
    fs : float
        Sampling rate (Hz), at least the weightings' minimum (127 Hz).
    variant : str
        Wb parameter set ("iso8041" or "en12299-coded").

    Raises
    ------
    InputError
        A rate below the weightings' minimum.

    References
    ----------
    ISO 2631-1:1997, Mechanical vibration and shock — Evaluation of human exposure to
    whole-body vibration — Part 1: General requirements (a_w, MTVV, VDV, crest factor, MSDV,
    vibration total value). EN 12299:2009, Railway applications — Ride comfort for passengers
    — Measurement and evaluation (Cc, N_MV). ISO 8041-1:2017, Human response to vibration —
    Measuring instrumentation — Part 1: General purpose vibration meters (the weightings).

    Examples
    --------
    >>> import numpy as np
    >>> x = np.random.default_rng(0).standard_normal(4000)
    >>> channel = StreamingChannel(ChannelStats("z", "Wb"), 200.0, "iso8041")
    >>> channel.process(x[:1500]); channel.process(x[1500:])
    >>> whole = comfort_report({"z": x}, 200.0, {"z": "z"})["channels"]["z"]
    >>> bool(np.isclose(channel.st.sum2, whole["a_w"] ** 2 * 4000)), len(channel.st.blocks)
    (True, 4)
    """

    def __init__(self, st: ChannelStats, fs: float, variant: str):
        self.st = st
        self.fs = fs
        self.filter = WeightingFilter(
            st.weighting, fs, variant if st.weighting == "Wb" else "iso8041"
        )
        self.wf = WeightingFilter("Wf", fs) if st.axis == "z" else None
        self.m1 = iso2631.window_samples(iso2631.RUNNING_RMS_TAU, fs)
        self.m5 = duration_samples(en12299.BLOCK_S, fs, "block")
        self.k = duration_samples(en12299.CC_STEP_S, fs, "step")
        self.alpha = 1.0 - math.exp(-1.0 / (iso2631.RUNNING_RMS_TAU * fs))
        self.exp_zi = np.zeros(1)
        self.tail = np.zeros(0)

    def _window_sums(self, c: np.ndarray, g0: int, ends: np.ndarray, m: int) -> np.ndarray:
        return np.maximum(c[ends - g0] - c[ends - g0 - m], 0.0) / m

    def process(self, x: np.ndarray) -> None:
        """Add the next chunk to the statistics.

        Parameters
        ----------
        x : ndarray, shape (n,)
            The next samples, unweighted (m/s²).
        """
        st = self.st
        a_w = self.filter.process(x)
        sq = a_w * a_w
        before, st.n = st.n, st.n + x.size
        st.sum2 += float(np.sum(sq))
        st.sum4 += float(np.sum(sq * sq))
        st.peak = max(st.peak, float(np.max(np.abs(a_w))))
        y, self.exp_zi = signal.lfilter([self.alpha], [1.0, self.alpha - 1.0], sq, zi=self.exp_zi)
        st.mtvv_exp = max(st.mtvv_exp, math.sqrt(float(np.max(y))))
        ext = np.concatenate((self.tail, sq))
        c = np.concatenate(([0.0], np.cumsum(ext)))
        g0 = before - self.tail.size
        ends = np.arange(max(self.m1, before + 1), st.n + 1)
        if ends.size:
            st.mtvv_lin = max(
                st.mtvv_lin, math.sqrt(float(np.max(self._window_sums(c, g0, ends, self.m1))))
            )
        first = self.m5 + max(0, -(-(before + 1 - self.m5) // self.k)) * self.k
        ends = np.arange(first, st.n + 1, self.k)
        st.cc_t.extend((ends / self.fs).tolist())
        st.cc.extend(np.sqrt(self._window_sums(c, g0, ends, self.m5)).tolist())
        ends = np.arange(-(-(before + 1) // self.m5) * self.m5, st.n + 1, self.m5)
        st.blocks.extend(np.sqrt(self._window_sums(c, g0, ends, self.m5)).tolist())
        self.tail = ext[-max(self.m1, self.m5) :]
        if self.wf is not None:
            st.msdv_sum2 += float(np.sum(self.wf.process(x) ** 2))
