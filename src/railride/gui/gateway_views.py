"""What the gateway tells the browsers: the run, the recording, its configuration and
status as JSON-ready views, and the frames it sends them (a snapshot or an event).

`GatewayViews` is the browser side of `railride.gui.gateway.Gateway`, which holds the
state these read (set up in its constructor) and takes the packets from the protocol.
"""

from __future__ import annotations

import time
from dataclasses import asdict
from pathlib import Path
from typing import Any

from railride.control.tilt import STRATEGIES
from railride.files import to_json
from railride.gui.alarms import AlarmLog
from railride.gui.clients import Client
from railride.gui.commands import Settings, run_table
from railride.gui.context import Context
from railride.gui.export import Outputs
from railride.gui.monitor import Monitor
from railride.realtime.link import Endpoint
from railride.track.linefile import shipped_lines
from railride.vehicles import shipped as shipped_vehicles


class GatewayViews:
    """The gateway's views and frames to the browsers (a part of
    `railride.gui.gateway.Gateway`, whose constructor sets the attributes below).

    Attributes
    ----------
    settings : railride.gui.commands.Settings
        The operator's settings of the run.
    platform : object or None
        The motion platform (its ``geometry`` and ``home_length``, m); None: none.
    restart_processes : callable or None
        Restarts the processes on new settings; None when the gateway does not own them.
    busy : bool
        A restart is under way.
    context : railride.gui.context.Context
        Line and car of the current settings.
    choices : dict of str to Path
        The scenario files the operator may load, by label.
    chosen : str or None
        The label of the scenario file loaded; None: none.
    monitor : railride.gui.monitor.Monitor
        What the gateway has heard from the simulation.
    outputs : railride.gui.export.Outputs
        The recording and the run reports.
    log_book : railride.gui.alarms.AlarmLog
        The alarm log.
    link : railride.realtime.link.Endpoint
        The UDP subscription (its counters).
    clients : set of railride.gui.clients.Client
        The browsers connected.
    start : float
        When the gateway started (s, `time.monotonic`).
    frames, commands_sent, errors, skipped_gone, too_slow : int
        Frames sent, commands sent, errors (browser messages refused, drains that failed),
        frames skipped for browsers since disconnected, browsers dropped for not keeping up.
    """

    settings: Settings
    platform: Any
    restart_processes: Any
    busy: bool
    context: Context
    choices: dict[str, Path]
    chosen: str | None
    monitor: Monitor
    outputs: Outputs
    log_book: AlarmLog
    link: Endpoint
    clients: set[Client]
    start: float
    frames: int
    commands_sent: int
    errors: int
    skipped_gone: int
    too_slow: int

    def run_view(self) -> dict:
        """The run as the browsers show it.

        Returns
        -------
        dict
            ``state``: the dynamics server's run state (its name; None when it is not
            heard), ``connected``: whether it is heard, ``t``: the newest simulation time
            (s; None before any).
        """
        state = self.monitor.run_state
        connected = self.monitor.alive("dynamics", time.monotonic()) and state is not None
        return {
            "state": state.name if connected and state is not None else None,
            "connected": connected,
            "t": self.monitor.latest["t"] if self.monitor.latest else None,
        }

    def recording_view(self) -> dict:
        """The recording as the browsers show it.

        Returns
        -------
        dict
            ``on``: whether it records, ``file``: the recording's path and ``url``: where
            the browser downloads it (both None when it does not record).
        """
        path = self.outputs.recording
        return {
            "on": path is not None,
            "file": None if path is None else str(path),
            "url": None if path is None else f"/files/{self.outputs.relative(path)}",
        }

    def post_log(self, entries: list[dict]) -> None:
        """The alarm log's new or changed entries to every browser, one event each.

        Parameters
        ----------
        entries : list of dict
            Entries of the alarm log (`railride.gui.alarms.AlarmLog`).
        """
        for entry in entries:
            self.event({"type": "log", "d": entry})

    def _text(self, message: dict) -> str:
        self.frames += 1
        return to_json(message, separators=(",", ":"))

    def stream(self, kind: str, message: dict) -> None:
        """A snapshot to every browser (a newer one replaces one not yet sent).

        Parameters
        ----------
        kind : str
            The kind of snapshot (``"sample"``, ``"status"``): a newer one of the same
            kind replaces it.
        message : dict
            The message, JSON-ready (sent as one text frame).
        """
        if self.clients:
            text = self._text(message)
            for client in list(self.clients):
                client.stream(kind, text)

    def event(self, message: dict) -> None:
        """A message every browser must get, in order (`Client.event`).

        Parameters
        ----------
        message : dict
            The message, JSON-ready (sent as one text frame).
        """
        if self.clients:
            text = self._text(message)
            for client in list(self.clients):
                client.event(text)

    def config(self) -> dict:
        """What the operator page offers and the run's configuration.

        Returns
        -------
        dict
            The settings, the shipped lines, vehicles and tilt strategies, whether the
            gateway can restart the processes and is restarting, the line's top speed
            (m/s), the vehicle, the line's URL, the platform's lengths (m; None without
            one), the run's end, the run table and the scenario files offered and loaded.
        """
        platform = None
        if self.platform is not None:
            g = self.platform.geometry
            platform = {
                "min_length": g.min_length,
                "max_length": g.max_length,
                "margin": g.margin,
                "home_length": self.platform.home_length,
            }
        return {
            "settings": asdict(self.settings),
            "lines": shipped_lines(),
            "vehicles": shipped_vehicles(),
            "strategies": list(STRATEGIES),
            "can_restart": self.restart_processes is not None,
            "busy": self.busy,
            "speed_max": self.context.speed_max,
            "vehicle": self.context.vehicle,
            "line_url": f"/api/line?g={self.context.generation}",
            "platform": platform,
            "run_end": self.context.run_end,
            "run_table": run_table(),
            "scenarios": list(self.choices),
            "scenario_file": self.chosen,
        }

    def gateway_status(self) -> dict:
        """The gateway's own counters.

        Returns
        -------
        dict
            Uptime (s), browsers connected, frames sent and skipped, the longest queue of
            events waiting, browsers dropped as too slow, commands sent, errors (browser
            messages refused, drains that failed), and the UDP datagrams received,
            dropped and lost.
        """
        return {
            "alive": True,
            "uptime": round(time.monotonic() - self.start, 1),
            "clients": len(self.clients),
            "frames": self.frames,
            "skipped": self.skipped_gone + sum(c.skipped for c in self.clients),
            "events_waiting": max((c.waiting for c in self.clients), default=0),
            "too_slow": self.too_slow,
            "commands": self.commands_sent,
            "errors": self.errors,
            "udp_received": self.link.counters.received,
            "udp_dropped": self.link.counters.dropped,
            "udp_lost": self.link.counters.lost,
        }

    def status(self) -> dict:
        """The status frame: the simulation's (`railride.gui.monitor.Monitor.status`) with
        the gateway's counters and each 3D view's frame rate, scale, delay and skips.

        Returns
        -------
        dict
            The status, JSON-ready.
        """
        views = [
            {"fps": c.fps, "scale": c.scale, "delay_ms": c.delay_ms, "skipped": c.skipped}
            for c in self.clients
            if c.kind == "view"
        ]
        return self.monitor.status(time.monotonic(), self.gateway_status(), views)

    def hello(self) -> dict:
        """The first message to a browser that connects: everything it shows.

        Returns
        -------
        dict
            The configuration, the plot history, the transition results, the status, the
            run, the alarm log and the recording.
        """
        return {
            "type": "hello",
            "config": self.config(),
            "history": list(self.monitor.history),
            "results": self.monitor.transitions.results,
            "status": self.status(),
            "run": self.run_view(),
            "log": list(self.log_book.entries.values()),
            "recording": self.recording_view(),
        }
