"""Every bad input file of issue 21, through the real command line (`railride.cli.main`):
exit code 2, one line on stderr naming the file and the key, no traceback, nothing written.
The output folders (`--out`, `--plot`): test_bad_inputs_out.py."""

import os
import subprocess
import sys
from pathlib import Path

import pytest

from railride import motion
from railride.vehicles import resolve

from helpers.bad_inputs import assert_refused, railride, replace
from helpers.recordings import recording
from helpers.studies import SCENARIO, STUDY  # seed-001 over a bump, 2 s at 1 ms, 20, 40 m/s

CURVING = """
kind = "curving"
name = "short-curving"
vehicle = "ttx"
line = "jungang"
speed_kmh = 115
start_km = 206.3
end_km = 206.8
dt = 0.001
"""

LINE = """
format = "railride-line/1"
[line]
name = "test line"
[[element]]
type = "straight"
length_m = 100.0
[[element]]
type = "arc"
length_m = 200.0
radius_m = 600.0
direction = "left"
"""

SEED = Path(resolve("seed-001")).read_text()
PLATFORM = (Path(motion.__file__).parent / "platforms" / "seed-000.toml").read_text()
WASHOUT = (Path(motion.__file__).parent / "washout" / "train.toml").read_text()

GOOD_CSV = recording(20.0)

