"""The `railride` command end to end, and every bad input it must refuse cleanly."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from railride.vehicles import resolve

from helpers.studies import bump_scenario

SHORT = (
    bump_scenario("short", "[30.0, 60.0]")
    + """
[[outputs]]
name = "sec"
element = "secondary_1_left"
quantities = ["deflection"]

[reference]
source = "seed 001 Table IV"
channel = "car_body_centre_acceleration"
wz = { "30" = 2.03, "60" = 1.62 }
"""
)


def railride(*args, cwd=None):
    return subprocess.run(
        [sys.executable, "-m", "railride", *map(str, args)], capture_output=True, text=True, cwd=cwd
    )


@pytest.mark.slow
def test_run_end_to_end(tmp_path):
    scenario = tmp_path / "short.toml"
    scenario.write_text(SHORT)
    out = tmp_path / "out"
    done = railride("run", scenario, "--out", out)
    assert done.returncode == 0, done.stderr
    assert "Table IV" in done.stdout
    summary = json.loads((out / "summary.json").read_text())
    rows = summary["results"]
    assert [r["speed_m_s"] for r in rows] == [30.0, 60.0]
    acc = rows[0]["channels"]["car_body_centre_acceleration"]
    assert acc["units"] == "m/s^2" and acc["peak"] > 0
    assert 0.5 < acc["sperling"]["per_line_seed001"] < 5
    assert summary["reference"]["rows"][1]["reference"] == 1.62
    assert summary["scenario"]["settings"]["time_step"] == 0.001
    data = xr.open_dataset(out / "timeseries.nc")
    assert data["car_body_centre_acceleration"].attrs["units"] == "m/s^2"
    assert data["sec_deflection"].attrs["units"] == "m"
    assert data.sizes == {"case": 2, "time": 2001}
    assert list(data.speed.values) == [30.0, 60.0]
    # the stored record is the one the summary was computed from
    assert abs(data["car_body_centre_acceleration"]).max("time").values[0] == pytest.approx(
        acc["peak"]
    )
    # the rail input under the leading wheel: the (1 − cos) bump, H/2 (1 − cos 2πvt/L) for vt ≤ L
    t = data.time.values
    for k, v in enumerate((30.0, 60.0)):
        bump = np.where(v * t <= 1.0, 0.015 * (1 - np.cos(2 * np.pi * v * t / 1.0)), 0.0)
        assert data["rail_input"].values[k] == pytest.approx(bump, abs=1e-12)
    data.close()
    for png in (
        "car_body_centre_displacement.png",
        "car_body_centre_acceleration.png",
        "car_body_centre_acceleration_spectrum.png",
        "rail_input.png",
    ):
        assert (out / png).read_bytes()[:4] == b"\x89PNG"


@pytest.mark.slow
def test_modes_json():
    done = railride("modes", "seed-001", "--json")
    assert done.returncode == 0, done.stderr
    found = json.loads(done.stdout)
    assert {"frequency_hz", "damping_ratio", "label"} <= set(found[0])
    assert any(m["label"] == "car body bounce" for m in found)
    table = railride("modes", "manchester-v1")
    assert table.returncode == 0 and "car body bounce" in table.stdout


@pytest.mark.slow
def test_modes_says_what_a_vertical_model_does_with_lateral_springs(tmp_path):
    """Under the table: seed-001 leaves the lateral components out; a file that gives the
    paper's held-lateral terms (eqs. 8 and 11) is flagged as constrained roll, with its
    2 sides × (2 bogies + 4 wheelsets) = 12 lateral springs, and its roll is higher."""
    plain = railride("modes", "seed-001")
    assert plain.returncode == 0, plain.stderr
    assert "lateral spring components left out" in plain.stdout
    text = vehicle_text()
    for stage, k, c in (("primary", "1.0e6", "6.0e4"), ("secondary", "1.7e6", "1.0e5")):
        text = edit(
            text,
            f"[{stage}]\n",
            f"[{stage}]\nlateral_stiffness = {k}\nlateral_damping = {c}\n",
        )
        text += "".join(
            f'"{stage}.lateral_{what}" = "seed 001 eqs. 8 and 11 (held-lateral)"\n'
            for what in ("stiffness", "damping")
        )  # [sources] is the file's last table
    (tmp_path / "held.toml").write_text(text)
    held = railride("modes", tmp_path / "held.toml")
    assert held.returncode == 0, held.stderr
    flat = " ".join(held.stdout.split())
    assert "constrained roll: 12 lateral spring components" in flat
    roll = [
        float(line.split("│")[2])
        for out in (plain, held)
        for line in out.stdout.splitlines()
        if line.rstrip("│ ").endswith("car body roll")
    ]
    assert roll[1] > 1.5 * roll[0]


def vehicle_text():
    return Path(resolve("seed-001")).read_text()


def edit(text, old, new):
    assert old in text
    return text.replace(old, new, 1)


VEHICLE_CASES = {
    "missing mass": (("mass = 32000.0\n", ""), r"car_body\.mass: missing"),
    "negative mass": (
        ("mass = 32000.0", "mass = -32000.0"),
        r"car_body\.mass: input should be greater than 0",
    ),
    "negative stiffness": (
        ("vertical_stiffness = 1.0e6", "vertical_stiffness = -1.0e6"),
        r"primary\.vertical_stiffness: input should be greater than 0",
    ),
    "unknown key": (
        ("[bogie]\n", "[bogie]\ncolour = 3\n"),
        r"bogie\.colour: unknown key; expected one of",
    ),
    "wrong type": (
        ("wheelbase_half = 1.4", 'wheelbase_half = "long"'),
        r"geometry\.wheelbase_half: input should be a valid number",
    ),
    "missing source": (
        ('"bogie.mass" = ', '"bogie.weight" = '),
        r"sources\.bogie\.mass: every parameter must say where it comes from",
    ),
    "unknown layout": (
        ('layout = "two-bogie-vertical"', 'layout = "monorail"'),
        r"layout: unknown layout 'monorail'",
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(VEHICLE_CASES))
def test_bad_vehicle_files(tmp_path, case):
    (old, new), expected = VEHICLE_CASES[case]
    vehicle = tmp_path / "bad-vehicle.toml"
    vehicle.write_text(edit(vehicle_text(), old, new))
    scenario = tmp_path / "s.toml"
    scenario.write_text(SHORT.replace('vehicle = "seed-001"', 'vehicle = "bad-vehicle.toml"'))
    out = tmp_path / "out"
    done = railride("run", scenario, "--out", out)
    assert done.returncode == 2
    assert "Traceback" not in done.stderr
    assert "bad-vehicle.toml" in done.stderr
    assert re.search(expected, done.stderr), done.stderr
    assert not out.exists()
    modes = railride("modes", vehicle)
    assert modes.returncode == 2 and re.search(expected, modes.stderr)


SCENARIO_CASES = {
    "time step too coarse for the bump": (
        ("time_step = 0.001", "time_step = 0.005"),
        r"time_step: 0.005 s is too coarse for the track input.*time_step ≤ 0.00167",
    ),
    "time step too coarse for the band": (
        ("time_step = 0.001", "time_step = 0.001\n[comfort]\nlines_band = [0.0, 450.0]"),
        r"time_step: .*too coarse for the comfort evaluation \(band up to 450 Hz",
    ),
    "duration too short": (
        ("duration = 2.0", "duration = 0.3"),
        r"duration: 0.3 s ends before the last wheelset",
    ),
    "unknown vehicle": (
        ('vehicle = "seed-001"', 'vehicle = "seed-002"'),
        r"seed-002: no such vehicle file.*shipped: .*seed-001",
    ),
    "unknown key": (
        ("duration = 2.0", "duration = 2.0\nspeed_limit = 3"),
        r"speed_limit: unknown key",
    ),
    "wrong type": (
        ("speeds = [30.0, 60.0]", 'speeds = ["fast"]'),
        r"speeds\.0: input should be a valid number",
    ),
    "negative speed": (
        ("speeds = [30.0, 60.0]", "speeds = [-30.0]"),
        r"speeds\.0: input should be greater than 0",
    ),
    "unknown body": (
        ('body = "car_body"', 'body = "roof"'),
        r"outputs\.0\.body: unknown body 'roof'",
    ),
    "unknown element": (
        ('element = "secondary_1_left"', 'element = "tertiary"'),
        r"outputs\.1\.element: unknown element",
    ),
    "zero bump": (
        ("height = 0.03", "height = 0.0"),
        r"irregularities\.0\.cosine_bump\.height: value error, height must be non-zero",
    ),
    "bad reference channel": (
        ('channel = "car_body_centre_acceleration"', 'channel = "sec_deflection"'),
        r"reference\.channel",
    ),
    "not toml": (("[[outputs]]", "[[outputs]"), r"short.toml: not valid TOML"),
}


@pytest.mark.slow
@pytest.mark.parametrize("case", sorted(SCENARIO_CASES))
def test_bad_scenarios(tmp_path, case):
    (old, new), expected = SCENARIO_CASES[case]
    scenario = tmp_path / "short.toml"
    scenario.write_text(edit(SHORT, old, new))
    out = tmp_path / "out"
    done = railride("run", scenario, "--out", out)
    assert done.returncode == 2, done.stderr
    assert "Traceback" not in done.stderr
    assert re.search(expected, done.stderr), done.stderr
    assert not out.exists()
    assert not list(tmp_path.glob(".out*"))  # no half-written staging folder either


def test_missing_scenario_file(tmp_path):
    done = railride("run", tmp_path / "nothing.toml", "--out", tmp_path / "out")
    assert done.returncode == 2 and "nothing.toml: file not found" in done.stderr


@pytest.mark.slow
def test_unstable_or_undamped_vehicle_is_refused_before_running(tmp_path):
    text = vehicle_text()
    for key in (
        "vertical_damping = 6.0e4",
        "vertical_damping = 1.0e5",
    ):
        text = edit(text, key, key.split("=")[0] + "= 0.0")
    (tmp_path / "undamped.toml").write_text(text)
    scenario = tmp_path / "s.toml"
    scenario.write_text(SHORT.replace('vehicle = "seed-001"', 'vehicle = "undamped.toml"'))
    done = railride("run", scenario, "--out", tmp_path / "out")
    assert done.returncode == 2 and "undamped mode:" in done.stderr
    assert not (tmp_path / "out").exists()
