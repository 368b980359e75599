"""The gateway: a protocol subscriber that serves the operator GUI and the 3D view.

One asyncio process (Tornado: HTTP, static files and WebSocket in one event loop). The
UDP socket is drained every `POLL_PERIOD` (some 700 datagrams a second arrive; waking
for each would cost more than handling them); at most one plot sample per 20 ms, of the
newest state drained, goes to every browser, as one JSON text frame built once. Per browser (`railride.gui.clients`)
samples and status are newest-only while a write is pending (skipped frames counted),
and events (run-state changes, P_CT, the alarm log, replies, scenario changes) queue in
order, bounded, so a stalled or slow browser costs the gateway little and the
simulation nothing at all: the real-time processes only ever send UDP to the gateway's
port. The gateway also raises the alarms (`railride.gui.alarms`), records what it
receives and writes a run report at a stop or the end of the line
(`railride.gui.export`).

The HTTP side (pages, API, WebSocket, the access checks) is `railride.gui.web`; the
operator's requests are `railride.gui.operator_requests`; the views and frames the gateway
sends the browsers (run, configuration, status) are `railride.gui.gateway_views`.
"""

from __future__ import annotations

import asyncio
import json
import struct
import sys
import time
from dataclasses import replace
from pathlib import Path

from tornado.httpserver import HTTPServer

from railride.gui.access import Access, clip
from railride.gui.alarms import AlarmLog, Checks
from railride.gui.clients import Client
from railride.gui.commands import (
    Settings,
    allowed_folders,
    scenario_choices,
    settings_command,
)
from railride.gui.context import build_context
from railride.gui.dome import CalibrationFile, load_calibration
from railride.gui.export import Outputs, write_report
from railride.gui.gateway_views import GatewayViews
from railride.gui.monitor import Monitor
from railride.gui.web import application, serve_http
from railride.realtime.link import Endpoint, Packet
from railride.realtime.protocol import (
    MAX_DATAGRAM,
    MsgType,
    ProtocolError,
    Set,
    VehicleFlag,
    decode,
    decode_header,
)

STATIC = Path(__file__).parent / "static"
STATUS_PERIOD = 0.5  # s between status frames to the browsers
POLL_PERIOD = 0.01  # s between drains of the UDP socket (adds ≤ 10 ms to the display delay)
TYPE = struct.Struct("<H")  # the header's message type, at offset 6
SEND_BUFFER = 64 * 1024  # bytes of kernel send buffer per browser (≈ 1 s of frames)


