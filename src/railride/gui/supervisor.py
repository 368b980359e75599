"""The simulator's child processes on loopback, started, stopped and restarted together.

`Processes` runs one set — dynamics server, reference TCU, motion base (optional) — for
a scenario file, each in its own process and session, plus a recorder that outlives
restarts. A scenario the operator changes (line, vehicle, tilt strategy, compensation,
motion base, internal or external TCU at start) is written to a scenario file in a
private folder and the set is restarted on it: the real-time processes never learn
about the GUI, they only see their command line and the protocol.

Ports are base + 0…5: sim, TCU, motion, view (recorder), actuators, GUI gateway.
"""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass
from pathlib import Path

from railride.gui.commands import Settings
from railride.scenario.curving import CurvingScenario
from railride.track.linefile import shipped_lines
from railride.vehicles import shipped as shipped_vehicles

# exit codes of a child stopped by SIGTERM (a KeyboardInterrupt once `railride.cli.main`
# runs; the signal itself before that)
STOPPED_OK = (0, 130, -signal.SIGINT, -signal.SIGTERM)
STOP_TIMEOUT = 10.0  # s a child gets to stop before it is killed


@dataclass(frozen=True)
class Ports:
    """The simulator's UDP ports on ``host``: base + 0…5.

    Attributes
    ----------
    base : int
        The first UDP port (the dynamics server's).
    host : str
        The host they are on (loopback).
    """

    base: int
    host: str = "127.0.0.1"

    def address(self, offset: int) -> str:
        """The address of port base + ``offset``.

        Parameters
        ----------
        offset : int
            0 … 5: sim, TCU, motion, view, actuators, GUI gateway.

        Returns
        -------
        str
            ``HOST:PORT``.

        Examples
        --------
        >>> Ports(47100).address(5)
        '127.0.0.1:47105'
        """
        return f"{self.host}:{self.base + offset}"

    sim = property(lambda self: self.address(0))
    tcu = property(lambda self: self.address(1))
    motion = property(lambda self: self.address(2))
    view = property(lambda self: self.address(3))
    actuators = property(lambda self: self.address(4))
    gui = property(lambda self: self.address(5))


def _toml_value(value) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value)
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    raise TypeError(f"cannot write {value!r} to TOML")


def to_toml(data: dict) -> str:
    """A TOML document for a dict of scalars, lists and one level of tables (None left out).

    Parameters
    ----------
    data : dict
        Keys to scalars (bool, int, float, str), lists of them, or dicts of them (tables).

    Returns
    -------
    str
        The TOML text.

    Raises
    ------
    TypeError
        A value of another type.

    Examples
    --------
    >>> print(to_toml({"kind": "curving", "end_km": None, "tilt": {"compensation": 0.7}}))
    kind = "curving"
    <BLANKLINE>
    [tilt]
    compensation = 0.7
    <BLANKLINE>
    """
    lines, tables = [], []
    for key, value in data.items():
        if isinstance(value, dict):
            tables.append((key, value))
        elif value is not None:
            lines.append(f"{key} = {_toml_value(value)}")
    for name, table in tables:
        lines.append(f"\n[{name}]")
        lines.extend(f"{k} = {_toml_value(v)}" for k, v in table.items() if v is not None)
    return "\n".join(lines) + "\n"


def scenario_file(
    scenario: CurvingScenario, base: Path | None, settings: Settings, folder: Path
) -> Path:
    """``scenario`` with the operator's settings, written to ``folder``; vehicle and line
    paths made absolute (the vehicle relative to ``base``, the line to the working
    directory, as the simulator reads them).

    Parameters
    ----------
    scenario : CurvingScenario
        The scenario running.
    base : Path or None
        The folder its vehicle path is relative to.
    settings : Settings
        The operator's settings (line, vehicle, strategy, compensation).
    folder : Path
        The folder written to (`Processes.folder`).

    Returns
    -------
    Path
        ``folder/scenario.toml``.
    """
    data = scenario.model_dump()
    vehicle = settings.vehicle
    if vehicle not in shipped_vehicles() and base is not None and not Path(vehicle).is_absolute():
        vehicle = str((base / vehicle).resolve())
    line = settings.line
    if line not in shipped_lines() and not Path(line).is_absolute():  # a shipped name wins
        line = str(Path(line).resolve())
    if settings.line != scenario.line:  # its start and end were on its own line
        data.update(start_km=None, end_km=None)
    data.update(vehicle=vehicle, line=line)
    data["tilt"].update(strategy=settings.strategy, compensation=settings.compensation)
    path = folder / "scenario.toml"
    path.write_text(to_toml(data))
    return path


