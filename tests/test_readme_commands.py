"""Every command of the README's 'What you can do' table, run once as a user would, on a
fresh `railride run` result: each exits 0 and what it writes or prints is read with a
strict parser and checked against a value from outside the code (a paper's table, a
closed form, the file it read). The real-time commands: test_readme_commands_realtime.py."""

from __future__ import annotations

import math
import re
import signal
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

import numpy as np
import pytest

from helpers.commands import Server, railride, strict

pytestmark = pytest.mark.slow
ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
G = 9.80665
COVERED = {  # tested here and in test_readme_commands_realtime.py
    "run",
    "stability",
    "curving",
    "fmu",
    "modes",
    "comfort",
    "track",
    "curve",
    "study",
    "simulator",
    "gui",
    "viewer",
    "sim",
    "tcu",
    "motion",
    "record",
    "relay",
    "replay",
    "decode",
    "operator",
    "contact",
    "frf",
}


def test_the_table_lists_exactly_the_commands_tested():
    readme = (ROOT / "README.md").read_text()
    table = readme.split("## What you can do", 1)[1].split("\n\n", 2)[1]
    listed = set()
    for row in table.splitlines()[2:]:
        first = re.split(r"(?<!\\)\|", row)[1]  # a cell may hold escaped pipes
        listed |= {
            item.split()[0] if not item.startswith("railride ") else item.split()[1]
            for item in re.findall(r"`([^`]+)`", first)
        }
    assert listed == COVERED


@pytest.fixture(scope="module")
def work(tmp_path_factory) -> Path:
    return tmp_path_factory.mktemp("readme")


@pytest.fixture(scope="module")
def result(work) -> Path:
    """`railride run`: the tilting TTX through Jungang curve 1 only (km 206.3–207.0),
    precedence with nulling assessed, at 115 km/h."""
    text = (EXAMPLES / "jungang-tilting.toml").read_text()
    text = text.replace('assess = ["nulling", "preview"]', 'assess = ["nulling"]')
    text = text.replace("speed_kmh = 115\n", "speed_kmh = 115\nstart_km = 206.3\nend_km = 207.0\n")
    (work / "curve1.toml").write_text(text)
    railride("run", "curve1.toml", "--out", "curve1", cwd=work)
    return work / "curve1"


def test_run(result):
    import xarray as xr

    summary = strict((result / "summary.json").read_text())
    assert summary["speed_kmh"] == 115 and [r["strategy"] for r in summary["runs"]] == [
        "precedence",
        "nulling",
    ]
    with xr.open_dataset(result / "timeseries.nc") as ds:
        a_t = ds["a_track"].values
        assert list(ds["strategy"].values) == ["precedence", "nulling"]
    # curve 1 (seed 000 Table 4: R = 400 m, cant 80 mm) at 115 km/h: a_t = v²/R cos φ − g sin φ
    v, phi = 115 / 3.6, math.asin(0.080 / 1.5)
    assert np.abs(a_t).max() == pytest.approx(
        v * v / 400 * math.cos(phi) - G * math.sin(phi), rel=0.02
    )
    assert list(result.glob("*.png"))


def test_modes(work):
    modes = strict(railride("modes", "ttx", "--json", cwd=work).stdout)
    freqs = [m["frequency_hz"] for m in modes]
    assert freqs == sorted(freqs) and freqs[0] > 0
    assert all(0 < m["damping_ratio"] < 1 for m in modes)
    for m in modes:  # the damped frequency of a mode: f_d = f_n √(1 − ζ²)
        assert m["damped_frequency_hz"] == pytest.approx(
            m["frequency_hz"] * math.sqrt(1 - m["damping_ratio"] ** 2), rel=1e-6
        )


def _wb(f: float) -> float:
    """|Wb(f)| from ISO 8041-1 Table 3 (f1 0.4, f2 100, f3 = f4 16 Hz, Q4 0.55, f5 2.5,
    Q5 0.9, f6 4 Hz, Q6 0.95, K 1.024)."""
    s = 2j * math.pi * f
    w = lambda hz: 2 * math.pi * hz
    high = s * s / (s * s + s * w(0.4) / (1 / math.sqrt(2)) + w(0.4) ** 2)
    low = w(100) ** 2 / (s * s + s * w(100) / (1 / math.sqrt(2)) + w(100) ** 2)
    trans = (1 + s / w(16)) / (1 + s / (0.55 * w(16)) + (s / w(16)) ** 2)
    step = (
        1.024
        * (1 + s / (0.9 * w(2.5)) + (s / w(2.5)) ** 2)
        / (1 + s / (0.95 * w(4)) + (s / w(4)) ** 2)
        * (w(2.5) / w(4)) ** 2
    )
    return abs(high * low * trans * step)


