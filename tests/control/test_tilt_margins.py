"""Tilt-loop margins on loops small enough to solve by hand: a one-step servo, a static or
first-order car and an unfiltered nulling integrator give L(z) = K g / (z (z − 1)), whose
gain margin, phase margin, crossovers and closed-loop poles have closed forms; the pieces
(`_biquad`, `_servo`, `_plant`, `controller_response`) against their formulas written out."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal

from railride.control import tilt_margins as tm
from railride.model.assembly import GRAVITY

DT = 0.01


def params(strategy=0, c=1.0, loop_rate=1.0, g_tilt=1.0, g_sensor=1.0, distance=0.0,
           tau_f=0.0, scale=1.0, biquad=(1.0, 0.0, 0.0, 0.0, 0.0), dt=DT):  # fmt: skip
    """The 15 controller parameters in `TiltController`'s order (deadband 0)."""
    return np.array(
        [strategy, c, loop_rate, g_tilt, g_sensor, distance, tau_f, 0.0, scale, *biquad, dt]
    )


def controller(p, strategy="nulling", measurements=("floor_ay", "car_roll")):
    return SimpleNamespace(
        params=p, dt=p[14], settings=SimpleNamespace(strategy=strategy), measurements=measurements
    )


# a servo that outputs last step's reference: θ_k = r_{k−1}, θ̇ = 0 — S(z) = (1/z, 0)
ONE_STEP = SimpleNamespace(params=np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0]), n=1)


def static_car(gain):
    """y = gain·θ (the bolster angle, command column 0) with one idle state."""
    return SimpleNamespace(
        Phi=np.zeros((1, 1)),
        Gamma=np.zeros((1, 2)),
        C=np.zeros((1, 1)),
        D=np.array([[gain, 0.0]]),
    )


def integrator_loop(kg):
    """The nulling loop with K = loop_rate·dt/g_tilt = 1 and a car of gain kg: L = kg/(z(z−1))."""
    p = params(loop_rate=1.0 / DT)
    return controller(p), ONE_STEP, static_car(kg), np.array([0, 1]), [0, None]


@pytest.mark.parametrize("kg", [0.25, 0.5])
def test_the_integrator_loop_margins_are_its_closed_forms(kg):
    # z = e^{jω}: arg L = −3ω/2 − π/2, |L| = kg / (2 sin(ω/2)). Phase crossover at ω = π/3
    # (f = 1/(6 dt)), where |L| = kg: GM = −20 log10 kg. Gain crossover at
    # ω_c = 2 asin(kg/2): PM = 90° − 1.5 ω_c (deg).
    report, (f, L) = tm.margins(*integrator_loop(kg), speed=30.0)
    assert report["feedback"] is True and report["strategy"] == "nulling"
    assert report["gain_margin_dB"] == pytest.approx(-20 * math.log10(kg), abs=0.02)
    assert report["phase_crossover_hz"] == pytest.approx(1 / (6 * DT), rel=2e-3)
    wc = 2 * math.asin(kg / 2)
    assert report["phase_margin_deg"] == pytest.approx(90 - 1.5 * math.degrees(wc), abs=0.1)
    assert report["gain_crossover_hz"] == pytest.approx(wc / (2 * math.pi * DT), rel=2e-3)
    assert report["warning"] is None
    # closed loop z² − z + kg = 0: a double pole at 1/2 (kg = 1/4), |z| = √kg beyond
    assert report["stable"] is True
    assert report["spectral_radius"] == pytest.approx(math.sqrt(kg), rel=1e-6)
    # the curve: L itself from 1 mHz up to (not at) the Nyquist frequency
    z = np.exp(2j * np.pi * f * DT)
    np.testing.assert_allclose(L, kg / (z * (z - 1)), rtol=1e-9)
    assert f[0] == pytest.approx(1e-3) and f[-1] < 0.5 / DT
    assert f[-1] == pytest.approx(0.5 / DT, rel=0.005) and f.size > 1000
    assert np.all(np.diff(f) > 0)


def test_a_loop_over_its_gain_margin_is_unstable_and_flagged():
    # kg = 1.2: GM = −20 log10 1.2 = −1.6 dB; the closed-loop poles |z| = √1.2 > 1
    report, _ = tm.margins(*integrator_loop(1.2), speed=30.0)
    assert report["stable"] is False
    assert report["spectral_radius"] == pytest.approx(math.sqrt(1.2), rel=1e-6)
    assert report["gain_margin_dB"] == pytest.approx(-20 * math.log10(1.2), abs=0.02)


