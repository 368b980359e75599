"""Fixed-step pacing against the monotonic clock, step statistics, real-time scheduling.

`Pacer.wait` sleeps until ``spin`` before the next tick, then spins the rest (a sleep
wakes tens of µs late, more on a loaded machine; the spin is kept short so that a
process with real-time priority leaves the core to the others most of the period).
Ticks are on a fixed grid t0 + k·period: a late step does not shift the ones after it,
so the loop catches up by running steps back to back; after a stall longer than
``max_behind`` periods it rebases the grid (a "slip") rather than run a burst.

`realtime_scheduling` asks the kernel for SCHED_FIFO, locked memory and a CPU wake-up
latency of 0 µs (/dev/cpu_dma_latency, as cyclictest does: idle CPUs poll instead of
entering an idle state they would wake slowly from, with cold caches — on the 2-core
virtual machine of the benchmarks it cut the step compute p50 from 85 to 54 µs) and
reports what it got; without the privilege the process runs as before.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import time
from array import array
from collections.abc import Callable
from typing import Any

import numpy as np

now_ns = time.monotonic_ns

RT_PRIORITY = 50  # SCHED_FIFO priority of the dynamics server (1–99)
TIMER_SLACK_NS = 1000  # timer slack for a process without real-time priority (default 50 µs)
_MCL_CURRENT, _MCL_FUTURE = 1, 2
CPU_LATENCY_DEVICE = "/dev/cpu_dma_latency"  # PM QoS: held while the file stays open
_cpu_latency_request: int | None = None  # the open file of this process's request
_PR_SET_TIMERSLACK = 29


class Pacer:
    """Ticks every ``period`` on the monotonic clock, sleeping, then spinning just before
    each tick.

    Parameters
    ----------
    period : float
        Tick period (s).
    spin : float, default 0.0002
        How long before each tick it stops sleeping and spins (s).
    max_behind : int, default 50
        Ticks behind after which the grid slips to now instead of catching up (counted in
        ``slips``).
    """

    def __init__(self, period: float, spin: float = 0.0002, max_behind: int = 50):
        self.period_ns = int(round(period * 1e9))
        self.spin_ns = int(spin * 1e9)
        self.max_behind = max_behind
        self.slips = 0
        self.overshoot = Durations()  # how late each sleep woke
        self.early_ns = 0  # how long the last ``early`` work took
        self.restart()

    def restart(self) -> None:
        """Put the next tick at now."""
        self.next_ns = now_ns()

    def wait(self, early: Callable[[], object] | None = None) -> int:
        """Block until the next tick.

        Parameters
        ----------
        early : callable, optional
            Runs when the sleep ends, before the spin: work for the tick that can be
            done ahead of it (its duration in ``early_ns``).

        Returns
        -------
        int
            The tick's lateness when it returns (ns).
        """
        target = self.next_ns
        wake = target - self.spin_ns
        remaining = wake - now_ns()
        if remaining > 0:
            time.sleep(remaining / 1e9)
            self.overshoot.add(now_ns() - wake)
        if early is not None:
            t = now_ns()
            early()
            self.early_ns = now_ns() - t
        t = now_ns()
        while t < target:
            t = now_ns()
        late = t - target
        if late > self.max_behind * self.period_ns:
            self.slips += 1
            self.next_ns = t + self.period_ns
        else:
            self.next_ns = target + self.period_ns
        return late


FINE_BINS = 10_000  # Durations: 1 µs bins from 0 to 10 ms …
COARSE_BINS = 10_000  # … then 1 ms bins to 10 s, the last one holding all beyond


class Durations:
    """Durations (ns) counted in bounded memory (a run of hours keeps 160 kB): per µs
    below 10 ms, per ms above; percentiles to that resolution (rounded down), the exact
    maximum."""

    def __init__(self) -> None:
        self.counts = array("q", bytes(8 * (FINE_BINS + COARSE_BINS)))
        self.n = self.max_ns = 0

    @staticmethod
    def _bin(ns: int) -> int:
        """The bin holding ``ns``."""
        i = max(ns // 1000, 0)
        if i >= FINE_BINS:
            i = min(FINE_BINS + i // 1000 - FINE_BINS // 1000, FINE_BINS + COARSE_BINS - 1)
        return i

    def add(self, ns: int) -> None:
        """Count one duration.

        Parameters
        ----------
        ns : int
            The duration (ns; negative counts as 0).
        """
        self.counts[self._bin(ns)] += 1
        self.n += 1
        if ns > self.max_ns:
            self.max_ns = ns

    def _at(self, cumulative: np.ndarray, q: float) -> float:
        """Lower edge (µs) of the bin where the share ``q`` of the durations is reached."""
        i = int(np.searchsorted(cumulative, q * self.n))
        return float(i) if i < FINE_BINS else float((i - FINE_BINS + FINE_BINS // 1000) * 1000)

    def share_at_least(self, ns: int) -> float:
        """The share of the durations at or above a threshold.

        Parameters
        ----------
        ns : int
            The threshold (ns): exact on the bins' edges (whole µs below 10 ms, whole ms
            above).

        Returns
        -------
        float
            Share in 0–1; 0 if nothing was counted.

        Examples
        --------
        >>> d = Durations()
        >>> for ns in (500, 1500, 2500, 20_000_000):
        ...     d.add(ns)
        >>> d.share_at_least(2000), d.share_at_least(10_000_000)
        (0.5, 0.25)
        """
        if not self.n:
            return 0.0
        counts = np.frombuffer(self.counts, dtype=np.int64)
        return float(counts[self._bin(ns) :].sum() / self.n)

    def summary(self) -> dict[str, float]:
        """The percentiles and the maximum.

        Returns
        -------
        dict
            "p50", "p99", "max" (µs) and "n" (count); empty if none was counted.
        """
        if not self.n:
            return {}
        cumulative = np.cumsum(np.frombuffer(self.counts, dtype=np.int64))
        return {
            "p50": self._at(cumulative, 0.5),
            "p99": self._at(cumulative, 0.99),
            "max": self.max_ns / 1e3,
            "n": self.n,
        }


LATE_MS = (1, 10, 50)  # thresholds of the late-tick shares in `StepStats.summary` (ms)


class StepStats:
    """Step compute time and lateness (ns); overruns and deadline misses.

    An overrun is a step that started a whole period late or more (SUBSYSTEM_STATUS
    ``overruns``): a tick of the grid was missed. A deadline miss is a step that ended
    after the next tick was due (lateness + compute > period), the stricter count. Both
    are counted apart during the first ``warmup`` (s) of steps, which the percentiles
    leave out.

    Parameters
    ----------
    period : float
        The step period (s).
    warmup : float, default 1.0
        The warm-up (s).
    """

    def __init__(self, period: float, warmup: float = 1.0):
        self.period_ns = int(round(period * 1e9))
        self.warmup_steps = int(warmup / period)
        self.steps = 0
        self.compute, self.lateness = Durations(), Durations()
        self.overruns = self.overruns_warmup = 0
        self.deadline_misses = self.deadline_misses_warmup = 0
        window = int(1.0 / period)
        self._recent = (array("q", bytes(8 * window)), array("q", bytes(8 * window)))

    @property
    def warm(self) -> bool:
        """Past the warm-up."""
        return self.steps > self.warmup_steps

    def add(self, compute_ns: int, late_ns: int) -> None:
        """Count one step.

        Parameters
        ----------
        compute_ns : int
            Its compute time (ns).
        late_ns : int
            Its start lateness behind its tick (ns).
        """
        recent_compute, recent_late = self._recent
        i = self.steps % len(recent_compute)
        recent_compute[i], recent_late[i] = compute_ns, late_ns
        self.steps += 1
        warm = self.warm
        if warm:
            self.compute.add(compute_ns)
            self.lateness.add(late_ns)
        if compute_ns + late_ns > self.period_ns:
            if warm:
                self.deadline_misses += 1
            else:
                self.deadline_misses_warmup += 1
            if late_ns >= self.period_ns:
                if warm:
                    self.overruns += 1
                else:
                    self.overruns_warmup += 1

    def recent_max(self) -> tuple[float, float]:
        """The worst step of the last second.

        Returns
        -------
        compute, lateness : float
            Largest compute time and lateness (s) over the last second of steps; 0.0 before
            the first.
        """
        n = min(self.steps, len(self._recent[0]))
        if not n:
            return 0.0, 0.0
        compute, lateness = (max(values[:n]) / 1e9 for values in self._recent)
        return compute, lateness

    def summary(self) -> dict[str, Any]:
        """Percentiles after warm-up, overrun and deadline-miss counts, late shares.

        Returns
        -------
        dict
            "steps", "overruns", "overruns_warmup", "deadline_misses",
            "deadline_misses_warmup" (counts); "compute_us", "lateness_us"
            (`Durations.summary`, µs); "late_share": per "<ms>ms" of `LATE_MS` the share of
            the ticks after warm-up that started at least that late.
        """
        return {
            "steps": self.steps,
            "overruns": self.overruns,
            "overruns_warmup": self.overruns_warmup,
            "deadline_misses": self.deadline_misses,
            "deadline_misses_warmup": self.deadline_misses_warmup,
            "compute_us": self.compute.summary(),
            "lateness_us": self.lateness.summary(),
            "late_share": {
                f"{ms}ms": round(self.lateness.share_at_least(ms * 1_000_000), 6) for ms in LATE_MS
            },
        }


def _libc() -> ctypes.CDLL:
    return ctypes.CDLL(ctypes.util.find_library("c"), use_errno=True)


def _lock_memory() -> str | None:
    """mlockall(MCL_CURRENT | MCL_FUTURE); None if done, else the reason it was refused."""
    libc = _libc()
    try:
        done = libc.mlockall(_MCL_CURRENT | _MCL_FUTURE) == 0
    except AttributeError:
        return "no mlockall"
    return None if done else os.strerror(ctypes.get_errno())


def _hold_cpu_latency() -> str | None:
    """Ask for 0 µs CPU wake-up latency for the life of this process; None if held, else
    the reason it was refused."""
    global _cpu_latency_request
    if _cpu_latency_request is None:
        try:
            fd = os.open(CPU_LATENCY_DEVICE, os.O_WRONLY)
        except OSError as exc:
            return exc.strerror
        try:
            os.write(fd, (0).to_bytes(4, "little", signed=True))
        except OSError as exc:
            os.close(fd)
            return exc.strerror
        _cpu_latency_request = fd
    return None


def realtime_scheduling(enable: bool = True, priority: int = RT_PRIORITY) -> dict[str, Any]:
    """Real-time scheduling for this process, as far as it is permitted: SCHED_FIFO at
    ``priority``, all memory locked (mlockall: no page faults in the loop) and CPU idle
    states held at 0 µs wake-up latency while the process lives (it costs the idle CPUs
    their power saving). Timer slack is cut to `TIMER_SLACK_NS` either way (it applies
    to SCHED_OTHER only).

    Parameters
    ----------
    enable : bool, default True
        Ask for it; False: only the timer slack.
    priority : int, default RT_PRIORITY
        SCHED_FIFO priority.

    Returns
    -------
    dict
        ``requested``, ``policy``, ``priority``, ``memory_locked``, ``cpu_latency_held``
        and ``refused`` (what was refused, with the reason).
    """
    try:
        _libc().prctl(_PR_SET_TIMERSLACK, TIMER_SLACK_NS, 0, 0, 0)
    except AttributeError:  # no prctl: not Linux
        pass
    refusals: dict[str, str] = {}
    applied: dict[str, Any] = {
        "requested": enable,
        "policy": "SCHED_OTHER",
        "priority": 0,
        "memory_locked": False,
        "cpu_latency_held": False,
        "refused": refusals,
    }
    if not enable:
        return applied
    try:
        os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(priority))
        applied["policy"], applied["priority"] = "SCHED_FIFO", priority
    except (OSError, AttributeError) as exc:  # EPERM without CAP_SYS_NICE; not on every OS
        refusals["policy"] = str(exc)
    refused = _lock_memory()
    if refused is None:
        applied["memory_locked"] = True
    else:
        refusals["mlockall"] = refused
    refused = _hold_cpu_latency()
    if refused is None:
        applied["cpu_latency_held"] = True
    else:
        refusals["cpu_dma_latency"] = refused
    return applied


def describe_scheduling(applied: dict[str, Any]) -> str:
    """One line for the log: the policy, the memory lock and what was refused.

    Parameters
    ----------
    applied : dict
        What `realtime_scheduling` returned.

    Returns
    -------
    str
        E.g. ``SCHED_OTHER (real-time scheduling turned off), memory not locked``.
    """
    text = f"{applied['policy']}" + (
        f" priority {applied['priority']}" if applied["priority"] else ""
    )
    if not applied["requested"]:
        text += " (real-time scheduling turned off)"
    text += ", memory locked" if applied["memory_locked"] else ", memory not locked"
    if applied["cpu_latency_held"]:
        text += ", CPU wake-up latency 0 µs"
    for what, why in applied["refused"].items():
        text += f"; {what}: {why}"
    return text
