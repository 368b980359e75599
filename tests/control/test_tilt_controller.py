"""The tilt controller and tilt system against closed forms: the Butterworth group delay,
the quasi-static tilt angle θ = −(g_a − 1 + C)·a_t/g_θ (tilt.py module doc), precedence as
scipy's filter of the sensor delayed by d/v − τ_f, the servo's first step from rest (a
second-order step response), and the compiled superposed loop against the same loop
stepped by hand."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import signal

from railride.control.servo import ServoSpec, TiltServo
from railride.control.tilt import Gains, TiltController, TiltSettings, TiltSystem, group_delay

DT = 0.01
GAINS = Gains(floor=1.2, tilt=9.0, sensor=1.6)  # reconstructed: round numbers, s_r = 0.2


def test_group_delay_is_root_two_over_the_corner():
    # second-order Butterworth: τ(0) = 2ζ/ω_c with ζ = 1/√2; at 0.5 Hz, √2/π s
    assert group_delay(0.5) == pytest.approx(math.sqrt(2) / math.pi, rel=1e-12)
    b, a = signal.butter(2, 2 * math.pi * 0.5, analog=True)
    w = np.array([1e-4])
    _, h = signal.freqs(b, a, worN=w)
    _, h2 = signal.freqs(b, a, worN=w * (1 + 1e-6))
    numeric = -(np.angle(h2) - np.angle(h))[0] / (w[0] * 1e-6)
    assert group_delay(0.5) == pytest.approx(numeric, rel=1e-4)


def test_preview_commands_the_quasi_static_angle():
    ctl = TiltController(TiltSettings("preview", compensation=0.65), GAINS, DT)
    assert ctl.measurements == ("preview_at",) and ctl.commands == ("tilt_command",)
    a_t = 1.1  # m/s²
    expected = -(1.2 - 1.0 + 0.65) * a_t / 9.0
    np.testing.assert_allclose(ctl.step(np.array([a_t]), DT), [expected], rtol=1e-12)
    # below the 0.2° deadband: no tilt; C = 0: the tilt is off
    assert ctl.step(np.array([0.02]), DT)[0] == 0.0
    off = TiltController(TiltSettings("preview", compensation=0.0), GAINS, DT)
    assert off.step(np.array([a_t]), DT)[0] == 0.0


def test_a_step_at_another_rate_is_refused():
    ctl = TiltController(TiltSettings("preview"), GAINS, DT)
    with pytest.raises(ValueError) as err:
        ctl.step(np.array([1.0]), 0.02)
    assert str(err.value) == "built for dt = 0.01 s, stepped with 0.02 s"


@pytest.mark.parametrize("distance,speed,steps", [(15.0, 30.0, 5), (3.0, 0.5, 255), (3.0, 30.0, 0)])
def test_precedence_is_the_filtered_sensor_delayed(distance, speed, steps):
    # 0.5 Hz filter: τ_f = √2/π = 0.450 s; delay max(d/max(v, 1 m/s) − τ_f, 0): 15 m at
    # 30 m/s, 0.050 s = 5 steps; 3 m at 0.5 m/s read at 1 m/s, 2.55 s; 3 m at 30 m/s, none
    tau = math.sqrt(2) / math.pi
    assert steps == round(max(distance / max(speed, 1.0) - tau, 0.0) / DT)
    ctl = TiltController(
        TiltSettings("precedence", compensation=0.65, precedence_m=distance, deadband=0.0),
        GAINS,
        DT,
    )
    assert ctl.measurements == ("sensor_ay", "speed")
    rng = np.random.default_rng(5)
    sensor = np.cumsum(rng.standard_normal(600)) * 0.05
    got = np.array([ctl.step(np.array([x, speed]), DT)[0] for x in sensor])
    b, a = signal.butter(2, 0.5, fs=1 / DT)
    filtered = signal.lfilter(b, a, sensor / 1.6)
    scale = -(1.2 - 1.0 + 0.65) / 9.0
    expected = scale * np.r_[np.zeros(steps), filtered][: sensor.size]
    # the delay line starts empty: the first `steps` commands read its zeros
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-15)
    # reset empties it again: the same record gives the same commands
    ctl.reset()
    assert not ctl.state.any() and not ctl.buffer.any() and ctl.state.shape == (6,)
    again = np.array([ctl.step(np.array([x, speed]), DT)[0] for x in sensor])
    np.testing.assert_array_equal(again, got)


SPEC = ServoSpec(bandwidth_hz=2.0, damping_ratio=0.7, max_angle=0.2, max_rate=1.0, max_torque=5e3)


def servo_from_rest(r, t, f_n=2.0, zeta=0.7):
    """θ(t) of θ̈ = ω²(r − θ) − 2ζωθ̇ from rest, r held: r(1 − e^{−ζωt}(cos ω_d t + ζω/ω_d sin ω_d t))."""
    w = 2 * math.pi * f_n
    wd = w * math.sqrt(1 - zeta**2)
    return r * (1 - math.exp(-zeta * w * t) * (math.cos(wd * t) + zeta * w / wd * math.sin(wd * t)))


def test_the_system_reads_its_measurements_and_sets_both_bolsters():
    ctl = TiltController(TiltSettings("preview", compensation=0.65, deadband=0.0), GAINS, DT)
    system = TiltSystem(ctl, TiltServo(SPEC, 2, DT))
    assert system.measurements == ("preview_at", "bolster_torque_1", "bolster_torque_2")
    assert system.commands == ("w:bolster_1", "wdot:bolster_1", "w:bolster_2", "wdot:bolster_2")
    a_t = 0.05  # a command of −0.0047 rad: inside the angle and rate limits
    r = -(0.85) * a_t / 9.0
    first = system.step(np.array([a_t, 0.0, 0.0]), DT)
    np.testing.assert_array_equal(first, np.zeros(4))  # the bolsters at rest before the step
    second = system.step(np.array([a_t, 0.0, 0.0]), DT)
    theta = servo_from_rest(r, DT)
    rate = (servo_from_rest(r, DT * (1 + 1e-6)) - servo_from_rest(r, DT * (1 - 1e-6))) / (2e-6 * DT)
    np.testing.assert_allclose(second[[0, 2]], theta, rtol=1e-9)
    np.testing.assert_allclose(second[[1, 3]], rate, rtol=1e-5)
    # a load at the torque limit that the motion would raise stalls that bolster alone
    system.reset()
    assert not system.servo.angle.any() and not ctl.state.any()
    system.step(np.array([a_t, 0.0, 6e3]), DT)
    held = system.step(np.array([a_t, 0.0, 0.0]), DT)
    assert held[2] == 0.0 and held[3] == 0.0 and held[0] == pytest.approx(theta, rel=1e-9)


def test_the_compiled_superposed_loop_is_the_loop_stepped_by_hand():
    # a 2-state car driven by bolster 1's angle and rate (input columns 1, 2 of 3); nulling
    # reads output 2 as the floor acceleration and a signal outside the plant as the roll
    Phi = np.array([[0.95, 0.02], [-0.1, 0.9]])
    Gamma = np.array([[0.0, 0.5, 0.01], [0.0, 0.2, 0.03], [0.0, 0.0, 0.0]][:2])
    C = np.array([[2.0, 0.3], [0.0, 1.0], [1.0, -1.0]])
    D = np.array([[0.0, 4.0, 0.1], [0.0, 0.0, 0.0], [0.0, 1.0, 0.0]])
    discrete = SimpleNamespace(Phi=Phi, Gamma=Gamma, C=C, D=D)
    commanded = np.array([1, 2])
    rows = [2, None, 0]  # floor_ay ← output 2; car_roll outside; bolster torque ← output 0
    settings = TiltSettings("nulling", compensation=0.65, loop_rate=2.0, deadband=0.0)
    n_t = 300
    rng = np.random.default_rng(11)
    y_exo = np.vstack([0.3 + 0.02 * rng.standard_normal(n_t), 0.01 * np.ones(n_t), np.zeros(n_t)])

    system = TiltSystem(TiltController(settings, GAINS, DT), TiltServo(SPEC, 1, DT))
    commands, y_cmd = system.run_superposed(discrete, y_exo, rows, commanded)

    hand = TiltSystem(TiltController(settings, GAINS, DT), TiltServo(SPEC, 1, DT))
    x, previous = np.zeros(2), np.zeros(3)
    want_c, want_y = np.zeros((2, n_t)), np.zeros((3, n_t))
    for k in range(n_t):
        c = hand.step(previous, DT)
        want_y[:, k] = C @ x + D[:, commanded] @ c
        previous = y_exo[:, k] + np.array([want_y[2, k], 0.0, want_y[0, k]])
        want_c[:, k] = c
        x = Phi @ x + Gamma[:, commanded] @ c
    assert np.abs(want_c).max() > 1e-3  # the loop tilts
    np.testing.assert_allclose(commands, want_c, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(y_cmd, want_y, rtol=1e-10, atol=1e-14)
    # run twice: it starts from rest each time
    again, _ = system.run_superposed(discrete, y_exo, rows, commanded)
    np.testing.assert_array_equal(again, commands)