def test_low_margins_are_warned_in_one_message():
    # kg = 0.6: GM = 4.437 dB < 6 dB, PM = 90° − 1.5·2 asin(0.3) = 37.6° < 45°
    report, _ = tm.margins(*integrator_loop(0.6), speed=30.0)
    assert report["warning"] == (
        "gain margin 4.4 dB < 6 dB; phase margin 38° < 45° (the classical floor)"
    )
    assert report["note"] == (
        "None: no crossing of −180° (gain margin) or of |L| = 1 (phase margin) "
        "between 0.001 Hz and the Nyquist frequency"
    )


def test_a_loop_without_feedback_has_no_margin():
    for p, rows in ((params(), [None, None]), (params(c=0.0), [0, None])):
        report, curve = tm.margins(
            controller(p, "precedence"), ONE_STEP, static_car(1.0), np.array([0, 1]), rows, 30.0
        )
        assert curve is None
        assert report == {
            "strategy": "precedence",
            "feedback": False,
            "note": "no feedback from this car's outputs to its tilt command: open loop, "
            "stable whenever the car is; no margin to state",
        }


def test_the_biquad_is_scipys_filter():
    b, a = signal.butter(2, 0.5, fs=1 / DT)
    p = params(biquad=(b[0], b[1], b[2], a[1], a[2]))
    w = np.array([0.01, 0.3, 2.0])
    _, h = signal.freqz(b, a, worN=w)
    np.testing.assert_allclose(tm._biquad(p, np.exp(1j * w)), h, rtol=1e-12)


def test_the_servo_response_is_its_resolvent():
    # (θ, θ̇)(z) = (zI − A)⁻¹ b with the adjugate written out
    a00, a01, b0, a10, a11, b1 = 0.9, 0.05, 0.1, -0.4, 0.8, 0.6
    servo = np.array([a00, a01, b0, a10, a11, b1, 9.0, 9.0, 9.0])
    z = np.exp(1j * np.array([0.1, 1.0, 2.5]))
    det = (z - a00) * (z - a11) - a01 * a10
    theta = ((z - a11) * b0 + a01 * b1) / det
    rate = (a10 * b0 + (z - a00) * b1) / det
    got = tm._servo(servo, z)
    assert got.shape == (2, 3)
    np.testing.assert_allclose(got, [theta, rate], rtol=1e-12)


def test_the_plant_response_is_c_resolvent_gamma_plus_d():
    # two decoupled first-order states, x_i' = a_i x_i + g_i u_0, and a direct term on u_1
    discrete = SimpleNamespace(
        Phi=np.diag([0.5, -0.3]),
        Gamma=np.array([[0.0, 2.0, 0.0], [0.0, 0.0, 1.0]]),
        C=np.array([[1.0, 0.0], [0.0, 3.0], [1.0, 1.0]]),
        D=np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.7], [0.0, 0.0, 0.0]]),
    )
    z = np.exp(1j * np.array([0.2, 1.5]))
    got = tm._plant(discrete, np.array([1, 2]), [2, 1], z)
    assert got.shape == (2, 2, 2)
    np.testing.assert_allclose(got[0, 0], 2.0 / (z - 0.5), rtol=1e-12)  # row 2, column 1
    np.testing.assert_allclose(got[0, 1], 1.0 / (z + 0.3), rtol=1e-12)
    np.testing.assert_allclose(got[1, 0], 0 * z, atol=1e-12)  # row 1 reads state 2 only
    np.testing.assert_allclose(got[1, 1], 3.0 / (z + 0.3) + 0.7, rtol=1e-12)


def test_the_nulling_controller_weights_acceleration_and_roll():
    # C(z) = −K z/(z − 1) F(z) [C_c, (1 − C_c) g], K = loop_rate dt / g_tilt
    b, a = signal.butter(2, 0.5, fs=1 / DT)
    p = params(c=0.65, loop_rate=0.4, g_tilt=2.5, biquad=(b[0], b[1], b[2], a[1], a[2]))
    w = np.array([0.02, 0.7])
    z = np.exp(1j * w)
    _, F = signal.freqz(b, a, worN=w)
    integral = -0.4 * DT / 2.5 * z / (z - 1)
    got = tm.controller_response(p, z, speed=30.0)
    np.testing.assert_allclose(got[0], integral * F * 0.65, rtol=1e-12)
    np.testing.assert_allclose(got[1], integral * F * 0.35 * GRAVITY, rtol=1e-12)


