"""Steady curving: the forces balance the non-compensated acceleration; safety quantities."""

from __future__ import annotations

import numpy as np
import pytest

from railride.constants import G
from railride.multibody.analysis.curving import steady_curving
from railride.multibody.dynamics import kernel
from railride.multibody.vehicle.full import load

MASS = 32000 + 2 * 2615 + 4 * 1813  # kg, Manchester V1
MOMENT_ARM = 32000 * 1.8 + 2 * 2615 * 0.6 + 4 * 1813 * 0.46  # kg·m: Σ m h above rail


@pytest.fixture(scope="module")
def sharp(manchester):
    return steady_curving(manchester, 400.0, 0.090, 115 / 3.6)  # seed 000's Table 6 curve


@pytest.mark.slow
@pytest.mark.parametrize(("radius", "cant", "kmh"), [(400.0, 0.090, 115.0), (1000.0, 0.150, 160.0)])
def test_rails_carry_the_non_compensated_acceleration(manchester, radius, cant, kmh):
    r = steady_curving(manchester, radius, cant, kmh / 3.6)
    assert r.steady
    a = (kmh / 3.6) ** 2 / radius - G * np.arcsin(cant / 1.5)
    assert r.total_lateral == pytest.approx(MASS * a, rel=1e-3)
    assert r.q.sum(axis=1) == pytest.approx(manchester.load, rel=1e-12)
    # the overturning moment on the rails: at least the rigid car's Σ m a h, and up to 15 %
    # more from the bodies rolling outwards on their suspension (weight shift)
    moment = manchester.guidance.e0 * np.sum(r.q[:, 1] - r.q[:, 0])
    assert 1.0 < moment / (MOMENT_ARM * a) < 1.15


@pytest.mark.slow
def test_sharp_curve_flanges_the_leading_wheelsets(sharp):
    # 400 m with 1.96 m/s² non-compensated: the leading wheelset of each bogie runs on its
    # outer (right) flange (beyond the 6.3 mm onset), yawed against the curve
    assert np.all(sharp.lateral[[0, 2]] < -6.0e-3)
    assert np.all(sharp.angle_of_attack[[0, 2]] < 0)
    assert np.all(sharp.y_over_q()[[0, 2], 1] < 0.8)  # Nadal's limit for 70°, μ 0.3 is ≈ 1.2
    assert np.all(sharp.unloading()[:, 0] > 0)  # the inner wheels unload
    assert np.all(sharp.sum_y < sharp.prudhomme)
    # Prud'homme: 10 kN + P/3 with P the static axle load, (car body + 2 bogies)/4 + wheelset
    axle = ((32000 + 2 * 2615) / 4 + 1813) * G
    assert sharp.prudhomme == pytest.approx(10e3 + axle / 3, rel=1e-12)
    assert sharp.q0 == pytest.approx(axle / 2, rel=1e-12)


def test_straight_track_leaves_only_the_gauge_spreading_of_the_cone(manchester):
    # each centred wheel pushes its rail outwards by Q0 tan δ0 (δ0 = 1.39° for S1002/60E1 at
    # 1:40, from the contact table), and the axle's ΣY is zero
    r = steady_curving(manchester, 1e12, 0.0, 50.0)
    spread = r.q0 * np.tan(manchester.guidance.angle_left[manchester.guidance.y.size // 2])
    assert r.y == pytest.approx(np.full((4, 2), spread), rel=1e-6)
    assert np.abs(r.sum_y).max() < 1e-3 and np.abs(r.q - r.q0).max() < 1e-3


@pytest.fixture(scope="module")
def ttx():
    return load("ttx")


@pytest.mark.slow
def test_ttx_at_400_m_settles_at_the_rate_of_its_lower_sway(ttx):
    # issue 19: "NOT STEADY after 30 s" was a slow transient, not a limit cycle: the least-
    # damped mode about the curving state is the car body's lower sway (0.47 Hz, ζ 0.047),
    # and the car body's deviation from its end state decays at exactly that mode's rate
    r = steady_curving(ttx, 400.0, 0.090, 115 / 3.6)
    assert r.steady and 30.0 < r.settled_after <= 60.0
    mode = r.slowest_mode()
    assert mode["dominant_coordinate"] == "car_body.y"
    assert 0.3 < mode["frequency_hz"] < 0.7 and 0.0 < mode["damping_ratio"] < 0.08
    args = ttx.args(115 / 3.6, 0.0, 1 / 400.0, float(np.arcsin(0.090 / 1.5)))
    out = kernel.rk4(np.zeros(ttx.nstate), 1e-3, 60_000, 10, *args)
    d = out[:, ttx.index("car_body.y")] - out[-1, ttx.index("car_body.y")]
    t = np.arange(d.size) * 0.01
    peaks = [
        k
        for k in range(1, d.size - 1)
        if 15 < t[k] < 45 and abs(d[k]) >= max(abs(d[k - 1]), abs(d[k + 1]))
    ]
    rate, _ = np.polyfit(t[peaks], np.log(np.abs(d[peaks])), 1)
    assert -rate == pytest.approx(mode["decay_rate_per_s"], rel=0.02)
    # successive extrema of |d| half a period apart: the mode's frequency
    assert 0.5 / np.diff(t[peaks]).mean() == pytest.approx(mode["frequency_hz"], rel=0.02)
