"""Tilt control (tilt-and-motion.md §1.3): three strategies behind the `Controller`
interface, and the tilt system (controller + bolster servos) the plant is driven by.

Signs: track frame of `railride.vehicles.tilting` (y left, roll positive left side up).
A track-plane acceleration a_t > 0 (left-hand curve) needs a negative tilt. The target is
a floor lateral specific force (1 − C)·a_t, C the compensation ratio; the quasi-static
gains of the vehicle (`Gains`) turn that into a bolster angle, compensating the
suspension roll: θ = −(g_a − 1 + C)·â_t / g_θ, g_a = 1 + s_r the floor value per unit a_t,
g_θ the floor value per radian of bolster tilt. C = 0 switches the tilt off (command 0:
the tilting car is then the non-tilting one).

Strategies (each with its estimate â_t of the track-plane acceleration):

- "nulling": â_t = a_floor − g·φ_c from the car body accelerometer and roll angle (both
  low-passed); an integral loop drives the bolster until a_floor = (1 − C)·â_t;
- "precedence": a lateral accelerometer on the front bogie of the leading vehicle, d ahead
  of this car, divided by its quasi-static gain, low-passed (Butterworth, group delay
  τ_f = √2/ω_c) and delayed by max(d/v − τ_f, 0);
- "preview": the track database's a_t at the car's position plus v·τ_p (τ_p the servo lag).

A deadband zeroes commands below ``deadband`` (rad) so that the car does not tilt on
straight track.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter

from railride.control.servo import TiltServo, servo_step
from railride.jit import njit
from railride.model.assembly import GRAVITY

STRATEGIES = ("nulling", "precedence", "preview")
MEASUREMENTS = {
    "nulling": ("floor_ay", "car_roll"),
    "precedence": ("sensor_ay", "speed"),
    "preview": ("preview_at",),
}
MIN_SPEED = 1.0  # m/s: below it the precedence delay is held at its 1 m/s value


@dataclass(frozen=True)
class Gains:
    """Quasi-static gains of the vehicle (`railride.vehicles.tilting`).

    Attributes
    ----------
    floor : float
        Floor lateral specific force per unit track-plane acceleration a_t, 1 + s_r (-).
    tilt : float
        Floor lateral specific force per radian of bolster tilt (m/s²/rad).
    sensor : float
        Precedence sensor's reading per unit a_t (-).
    """

    floor: float
    tilt: float
    sensor: float


@dataclass(frozen=True)
class TiltSettings:
    """Settings of a tilt controller (module docstring).

    Attributes
    ----------
    strategy : {"nulling", "precedence", "preview"}, default "precedence"
        How â_t is estimated.
    compensation : float, default 0.65
        Compensation ratio C (0–1); 0 switches the tilt off.
    filter_hz : float, default 0.5
        Corner of the second-order Butterworth low-pass (Hz).
    loop_rate : float, default 0.4
        Integral rate of the nulling loop (1/s).
    precedence_m : float, default 0.0
        Distance d of the precedence sensor ahead of this car (m).
    deadband : float, default 0.2°
        Commands below it are zeroed (rad).
    """

    strategy: str = "precedence"
    compensation: float = 0.65
    filter_hz: float = 0.5
    loop_rate: float = 0.4  # 1/s: gain margin 8.6 dB, phase margin 78° (docs/tilt.md)
    precedence_m: float = 0.0
    deadband: float = math.radians(0.2)


def group_delay(corner_hz: float) -> float:
    """DC group delay of the second-order Butterworth low-pass: √2/ω_c.

    Parameters
    ----------
    corner_hz : float
        Corner frequency f_c = ω_c/2π (Hz).

    Returns
    -------
    float
        The group delay at zero frequency (s).

    Examples
    --------
    >>> round(group_delay(0.5), 6)  # √2/π
    0.450158
    """
    return math.sqrt(2.0) / (2 * math.pi * corner_hz)


class TiltController:
    """One strategy; ``step`` returns the bolster tilt command (rad).

    The arithmetic is `tilt_step` on the arrays ``params``, ``state``, ``buffer``, which
    compiled loops call directly. Its ``measurements`` are the strategy's signals
    (`MEASUREMENTS`): m/s² and rad, m/s² and m/s, or m/s².

    Parameters
    ----------
    settings : TiltSettings
        Strategy and tuning; may be replaced while running (the filters keep their state).
    gains : Gains
        The vehicle's quasi-static gains.
    dt : float
        Step (s); ``step`` must be called with it.

    Examples
    --------
    Preview of a_t = 1 m/s²: θ = −(g_a − 1 + C)·â_t / g_θ = −0.85/9 rad; a tenth of a
    milliradian falls in the deadband.

    >>> ctl = TiltController(TiltSettings(strategy="preview"), Gains(1.2, 9.0, 1.0), dt=0.01)
    >>> ctl.measurements, ctl.step([1.0], 0.01).round(9).tolist(), ctl.step([0.01], 0.01).tolist()
    (('preview_at',), [-0.094444444], [0.0])
    """

    commands = ("tilt_command",)

    def __init__(self, settings: TiltSettings, gains: Gains, dt: float):
        self.gains, self.dt, self.buffer = gains, dt, np.zeros(0)
        self.settings = settings
        self.reset()

    @property
    def settings(self) -> TiltSettings:
        return self._settings

    @settings.setter
    def settings(self, settings: TiltSettings) -> None:
        """New settings take effect at the next step; the filters keep their state."""
        self._settings, g, dt = settings, self.gains, self.dt
        self.measurements = MEASUREMENTS[settings.strategy]
        b, a = butter(2, settings.filter_hz, fs=1.0 / dt)  # second-order Butterworth, bilinear
        c = settings.compensation
        scale = -(g.floor - 1.0 + c) / g.tilt if c > 0 else 0.0  # angle per unit â_t
        self.params = np.array(
            [
                STRATEGIES.index(settings.strategy),
                c,
                settings.loop_rate,
                g.tilt,
                g.sensor,
                settings.precedence_m,
                group_delay(settings.filter_hz),
                settings.deadband,
                scale,
                b[0],
                b[1],
                b[2],
                a[1],
                a[2],
                dt,
            ]
        )
        # precedence delay line: long enough for the distance at 1 m/s
        size = int(settings.precedence_m / (MIN_SPEED * dt)) + 2
        if self.buffer.size != size:
            self.buffer = np.zeros(size)

    def reset(self) -> None:
        """Filters, the nulling integral and the precedence delay line cleared."""
        self.state = np.zeros(6)  # two filters (z1, z2), the nulling integral, the step count
        self.buffer[:] = 0.0

    def step(self, measured, dt: float) -> np.ndarray:
        """The tilt command for this step (`tilt_step`).

        Parameters
        ----------
        measured : array_like, shape (n_measurements,)
            The strategy's signals (`MEASUREMENTS`).
        dt : float
            Step (s), the one the controller was built for.

        Returns
        -------
        ndarray, shape (1,)
            The bolster tilt command (rad).

        Raises
        ------
        ValueError
            Another step than the controller's.
        """
        if dt != self.dt:
            raise ValueError(f"built for dt = {self.dt} s, stepped with {dt} s")
        m = np.zeros(2)
        m[: len(self.measurements)] = measured[: len(self.measurements)]
        return np.array([tilt_step(self.params, self.state, self.buffer, m)])


@njit(cache=True)
def _low_pass(params, state, j, x):
    """Filter j's biquad (transposed direct form II) on sample x; state updated in place."""
    b0, b1, b2, a1, a2 = params[9], params[10], params[11], params[12], params[13]
    y = b0 * x + state[2 * j]
    state[2 * j] = b1 * x - a1 * y + state[2 * j + 1]
    state[2 * j + 1] = b2 * x - a2 * y
    return y