# name: (files {name: text or bytes}, arguments, words the one line must hold).
# Arguments and words may use {d}, the folder of the files; "OUT" is a fresh output path.
# A fourth item is the folder to run in (default: {d}).
CASES = {
    # platform and washout files: numbers finite, booleans not numbers
    "platform: infinite stroke": (
        {"p.toml": replace(PLATFORM, "stroke_mm = 500.0", "stroke_mm = inf")},
        ["motion", "--workspace", "--platform", "{d}/p.toml", "--out", "OUT"],
        ["p.toml", "actuator.stroke_mm"],
    ),
    "platform: boolean radius": (
        {"p.toml": replace(PLATFORM, "base_radius_mm = 1200.0", "base_radius_mm = true")},
        ["motion", "--workspace", "--platform", "{d}/p.toml", "--out", "OUT"],
        ["p.toml", "geometry.base_radius_mm"],
    ),
    "washout: NaN rate": (
        {"w.toml": replace(WASHOUT, "rate_hz = 100.0", "rate_hz = nan")},
        ["motion", "--replay", "{d}/none", "--washout", "{d}/w.toml", "--out", "OUT"],
        ["w.toml", "rate_hz"],
    ),
    # a directory or a non-UTF-8 file, for every command that reads a file
    "run: scenario is a folder": (
        {"dir/": ""},
        ["run", "{d}/dir", "--out", "OUT"],
        ["dir", "is a folder"],
    ),
    "study: file is a folder": (
        {"dir/": ""},
        ["study", "{d}/dir", "--out", "OUT"],
        ["dir", "is a folder"],
    ),
    "modes: vehicle is a folder": ({"dir/": ""}, ["modes", "{d}/dir"], ["dir", "is a folder"]),
    "track: line is a folder": ({"dir/": ""}, ["track", "{d}/dir"], ["dir", "directory"]),
    "comfort: recording is a folder": (
        {"dir/": ""},
        ["comfort", "{d}/dir", "--rate", "100"],
        ["dir", "is a folder"],
    ),
    "run: scenario not UTF-8": (
        {"s.toml": b'name = "\xff\xfe"\n'},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "not UTF-8"],
    ),
    "study: file not UTF-8": (
        {"st.toml": b"\xff\n"},
        ["study", "{d}/st.toml", "--out", "OUT"],
        ["st.toml", "not UTF-8"],
    ),
    "modes: vehicle not UTF-8": (
        {"v.toml": b"\xff\n"},
        ["modes", "{d}/v.toml"],
        ["v.toml", "not UTF-8"],
    ),
    "track: line not UTF-8": (
        {"l.toml": b"\xff\n"},
        ["track", "{d}/l.toml"],
        ["l.toml", "not UTF-8"],
    ),
    "comfort: recording not UTF-8": (
        {"r.csv": b"t,az\n0,\xff\n"},
        ["comfort", "{d}/r.csv"],
        ["r.csv", "not UTF-8"],
    ),
    # infinite and implausible vehicle parameters
    "vehicle: infinite mass": (
        {
            "v.toml": replace(SEED, "mass = 32000.0", "mass = inf"),
            "s.toml": replace(SCENARIO, '"seed-001"', '"v.toml"'),
        },
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["v.toml", "car_body.mass", "finite"],
    ),
    "vehicle: infinite stiffness": (
        {
            "v.toml": replace(SEED, "vertical_stiffness = ", "vertical_stiffness = inf #"),
            "s.toml": replace(SCENARIO, '"seed-001"', '"v.toml"'),
        },
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["v.toml", "vertical_stiffness", "finite"],
    ),
    "vehicle: infinite damping": (
        {
            "v.toml": replace(SEED, "vertical_damping = ", "vertical_damping = inf #"),
            "s.toml": replace(SCENARIO, '"seed-001"', '"v.toml"'),
        },
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["v.toml", "vertical_damping", "finite"],
    ),
    "vehicle: mass = true": (
        {
            "v.toml": replace(SEED, "mass = 32000.0", "mass = true"),
            "s.toml": replace(SCENARIO, '"seed-001"', '"v.toml"'),
        },
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["v.toml", "car_body.mass", "not a boolean"],
    ),
    "vehicle: 1e-30 kg car body": (
        {
            "v.toml": replace(SEED, "mass = 32000.0", "mass = 1e-30"),
            "s.toml": replace(SCENARIO, '"seed-001"', '"v.toml"'),
        },
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["v.toml", "car_body", "implausible mass"],
    ),
    "scenario: unknown vehicle": (
        {"s.toml": replace(SCENARIO, '"seed-001"', '"seed-01"')},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "vehicle", "seed-01", "not a shipped vehicle"],
    ),
    # scenario values
    "scenario: reversed comfort band": (
        {"s.toml": SCENARIO + "[comfort]\nlines_band = [25.0, 0.5]\n"},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "comfort.lines_band", "low < high"],
    ),
    "scenario: inf in speed_profile_kmh": (
        {"s.toml": replace(SCENARIO, "speeds = [20.0, 40.0]", "speed_profile_kmh = [[0.0, inf]]")},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "speed_profile_kmh", "finite"],
    ),
    "scenario: time_step = true": (
        {"s.toml": replace(SCENARIO, "time_step = 0.001", "time_step = true")},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "time_step", "not a boolean"],
    ),
    "scenario: duration = 1e5": (
        {"s.toml": replace(SCENARIO, "duration = 2.0", "duration = 1e5")},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "duration", "RAILRIDE_MAX_STEPS"],
    ),
    "scenario: time_step = 1e-12": (
        {"s.toml": replace(SCENARIO, "time_step = 0.001", "time_step = 1e-12")},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "time_step", "RAILRIDE_MAX_STEPS"],
    ),
    "scenario: speed 1e6 m/s": (
        {"s.toml": replace(SCENARIO, "speeds = [20.0, 40.0]", "speeds = [1e6]")},
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "speeds.0", "less than or equal"],
    ),
    "scenario: reference channel not rated": (
        {
            "s.toml": SCENARIO
            + '[reference]\nsource = "x"\nchannel = "car_body_centre_displacement"'
            '\nwz = { "20" = 2.0 }\n'
        },
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "reference.channel", "not a vertical"],
    ),
    "scenario: control channel not an output": (
        {
            "s.toml": SCENARIO + '[control]\nacceleration_channel = "floor_acceleration"\n'
            "[control.actuators]\nforce_limit = 2e4\nbandwidth_hz = 10.0\nstroke_limit = 0.05\n"
            '[[control.controllers]]\ntype = "skyhook"\nc_sky = 5e4\n'
        },
        ["run", "{d}/s.toml", "--out", "OUT"],
        ["s.toml", "control.acceleration_channel", "not a vertical acceleration"],
    ),
    # curving scenarios
    "curving: speed 1e6 km/h": (
        {"c.toml": replace(CURVING, "speed_kmh = 115", "speed_kmh = 1e6")},
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "speed_kmh", "less than or equal to 600"],
    ),
    "curving: speed inf": (
        {"c.toml": replace(CURVING, "speed_kmh = 115", "speed_kmh = inf")},
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "speed_kmh", "finite"],
    ),
    "curving: dt = inf": (
        {"c.toml": replace(CURVING, "dt = 0.001", "dt = inf")},
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "dt", "finite"],
    ),
    "curving: dt = 0.5": (
        {"c.toml": replace(CURVING, "dt = 0.001", "dt = 0.5")},
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "dt", "too coarse"],
    ),
    "curving: reversed end_km": (
        {
            "c.toml": replace(CURVING, "end_km = 206.8", "end_km = 206.0").replace(
                "start_km = 206.3", "start_km = 206.5"
            )
        },
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "end_km", "not on the line"],
    ),
    "curving: end_km before start_km": (
        {
            "c.toml": replace(CURVING, "start_km = 206.3", "start_km = 206.7").replace(
                "end_km = 206.8", "end_km = 206.4"
            )
        },
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "end_km", "not after its start"],
    ),
    "curving: NaN end_km": (
        {"c.toml": replace(CURVING, "end_km = 206.8", "end_km = nan")},
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "end_km", "finite"],
    ),
    "curving: end_km = 999": (
        {"c.toml": replace(CURVING, "end_km = 206.8", "end_km = 999")},
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "end_km", "not on the line"],
    ),
    "curving: time_step 1e-9": (
        {"c.toml": replace(CURVING, "dt = 0.001", "dt = 1e-9")},
        ["run", "{d}/c.toml", "--out", "OUT"],
        ["c.toml", "dt", "RAILRIDE_MAX_STEPS"],
    ),
    # line files
    "line: radius 1e-9 m": (
        {"l.toml": replace(LINE, "radius_m = 600.0", "radius_m = 1e-9")},
        ["track", "{d}/l.toml"],
        ["l.toml", "radius_m", "no railway curve"],
    ),
    "line: length 1e12 m": (
        {"l.toml": replace(LINE, "length_m = 100.0", "length_m = 1e12")},
        ["track", "{d}/l.toml"],
        ["l.toml", "length_m", "RAILRIDE_MAX_LINE_KM"],
    ),
    # studies
    "study: samples = 1e9": (
        {
            "s.toml": SCENARIO,
            "st.toml": STUDY + "[random]\nsamples = 1e9\n[random.draws]\n"
            '"vehicle.car_body.mass" = { distribution = "uniform", low = 3e4, high = 3.4e4 }\n',
        },
        ["study", "{d}/st.toml", "--out", "OUT"],
        ["st.toml", "random.samples", "RAILRIDE_MAX_CASES"],
    ),
    "study: 9-million-case grid": (
        {
            "s.toml": SCENARIO,
            "st.toml": STUDY
            + "[grid]\n"
            + "".join(
                f'"irregularities.0.{k}" = [{", ".join(str(0.01 * (i + 1)) for i in range(n))}]\n'
                for k, n in (("height", 300), ("length", 300), ("start", 100))
            ),
        },
        ["study", "{d}/st.toml", "--out", "OUT"],
        ["st.toml", "grid", "RAILRIDE_MAX_CASES"],
    ),
    "study: case too long": (
        {"s.toml": SCENARIO, "st.toml": STUDY + "[grid]\nduration = [2.0, 1e5]\n"},
        ["study", "{d}/st.toml", "--out", "OUT"],
        ["st.toml", "grid.duration", "RAILRIDE_MAX_STEPS"],
    ),
    "study: curving case too long": (
        {
            "c.toml": CURVING,
            "st.toml": 'name = "cs"\nscenario = "c.toml"\n[grid]\n'
            'dt = [0.001, 1e-9]\n[metrics]\np_ct = "curves.max.p_ct_percent"\n',
        },
        ["study", "{d}/st.toml", "--out", "OUT"],
        ["st.toml", "grid.dt", "RAILRIDE_MAX_STEPS"],
    ),
    # recordings
    "comfort: --rate nan": (
        {"r.csv": GOOD_CSV},
        ["comfort", "{d}/r.csv", "--rate", "nan"],
        ["--rate", "positive"],
    ),
    "comfort: --max-gap nan": (
        {"r.csv": GOOD_CSV},
        ["comfort", "{d}/r.csv", "--max-gap", "nan"],
        ["--max-gap", ">= 0"],
    ),
    "comfort: time column as acceleration": (
        {"r.csv": GOOD_CSV},
        ["comfort", "{d}/r.csv", "--columns", "t,ax"],
        ["r.csv", "--columns", "'t' is the time column"],
    ),
    "comfort: a column mapped twice": (
        {"r.csv": GOOD_CSV},
        ["comfort", "{d}/r.csv", "--columns", "az=z,az=x"],
        ["r.csv", "--columns", "given twice"],
    ),
    "comfort: 10 ms recording": (
        {"r.csv": recording(0.01, 1000.0)},
        ["comfort", "{d}/r.csv"],
        ["r.csv", "shorter than one 5 s"],
    ),
}


