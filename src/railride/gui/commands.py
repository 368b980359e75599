"""Operator requests from the browser, validated, and turned into OPERATOR_COMMAND packets
or scenario changes. A bad request raises `CommandError` naming the field; the gateway
shows it in the browser and sends nothing.

Browser messages (JSON):

- ``{"type": "run", "action": "start" | "pause" | "resume" | "stop" | "reset"}``: refused
  with the reason when it does not apply in the run's state (`railride.realtime.run_control`)
- ``{"type": "set", ...}`` with any of ``speed_kmh`` (number, km/h, 0 … line limit),
  ``line_speed`` (true: follow the line's speed), ``tilt`` (bool), ``compensation``
  (0 … 1), ``tcu`` ("internal" | "external")
- ``{"type": "scenario", ...}`` with any of ``line``, ``vehicle`` (shipped name or a file
  in the simulator's allowed folders), ``strategy``, ``motion`` (bool), plus the ``set`` fields.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from railride.control.tilt import STRATEGIES
from railride.errors import InputError
from railride.gui.access import clip
from railride.realtime.protocol import Action, OperatorCommand, RunState, Set
from railride.realtime.run_control import RUN_STATES, Refused, transition
from railride.track.linefile import shipped_lines
from railride.vehicles import shipped as shipped_vehicles

ACTIONS = {
    "start": Action.START,
    "pause": Action.PAUSE,
    "resume": Action.RESUME,
    "stop": Action.STOP,
    "reset": Action.RESET,
}
SET_FIELDS = ("speed_kmh", "line_speed", "tilt", "compensation", "tcu")
SCENARIO_FIELDS = ("line", "vehicle", "strategy", "motion")


class CommandError(ValueError):
    """A request the gateway refuses: ``field`` names what is wrong.

    Parameters
    ----------
    field : str
        The field of the request that is wrong (``speed_kmh``, ``file``).
    message : str
        What is wrong and what was expected.
    """

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field, self.message = field, message


@dataclass(frozen=True)
class Settings:
    """What the operator has chosen. Runtime settings go over the protocol; scenario
    settings (line, vehicle, strategy, motion) need the processes restarted.

    Attributes
    ----------
    line : str
        The line: a shipped name or a file path.
    vehicle : str
        The vehicle: a shipped name or a file path.
    strategy : str
        The tilt strategy (one of `railride.control.tilt.STRATEGIES`).
    motion : bool
        Whether the motion base runs.
    compensation : float
        Tilt compensation, the share of the non-compensated acceleration tilted out (0 … 1).
    tilt : bool
        Whether tilt is enabled.
    external_tcu : bool
        Whether the tilt commands come from the TCU process (else the server's own).
    speed : float or None
        Speed setpoint (m/s); None to follow the line's speed.
    name : str
        The scenario's name (shown).
    irregularity : str
        The track irregularity, ``"family level"`` or ``"none"`` (shown).
    end_km : float or None
        Where the run ends (km along the line); None at the end of the line.
    """

    line: str
    vehicle: str
    strategy: str
    motion: bool
    compensation: float
    tilt: bool = True
    external_tcu: bool = True
    speed: float | None = None  # m/s setpoint; None: follow the line's speed
    name: str = ""  # the scenario's name (shown)
    irregularity: str = "none"  # the track irregularity (shown)
    end_km: float | None = None  # where the run ends (None: the end of the line)


EXAMPLES = Path(__file__).resolve().parents[3] / "examples"  # the shipped examples (a source tree)


def scenario_choices(folders: list[Path]) -> dict[str, Path]:
    """The curving scenarios the operator may load, by label (``folder/name.toml``): the
    shipped examples and the TOML files in ``folders``. Scenarios on wheel–rail contact
    (``contact = "wheel-rail"``) are for ``railride run`` and not offered: the real-time car
    follows the track.

    Parameters
    ----------
    folders : list of Path
        The allowed folders (``--allow-dir``) besides the shipped examples.

    Returns
    -------
    dict of str to Path
        Label → resolved scenario file, a folder's files in name order.
    """
    from railride.files import read_toml

    choices = {}
    for folder in [EXAMPLES, *folders]:
        for path in sorted(Path(folder).glob("*.toml")) if Path(folder).is_dir() else []:
            try:
                data = read_toml(path)
                if data.get("kind") == "curving" and data.get("contact", "follow") == "follow":
                    choices[f"{path.parent.name}/{path.name}"] = path.resolve()
            except (InputError, OSError):
                continue
    return choices


def load_choice(label, choices: dict[str, Path], motion: bool):
    """(settings, scenario, its folder, its file) of the scenario ``label`` names;
    `CommandError` naming ``file`` if it is not listed or does not load.

    Parameters
    ----------
    label : str
        The label, as `scenario_choices` makes it.
    choices : dict of str to Path
        The scenarios offered (`scenario_choices`).
    motion : bool
        Whether the motion base runs.

    Returns
    -------
    tuple
        (`Settings`, `CurvingScenario`, its folder (Path), its file (Path)).

    Raises
    ------
    CommandError
        A label not offered, or a scenario that does not load (field ``file``).
    """
    from railride.scenario.curving import load_scenario
    from railride.vehicles import resolve

    if label not in choices:
        raise CommandError(
            "file",
            f"{label!r} is not one of the scenarios offered ({', '.join(choices) or 'none'})",
        )
    path = choices[label]
    try:
        scenario, _ = load_scenario(path)
        vehicle = (
            scenario.vehicle
            if scenario.vehicle in shipped_vehicles()
            else str(resolve(scenario.vehicle, path.parent).resolve())
        )
    except InputError as exc:
        raise CommandError("file", f"{label}: {exc}") from None
    return scenario_settings(scenario, vehicle, motion), scenario, path.parent, path


def scenario_settings(scenario, vehicle: str, motion: bool) -> Settings:
    """The operator's settings at the start of ``scenario`` (a `CurvingScenario`; its
    vehicle resolved to ``vehicle``, a shipped name or a path).

    Parameters
    ----------
    scenario : railride.scenario.curving.CurvingScenario
        The scenario.
    vehicle : str
        Its vehicle, a shipped name or a resolved path.
    motion : bool
        Whether the motion base runs.

    Returns
    -------
    Settings
        Tilt on, the external TCU, the line's speed.
    """
    irr = scenario.irregularity
    return Settings(
        line=scenario.line,
        vehicle=vehicle,
        strategy=scenario.tilt.strategy,
        motion=motion,
        compensation=scenario.tilt.compensation,
        name=scenario.name,
        irregularity=f"{irr.family} {irr.level}" if irr.enabled else "none",
        end_km=scenario.end_km,
    )


def _bool(value, field: str) -> bool:
    if not isinstance(value, bool):
        raise CommandError(field, f"expected true or false, got {value!r}")
    return value


def _number(value, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise CommandError(field, f"expected a number, got {value!r}")
    try:
        number = float(value)
    except ValueError:
        raise CommandError(field, f"expected a number, got {value!r}") from None
    if not math.isfinite(number):
        raise CommandError(field, f"expected a finite number, got {value!r}")
    return number


def only(message: dict, allowed: tuple) -> None:
    """`CommandError` naming the first field of ``message`` not in ``allowed`` (besides
    ``type`` and the request ``id``).

    Parameters
    ----------
    message : dict
        The browser's request.
    allowed : tuple of str
        The fields it may carry.

    Raises
    ------
    CommandError
        A field not allowed, naming it.
    """
    extra = sorted(set(message) - set(allowed) - {"type", "id"})
    if extra:
        raise CommandError(extra[0], f"unknown field; expected one of {', '.join(allowed)}")


def run_command(message: dict, state: RunState | None) -> OperatorCommand:
    """START, PAUSE, RESUME, STOP or RESET, if it applies in the run's ``state`` (None:
    the dynamics server is not heard).

    Parameters
    ----------
    message : dict
        ``{"type": "run", "action": ...}``.
    state : RunState or None
        The run's state as last heard.

    Returns
    -------
    OperatorCommand
        The command to send.

    Raises
    ------
    CommandError
        An unknown field or action, no server heard, or an action the state refuses.
    """
    only(message, ("action",))
    action = message.get("action")
    if action not in ACTIONS:
        raise CommandError("action", f"expected one of {', '.join(ACTIONS)}, got {action!r}")
    if state is None:
        raise CommandError("action", f"{action} refused: the simulator is not connected")
    try:
        transition(state, ACTIONS[action])
    except Refused as exc:
        raise CommandError("action", str(exc)) from None
    return OperatorCommand(action=ACTIONS[action])


def run_table() -> dict:
    """For each run state, each action's refusal reason (None: it applies), for the
    buttons of the GUI.

    Returns
    -------
    dict of str to dict
        Run state name → action name → refusal reason (str) or None.
    """
    table: dict[str, dict[str, str | None]] = {}
    for state in RUN_STATES:
        table[state.name] = {}
        for name, action in ACTIONS.items():
            try:
                transition(state, action)
                table[state.name][name] = None
            except Refused as exc:
                table[state.name][name] = str(exc)
    return table


def apply_set(settings: Settings, message: dict, speed_max: float | None) -> Settings:
    """The settings with the runtime fields of ``message`` applied; ``speed_max`` (m/s)
    is the line's limit (None: the line has none).

    Parameters
    ----------
    settings : Settings
        The current settings.
    message : dict
        The ``set`` request (the module's docstring): ``speed_kmh`` in km/h.
    speed_max : float or None
        The line's speed limit (m/s), or None.

    Returns
    -------
    Settings
        The new settings.

    Raises
    ------
    CommandError
        A field of the wrong type or out of range, naming it.
    """
    changes: dict[str, Any] = {}
    if "speed_kmh" in message:
        v = _number(message["speed_kmh"], "speed_kmh")
        if v < 0:
            raise CommandError("speed_kmh", f"must be >= 0 km/h, got {v:g}")
        if speed_max is not None and v / 3.6 > speed_max + 1e-9:
            raise CommandError(
                "speed_kmh",
                f"{v:g} km/h is above the line's speed limit of {3.6 * speed_max:.0f} km/h",
            )
        changes["speed"] = v / 3.6
    if "line_speed" in message:
        if _bool(message["line_speed"], "line_speed"):
            changes["speed"] = None
    if "tilt" in message:
        changes["tilt"] = _bool(message["tilt"], "tilt")
    if "compensation" in message:
        c = _number(message["compensation"], "compensation")
        if not 0.0 <= c <= 1.0:
            raise CommandError("compensation", f"must be between 0 and 1, got {c:g}")
        changes["compensation"] = c
    if "tcu" in message:
        if message["tcu"] not in ("internal", "external"):
            raise CommandError("tcu", f"expected 'internal' or 'external', got {message['tcu']!r}")
        changes["external_tcu"] = message["tcu"] == "external"
    return replace(settings, **changes)


def set_command(settings: Settings, message: dict) -> OperatorCommand:
    """The OPERATOR_COMMAND that applies the runtime fields present in ``message``.

    Parameters
    ----------
    settings : Settings
        The settings after `apply_set`.
    message : dict
        The ``set`` request: its fields choose the `Set` bits.

    Returns
    -------
    OperatorCommand
        The command to send.
    """
    bits = 0
    if "speed_kmh" in message or "line_speed" in message:
        bits |= Set.LINE_SPEED if settings.speed is None else Set.SPEED
    if "tilt" in message:
        bits |= Set.TILT
    if "compensation" in message:
        bits |= Set.COMPENSATION
    if "tcu" in message:
        bits |= Set.TCU
    return settings_command(settings, bits)


def settings_command(settings: Settings, bits: int | None = None) -> OperatorCommand:
    """An OPERATOR_COMMAND carrying ``settings`` (all runtime fields unless ``bits``).

    Parameters
    ----------
    settings : Settings
        The settings to send.
    bits : int or None, optional
        The `Set` bits of the fields to apply; None for every runtime field.

    Returns
    -------
    OperatorCommand
        The command, action NONE.
    """
    if bits is None:
        bits = (
            Set.TILT
            | Set.COMPENSATION
            | Set.TCU
            | (Set.LINE_SPEED if settings.speed is None else Set.SPEED)
        )
    return OperatorCommand(
        action=Action.NONE,
        set=int(bits),
        speed_setpoint=settings.speed or 0.0,
        tilt_enabled=int(settings.tilt),
        tcu_external=int(settings.external_tcu),
        compensation=settings.compensation,
    )


def allowed_folders(base: Path | None, folders=()) -> tuple[Path, ...]:
    """The folders whose files a browser may name: ``base`` (the scenario file's) and
    ``folders``, resolved.

    Parameters
    ----------
    base : Path or None
        The scenario file's folder, or None.
    folders : iterable of Path, optional
        The ``--allow-dir`` folders.

    Returns
    -------
    tuple of Path
        The folders, resolved.
    """
    return tuple(Path(f).resolve() for f in ([base] if base is not None else []) + list(folders))


def _name_or_path(value, field: str, shipped: list[str], folders: tuple[Path, ...]) -> str:
    """A shipped name, or a file inside one of ``folders`` (a relative path is taken
    from each folder in turn). Anything else, present or not, gets the same refusal:
    the browser learns nothing of the host's other files."""
    if not isinstance(value, str) or not value.strip():
        raise CommandError(field, f"expected a name or a path, got {value!r}")
    value = value.strip()
    if value in shipped:
        return value
    for folder in folders:
        try:
            path = (folder / value).resolve()  # an absolute value stays itself
            if path.is_relative_to(folder) and path.is_file():
                return str(path)
        except (OSError, ValueError):  # a NUL byte, a name too long: no such file either
            continue
    where = ", ".join(str(f) for f in folders) or "none: --allow-dir DIR"
    raise CommandError(
        field,
        f"unknown {field} {clip(repr(value), 80)}: not a shipped one "
        f"({', '.join(shipped)}) nor a file in the simulator's allowed "
        f"folders ({where})",
    )


def apply_scenario(settings: Settings, message: dict, folders: tuple[Path, ...] = ()) -> Settings:
    """The settings with the scenario fields of ``message`` applied (checked: shipped
    names or files in ``folders``, a known strategy).

    Parameters
    ----------
    settings : Settings
        The current settings.
    message : dict
        The ``scenario`` request: ``line``, ``vehicle``, ``strategy``, ``motion``.
    folders : tuple of Path, optional
        The folders whose files the request may name (`allowed_folders`).

    Returns
    -------
    Settings
        The new settings (a changed line drops the scenario's end).

    Raises
    ------
    CommandError
        An unknown name or strategy, a file outside ``folders``, a non-bool ``motion``.
    """
    changes: dict[str, Any] = {}
    if "line" in message:
        changes["line"] = _name_or_path(message["line"], "line", shipped_lines(), folders)
        if changes["line"] != settings.line:
            changes["end_km"] = None  # the scenario's end was on its own line
    if "vehicle" in message:
        changes["vehicle"] = _name_or_path(
            message["vehicle"], "vehicle", shipped_vehicles(), folders
        )
    if "strategy" in message:
        if message["strategy"] not in STRATEGIES:
            raise CommandError(
                "strategy", f"expected one of {', '.join(STRATEGIES)}, got {message['strategy']!r}"
            )
        changes["strategy"] = message["strategy"]
    if "motion" in message:
        changes["motion"] = _bool(message["motion"], "motion")
    return replace(settings, **changes)