@njit(cache=True)
def tilt_step(params, state, buffer, measured):
    """The tilt command for this step (module docstring); compiled.

    Parameters
    ----------
    params : ndarray, shape (15,)
        `TiltController.params`: strategy index, C, loop rate (1/s), g_θ (m/s²/rad),
        sensor gain, distance (m), τ_f (s), deadband (rad), angle per unit â_t (rad·s²/m),
        the biquad's b0, b1, b2, a1, a2, and dt (s).
    state : ndarray, shape (6,)
        Two filters' states, the nulling integral (rad), the step count; updated.
    buffer : ndarray, shape (n_buffer,)
        The precedence delay line; updated.
    measured : ndarray, shape (2,)
        The strategy's signals (`MEASUREMENTS`), zero-padded.

    Returns
    -------
    float
        The bolster tilt command (rad).
    """
    strategy, c, loop_rate, g_tilt, g_sensor, distance, tau_f, deadband, scale = params[:9]
    dt = params[14]
    if c == 0.0:
        return 0.0
    if strategy == 0:  # nulling
        a_floor, roll = (
            _low_pass(params, state, 0, measured[0]),
            _low_pass(params, state, 1, measured[1]),
        )
        target = (1.0 - c) * (a_floor - GRAVITY * roll)
        state[4] -= loop_rate * dt * (a_floor - target) / g_tilt
        command = state[4]
    elif strategy == 1:  # precedence
        state[5] += 1.0
        k, size = int(state[5]), buffer.size
        buffer[k % size] = _low_pass(params, state, 0, measured[0] / g_sensor)
        lag = distance / max(measured[1], MIN_SPEED) - tau_f
        back = min(int(round(max(lag, 0.0) / dt)), k, size - 1)
        command = scale * buffer[(k - back) % size]
    else:  # preview
        command = scale * measured[0]
    if abs(command) < deadband:
        command = 0.0
    return command