def test_comfort(work):
    t = np.arange(0.0, 20.0, 0.002)
    zero = np.zeros_like(t)
    np.savetxt(
        work / "sine.csv",
        np.column_stack([zero, zero, np.sin(2 * math.pi * 8.0 * t)]),
        delimiter=",",
        header="x,y,z",
        comments="",
    )
    report = strict(railride("comfort", "sine.csv", "--rate", 500, "--json", cwd=work).stdout)
    assert report["channels"]["z"]["a_w"] == pytest.approx(_wb(8.0) / math.sqrt(2), rel=0.01)
    assert report["channels"]["y"]["a_w"] == 0.0


def test_track(work):
    line = strict(railride("track", "jungang", "--json", cwd=work).stdout)
    first = line["curves"][0]
    # seed 000 Table 4: curve 1, BTC km 206.405, ETC km 206.904, R = 400 m
    assert (first["btc_km"], first["etc_km"], first["radius_m"]) == pytest.approx(
        (206.405, 206.904, 400.0)
    )
    assert line["length_m"] == pytest.approx(1000 * (216.9 - 206.3))


def test_curve(work):
    out = strict(
        railride("curve", "--radius", 400, "--cant", 90, "--speed", 115, "--json", cwd=work).stdout
    )
    v = 115 / 3.6
    assert out["lateral_acceleration_linear_ms2"] == pytest.approx(
        v * v / 400 - G * 0.090 / 1.5, rel=1e-3
    )
    assert round(out["lateral_acceleration_linear_ms2"], 2) == 1.96  # seed 000 Table 6


def test_study(work):
    import pyarrow.parquet as pq

    (work / "tiny-study.toml").write_text(
        f'name = "tiny"\nscenario = "{EXAMPLES / "seed-001-passive.toml"}"\n[set]\nduration = 2.0\n'
        '[grid]\n"vehicle.secondary.vertical_damping" = [2.5e4, 4.0e5]\nspeeds = [30.0]\n'
        '[metrics]\nwz = "channels.car_body_centre_acceleration.sperling.per_line_seed001"\n'
        'peak_deflection = "channels.secondary_1_left_deflection.peak"\n'
    )
    railride("study", "tiny-study.toml", "--out", "tiny", "--workers", 1, "--quiet", cwd=work)
    tables = sorted((work / "tiny").glob("*.parquet"))
    assert tables, sorted(p.name for p in (work / "tiny").iterdir())
    table = pq.read_table(tables[0]).to_pandas()
    assert len(table) == 2 and np.isfinite(table["wz"]).all()
    soft, stiff = table.sort_values("vehicle.secondary.vertical_damping")["peak_deflection"]
    assert stiff < soft  # 16 times the damping: less secondary travel over the bump


def test_viewer(result, work):
    server = Server(
        ["viewer", result, "--http", "127.0.0.1:0"], work, r"viewer: .* at (http://\S+/)"
    )
    try:
        assert b"<html" in server.get("/").lower()
        run = strict(server.get("/api/run").decode())
        assert run["summary"] == strict((result / "summary.json").read_text())
        png = server.get(f"/files/{run['images'][0]}")
        assert png[:8] == b"\x89PNG\r\n\x1a\n"
        series = strict(server.get("/api/series?name=floor_ay").decode())
        assert len(series["series"]) == 2
    finally:
        assert server.stop() in (0, 130, -signal.SIGTERM)


def test_motion(result, work):
    railride("motion", "--replay", result, "--quiet", cwd=work)
    summary = strict((result / "motion" / "motion.json").read_text())
    assert summary["strategy"] == "precedence" and summary["states"] == ["running"]
    railride("motion", "--workspace", "--out", "workspace", "--quiet", cwd=work)
    assert strict((work / "workspace" / "workspace.json").read_text())


