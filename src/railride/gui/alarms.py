"""The operator's alarm and event log: timestamped entries with a severity, the threshold
that raised them, and an acknowledgement.

`Checks.evaluate` turns the gateway's status (2 Hz, `railride.gui.monitor.Monitor.status`)
and the recent plot samples into the conditions below; `AlarmLog` raises an alarm when a
condition starts, clears it when it ends (the entry stays, marked cleared, until it is
acknowledged and scrolled away) and notes events (run-state changes). Every change is
one entry dict, sent to the browsers as a ``log`` event.

Thresholds (budgets stated here and shown with each alarm):

- dynamics server not heard for `railride.gui.monitor.ALIVE_S` (alarm);
- overruns per minute above `OVERRUN_BUDGET` of the loop's steps (warning) — a budget,
  reconstructed: this 2-core virtual machine's own stalls give 3–9 % (docs/protocol.md);
- a TCU timeout (no tilt command within the dynamics server's timeout) while tilt is on
  and the TCU external (warning);
- packet loss above `LOSS_BUDGET` of the vehicle states or tilt commands expected over
  the last check (warning);
- the motion base limiting its envelope or actuators (warning);
- the tilt oscillating: more than `OSCILLATION_REVERSALS` reversals of the bolster angle
  by more than `OSCILLATION_DEG` within `OSCILLATION_WINDOW` (warning) — reconstructed:
  a tilt that follows the curves reverses once per curve transition, seconds apart;
- a subsystem reporting FAULT (alarm).
"""

from __future__ import annotations

import collections
import math
import time

OVERRUN_BUDGET = 0.10  # share of the steps in a minute
LOSS_BUDGET = 0.01  # share of the packets expected
OSCILLATION_WINDOW = 4.0  # s of simulation time
OSCILLATION_DEG = 0.5  # degrees between a bolster angle's turning points
OSCILLATION_REVERSALS = 4  # within the window
LOG_SIZE = 500  # entries kept


class AlarmLog:
    """Entries by id, newest last; alarms keyed by their condition."""

    def __init__(self):
        self.entries: collections.OrderedDict[int, dict] = collections.OrderedDict()
        self.active: dict[str, int] = {}  # condition key → entry id
        self._next = 1

    def _add(self, entry: dict) -> dict:
        entry.update(id=self._next, time=round(time.time(), 3))
        self._next += 1
        self.entries[entry["id"]] = entry
        while len(self.entries) > LOG_SIZE:
            self.entries.popitem(last=False)
        return entry

    def note(self, source: str, text: str, sim_time: float | None = None) -> dict:
        """An event (severity info), acknowledged by nature.

        Parameters
        ----------
        source : str
            Who reports it (``dynamics``, ``gateway``).
        text : str
            What happened.
        sim_time : float or None, optional
            Simulation time (s) of the event, None if no run.

        Returns
        -------
        dict
            The entry added (with its ``id``).
        """
        return self._add(
            {
                "severity": "info",
                "source": source,
                "text": text,
                "threshold": None,
                "sim_time": sim_time,
                "active": False,
                "acked": True,
            }
        )

    def update(self, conditions: dict[str, tuple], sim_time: float | None) -> list[dict]:
        """Raise the conditions that are new, clear those gone; ``conditions``: key →
        (severity, source, text, threshold). The entries changed.

        Parameters
        ----------
        conditions : dict of str to tuple
            The conditions holding now, key → (severity, source, text, threshold), as
            `Checks.evaluate` returns them.
        sim_time : float or None
            Simulation time (s) now, None if no run.

        Returns
        -------
        list of dict
            The entries raised or cleared.
        """
        changed = []
        for key, (severity, source, text, threshold) in conditions.items():
            if key not in self.active:
                entry = self._add(
                    {
                        "severity": severity,
                        "source": source,
                        "text": text,
                        "threshold": threshold,
                        "sim_time": sim_time,
                        "active": True,
                        "acked": False,
                        "key": key,
                    }
                )
                self.active[key] = entry["id"]
                changed.append(entry)
        for key in [k for k in self.active if k not in conditions]:
            ended = self.entries.get(self.active.pop(key))
            if ended is not None:
                ended.update(active=False, cleared=round(time.time(), 3))
                changed.append(ended)
        return changed

    def acknowledge(self, ident) -> list[dict]:
        """Acknowledge entry ``ident`` ("all": every one); the entries changed.
        `KeyError` for an unknown id.

        Parameters
        ----------
        ident : int or str
            An entry's id, or ``"all"``.

        Returns
        -------
        list of dict
            The entries acknowledged.

        Raises
        ------
        KeyError
            An unknown id.
        """
        if ident == "all":
            chosen = [e for e in self.entries.values() if not e["acked"]]
        else:
            chosen = [self.entries[ident]]
        for entry in chosen:
            entry["acked"] = True
        return chosen