class TiltSystem:
    """Tilt controller + bolster servos as one `Controller`.

    It reads the controller's measurements and the bolster loads ("bolster_torque_<j>",
    N·m) and sets the bolster angles and rates ("w:bolster_<j>" rad, "wdot:bolster_<j>"
    rad/s).

    Parameters
    ----------
    controller : TiltController
        The strategy.
    servo : TiltServo
        The bolster servos, one per bogie.
    """

    def __init__(self, controller: TiltController, servo: TiltServo):
        self.controller, self.servo = controller, servo
        n = servo.n
        self.measurements = tuple(controller.measurements) + tuple(
            f"bolster_torque_{j + 1}" for j in range(n)
        )
        self.commands = tuple(
            c for j in range(n) for c in (f"w:bolster_{j + 1}", f"wdot:bolster_{j + 1}")
        )
        self._n_ctrl = len(controller.measurements)

    def reset(self) -> None:
        """The controller and the servos reset."""
        self.controller.reset()
        self.servo.reset()

    def step(self, measured, dt: float) -> np.ndarray:
        """The bolster inputs at this instant, then the controller and servos advanced.

        Parameters
        ----------
        measured : array_like, shape (n_measurements,)
            The controller's signals, then the bolster torques (N·m).
        dt : float
            Step (s).

        Returns
        -------
        ndarray, shape (2·n_bolsters,)
            θ1 (rad), θ̇1 (rad/s), θ2, θ̇2, … in the order of ``commands``.
        """
        out = np.column_stack([self.servo.angle, self.servo.rate]).ravel()
        command = float(self.controller.step(measured[: self._n_ctrl], dt)[0])
        self.servo.step(command, measured[self._n_ctrl :])
        return out

    def run_superposed(self, discrete, y_exo: np.ndarray, rows, commanded: np.ndarray):
        """The closed loop on a linear plant by superposition, compiled (`superposed_loop`).

        The measurements are the track-driven records ``y_exo`` (n_measured, n_t) plus
        the response to the commands (plant output ``rows[i]``, or None for a signal
        outside the plant); step k reads the measurements of step k − 1, as
        `railride.control.run_closed_loop` does.

        Parameters
        ----------
        discrete : DiscreteModel
            The car (linear).
        y_exo : ndarray, shape (n_measured, n_t)
            The track-driven measurements.
        rows : sequence of int or None
            The plant output row of each measurement, None outside the plant.
        commanded : ndarray of int, shape (2·n_bolsters,)
            The bolster input columns.

        Returns
        -------
        commands : ndarray, shape (n_commands, n_t)
            The bolster angles (rad) and rates (rad/s).
        y_cmd : ndarray, shape (n_outputs, n_t)
            The command-driven part of every plant output.
        """
        self.reset()
        live = np.array([r is not None for r in rows])
        rows_all = np.array([r if r is not None else 0 for r in rows], dtype=np.int64)
        ctrl, servo = self.controller, self.servo
        Phi, Gc, C, Dc, y = (
            np.ascontiguousarray(a, dtype=float)
            for a in (
                discrete.Phi,
                discrete.Gamma[:, commanded],
                discrete.C,
                discrete.D[:, commanded],
                y_exo,
            )
        )
        return superposed_loop(
            Phi,
            Gc,
            C,
            Dc,
            y,
            rows_all,
            live,
            self._n_ctrl,
            ctrl.params,
            ctrl.state,
            ctrl.buffer,
            servo.params,
            servo.state,
            servo.counts,
        )