def test_contact(work):
    """S1002 on 60E1 at 1:40, gauge 1435 mm, flange-back 1360 mm (the Manchester contact
    benchmark's set-up): flange contact from 6.0–6.5 mm of lateral shift (Shackleton &
    Iwnicki 2008), Δr odd in y, and the equivalent conicity at 3 mm in the 0.1–0.25 that
    new S1002/UIC60 1:40 wheelsets are quoted with."""
    out = strict(railride("contact", "s1002", "60e1", "--json", cwd=work).stdout)
    assert 6.0 <= out["flange_contact_onset_mm"] <= 6.5
    y, dr = np.array(out["y_mm"]), np.array(out["rolling_radius_difference_mm"])
    assert np.interp(0.0, y, dr) == pytest.approx(0.0, abs=1e-6)
    assert np.interp(3.0, y, dr) == pytest.approx(-np.interp(-3.0, y, dr), rel=1e-3)
    assert sorted(out["equivalent_conicity"], key=float) == ["1", "2", "3", "4", "5", "6"]
    assert 0.1 < out["equivalent_conicity"]["3"] < 0.25


def test_frf(work):
    """At 0 Hz the car body follows the track's vertical level (|H| = 1: the quasi-static
    limit), and cross level does not move the centre of a symmetric car up or down."""
    out = strict(
        railride(
            "frf",
            "seed-001",
            "--output",
            "car_body_centre_displacement",
            "--speed",
            100,
            "--json",
            cwd=work,
        ).stdout
    )
    assert out["frequency_hz"][0] == 0.0
    assert out["response"]["vertical"]["magnitude"][0] == pytest.approx(1.0, abs=1e-9)
    assert max(out["response"]["cross_level"]["magnitude"]) < 1e-9


def test_stability(work):
    """Manchester V1 on S1002/60E1: the least-damped mode turns unstable between 320 and 360
    km/h (docs/validation.md: 343 km/h), and a limit cycle survives below that (subcritical)."""
    out = strict(
        railride(
            "stability",
            "manchester-v1",
            "--speeds",
            "100,320,360",
            "--deceleration",
            "3",
            "--json",
            cwd=work,
        ).stdout
    )
    linear, ramp = out["linear"], out["ramp"]
    assert 320 < linear["linear_critical_speed_kmh"] < 360
    assert linear["least_damped_real_per_s"][-1] > 0 > linear["least_damped_real_per_s"][1]
    assert ramp["nonlinear_critical_speed_kmh"] < linear["linear_critical_speed_kmh"]


def test_curving(work):
    """Manchester V1 on seed 000's curve (R 400 m, 90 mm, 115 km/h): the rails carry the
    vehicle's mass times the non-compensated 1.96 m/s² (44 482 kg), the leading wheelsets
    flange on the outer rail, and ΣY stays below Prud'homme's 10 kN + P/3."""
    out = strict(
        railride(
            "curving",
            "manchester-v1",
            "--radius",
            400,
            "--cant",
            90,
            "--speed",
            115,
            "--json",
            cwd=work,
        ).stdout
    )
    assert out["steady"] and out["non_compensated_m_s2"] == pytest.approx(1.962, abs=1e-3)
    total = sum(w["sum_Y_kN"] for w in out["wheelsets"])
    assert total == pytest.approx(44482 * out["non_compensated_m_s2"] / 1e3, rel=1e-3)
    assert out["prudhomme_limit_kN"] == pytest.approx(10 + 44482 * 9.80665 / 4 / 3e3)
    leading = out["wheelsets"][0]
    assert leading["lateral_on_rails_mm"] < -6.0 and leading["sum_Y_kN"] < out["prudhomme_limit_kN"]


def test_fmu(work):
    """The FMU of the seed-001 car: valid FMI 2.0 (fmpy's check), one input per rail under
    each of the 4 wheelsets with its rate and one per secondary actuator, 2·8 + 4 = 20."""
    from fmpy import validation

    railride("fmu", "seed-001", "--out", "seed-001.fmu", cwd=work)
    assert validation.validate_fmu(str(work / "seed-001.fmu")) == []
    with zipfile.ZipFile(work / "seed-001.fmu") as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    causality = [v.get("causality") for v in root.iter("ScalarVariable")]
    assert causality.count("input") == 20
    assert causality.count("output") == 5  # the car body centre, floor above 2 bogies, 2 bogies
