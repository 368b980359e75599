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
# (the limits after the six step coefficients, as `TiltServo.params` holds them)
ONE_STEP = SimpleNamespace(params=np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.2, 0.01, 1e4]), n=1)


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
    b, a = signal.butter(2, 0.5, fs=1 / DT)
    p = params(strategy=1, g_sensor=1.6, distance=distance, tau_f=tau_f, scale=-0.05,
               biquad=(b[0], b[1], b[2], a[1], a[2]))  # fmt: skip
    w = np.array([0.3, 1.1])
    z = np.exp(1j * w)
    _, F = signal.freqz(b, a, worN=w)
    got = tm.controller_response(p, z, speed)
    np.testing.assert_allclose(got[0], -0.05 / 1.6 * F * z ** (-steps), rtol=1e-9)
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


def test_two_bolsters_and_their_rates_add_up_in_the_loop():
    # two servos θ_j = r_{k−1}, θ̇_j = β r_{k−1}; the car reads d·(θ1, θ̇1, θ2, θ̇2): the loop is
    # the integrator loop with kg = d0 + β d1 + d2 + β d3 = 0.1 + 0.5·0.2 + 0.15 + 0.5·0.3 = 0.5
    beta, d = 0.5, np.array([0.1, 0.2, 0.15, 0.3])
    servo = SimpleNamespace(params=np.array([0, 0, 1.0, 0, 0, beta, 0.2, 0.01, 1e4]), n=2)
    car = SimpleNamespace(
        Phi=np.array([[0.3]]), Gamma=np.zeros((1, 5)), C=np.zeros((1, 1)), D=np.r_[0, d][None, :]
    )
    ctl, *_ = integrator_loop(0.5)
    report, (f, L) = tm.margins(ctl, servo, car, np.array([1, 2, 3, 4]), [0, None], 30.0)
    z = np.exp(2j * np.pi * f * DT)
    np.testing.assert_allclose(L, 0.5 / (z * (z - 1)), rtol=1e-9)
    assert report["gain_margin_dB"] == pytest.approx(-20 * math.log10(0.5), abs=0.02)
    assert report["stable"] and report["spectral_radius"] == pytest.approx(math.sqrt(0.5))


@pytest.mark.parametrize("k,stable", [(0.6, True), (1.5, False)])
def test_precedence_on_its_own_bogie_is_a_delay_loop(k, stable):
    # C = scale/g_s · z^−n with n = round(d/v / dt) = 0.6 m / 30 m/s / 10 ms = 2 steps; with
    # the one-step servo and memory L = k z^−4, k = −scale·g/g_s: poles z⁴ = −k, |z| = k^¼;
    # |L| = k at every phase crossover: GM = −20 log10 k, and no gain crossover
    g_s, g = 1.6, 2.0
    p = params(strategy=1, g_sensor=g_s, distance=0.6, scale=-k * g_s / g)
    ctl = controller(p, "precedence", ("sensor_ay", "speed"))
    report, (f, L) = tm.margins(ctl, ONE_STEP, static_car(g), np.array([0, 1]), [0, None], 30.0)
    z = np.exp(2j * np.pi * f * DT)
    np.testing.assert_allclose(L, k * z**-4, rtol=1e-9)
    assert report["gain_margin_dB"] == pytest.approx(-20 * math.log10(k), abs=1e-6)
    assert report["phase_margin_deg"] is None and report["stable"] is stable
    # the crossovers −4ω = −π, −3π: ω = π/4 or 3π/4 (which one: |L| = k at both, to rounding)
    assert min(abs(report["phase_crossover_hz"] * 8 * DT - m) for m in (1, 3)) < 2e-3
    assert report["spectral_radius"] == pytest.approx(k**0.25, rel=1e-6)
    found = tm.closed_loop_stability(
        ctl, ONE_STEP, static_car(g), np.array([0, 1]), [0, None], 30.0
    )
    # the continuous rate of the worst pole: ln|z|/dt
    assert f"s = {math.log(k**0.25) / DT:.4g} " in found.describe()


def realised(form, z):
    """C_c (zI − A_c)⁻¹ B_c + D_c of a `LinearForm`, (n_outputs, n_inputs, n_z)."""
    n = form.Ac.shape[0]
    return np.stack(
        [form.Cc @ np.linalg.solve(zk * np.eye(n) - form.Ac, form.Bc) + form.Dc for zk in z], -1
    )