class Processes:
    """The child processes of `railride simulator`.

    ``motion_args(listen, status, send)`` gives the motion node's arguments (None when
    no motion base is installed); ``gui`` adds the gateway's port to the subscribers;
    ``autostart``: the dynamics server drives off at once (else it waits, READY).

    Parameters
    ----------
    ports : Ports
        The UDP ports.
    motion_args : callable
        ``motion_args(listen, status, send)`` → list of str, or None.
    record : Path or None
        The view port's capture file, or None for no recorder.
    gui : bool
        Whether the GUI gateway subscribes (base + 5).
    log : callable, optional
        Takes one line (str); default stderr.
    autostart : bool, optional
        Whether the dynamics server drives off at once.
    key : str, optional
        The shared key file passed to sim and TCU (``''``: none).
    """

    def __init__(
        self,
        ports: Ports,
        motion_args,
        record: Path | None,
        gui: bool,
        log=lambda text: print(text, file=sys.stderr, flush=True),
        autostart: bool = False,
        key: str = "",
    ):
        self.ports, self.motion_args, self.record, self.gui, self.log = (
            ports,
            motion_args,
            record,
            gui,
            log,
        )
        self.key = ["--key", key] if key else []  # the shared key file, passed to sim and TCU
        self.autostart = autostart
        self.head = [sys.executable, "-m", "railride"]
        self.children: dict[str, subprocess.Popen] = {}
        self.recorder: subprocess.Popen | None = None
        self.codes: dict[str, list[int]] = {}
        self._lock = threading.Lock()
        self._folder = tempfile.TemporaryDirectory(prefix="railride-simulator-")

    @property
    def folder(self) -> Path:
        """Private folder for the scenario files written for restarts."""
        return Path(self._folder.name)

    def commands(
        self, scenario: Path | None, motion: bool, internal_tcu: bool, duration: float | None
    ) -> dict[str, list[str]]:
        """The command line of each child, by name (the dynamics server last).

        Parameters
        ----------
        scenario : Path or None
            The scenario file (None: the default scenario).
        motion : bool
            Whether to run the motion base (when installed).
        internal_tcu : bool
            Whether the dynamics server runs the TCU inside.
        duration : float or None
            The dynamics server's ``--duration`` (s).

        Returns
        -------
        dict of str to list of str
            ``tcu``, ``motion`` (if it runs) and ``sim`` command lines.
        """
        p, head = self.ports, self.head
        extra = [] if scenario is None else [str(scenario)]
        gui_to = ["--to", p.gui] if self.gui else []
        commands = {
            "tcu": head
            + [
                "tcu",
                *extra,
                *self.key,
                "--bind",
                p.tcu,
                "--sim",
                p.sim,
                "--monitor",
                p.view,
                *(["--monitor", p.gui] if self.gui else []),
            ]
        }
        args = (
            self.motion_args(p.motion, p.gui if self.gui else p.view, p.actuators)
            if motion
            else None
        )
        if args is not None:
            commands["motion"] = head + args
        commands["sim"] = head + [
            "sim",
            *extra,
            *self.key,
            "--bind",
            p.sim,
            "--tcu",
            p.tcu,
            *(["--to", p.motion] if args is not None else []),
            "--to",
            p.view,
            *gui_to,
            *([] if duration is None else ["--duration", str(duration)]),
            *(["--internal-tcu"] if internal_tcu else []),
            *(["--autostart"] if self.autostart else []),
        ]
        return commands

    def start(
        self, scenario: Path | None, motion: bool, internal_tcu: bool, duration: float | None
    ) -> list[str]:
        """Start the set (and the recorder, once); the names started.

        Parameters
        ----------
        scenario : Path or None
            The scenario file (None: the default scenario).
        motion : bool
            Whether to run the motion base (when installed).
        internal_tcu : bool
            Whether the dynamics server runs the TCU inside.
        duration : float or None
            The dynamics server's ``--duration`` (s).

        Returns
        -------
        list of str
            The children started (`commands`' names).
        """
        with self._lock:
            if self.record is not None and self.recorder is None:
                self.recorder = subprocess.Popen(
                    self.head + ["record", str(self.record), "--bind", self.ports.view],
                    start_new_session=True,
                )
            commands = self.commands(scenario, motion, internal_tcu, duration)
            self.children = {
                name: subprocess.Popen(cmd, start_new_session=True)
                for name, cmd in commands.items()
            }
            return list(commands)

    def sim_exited(self) -> bool:
        """True once the dynamics server has ended by itself (e.g. its --duration).

        Returns
        -------
        bool
            False while it runs, during a restart and before the first start.
        """
        sim = self.children.get("sim")
        return sim is not None and not self._lock.locked() and sim.poll() is not None

    def stop(self, recorder: bool = False) -> None:
        """Stop every child (and the recorder if asked) one after the other, the
        dynamics server first, the recorder last: SIGTERM (SIGINT may be ignored, as in a
        process started in the background), wait, kill after `STOP_TIMEOUT`. One at a
        time, because each prints its summary line on the shared stdout as it stops, and
        a line longer than a pipe's atomic write (4 kB; the dynamics server's is 5–6 kB)
        could be interleaved with another's.

        Parameters
        ----------
        recorder : bool, optional
            Whether to stop the recorder too.
        """
        with self._lock:
            children = dict(reversed(self.children.items()))  # started with the dynamics last
            if recorder and self.recorder is not None:
                children["record"] = self.recorder
                self.recorder = None
            self.children = {}
            for name, child in children.items():
                if child.poll() is None:
                    child.send_signal(signal.SIGTERM)
                try:
                    code = child.wait(timeout=STOP_TIMEOUT)
                except subprocess.TimeoutExpired:
                    child.kill()
                    code = child.wait()
                self.codes.setdefault(name, []).append(code)

    def failures(self) -> dict[str, list[int]]:
        """Exit codes other than a clean stop, by child.

        Returns
        -------
        dict of str to list of int
            Child name → its exit codes not in `STOPPED_OK`.
        """
        return {
            n: [c for c in codes if c not in STOPPED_OK]
            for n, codes in self.codes.items()
            if any(c not in STOPPED_OK for c in codes)
        }

    def close(self) -> None:
        """Stop every child and the recorder; remove the private folder."""
        self.stop(recorder=True)
        self._folder.cleanup()