@pytest.mark.slow
@pytest.mark.parametrize("name", CASES)
def test_bad_input_is_one_line_naming_file_and_key(tmp_path, capsys, monkeypatch, name):
    assert_refused(CASES[name], tmp_path, capsys, monkeypatch)


def test_limits_are_raised_by_their_environment_variable(tmp_path, capsys, monkeypatch):
    """The step limit names its variable; set higher, the same check passes (here the
    run is then refused later, on the memory estimate, with its own variable)."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "s.toml").write_text(replace(SCENARIO, "duration = 2.0", "duration = 1e4"))
    code, _, err = railride(capsys, "run", tmp_path / "s.toml", "--out", tmp_path / "o")
    assert code == 2 and "RAILRIDE_MAX_STEPS = 5e+06" in err
    monkeypatch.setenv("RAILRIDE_MAX_STEPS", "1e8")
    monkeypatch.setenv("RAILRIDE_MAX_MEMORY_MB", "10")
    code, _, err = railride(capsys, "run", tmp_path / "s.toml", "--out", tmp_path / "o")
    assert code == 2 and "RAILRIDE_MAX_MEMORY_MB = 10" in err
    # 2 cases x 1e7 steps x (2 outputs + 6 x 8 rail inputs + 2) records x 8 bytes
    assert "8.32e+03" in err
    assert not (tmp_path / "o").exists()


def test_no_traceback_in_a_real_process(tmp_path):
    """The console entry point as a user starts it."""
    (tmp_path / "s.toml").write_bytes(b"\xff\xfe")
    done = subprocess.run(
        [sys.executable, "-m", "railride", "run", "s.toml", "--out", "o"],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)},
    )
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        "error: s.toml: not UTF-8 text (byte 0); expected a TOML file"
    ]