@pytest.mark.parametrize(
    "strategy,live", [(0, [0, 1]), (0, [0]), (0, [1]), (1, [0]), (1, [0, 1]), (2, [0])]
)
def test_the_controller_realisation_answers_as_its_transfer_function(strategy, live):
    # the state-space form closed by the eigenvalue check is the C(z) of the margins
    b, a = signal.butter(2, 0.5, fs=1 / DT)
    p = params(strategy=strategy, c=0.65, loop_rate=0.4, g_tilt=2.5, g_sensor=1.6,
               distance=3.0, tau_f=0.02, scale=-0.05, biquad=(b[0], b[1], b[2], a[1], a[2]))  # fmt: skip
    z = np.exp(1j * np.array([0.05, 0.4, 2.0]))
    form = tm.controller_form(p, 30.0, live)
    want = tm.controller_response(p, z, 30.0)[live]
    got = realised(form, z)
    assert got.shape == (1, len(live), 3)
    np.testing.assert_allclose(got[0], want, rtol=1e-9, atol=1e-15)
    if strategy == 1:  # 3 m at 30 m/s less 20 ms: 8 steps of delay on the biquad's 2
        assert form.Ac.shape == (10, 10)


def test_the_second_phase_crossover_can_hold_the_smaller_gain_margin():
    # arg L as above (−180° at x = −1.294, −540° at x = 1.529), log10|L| = −1.5 + 0.4 x:
    # GM 40.4 dB at the first, 17.8 dB at the second
    g = lambda x: -1.5 + 0.4 * x
    f, L = crossover(g, lambda x: -90.0 - 127.5 * (x + 2.0))
    found = tm.crossover_margins(f, L)
    x_gm = -2.0 + 450.0 / 127.5
    assert found["gain_margin_dB"] == pytest.approx(-20 * g(x_gm), abs=0.05)
    assert found["phase_crossover_hz"] == pytest.approx(10**x_gm, rel=0.01)


def test_a_crossing_reads_the_two_samples_around_it():
    # five samples: |L| crosses 1 between the first two (arg −100°, −140°: mean −120°, PM 60°
    # at √(1·2) Hz) and arg L crosses −180° between the third and fourth (|L| 0.25, 0.1: mean
    # 0.175, GM −20 log10 0.175 = 15.14 dB at √(4·8) Hz)
    f = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    L = np.array([2.0, 0.5, 0.25, 0.1, 0.05]) * np.exp(
        1j * np.radians([-100.0, -140.0, -170.0, -200.0, -260.0])
    )
    found = tm.crossover_margins(f, L)
    assert found["phase_margin_deg"] == pytest.approx(60.0, abs=1e-9)
    assert found["gain_crossover_hz"] == pytest.approx(math.sqrt(2.0), rel=1e-12)
    assert found["gain_margin_dB"] == pytest.approx(-20 * math.log10(0.175), abs=1e-9)
    assert found["phase_crossover_hz"] == pytest.approx(math.sqrt(32.0), rel=1e-12)


def test_of_equal_phase_margins_the_lowest_crossover_is_given():
    f = np.array([1.0, 2.0, 4.0, 8.0])
    L = np.array([2.0, 0.5, 2.0, 0.5]) * np.exp(1j * np.radians([-100.0, -140.0, -100.0, -140.0]))
    found = tm.crossover_margins(f, L)
    assert found["phase_margin_deg"] == pytest.approx(60.0, abs=1e-9)
    assert found["gain_crossover_hz"] == pytest.approx(math.sqrt(2.0), rel=1e-12)
    # and of equal gain margins: arg L crosses −180° between the first two samples and
    # −540° between the last two, |L| 0.5 around both
    f = 2.0 ** np.arange(6)
    L = np.array([0.5, 0.5, 0.3, 0.3, 0.5, 0.5]) * np.exp(
        1j * np.radians([-170.0, -190.0, -330.0, -470.0, -530.0, -550.0])
    )
    L[4:] = L[:2]  # the same samples, one turn on: equal |L| to the last bit
    found = tm.crossover_margins(f, L)
    assert found["gain_margin_dB"] == pytest.approx(-20 * math.log10(0.5), abs=1e-12)
    assert found["phase_crossover_hz"] == pytest.approx(math.sqrt(2.0), rel=1e-12)


def test_a_phase_margin_of_exactly_45_degrees_meets_the_floor():
    f = np.array([1.0, 2.0])
    L = np.array([2.0, 0.5]) * np.exp(1j * np.radians([-135.0, -135.0]))
    found = tm.crossover_margins(f, L)
    assert found["phase_margin_deg"] == 45.0 and found["warning"] is None
