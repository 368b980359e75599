"""Operator requests: validation with errors naming the field, and the OPERATOR_COMMAND
packets they become (SI units on the wire)."""

from __future__ import annotations

import re

import pytest

from railride.gui.commands import (
    CommandError,
    Settings,
    apply_scenario,
    apply_set,
    run_command,
    run_table,
    set_command,
    settings_command,
)
from railride.realtime.protocol import Action, OperatorCommand, RunState, Set, decode, encode

ECHOED = re.compile(r"unknown line .*?: not")  # the echoed value of a refusal
SETTINGS = Settings(
    line="jungang", vehicle="ttx", strategy="precedence", motion=True, compensation=0.65
)
LIMIT = 115 / 3.6  # m/s


def wire(command: OperatorCommand) -> OperatorCommand:
    """Through encode and decode, as the simulation receives it."""
    return decode(encode(command, 0, 1, 0, 0.0))[1]


def test_speed_setpoint_goes_out_in_m_per_s():
    settings = apply_set(SETTINGS, {"speed_kmh": 90}, LIMIT)
    m = wire(set_command(settings, {"speed_kmh": 90}))
    assert m.set == Set.SPEED and m.speed_setpoint == pytest.approx(25.0)
    m = wire(set_command(apply_set(settings, {"line_speed": True}, LIMIT), {"line_speed": True}))
    assert m.set == Set.LINE_SPEED


@pytest.mark.parametrize(
    "message, field, words",
    [
        ({"speed_kmh": 116}, "speed_kmh", "above the line's speed limit of 115 km/h"),
        ({"speed_kmh": -1}, "speed_kmh", ">= 0"),
        ({"speed_kmh": "fast"}, "speed_kmh", "expected a number"),
        ({"speed_kmh": float("nan")}, "speed_kmh", "finite"),
        ({"compensation": 1.2}, "compensation", "between 0 and 1"),
        ({"tilt": "yes"}, "tilt", "true or false"),
        ({"tcu": "remote"}, "tcu", "'internal' or 'external'"),
    ],
)
def test_bad_settings_name_the_field(message, field, words):
    with pytest.raises(CommandError) as error:
        apply_set(SETTINGS, message, LIMIT)
    assert error.value.field == field and words in str(error.value)
    assert str(error.value).startswith(f"{field}: ")


def test_runtime_settings_and_actions():
    settings = apply_set(SETTINGS, {"tilt": False, "compensation": 0.4, "tcu": "internal"}, LIMIT)
    m = wire(settings_command(settings))
    assert m.set == Set.TILT | Set.COMPENSATION | Set.TCU | Set.LINE_SPEED
    assert (m.tilt_enabled, m.compensation, m.tcu_external) == (0, 0.4, 0)
    assert wire(run_command({"action": "reset"}, RunState.STOPPED)).action == Action.RESET
    with pytest.raises(
        CommandError, match="action: expected one of start, pause, resume, stop, reset"
    ):
        run_command({"action": "jump"}, RunState.READY)


@pytest.mark.parametrize(
    "state, action, reason",
    [
        (RunState.RUNNING, "reset", "reset refused: the train is running: stop or pause it first"),
        (RunState.READY, "pause", "pause refused: the run has not started"),
        (RunState.ARRIVED, "start", "start refused: the train is at the end of the line"),
        (RunState.PAUSED, "start", "start refused: the run is paused: resume it"),
        (None, "start", "start refused: the simulator is not connected"),
    ],
)
def test_run_commands_that_do_not_apply_are_refused_with_the_reason(state, action, reason):
    with pytest.raises(CommandError) as error:
        run_command({"action": action}, state)
    assert error.value.field == "action" and str(error.value).startswith(f"action: {reason}")


def test_the_run_table_lets_each_state_leave_only_as_documented():
    """The GUI's buttons: from each state, the actions that apply (docs/protocol.md)."""
    table = run_table()
    allowed = {
        state: sorted(a for a, why in row.items() if why is None) for state, row in table.items()
    }
    assert allowed == {
        "READY": ["reset", "start"],
        "RUNNING": ["pause", "stop"],
        "PAUSED": ["reset", "resume", "stop"],
        "STOPPED": ["reset", "start"],
        "ARRIVED": ["reset"],
    }


def test_scenario_fields_are_checked(tmp_path):
    with pytest.raises(CommandError, match="line: unknown line 'atlantis'"):
        apply_scenario(SETTINGS, {"line": "atlantis"}, ())
    with pytest.raises(CommandError, match="strategy: expected one of"):
        apply_scenario(SETTINGS, {"strategy": "guess"}, ())
    line = tmp_path / "my-line.toml"
    line.write_text("x")
    settings = apply_scenario(
        SETTINGS,
        {"line": "my-line.toml", "vehicle": "ttx-nontilting", "motion": False},
        (tmp_path,),
    )
    assert settings.line == str(line.resolve()) and settings.vehicle == "ttx-nontilting"
    assert settings.motion is False
    assert apply_scenario(SETTINGS, {"line": str(line)}, (tmp_path,)).line == str(line.resolve())


def test_files_outside_the_allowed_folders_are_refused_alike(tmp_path):
    """A file that exists outside the allowed folders gets the very refusal of one that
    does not: nothing is opened, and the browser cannot tell which is which."""
    allowed = tmp_path / "lines"
    allowed.mkdir()
    outside = tmp_path / "secret.toml"
    outside.write_text("x")
    (allowed / "link.toml").symlink_to(outside)  # a link out of the folder is outside too
    messages = []
    for value in (
        str(outside),
        "../secret.toml",
        "link.toml",
        "../missing.toml",
        "/etc/passwd",
        "/etc/no-such-file",
        "a\x00b",
    ):
        with pytest.raises(CommandError) as error:
            apply_scenario(SETTINGS, {"line": value}, (allowed,))
        # the echoed value (shortened with … when long) is the only part that may differ
        messages.append(ECHOED.sub("unknown line VALUE: not", str(error.value)))
    assert len(set(messages)) == 1 and "allowed folders" in messages[0]
    with pytest.raises(CommandError, match="none: --allow-dir"):
        apply_scenario(SETTINGS, {"vehicle": "/etc/passwd"}, ())
