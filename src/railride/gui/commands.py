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
    """A request the gateway refuses: ``field`` names what is wrong."""

    def __init__(self, field: str, message: str):
        super().__init__(f"{field}: {message}")
        self.field, self.message = field, message


@dataclass(frozen=True)
class Settings:
    """What the operator has chosen. Runtime settings go over the protocol; scenario
    settings (line, vehicle, strategy, motion) need the processes restarted."""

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
    follows the track."""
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
    `CommandError` naming ``file`` if it is not listed or does not load."""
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
    vehicle resolved to ``vehicle``, a shipped name or a path)."""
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
    ``type`` and the request ``id``)."""
    extra = sorted(set(message) - set(allowed) - {"type", "id"})
    if extra:
        raise CommandError(extra[0], f"unknown field; expected one of {', '.join(allowed)}")


def run_command(message: dict, state: RunState | None) -> OperatorCommand:
    """START, PAUSE, RESUME, STOP or RESET, if it applies in the run's ``state`` (None:
    the dynamics server is not heard)."""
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
    buttons of the GUI."""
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
    is the line's limit (None: the line has none)."""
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
    """The OPERATOR_COMMAND that applies the runtime fields present in ``message``."""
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
    """An OPERATOR_COMMAND carrying ``settings`` (all runtime fields unless ``bits``)."""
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
    ``folders``, resolved."""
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
    names or files in ``folders``, a known strategy)."""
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