@pytest.mark.parametrize(
    "distance,speed,tau_f,steps",
    [(3.0, 30.0, 0.02, 8), (3.0, 0.5, 0.0, 300), (0.0, 30.0, 0.05, 0), (1.0, 2.0, 0.1, 40)],
)
def test_precedence_is_a_scaled_delay(distance, speed, tau_f, steps):
    # C = scale/g_s · F · z^−n, n = round(max(d/max(v, 1 m/s) − τ_f, 0)/dt): 3 m at 30 m/s
    # less 20 ms is 8 steps; at 0.5 m/s the 1 m/s floor gives 3 s = 300 steps
    p = params(strategy=1, g_sensor=1.6, distance=distance, tau_f=tau_f, scale=-0.05)
    z = np.exp(1j * np.array([0.3, 1.1]))
    got = tm.controller_response(p, z, speed)
    np.testing.assert_allclose(got[0], -0.05 / 1.6 * z ** (-steps), rtol=1e-9)
    np.testing.assert_array_equal(got[1], 0)


def test_preview_is_its_scale():
    z = np.exp(1j * np.array([0.3, 1.1]))
    np.testing.assert_allclose(tm.controller_response(params(strategy=2, scale=-0.07), z, 9.0),
                               [[-0.07, -0.07]])  # fmt: skip


def crossover(g, phase):
    """The (f, L) arrays of a loop with log10|L| = g(x), arg L = phase(x) (deg), x = log10 f."""
    x = np.linspace(-2.0, 2.0, 2001)
    return 10**x, 10 ** g(x) * np.exp(1j * np.radians(phase(x)))


def test_the_smallest_margins_of_several_crossings_are_reported():
    # log10|L| = 0.5 − x², arg L = −90° − 127.5°·(x + 2): |L| = 1 at x = ±1/√2, where
    # arg L = −254.8° (PM 74.8°) and −435.2° (PM 104.8°); −180° at x = −1.294 (GM 23.5 dB),
    # −540° at x = 1.529 (GM 36.8 dB)
    g = lambda x: 0.5 - x**2
    phase = lambda x: -90.0 - 127.5 * (x + 2.0)
    f, L = crossover(g, phase)
    found = tm.crossover_margins(f, L)
    x_pm = -1 / math.sqrt(2)
    pm = abs(((phase(x_pm) + 360.0) % 360.0) - 180.0)
    assert found["phase_margin_deg"] == pytest.approx(pm, abs=0.3)
    assert found["gain_crossover_hz"] == pytest.approx(10**x_pm, rel=0.01)
    x_gm = -2.0 + 90.0 / 127.5
    assert found["gain_margin_dB"] == pytest.approx(-20 * g(x_gm), abs=0.05)
    assert found["phase_crossover_hz"] == pytest.approx(10**x_gm, rel=0.01)
    # the other crossings give larger margins
    assert found["phase_margin_deg"] < 104 and found["gain_margin_dB"] < 36
    assert found["warning"] is None


def test_margins_are_none_without_a_crossing():
    # |L| < 1 everywhere and arg L above −180°: neither margin exists
    f, L = crossover(lambda x: -1.0 + 0 * x, lambda x: -90.0 + 0 * x)
    found = tm.crossover_margins(f, L)
    assert found["gain_margin_dB"] is None and found["phase_crossover_hz"] is None
    assert found["phase_margin_deg"] is None and found["gain_crossover_hz"] is None
    assert found["warning"] is None
    assert "between 0.01 Hz and the Nyquist frequency" in found["note"]


@pytest.mark.parametrize("arg,pm", [(-335.0, 155.0), (-170.0, 10.0), (-200.0, 20.0)])
def test_the_phase_margin_is_the_angle_between_l_and_minus_one(arg, pm):
    # arg L = −335° points 25° above the positive real axis: 155° from −1 (not the −155°
    # that 180° + arg L reads); −170° and −200° lie 10° and 20° from −1, either side
    f, L = crossover(lambda x: -x, lambda x: arg + 0 * x)
    found = tm.crossover_margins(f, L)
    assert found["phase_margin_deg"] == pytest.approx(pm, abs=1e-9)
    assert found["gain_crossover_hz"] == pytest.approx(1.0, rel=0.01)
    if pm < 45:
        assert found["warning"] == f"phase margin {pm:.0f}° < 45° (the classical floor)"
