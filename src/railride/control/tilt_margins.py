"""Stability margins of a tilt loop, linearised around straight track (issue 15.10).

The loop, broken at the tilt command u (rad), in the discrete time of the run (z = e^(jωdt)):

    u → servo S(z) (θ, θ̇ of both bolsters) → car P(z) (the measured outputs) → one step of
    measurement memory z⁻¹ → controller C(z) → u

with the limits (angle, rate, torque), the deadband and the end stop left out (linearised
for commands inside them). The controllers, from `railride.control.tilt.tilt_step`:

- nulling: u_k = u_{k−1} − K·e_k, K = loop_rate·dt/g_θ, e = C_c·a_f + (1 − C_c)·g·φ_c of the
  low-passed floor acceleration and car roll: C(z) = −K z/(z − 1)·F(z)·[C_c, (1 − C_c) g];
- precedence reading this car's own front bogie (first car, no shift): C(z) = scale/g_s·
  F(z)·z^(−n), n the delay in steps; reading the car ahead, or preview from the track
  database, there is no feedback path and no margin to state.

With the loop gain L = −C z⁻¹ P S (negative feedback), the gain margin is −20 log10 |L| at
each phase crossover (arg L = −180°) and the phase margin the angle between L and −1 at each
gain crossover (|L| = 1); the smallest of each is given, with its frequency, and a warning
when either is below the classical design floor (`MIN_GAIN_MARGIN_DB`,
`MIN_PHASE_MARGIN_DEG`). Stability comes from the closed loop's eigenvalues (a state-space
realisation of the same loop), not from the signs of the margins.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import signal

from railride.control.linear import LinearForm, LoopStability, loop_matrix
from railride.model.assembly import GRAVITY

MIN_GAIN_MARGIN_DB = 6.0  # the classical floors (e.g. Franklin, Powell & Emami-Naeini)
MIN_PHASE_MARGIN_DEG = 45.0
N_FREQUENCIES = 4000
LOWEST_HZ = 1e-3


def _biquad(params, z):
    b0, b1, b2, a1, a2 = params[9:14]
    zi = 1 / z
    return (b0 + b1 * zi + b2 * zi * zi) / (1 + a1 * zi + a2 * zi * zi)


def _servo(servo_params, z):
    """(θ, θ̇) per unit reference, (2, n_z)."""
    a00, a01, b0, a10, a11, b1 = servo_params[:6]
    A, b = np.array([[a00, a01], [a10, a11]]), np.array([b0, b1])
    return np.array([np.linalg.solve(zk * np.eye(2) - A, b) for zk in z]).T


def _plant(discrete, commanded, rows, z):
    """Measured rows per unit command column, (n_rows, n_commands, n_z)."""
    lam, V = np.linalg.eig(discrete.Phi)
    Vi = np.linalg.inv(V)
    C, G = discrete.C[rows] @ V, Vi @ discrete.Gamma[:, commanded]
    D = discrete.D[rows][:, commanded]
    return np.einsum("ri,iz,ic->rcz", C, 1 / (z[None, :] - lam[:, None]), G) + D[:, :, None]


def delay_steps(distance: float, speed: float, tau_f: float, dt: float) -> int:
    """Steps of the precedence delay, round(max(d/max(v, 1 m/s) − τ_f, 0)/dt), as
    `railride.control.tilt.tilt_step` delays its sensor.

    Parameters
    ----------
    distance : float
        Precedence distance d (m) from the sensor to this car.
    speed : float
        Running speed v (m/s); below 1 m/s the delay of 1 m/s is used.
    tau_f : float
        Group delay of the sensor's low-pass filter (s), `railride.control.tilt.group_delay`.
    dt : float
        Controller step (s).

    Returns
    -------
    int
        Whole steps, ≥ 0.

    Examples
    --------
    >>> delay_steps(15.0, 30.0, 0.45, 0.01), delay_steps(3.0, 0.5, 0.45, 0.01)
    (5, 255)
    """
    return int(round(max(distance / max(speed, 1.0) - tau_f, 0.0) / dt))


def controller_response(params, z, speed: float) -> np.ndarray:
    """C(z) of the tilt controller per measured signal (module docstring).

    Parameters
    ----------
    params : ndarray, shape (15,)
        `TiltController.params` (`railride.control.tilt.tilt_step`).
    z : ndarray of complex, shape (n_z,)
        Points z = e^(jω dt).
    speed : float
        Running speed (m/s), for the precedence delay.

    Returns
    -------
    ndarray of complex, shape (n_measured, n_z)
        Command (rad) per unit of each measured signal.
    """
    strategy, c, loop_rate, g_tilt, g_sensor, distance, tau_f, _, scale = params[:9]
    dt = params[14]
    F = _biquad(params, z)
    if strategy == 0:
        integral = -loop_rate * dt / g_tilt * z / (z - 1)
        return np.array([integral * F * c, integral * F * (1 - c) * GRAVITY])
    if strategy == 1:
        back = delay_steps(distance, speed, tau_f, dt)
        return np.array([scale / g_sensor * F * z ** (-back), 0 * z])
    return np.array([scale * z**0])


def margins(controller, servo, discrete, commanded, rows, speed: float):
    """Gain and phase margins and the stability of the tilt loop (module docstring).

    Parameters
    ----------
    controller : TiltController
        The tilt controller (its ``params``, ``dt`` and ``measurements``).
    servo : TiltServo
        The bolster servos (one reference for all).
    discrete : DiscreteModel
        The car at the controller's step.
    commanded : ndarray of int, shape (2·n_bolsters,)
        The plant's input columns of the bolster angles and rates (θ1, θ̇1, θ2, θ̇2, …).
    rows : sequence of int or None
        The plant output row of each controller measurement; None where the signal does not
        come from this car's outputs (the car ahead, the track database).
    speed : float
        Running speed (m/s), for the precedence delay.

    Returns
    -------
    report : dict
        "strategy" and "feedback"; with feedback the `crossover_margins` entries, "stable"
        and "spectral_radius" (`closed_loop_stability`); without, a "note".
    curve : tuple of 2 ndarray, shape (n_f,) each, or None
        f (Hz, up to the Nyquist frequency) and L(f), for a Bode or Nyquist diagram; None
        without feedback.
    """
    params, dt = controller.params, controller.dt
    name = controller.settings.strategy
    live = [i for i in range(len(controller.measurements)) if rows[i] is not None]
    if not live or params[1] == 0.0:
        return {
            "strategy": name,
            "feedback": False,
            "note": "no feedback from this car's outputs to its tilt command: open loop, "
            "stable whenever the car is; no margin to state",
        }, None
    f = np.geomspace(LOWEST_HZ, 0.5 / dt, N_FREQUENCIES)[:-1]
    L = loop_gain(controller, servo, discrete, commanded, rows, speed, f)
    found = closed_loop_stability(controller, servo, discrete, commanded, rows, speed)
    return {
        "strategy": name,
        "feedback": True,
        **crossover_margins(f, L),
        "stable": found.stable,
        "spectral_radius": found.radius,
    }, (f, L)


def controller_form(params, speed: float, live) -> LinearForm:
    """A minimal state-space realisation of C(z) (`controller_response`).

    C(z) = G(z)·w: one shared SISO G = num/den in powers of z (`scipy.signal.tf2ss`) fed by
    the weighted sum w·m of the measurements (one integrator for nulling's two signals,
    not two).

    Parameters
    ----------
    params : ndarray, shape (15,)
        `TiltController.params`.
    speed : float
        Running speed (m/s), for the precedence delay.
    live : sequence of int
        The measurements with a plant row, the form's inputs.

    Returns
    -------
    LinearForm
        From the ``live`` measurements to the tilt command (rad).
    """
    strategy, c, loop_rate, g_tilt, g_sensor, distance, tau_f, _, scale = params[:9]
    dt = params[14]
    b0, b1, b2, a1, a2 = params[9:14]
    filt, filt_den = np.array([b0, b1, b2]), np.array([1.0, a1, a2])
    if strategy == 0:
        num = -loop_rate * dt / g_tilt * np.convolve([1.0, 0.0], filt)
        den, w = np.convolve([1.0, -1.0], filt_den), np.array([c, (1 - c) * GRAVITY])
    elif strategy == 1:
        back = delay_steps(distance, speed, tau_f, dt)
        num, den = scale / g_sensor * filt, np.concatenate([filt_den, np.zeros(back)])
        w = np.array([1.0, 0.0])
    else:
        num, den, w = np.array([scale]), np.ones(1), np.ones(1)
    A, B, C, D = signal.tf2ss(num, den)
    w = w[list(live)][None, :]
    return LinearForm(A, B @ w, C, D @ w)


def closed_loop_stability(
    controller, servo, discrete, commanded, rows, speed: float
) -> LoopStability:
    """Eigenvalues of the linearised tilt loop closed (module docstring).

    One servo (θ, θ̇, the same reference for every bolster) in series with the car, closed
    through one step of memory by `controller_form` (`railride.control.linear.loop_matrix`).

    Parameters
    ----------
    controller : TiltController
        The tilt controller (its ``params``, ``dt`` and ``measurements``).
    servo : TiltServo
        The bolster servos (one reference for all).
    discrete : DiscreteModel
        The car at the controller's step.
    commanded : ndarray of int, shape (2·n_bolsters,)
        The plant's input columns of the bolster angles and rates (θ1, θ̇1, θ2, θ̇2, …).
    rows : sequence of int or None
        The plant output row of each controller measurement; None where the signal does not
        come from this car's outputs (the car ahead, the track database).
    speed : float
        Running speed (m/s), for the precedence delay.

    Returns
    -------
    LoopStability
        The loop's eigenvalues at the controller's step.
    """
    live = [i for i in range(len(controller.measurements)) if rows[i] is not None]
    a00, a01, b0, a10, a11, b1 = servo.params[:6]
    As, bs = np.array([[a00, a01], [a10, a11]]), np.array([[b0], [b1]])
    Cs = np.tile(np.eye(2), (servo.n, 1))  # θ1, θ̇1, θ2, θ̇2 of the one state
    G = discrete.Gamma[:, commanded]
    C, D = discrete.C[[rows[i] for i in live]], discrete.D[[rows[i] for i in live]][:, commanded]
    n = discrete.Phi.shape[0]
    Phi = np.block([[As, np.zeros((2, n))], [G @ Cs, discrete.Phi]])
    Gamma = np.vstack([bs, np.zeros((n, 1))])
    Cp, Dp = np.hstack([D @ Cs, C]), np.zeros((len(live), 1))
    form = controller_form(controller.params, speed, live)
    return LoopStability(np.linalg.eigvals(loop_matrix(Phi, Gamma, Cp, Dp, form)), controller.dt)


def loop_gain(controller, servo, discrete, commanded, rows, speed: float, f) -> np.ndarray:
    """L(e^(j2πf·dt)) = −C z⁻¹ P S of the tilt loop (module docstring).

    Parameters
    ----------
    controller : TiltController
        The tilt controller (its ``params``, ``dt`` and ``measurements``).
    servo : TiltServo
        The bolster servos (one reference for all).
    discrete : DiscreteModel
        The car at the controller's step.
    commanded : ndarray of int, shape (2·n_bolsters,)
        The plant's input columns of the bolster angles and rates (θ1, θ̇1, θ2, θ̇2, …).
    rows : sequence of int or None
        The plant output row of each controller measurement; None where the signal does not
        come from this car's outputs (the car ahead, the track database).
    speed : float
        Running speed (m/s), for the precedence delay.
    f : array_like, shape (n_f,)
        Frequencies (Hz), below the Nyquist frequency 1/(2 dt).

    Returns
    -------
    ndarray of complex, shape (n_f,)
        The loop gain (-), from the measurements with a plant row.
    """
    live = [i for i in range(len(controller.measurements)) if rows[i] is not None]
    z = np.exp(2j * np.pi * np.asarray(f, dtype=float) * controller.dt)
    C = controller_response(controller.params, z, speed)[live]
    S = np.tile(_servo(servo.params, z), (servo.n, 1))  # θ1, θ̇1, θ2, θ̇2: one command for all
    P = _plant(discrete, commanded, [rows[i] for i in live], z)
    return -np.einsum("mz,mcz,cz->z", C, P, S) / z


def crossover_margins(f, L) -> dict:
    """Smallest gain margin (dB) and phase margin (deg) of the loop gain L over ``f`` (Hz),
    with their crossover frequencies (module doc). The phase margin is the angle between L
    and −1 at the gain crossover, |180° + arg L| wrapped to 0…180°: with lags and delays the
    unwrapped crossover phase of a stable loop can lie past −180° (e.g. −335°, where
    180° + arg L would read −155°). Of equal margins, the lowest crossover frequency is
    given. No stability verdict: the margins cannot tell the side
    of −1 a loop passes on; the callers take it from the closed loop's eigenvalues.

    Parameters
    ----------
    f : ndarray, shape (n,)
        Increasing frequencies (Hz).
    L : ndarray of complex, shape (n,)
        The loop gain at ``f``; each crossing is read from the two samples around it
        (the mean of their |L| or arg L, at the geometric mean of their frequencies).

    Returns
    -------
    dict
        "gain_margin_dB" and "phase_crossover_hz", "phase_margin_deg" (0–180°) and
        "gain_crossover_hz" (None where there is no crossing), "warning" (the margins
        below `MIN_GAIN_MARGIN_DB`, `MIN_PHASE_MARGIN_DEG`, or None) and "note".

    References
    ----------
    G. F. Franklin, J. D. Powell and A. Emami-Naeini, *Feedback Control of Dynamic
    Systems* (gain and phase margins; the 6 dB and 45° floors).

    Examples
    --------
    L = 0.5/(z(z − 1)) at dt = 10 ms: GM −20 log10 0.5 = 6.02 dB at 1/(6 dt) = 16.7 Hz.

    >>> import numpy as np
    >>> f = np.geomspace(0.01, 49.9, 4000)
    >>> z = np.exp(2j * np.pi * f * 0.01)
    >>> found = crossover_margins(f, 0.5 / (z * (z - 1)))
    >>> abs(found["gain_margin_dB"] - 6.02) < 0.02, abs(found["phase_crossover_hz"] - 100 / 6) < 0.1
    (True, True)
    """
    magnitude, phase = np.abs(L), np.unwrap(np.angle(L))
    gm, gm_f, pm, pm_f = None, None, None, None
    wrapped = (phase + np.pi) / (2 * np.pi)  # integer at arg L = −180° (mod 360°)
    for i in np.flatnonzero(np.floor(wrapped[1:]) != np.floor(wrapped[:-1])):
        value = -20 * math.log10(0.5 * (magnitude[i] + magnitude[i + 1]))
        if gm is None or value < gm:
            gm, gm_f = value, float(np.sqrt(f[i] * f[i + 1]))
    for i in np.flatnonzero(np.sign(magnitude[1:] - 1) != np.sign(magnitude[:-1] - 1)):
        value = abs(math.degrees(0.5 * (phase[i] + phase[i + 1]) % (2 * np.pi) - np.pi))
        if pm is None or value < pm:
            pm, pm_f = value, float(np.sqrt(f[i] * f[i + 1]))
    low = []
    if gm is not None and gm < MIN_GAIN_MARGIN_DB:
        low.append(f"gain margin {gm:.1f} dB < {MIN_GAIN_MARGIN_DB:g} dB")
    if pm is not None and pm < MIN_PHASE_MARGIN_DEG:
        low.append(f"phase margin {pm:.0f}° < {MIN_PHASE_MARGIN_DEG:g}°")
    return {
        "gain_margin_dB": gm,
        "phase_crossover_hz": gm_f,
        "phase_margin_deg": pm,
        "gain_crossover_hz": pm_f,
        "warning": ("; ".join(low) + " (the classical floor)") if low else None,
        "note": "None: no crossing of −180° (gain margin) or of |L| = 1 (phase margin) "
        f"between {f[0]:g} Hz and the Nyquist frequency",
    }