class Simulator:
    """The processes run on the operator's settings, restartable on new ones, within an
    overall ``duration`` (s of wall time; None: until stopped).

    Parameters
    ----------
    processes : Processes
        The children.
    scenario : CurvingScenario
        The scenario at the start.
    base : Path or None
        Its file's folder (vehicle paths are relative to it).
    source : Path or None
        The user's scenario file (None: the default scenario).
    duration : float or None
        Overall wall time (s), or None.
    """

    def __init__(
        self,
        processes: Processes,
        scenario: CurvingScenario,
        base: Path | None,
        source: Path | None,
        duration: float | None,
    ):
        self.processes, self.scenario, self.base, self.source = processes, scenario, base, source
        self.end = None if duration is None else time.monotonic() + duration
        self.restarts = 0

    def remaining(self) -> float | None:
        """The wall time left of the overall ``duration``.

        Returns
        -------
        float or None
            Seconds left (at least 1 ms), or None without a duration.
        """
        return None if self.end is None else max(self.end - time.monotonic(), 0.001)

    def start(self, settings: Settings, path: Path | None = None) -> list[str]:
        """Start on ``settings`` from scenario file ``path`` (None: write one).

        Parameters
        ----------
        settings : Settings
            The operator's settings.
        path : Path or None, optional
            A scenario file; None to write one from ``settings`` (`scenario_file`).

        Returns
        -------
        list of str
            The children started.
        """
        if path is None:
            path = scenario_file(self.scenario, self.base, settings, self.processes.folder)
        return self.processes.start(
            path, settings.motion, not settings.external_tcu, self.remaining()
        )

    def first(self, settings: Settings) -> list[str]:
        """The first start, on the user's own scenario file (None: the default scenario).

        Parameters
        ----------
        settings : Settings
            The operator's settings (motion, TCU).

        Returns
        -------
        list of str
            The children started.
        """
        return self.processes.start(
            self.source, settings.motion, not settings.external_tcu, self.remaining()
        )

    def restart(self, settings: Settings, scenario=None) -> None:
        """Stop the set, then start it on ``settings`` (blocking, seconds); ``scenario``:
        (CurvingScenario, its folder) of a scenario file the operator chose instead.

        Parameters
        ----------
        settings : Settings
            The new settings.
        scenario : tuple of (CurvingScenario, Path) or None, optional
            A scenario the operator chose and its folder; None to keep the current one.
        """
        if scenario is not None:
            self.scenario, self.base = scenario
        self.processes.log(
            f"simulator: restarting on {settings.line}, {settings.vehicle}, "
            f"{settings.strategy}, motion {'on' if settings.motion else 'off'}"
        )
        self.processes.stop()
        self.restarts += 1
        self.start(settings)
