"""Ride values computed live from the vehicle state stream: running continuous comfort Cc
(EN 12299: r.m.s. of the weighted acceleration over the last 5 s, Wd lateral, Wb
vertical) and P_CT after each curve transition.

Both read the car body floor at the car centre of VEHICLE_STATE (where EN 12299
measures): ``body_ay`` (the 9-DOF tilting car; the gauge of the quasi-static references)
and ``body_az`` (the vertical car), in m/s².
The stream's rate is estimated from its first samples' simulation times; a stream too
slow for the weighting filters (ISO 8041-1's tolerances need some 127 Hz) gets no Cc,
with the reason in `RunningComfort.refused`.
"""

from __future__ import annotations

import math

import numpy as np

from railride.comfort.en12299 import P_CT_MARGIN, p_ct_transition
from railride.comfort.weighting import WeightingFilter
from railride.errors import InputError

CC_WINDOW = 5.0  # s, EN 12299 Cc
RATE_SAMPLES = 20  # samples used to estimate the stream's rate
CC_UPDATE = 0.2  # s of samples gathered before Cc is computed again (a filter call costs ~0.3 ms)
KEEP_S = 120.0  # s of raw samples kept for P_CT windows


class RunningComfort:
    """Cc_y and Cc_z (m/s²) over the last `CC_WINDOW` s; `add` samples, `value` reads."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        """Forget every sample and the stream's rate (a new run)."""
        self.fs: float | None = None
        self.refused: str | None = None  # why Cc is not computed (the stream's rate)
        self._t: list[float] = []
        self._pending: list[tuple[float, float]] = []
        self._filters: tuple[WeightingFilter, WeightingFilter] | None = None
        self._rings: np.ndarray | None = None
        self._n = 0

    def add(self, t: float, ay: float, az: float) -> None:
        """One sample: sim time (s), lateral and vertical specific force (m/s²).

        Parameters
        ----------
        t : float
            Simulation time (s).
        ay, az : float
            Lateral and vertical specific force on the car body floor (m/s²).
        """
        if self.refused is not None:
            return
        self._pending.append((ay, az))
        if self.fs is None:
            self._t.append(t)
            if len(self._t) >= RATE_SAMPLES:
                dt = float(np.median(np.diff(self._t)))
                self.fs = 1.0 / dt if dt > 0 else None
                if self.fs is not None:
                    try:
                        self._filters = (
                            WeightingFilter("Wd", self.fs),
                            WeightingFilter("Wb", self.fs),
                        )
                    except InputError as exc:
                        self.refused = f"Cc not computed: {exc}"
                        self._pending.clear()
                        return
                    self._rings = np.zeros((2, max(int(round(CC_WINDOW * self.fs)), 1)))

    def value(self) -> tuple[float | None, float | None]:
        """(Cc_y, Cc_z) in m/s², None until the stream's rate is known (and for good when
        it is too slow: `refused`).

        Returns
        -------
        cc_y, cc_z : float or None
            Lateral (Wd) and vertical (Wb) Cc (m/s²).
        """
        filters, rings, fs = self._filters, self._rings, self.fs  # set together (`add`)
        if filters is None or rings is None or fs is None:
            return None, None
        if self._pending and (len(self._pending) >= CC_UPDATE * fs or self._n == 0):
            data = np.array(self._pending)
            self._pending.clear()
            size = rings.shape[1]
            added = 0
            for axis in (0, 1):
                weighted = filters[axis].process(data[:, axis])[-size:]
                idx = (self._n + np.arange(weighted.size)) % size
                rings[axis, idx] = weighted * weighted
                added = idx.size
            self._n += added
        filled = min(self._n, rings.shape[1])
        if filled == 0:
            return None, None
        mean = rings.sum(axis=1) / filled
        return math.sqrt(mean[0]), math.sqrt(mean[1])


class TransitionComfort:
    """P_CT (standing, %) of each curve transition once the car is `P_CT_MARGIN` past its
    end, by EN 12299's procedure (`p_ct_transition`) on the samples from `P_CT_MARGIN`
    before its start to `P_CT_MARGIN` after its end, as `railride run` computes it. A
    transition whose window was not seen from its beginning is skipped.

    Parameters
    ----------
    transitions : list of dict
        The line's transitions (`railride.gui.geometry.transitions`): ``start`` and ``end``
        (m of s).
    start_km : float
        The kilometre post at s = 0 (km), for the results' ``km``.
    """

    def __init__(self, transitions: list[dict], start_km: float):
        self.transitions, self.start_km = transitions, start_km
        self.results: list[dict] = []
        self.reset()

    def reset(self) -> None:
        """Forget every sample and result (a new run)."""
        self._data: list[tuple[float, float, float, float]] = []  # t, s, ay, roll rate
        self._done: set[int] = set()
        self.results = []

    def add(self, t: float, s: float, ay: float, roll_rate: float) -> None:
        """One sample: sim time (s), position (m), lateral acceleration (m/s²), roll rate (rad/s).

        Parameters
        ----------
        t : float
            Simulation time (s).
        s : float
            Car centre position along the line (m).
        ay : float
            Lateral specific force on the car body floor (m/s²).
        roll_rate : float
            Car body roll rate (rad/s).
        """
        self._data.append((t, s, ay, roll_rate))
        if t - self._data[0][0] > KEEP_S and len(self._data) > 1000:
            del self._data[: len(self._data) // 4]

    def check(self, s_now: float) -> list[dict]:
        """The transitions completed since the last call, with their P_CT.

        Parameters
        ----------
        s_now : float
            The car's position now (m of s).

        Returns
        -------
        list of dict
            ``curve``, ``which``, ``km`` (of its start), ``p_ct`` (%), the largest ``accel``
            (m/s²), ``jerk`` (m/s³) and ``roll_rate_deg_s`` (deg/s).
        """
        new = []
        for i, tr in enumerate(self.transitions):
            if i in self._done or s_now < tr["end"] + P_CT_MARGIN:
                continue
            self._done.add(i)
            result = self._evaluate(tr)
            if result is not None:
                self.results.append(result)
                new.append(result)
        return new

    def _evaluate(self, tr: dict) -> dict | None:
        if len(self._data) < 16:
            return None
        data = np.array(self._data)
        t, s = data[:, 0], data[:, 1]
        inside = (s >= tr["start"] - P_CT_MARGIN) & (s <= tr["end"] + P_CT_MARGIN)
        if inside.sum() < 16 or s[inside].min() > tr["start"] - P_CT_MARGIN + 5.0:
            return None
        dt = float(np.median(np.diff(t[inside])))
        if not dt > 0:
            return None
        ay, rr, ti, si = data[inside, 2], np.degrees(data[inside, 3]), t[inside], s[inside]
        ends = np.interp([tr["start"], tr["end"]], si, ti) - ti[0]
        index, maxima = p_ct_transition(ay, rr, 1.0 / dt, *ends)
        value, a_max, j_max, r_max = (
            index.values[0],
            maxima.acceleration,
            maxima.jerk,
            maxima.roll_velocity,
        )
        return {
            "curve": tr["curve"],
            "which": tr["which"],
            "km": round(self.start_km + tr["start"] / 1000.0, 3),
            "p_ct": round(value, 2),
            "accel": round(a_max, 3),
            "jerk": round(j_max, 3),
            "roll_rate_deg_s": round(r_max, 2),
        }