class Gateway(GatewayViews):
    """Subscriber on ``listen`` (host, port); operator commands to ``targets``;
    MOTION_STATUS datagrams also relayed verbatim to ``relay`` (the recorder, which the
    motion node cannot address as well). ``restart(settings)`` (blocking, run in a
    thread) restarts the processes on new settings; None when this gateway does not own
    them (then only runtime settings can change). Line and vehicle files the browser
    names are read only from ``base`` (the scenario file's folder) and ``folders``. With
    ``key`` (bytes, `railride.realtime.link.read_key`) the gateway signs its commands and
    drops datagrams without a valid tag, as every keyed node does (docs/security.md).
    Its views and frames to the browsers are `railride.gui.gateway_views.GatewayViews`.

    Parameters
    ----------
    settings : railride.gui.commands.Settings
        The operator's settings of the run (line, vehicle, tilt, speed, …).
    base : Path or None
        The scenario file's folder (its scenarios are offered too); None: none.
    listen : tuple of (str, int)
        Host and UDP port the gateway subscribes on.
    targets : iterable of tuple of (str, int)
        Where its OPERATOR_COMMANDs go (host, UDP port).
    relay : iterable of tuple of (str, int), optional
        Where MOTION_STATUS datagrams are relayed verbatim; default nowhere.
    restart : callable or None, optional
        ``restart(settings)``: restarts the processes (blocking); None: not owned.
    platform : railride.motion.platform.Platform or None, optional
        The motion platform (its lengths go to the browsers); None: none.
    output : Path, optional
        Folder of the recordings and run reports; default ``simulator-runs``.
    log : callable, optional
        Takes one line (str); default stderr.
    folders : iterable of Path, optional
        Further folders whose line and vehicle files a browser may name.
    key : bytes or None, optional
        The shared key of a keyed simulation; None: unkeyed.
    dome : railride.gui.dome.CalibrationFile or None, optional
        The dome's calibration; None: the shipped one (`railride.gui.dome.load_calibration`).
    """

    def __init__(
        self,
        settings: Settings,
        base: Path | None,
        listen,
        targets,
        relay=(),
        restart=None,
        platform=None,
        output: Path = Path("simulator-runs"),
        log=lambda text: print(text, file=sys.stderr, flush=True),
        folders=(),
        key: bytes | None = None,
        dome: CalibrationFile | None = None,
    ):
        self.dome = load_calibration() if dome is None else dome  # the dome's projectors
        self.settings, self.base, self.targets, self.relay = (
            settings,
            base,
            list(targets),
            list(relay),
        )
        self.folders = allowed_folders(base, folders)
        self.restart_processes = restart
        self.log = lambda text: log(clip(text))  # lines quoting a browser's message are bounded
        self.platform = platform
        self.context = build_context(settings, 0)
        self.monitor = Monitor(
            json.loads(self.context.line_json), self.context.floor_gain, settings.compensation
        )
        self.link = Endpoint(listen, key=key)
        self.clients: set[Client] = set()
        self.busy = False  # a restart is under way
        self.commands_sent = self.errors = self.frames = 0
        self.skipped_gone = 0  # frames skipped for browsers since disconnected
        self.start = time.monotonic()
        self._session: int | None = None
        self._resets = 0
        self._run_key: tuple[str | None, bool] | None = None
        self._refused: str | None = None  # the last reason logged why Cc is not computed
        self.log_book, self.checks = AlarmLog(), Checks()
        self.outputs = Outputs(output)
        self.choices = scenario_choices([base] if base is not None else [])
        self.chosen: str | None = None  # the scenario file loaded from the choices
        self.too_slow = 0  # browsers disconnected for not keeping up with the events
        self._server: HTTPServer | None = None
        self.access: Access | None = None
        self.ping_s = 5.0  # s: WebSocket ping interval and timeout (a dead browser is dropped)
        self._tasks: list = []

    # ---- protocol side -------------------------------------------------------------
    def _drain(self) -> list[Packet]:
        """Every datagram waiting, as `Endpoint.poll` does (with a key: tags checked), except
        that TILT_COMMANDs (the TCU's 500 Hz monitor copies, only counted here) are not
        decoded past the header."""
        link, packets = self.link, list[Packet]()
        while True:
            try:
                data, source = link.sock.recvfrom(MAX_DATAGRAM + 1)
            except (BlockingIOError, InterruptedError):
                return packets
            except OSError:
                continue
            if link.signer is not None:  # keyed: only datagrams with a valid tag go on
                body = link.signer.verify(data)
                if body is None:
                    link.counters.unauthenticated += 1
                    continue
                data = bytes(body)  # recorded and relayed without the tag (re-signed)
            self.outputs.tap(data, source, time.monotonic_ns())
            if (
                self.relay
                and len(data) >= 8
                and TYPE.unpack_from(data, 6)[0] == MsgType.MOTION_STATUS
            ):
                link.send_raw(data, self.relay)
            try:
                if len(data) >= 8 and TYPE.unpack_from(data, 6)[0] == MsgType.TILT_COMMAND:
                    header, message = decode_header(data), None
                else:
                    header, message = decode(data)
            except ProtocolError as exc:
                kind = "version" if str(exc).startswith("version") else "malformed"
                setattr(link.counters, kind, getattr(link.counters, kind) + 1)
                continue
            if link.tracker.accept(header):
                link.counters.received += 1
                packets.append(Packet(header, message, source, 0))

    def _on_udp(self) -> None:
        """One drain: every packet to the monitor (events as they happen), then one plot
        sample of the newest state, if due."""
        now = time.monotonic()
        for packet in self._drain():
            self.monitor.packet(packet, now)
            if (
                packet.header.type is MsgType.VEHICLE_STATE
                and packet.header.session != self._session
            ):
                self._new_session(packet)
            if self.monitor.resets != self._resets:
                self._resets = self.monitor.resets
                self.event({"type": "reset"})
            self._run_events()
        sample = self.monitor.sample(now)
        if sample is not None:
            self.stream("sample", {"type": "sample", "d": sample})
        refused = self.monitor.comfort.refused
        if refused is not None and refused != self._refused:
            self._refused = refused
            self.post_log([self.log_book.note("gateway", refused, self.run_view()["t"])])
        if self.monitor.new_results:
            for result in self.monitor.new_results:
                self.event({"type": "pct", "d": result})
            self.monitor.new_results.clear()

    def _new_session(self, packet) -> None:
        """A new dynamics session. The first one seen by a gateway that does not own the
        processes: adopt its tilt and TCU flags; any other: give it the operator's runtime
        settings (tilt, compensation, TCU, speed), e.g. after a restart."""
        first = self._session is None
        self._session = packet.header.session
        flags = packet.message.flags
        if first and self.restart_processes is None:
            self.settings = replace(
                self.settings,
                tilt=bool(flags & VehicleFlag.TILT_ENABLED),
                external_tcu=bool(flags & VehicleFlag.TCU_EXTERNAL),
            )
        else:
            bits = (
                Set.TILT
                | Set.COMPENSATION
                | (Set.LINE_SPEED if self.settings.speed is None else Set.SPEED)
            )
            if bool(flags & VehicleFlag.TCU_EXTERNAL) != self.settings.external_tcu:
                bits |= Set.TCU  # (it makes the dynamics wait for a fresh tilt command)
            self.send(settings_command(self.settings, bits))

    def send(self, command) -> None:
        """An OPERATOR_COMMAND to the simulation (UDP, never blocks), to every target.

        Parameters
        ----------
        command : railride.realtime.protocol.OperatorCommand
            The command, stamped with the newest simulation time heard (s).
        """
        t = self.monitor.latest["t"] if self.monitor.latest else 0.0
        self.link.send(command, self.targets, t)
        self.commands_sent += 1

    # ---- events: the run state and the simulator's presence ---------------------------
    def _run_events(self) -> None:
        """An event to every browser when the run state or the simulator's presence changes."""
        view = self.run_view()
        key = (view["state"], view["connected"])
        if key != self._run_key:
            before = self._run_key[0] if self._run_key is not None else None
            if view["connected"]:
                text = (
                    f"run {before} → {view['state']}"
                    if before is not None
                    else f"simulator connected, run {view['state']}"
                )
                self.post_log([self.log_book.note("dynamics", text, view["t"])])
            self._run_key = key
            self.event({"type": "run", **view})
            if view["state"] in ("STOPPED", "ARRIVED") and before != view["state"]:
                self._tasks.append(asyncio.ensure_future(self._report(view["state"])))

    async def _report(self, state: str) -> None:
        """The run report at a stop or the end of the line (written off the event loop)."""
        folder = self.outputs.report_folder(self.settings.name, state)
        args = (
            folder,
            self.settings,
            state,
            list(self.monitor.history),
            list(self.monitor.transitions.results),
            list(self.log_book.entries.values()),
        )
        try:
            await asyncio.get_running_loop().run_in_executor(None, write_report, *args)
        except OSError as exc:
            self.post_log(
                self.log_book.update(
                    {
                        "report": (
                            "warning",
                            "gateway",
                            f"run report not written: {exc}",
                            folder.as_posix(),
                        )
                    },
                    None,
                )
            )
            return
        self.post_log([self.log_book.note("gateway", f"report written to {folder}")])
        self.event(
            {
                "type": "report",
                "folder": str(folder),
                "url": f"/files/{self.outputs.relative(folder)}/summary.json",
            }
        )

    def _check_alarms(self, status: dict) -> None:
        samples = list(self.monitor.history)[-300:]  # 6 s at 50 Hz
        conditions = self.checks.evaluate(status, samples, self.settings, time.monotonic())
        self.post_log(self.log_book.update(conditions, self.run_view()["t"]))

    # ---- serving ---------------------------------------------------------------------
    def listen(self, http, fallback: bool = False, token: str | None = None) -> tuple[str, int]:
        """Bind HTTP (the pages: `railride.gui.web.application`) and start reading UDP
        and sending status; ``self.access`` holds the address bound and the token.

        Parameters
        ----------
        http : tuple of (str, int)
            Host and TCP port; port 0 for any free one.
        fallback : bool, optional
            Serve on a free port if ``http``'s is in use (`serve_http`).
        token : str or None, optional
            The access token (`railride.gui.access.Access.for_bind`).

        Returns
        -------
        host, port : str, int
            The HTTP address bound.

        Raises
        ------
        InputError
            The address cannot be bound (naming --http).
        """
        self._server, self.access = serve_http(application(self), http, fallback, self.log, token)
        self._tasks += [
            asyncio.ensure_future(self._udp_loop()),
            asyncio.ensure_future(self._status_loop()),
        ]
        return self.access.host, self.access.port

    async def _udp_loop(self) -> None:
        """Drain the socket every `POLL_PERIOD`. A failure handling one drain is logged
        (once per message) and counted; the subscription goes on."""
        failures: set[str] = set()
        while True:
            await asyncio.sleep(POLL_PERIOD)
            try:
                self._on_udp()
            except Exception as exc:  # a bug must not end the subscription silently
                self.errors += 1
                text = f"gui: error handling datagrams: {type(exc).__name__}: {exc}"
                if text not in failures and len(failures) < 100:
                    failures.add(text)
                    self.log(text)

    async def _status_loop(self) -> None:
        while True:
            await asyncio.sleep(STATUS_PERIOD)
            self._run_events()  # the simulator falling silent shows here
            status = self.status()
            self._check_alarms(status)
            self.stream("status", {"type": "status", "d": status})

    def close(self) -> None:
        """Stop: the loops, the HTTP server, every browser's socket, the recording (closed
        as a complete file) and the UDP socket."""
        for task in self._tasks:
            task.cancel()
        if self._server is not None:
            self._server.stop()
        for client in list(self.clients):
            client.handler.close()
        if self.outputs.recorder is not None:
            self.outputs.stop_recording()
        self.link.close()