@njit(cache=True)
def superposed_loop(
    Phi,
    Gc,
    C,
    Dc,
    y_exo,
    rows,
    live,
    n_ctrl,
    ctrl_params,
    ctrl_state,
    buffer,
    servo_params,
    servo_state,
    counts,
):
    """`TiltSystem.run_superposed` in one compiled loop (same arithmetic as its `step`).

    Parameters
    ----------
    Phi : ndarray, shape (n, n)
        The plant's transition.
    Gc : ndarray, shape (n, n_c)
        Its columns of the bolster inputs (angle and rate per bolster).
    C : ndarray, shape (n_y, n)
        All its output rows.
    Dc : ndarray, shape (n_y, n_c)
        Their feedthrough from the bolster inputs.
    y_exo : ndarray, shape (n_m, n_t)
        The track-driven measurements: the controller's n_ctrl, then the bolster torques.
    rows : ndarray of int64, shape (n_m,)
        Plant output row of each measurement's command-driven part.
    live : ndarray of bool, shape (n_m,)
        Whether a measurement has a command-driven part (a row of the plant).
    n_ctrl : int
        How many measurements the controller reads.
    ctrl_params, ctrl_state, buffer : ndarray
        `tilt_step`'s arrays; updated.
    servo_params, servo_state, counts : ndarray
        `servo_step`'s arrays; updated.

    Returns
    -------
    commands : ndarray, shape (n_c, n_t)
        The bolster angles (rad) and rates (rad/s) applied.
    y_cmd : ndarray, shape (n_y, n_t)
        The command-driven part of every plant output.
    """
    n, n_c = Phi.shape[0], Gc.shape[1]
    n_m, n_t = y_exo.shape
    n_servo = servo_state.shape[1]
    commands = np.zeros((n_c, n_t))
    y_cmd = np.zeros((C.shape[0], n_t))
    x = np.zeros(n)
    x_next = np.zeros(n)
    c = np.zeros(n_c)
    previous = np.zeros(n_m)
    m = np.zeros(2)
    torques = np.zeros(n_servo)
    for k in range(n_t):
        for j in range(n_servo):  # the servo's outputs at this instant
            c[2 * j], c[2 * j + 1] = servo_state[0, j], servo_state[1, j]
        for i in range(n_ctrl):
            m[i] = previous[i]
        for j in range(n_servo):
            torques[j] = previous[n_ctrl + j]
        command = tilt_step(ctrl_params, ctrl_state, buffer, m)
        servo_step(servo_params, servo_state, counts, command, torques)
        for r in range(C.shape[0]):  # command-driven outputs y = C x + D c
            acc = 0.0
            for i in range(n):
                acc += C[r, i] * x[i]
            for i in range(n_c):
                acc += Dc[r, i] * c[i]
            y_cmd[r, k] = acc
        for i in range(n_m):
            previous[i] = y_exo[i, k] + (y_cmd[rows[i], k] if live[i] else 0.0)
        for i in range(n_c):
            commands[i, k] = c[i]
        for r in range(n):
            acc = 0.0
            for i in range(n):
                acc += Phi[r, i] * x[i]
            for i in range(n_c):
                acc += Gc[r, i] * c[i]
            x_next[r] = acc
        x, x_next = x_next, x
    return commands, y_cmd
