"""The active study: the shipped example end to end in-process, the command on a short case,
and every bad [control] input refused cleanly (exit code 2, the key named, nothing written)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import xarray as xr

from railride.scenario.run import run_file

from helpers.studies import bump_scenario

EXAMPLE = Path(__file__).parents[2] / "examples" / "seed-001-active.toml"

SHORT = (
    bump_scenario("short-active", "[30.0, 60.0]", at=False)
    + """
[control.actuators]
force_limit = 20000.0
bandwidth_hz = 10.0
stroke_limit = 0.04
replaces_damper = true

[[control.controllers]]
type = "pid"
name = "pid-given"
measure = "car_body_acceleration"
tuning = "given"
kp = 20000.0
ki = 0.0
kd = 0.0

[[control.controllers]]
type = "lqr"
weights = { acceleration = 100.0, stroke = 2500.0, force = 1.0e-8 }
"""
)


@pytest.fixture(scope="module")
def study():
    return run_file(EXAMPLE)


@pytest.mark.slow
def test_every_controller_beats_passive_at_every_speed_within_the_limits(study):
    control = study.summary["control"]
    limits = control["actuators"]
    assert [c["name"] for c in control["controllers"]] == ["p-zn", "skyhook", "lqr"]
    for entry in control["controllers"]:
        assert entry["stability"]["stable"]
        for row in entry["results"]:
            # 5 %: skyhook behind the 5 ms sensor delay gains 8.9 % at 15 m/s (measured)
            assert row["wz_active"] < 0.95 * row["wz_passive"], (entry["name"], row)
            assert row["peak_force_N"] <= limits["force_limit_N"]
            assert row["peak_stroke_m"] < limits["stroke_limit_m"]
            assert row["stroke_cut_steps"] == 0
            assert row["force_saturated_fraction"] < 0.02
    passive = [
        r["channels"]["car_body_centre_acceleration"]["sperling"]["per_line_seed001"]
        for r in study.summary["results"]
    ]
    assert [r["wz_passive"] for r in control["controllers"][0]["results"]] == passive


@pytest.mark.slow
def test_the_study_reports_its_tuning_and_flags_the_papers_15_m_s_row(study):
    control = study.summary["control"]
    found = control["controllers"][0]["design"]["identified"]
    ku = found["ultimate_gain_Ku_N_per_m/s^2"]
    assert 1e4 < ku < 1e6 and 0 < found["ultimate_period_Tu_s"] < 0.1
    assert control["controllers"][0]["design"]["gains"]["kp"] == pytest.approx(0.5 * ku)
    flags = control["reference"]["inconsistent_rows"]
    assert [f["speed_m_s"] for f in flags] == [15.0]
    assert flags[0]["implied_percent"] == pytest.approx(35.18, abs=0.01)


def refuse(constant):
    raise ValueError(f"{constant} is not JSON")


def railride(*args):
    return subprocess.run(
        [sys.executable, "-m", "railride", *map(str, args)], capture_output=True, text=True
    )


@pytest.mark.slow
def test_study_command_end_to_end(tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT)
    out = tmp_path / "out"
    done = railride("run", scenario, "--out", out)
    assert done.returncode == 0, done.stderr
    assert "pid-given: PID on car_body_acceleration: Kp = 2e+04" in done.stdout
    assert "improv. %" in done.stdout and "limits hit" in done.stdout
    assert "(!) pid-given: the closed-loop car body bounce mode" in done.stdout
    summary = json.loads((out / "summary.json").read_text(), parse_constant=refuse)
    stability = summary["control"]["controllers"][0]["stability"]
    assert stability["warnings"] and stability["versus_passive"][0]["less_damped"]
    rows = summary["control"]["controllers"][1]["results"]
    assert [r["speed_m_s"] for r in rows] == [30.0, 60.0]
    for entry in summary["control"]["controllers"]:  # loop at a time, per actuator
        margins = entry["stability"]["loop_margins"]
        assert set(margins["channels"]) == set(summary["control"]["actuators"]["names"])
        for r in margins["channels"].values():  # the margins M_s guarantees (docs/frequency.md)
            assert r["stable"] and r["gain_margin_dB"] >= r["guaranteed_gain_margin_dB"] - 1e-6
            assert r["phase_margin_deg"] >= r["guaranteed_phase_margin_deg"] - 1e-6
        first = next(iter(margins["channels"].values()))
        assert (
            f"{first['gain_margin_dB']:.1f} at {first['phase_crossover_hz']:.3g} Hz"
            in done.stdout.replace("\n", " ")
        )
    assert "loop at a time (broken at one actuator, the others closed)" in done.stdout
    data = xr.open_dataset(out / "timeseries.nc")
    assert data["actuator_force"].sizes == {"controller": 2, "case": 2, "actuator": 4, "time": 2001}
    assert list(data.controller.values) == ["pid-given", "lqr"]
    peak = float(abs(data["actuator_force"].sel(controller="lqr")).isel(case=1).max())
    assert peak == pytest.approx(rows[1]["peak_force_N"])
    data.close()
    for png in (
        "active_car_body_centre_displacement.png",
        "active_car_body_centre_acceleration.png",
        "active_car_body_centre_acceleration_spectrum.png",
        "actuator_forces_lqr.png",
        "wz_against_speed.png",
        "loop_pid-given.png",
        "loop_lqr.png",
    ):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"


BAD = {
    "unknown controller": (
        ('type = "lqr"', 'type = "fuzzy"'),
        r"control\.controllers\.1: .*'fuzzy'.*'pid', 'skyhook', 'lqr'",
    ),
    "negative force limit": (
        ("force_limit = 20000.0", "force_limit = -1.0"),
        r"control\.actuators\.force_limit: input should be greater than 0",
    ),
    "zero bandwidth": (
        ("bandwidth_hz = 10.0", "bandwidth_hz = 0.0"),
        r"control\.actuators\.bandwidth_hz: input should be greater than 0",
    ),
    "unknown sensor": (
        ('measure = "car_body_acceleration"', 'measure = "roof_velocity"'),
        r"control\.controllers\.0\.pid\.measure: input should be",
    ),
    "unknown noise sensor": (
        (
            "[[control.controllers]]",
            "[control.sensors]\nnoise = { bogie_velocity = 0.1 }\n\n[[control.controllers]]",
        ),
        r"control\.sensors\.noise\.bogie_velocity",
    ),
    "negative weight": (
        ("acceleration = 100.0", "acceleration = -100.0"),
        r"control\.controllers\.1\.lqr\.weights\.acceleration",
    ),
    "weights of the wrong shape": (
        ("acceleration = 100.0", "acceleration = [1.0, 2.0]"),
        r"control\.controllers\.1\.weights\.acceleration: give one weight for all actuators or one per actuator \(4\); got 2",
    ),
    "negative gain": (
        ("kp = 20000.0", "kp = -20000.0"),
        r"control\.controllers\.0\.pid\.kp: input should be greater than or equal to 0",
    ),
    "missing gains": (
        ("ki = 0.0\n", ""),
        r"control\.controllers\.0\.pid: value error, tuning = 'given' needs kp, ki and kd",
    ),
    "unknown actuator": (
        ("stroke_limit = 0.04", 'stroke_limit = 0.04\nuse = ["actuator_3_left"]'),
        r"control\.actuators\.use\.0: no actuator 'actuator_3_left' on this vehicle",
    ),
    "unstable design": (
        ("kp = 20000.0", "kp = 2.0e6"),
        r"control\.controllers\.0: the closed loop is unstable \(limits aside\): eigenvalue μ = .*Hz\)",
    ),
    "delay shorter than the sampled loop's": (
        ("[[control.controllers]]", "[control.sensors]\ndelay = 0.001\n\n[[control.controllers]]"),
        r"control\.sensors\.delay: the sensor and computation delay \(0\.001 s\) must be at least 1\.5 time steps",
    ),
    "step response of a rate": (
        ('tuning = "given"\nkp = 20000.0\nki = 0.0\nkd = 0.0', 'tuning = "step_response"'),
        r"control\.controllers\.0\.measure: Ziegler–Nichols step response .*no steady change",
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_control_input_is_refused_naming_file_and_key(tmp_path, case):
    (old, new), expected = BAD[case]
    assert old in SHORT
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT.replace(old, new, 1))
    out = tmp_path / "out"
    done = railride("run", scenario, "--out", out)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr and "short.toml" in done.stderr
    assert re.search(expected, done.stderr), done.stderr
    assert not out.exists() and not list(tmp_path.glob(".out*"))