def _reversals(values: list[float], threshold: float) -> int:
    """Turning points of ``values`` that are more than ``threshold`` from the previous one."""
    count, last_turn, direction = 0, None, 0
    for v in values:
        if last_turn is None:
            last_turn = v
            continue
        if direction >= 0 and v < last_turn - threshold:
            count, direction, last_turn = count + (direction > 0), -1, v
        elif direction <= 0 and v > last_turn + threshold:
            count, direction, last_turn = count + (direction < 0), 1, v
        elif (direction > 0 and v > last_turn) or (direction < 0 and v < last_turn):
            last_turn = v
    return count


def oscillation(samples: list[dict]) -> int:
    """Reversals of the mean bolster angle by more than `OSCILLATION_DEG` over the
    samples of the last `OSCILLATION_WINDOW` s.

    Parameters
    ----------
    samples : list of dict
        The recent samples, oldest first, each with ``t`` (simulation time, s) and
        ``bolster`` (mean bolster tilt angle, rad).

    Returns
    -------
    int
        The number of reversals; 0 without samples.
    """
    if not samples:
        return 0
    end = samples[-1]["t"]
    values = [math.degrees(d["bolster"]) for d in samples if d["t"] >= end - OSCILLATION_WINDOW]
    return _reversals(values, OSCILLATION_DEG)


class Checks:
    """The conditions of the status, with what each needs remembered between calls."""

    def __init__(self):
        self._overruns: collections.deque = collections.deque()  # (monotonic s, count)
        self._lost: dict[str, tuple] = {}  # stream → (monotonic s, lost count)
        self._heard = False

    def evaluate(self, status: dict, samples: list[dict], settings, now: float) -> dict[str, tuple]:
        """The conditions holding now, for `AlarmLog.update`.

        Parameters
        ----------
        status : dict
            The gateway's status (`railride.gui.monitor.Monitor.status`): ``dynamics``,
            ``tcu`` and ``motion`` entries.
        samples : list of dict
            The recent samples, oldest first (`oscillation`).
        settings : railride.gui.commands.Settings
            The run settings (tilt, external TCU, motion).
        now : float
            Monotonic time (s).

        Returns
        -------
        dict of str to tuple
            Condition key → (severity, source, text, threshold).
        """
        d, tcu, motion = status["dynamics"], status["tcu"], status["motion"]
        out = {}
        self._heard |= d["alive"]
        if self._heard and not d["alive"]:
            out["dynamics-lost"] = (
                "alarm",
                "dynamics",
                "dynamics server not heard: simulator not connected",
                "no message for 2 s",
            )
        if d.get("overruns") is not None and d.get("loop_hz"):
            q = self._overruns
            q.append((now, d["overruns"]))
            while q and q[0][0] < now - 60.0:
                q.popleft()
            if len(q) > 1 and q[-1][0] - q[0][0] >= 10.0:
                per_minute = (q[-1][1] - q[0][1]) * 60.0 / (q[-1][0] - q[0][0])
                budget = OVERRUN_BUDGET * d["loop_hz"] * 60.0
                if per_minute > budget:
                    out["overruns"] = (
                        "warning",
                        "dynamics",
                        f"{per_minute:.0f} overruns per minute",
                        f"budget {budget:.0f} per minute "
                        f"({100 * OVERRUN_BUDGET:.0f} % of the steps)",
                    )
        if d["alive"] and tcu["timeout"] and settings.tilt and settings.external_tcu:
            out["tcu-timeout"] = (
                "warning",
                "TCU",
                "TCU timeout: tilt returning to centre",
                "no tilt command within 0.1 s",
            )
        for key, lost, rate in (
            ("state", d["state_lost"], d["state_hz"]),
            ("command", tcu["command_lost"], tcu["command_hz"]),
        ):
            before = self._lost.get(key)
            self._lost[key] = (now, lost)
            if before is not None and rate > 0 and now > before[0]:
                share = (lost - before[1]) / (rate * (now - before[0]) + (lost - before[1]))
                if share > LOSS_BUDGET:
                    out[f"loss-{key}"] = (
                        "warning",
                        "network",
                        f"{100 * share:.1f} % of the "
                        f"{'vehicle states' if key == 'state' else 'tilt commands'} lost",
                        f"budget {100 * LOSS_BUDGET:.0f} %",
                    )
        limited = [
            f for f in motion.get("flags", []) if f in ("ENVELOPE_LIMITED", "ACTUATOR_LIMITED")
        ]
        if settings.motion and motion["alive"] and limited:
            out["motion-limited"] = (
                "warning",
                "motion base",
                "motion base limiting: " + ", ".join(f.lower().replace("_", " ") for f in limited),
                "envelope or actuator stroke reached",
            )
        reversals = oscillation(samples)
        if reversals > OSCILLATION_REVERSALS:
            out["oscillation"] = (
                "warning",
                "tilt",
                f"tilt oscillating: {reversals} reversals in {OSCILLATION_WINDOW:g} s",
                f"more than {OSCILLATION_REVERSALS} of over {OSCILLATION_DEG:g}°",
            )
        for name in ("dynamics", "tcu"):
            if status[name].get("state") == "FAULT":
                out[f"fault-{name}"] = ("alarm", name, f"{name} reports FAULT", "state FAULT")
        return out
