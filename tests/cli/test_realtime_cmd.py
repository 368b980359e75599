"""`railride tcu` and `railride sim` on a vehicle that cannot tilt: a one-line error naming
the vehicle file, exit 2, no traceback (the reference TCU read the tilt section of any
vehicle and failed with an AttributeError on a vertical one)."""

import pytest

from railride.cli import main


@pytest.mark.slow  # the first builds the vehicle model and the TCU (s)
@pytest.mark.parametrize("command", ["tcu", "sim"])
def test_a_vertical_vehicle_is_refused_by_name(tmp_path, capsys, command):
    scenario = tmp_path / "vertical.toml"
    scenario.write_text('kind = "curving"\nvehicle = "ttx-vertical"\nline = "jungang"\n')
    with pytest.raises(SystemExit) as stop:
        main([command, str(scenario), "--duration", "0.01", "--no-rt-priority"])
    err = capsys.readouterr().err
    assert stop.value.code == 2
    assert "ttx-vertical.toml" in err and "'tilting-lateral'" in err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
