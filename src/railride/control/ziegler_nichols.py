"""Ziegler–Nichols tuning (Ziegler & Nichols 1942), both methods.

Step-response (reaction-curve) method — the one seed 001 uses: step the plant's input open
loop, draw the tangent at the steepest point of the S-shaped response; it crosses the
initial value at the apparent delay L and the final value at L + T; K is the final change
over the step size. Gains (a = K L / T):

    P    Kp = 1/a
    PI   Kp = 0.9/a,  Ti = L/0.3 (≈ 3.33 L)
    PID  Kp = 1.2/a,  Ti = 2 L,   Td = L/2

Ultimate-gain (closed-loop) method: the proportional gain Ku at which the loop just
oscillates, and the period Tu of that oscillation. Here they come from the eigenvalues of
the sampled loop as it runs (the plant exact, the measurement one step old): Ku is where
the largest eigenvalue modulus crosses 1, Tu = 2π dt / arg μ. Gains:

    P    Kp = 0.5 Ku
    PI   Kp = 0.45 Ku, Ti = Tu/1.2
    PID  Kp = 0.6 Ku,  Ti = Tu/2,  Td = Tu/8

Ki = Kp/Ti, Kd = Kp Td in the parallel form of `railride.control.pid`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from railride.control.linear import LinearForm, loop_stability
from railride.engine import DiscreteModel, simulate

STEADY_FRACTION = 1e-3  # a final change below this fraction of the peak is no static gain
SETTLED_FRACTION = 0.02  # the last 10 % of a settled response moves by less than this (of it)


@dataclass(frozen=True)
class Gains:
    """Gains of the parallel PID form u = kp·e + ki·∫e dt + kd·de/dt (`railride.control.pid`).

    Attributes
    ----------
    kp : float
        Proportional gain (input units per output unit).
    ki : float
        Integral gain (per s); 0 when there is no integral action.
    kd : float
        Derivative gain (s).
    """

    kp: float
    ki: float
    kd: float


@dataclass(frozen=True)
class FirstOrderDelay:
    """The reaction-curve plant K e^(−Ls)/(T s + 1) (`identify_step`).

    Attributes
    ----------
    gain : float
        Static gain K (output units per input unit).
    delay : float
        Apparent delay L (s).
    time_constant : float
        Time constant T (s).
    """

    gain: float
    delay: float
    time_constant: float


@dataclass(frozen=True)
class Ultimate:
    """The loop at its stability limit (`ultimate_gain`).

    Attributes
    ----------
    gain : float
        Ultimate gain Ku (input units per output unit).
    period : float
        Period Tu of the oscillation at Ku (s).
    """

    gain: float
    period: float


def identify_step(t: np.ndarray, y: np.ndarray, step: float) -> FirstOrderDelay:
    """K, L, T of the reaction curve, by the tangent at its steepest point (module docstring).

    Parameters
    ----------
    t : ndarray, shape (n,)
        Times (s), increasing; the step is applied at t[0].
    y : ndarray, shape (n,)
        The response from rest (y[0] the initial value), settled by t[-1].
    step : float
        Size of the input step (input units).

    Returns
    -------
    FirstOrderDelay
        K = (y[-1] − y[0])/step, L and T.

    Raises
    ------
    ValueError
        No steady change (a rate has no static gain), a response still moving over its last
        10 %, or one steepest at the start (no delay: use the ultimate-gain method).

    References
    ----------
    J. G. Ziegler and N. B. Nichols, "Optimum settings for automatic controllers",
    Transactions of the ASME 64, 759–768, 1942.

    Examples
    --------
    The response 2(1 − e^(−(t − 0.2)/0.5)) after 0.2 s to a step of 0.5 is steepest at
    t = L: K = 4, L = 0.2 s, T = 0.5 s (to the 1 ms sampling).

    >>> import numpy as np
    >>> t = np.arange(0.0, 10.0, 1e-3)
    >>> y = 2.0 * np.where(t > 0.2, 1 - np.exp(-(t - 0.2) / 0.5), 0.0)
    >>> plant = identify_step(t, y, 0.5)
    >>> round(float(plant.gain), 6), round(plant.delay, 6), round(plant.time_constant, 3)
    (4.0, 0.2, 0.501)
    """
    t, y = np.asarray(t, dtype=float), np.asarray(y, dtype=float) - y[0]
    final = y[-1]
    if not abs(final) > STEADY_FRACTION * np.abs(y).max():
        raise ValueError(
            "the step response has no steady change: the step method needs a "
            "plant with a static gain (measure a displacement, not a rate)"
        )
    tail = y[-max(2, y.size // 10) :]
    if np.ptp(tail) > SETTLED_FRACTION * abs(final):
        raise ValueError(
            "the step response has no steady change by the end of the step: its last "
            f"10 % still moves by {100 * np.ptp(tail) / abs(final):.3g} % of its final value "
            "(lengthen step_duration, or measure a displacement: a rate has no static gain)"
        )
    z = y / final  # rises towards 1
    slopes = np.diff(z) / np.diff(t)
    i = int(np.argmax(slopes))
    t_mid, z_mid = 0.5 * (t[i] + t[i + 1]), 0.5 * (z[i] + z[i + 1])
    delay = t_mid - z_mid / slopes[i] - t[0]
    if not delay > 0:
        raise ValueError(
            "the step response is steepest at the start (no S shape, no delay): "
            "the step method does not apply; use the ultimate-gain method"
        )
    return FirstOrderDelay(final / step, float(delay), float(1.0 / slopes[i]))


def step_rules(plant: FirstOrderDelay, rule: str = "pid") -> Gains:
    """Ziegler–Nichols step-response gains for the identified plant.

    Parameters
    ----------
    plant : FirstOrderDelay
        K, L, T of the reaction curve (`identify_step`).
    rule : {"p", "pi", "pid"}, default "pid"
        The controller (module docstring's table, a = K L / T).

    Returns
    -------
    Gains
        kp, ki = kp/Ti, kd = kp·Td.

    Raises
    ------
    KeyError
        An unknown ``rule``.

    References
    ----------
    J. G. Ziegler and N. B. Nichols, "Optimum settings for automatic controllers",
    Transactions of the ASME 64, 759–768, 1942.

    Examples
    --------
    K = 1, L = 0.1 s, T = 1 s (a = 0.1): PID Kp = 1.2/a = 12, Ti = 2L, Td = L/2.

    >>> gains = step_rules(FirstOrderDelay(gain=1.0, delay=0.1, time_constant=1.0))
    >>> round(gains.kp, 9), round(gains.ki, 9), round(gains.kd, 9)
    (12.0, 60.0, 0.6)
    """
    a = plant.gain * plant.delay / plant.time_constant
    L = plant.delay
    kp, ti, td = {
        "p": (1 / a, np.inf, 0.0),
        "pi": (0.9 / a, L / 0.3, 0.0),
        "pid": (1.2 / a, 2 * L, L / 2),
    }[rule]
    return Gains(kp, kp / ti, kp * td)


def ultimate_rules(ultimate: Ultimate, rule: str = "pid") -> Gains:
    """Ziegler–Nichols ultimate-gain gains.

    Parameters
    ----------
    ultimate : Ultimate
        Ku and Tu of the loop at the stability limit.
    rule : {"p", "pi", "pid"}, default "pid"
        The controller (module docstring's table).

    Returns
    -------
    Gains
        kp, ki = kp/Ti, kd = kp·Td.

    Raises
    ------
    KeyError
        An unknown ``rule``.

    References
    ----------
    J. G. Ziegler and N. B. Nichols, "Optimum settings for automatic controllers",
    Transactions of the ASME 64, 759–768, 1942.

    Examples
    --------
    Ku = 10, Tu = 0.5 s: PID Kp = 0.6 Ku = 6, Ti = Tu/2, Td = Tu/8.

    >>> ultimate_rules(Ultimate(gain=10.0, period=0.5))
    Gains(kp=6.0, ki=24.0, kd=0.375)
    """
    ku, tu = ultimate.gain, ultimate.period
    kp, ti, td = {
        "p": (0.5 * ku, np.inf, 0.0),
        "pi": (0.45 * ku, tu / 1.2, 0.0),
        "pid": (0.6 * ku, tu / 2, tu / 8),
    }[rule]
    return Gains(kp, kp / ti, kp * td)


def step_response(
    d: DiscreteModel, commands: np.ndarray, rows: np.ndarray, amplitude: float, duration: float
) -> tuple[np.ndarray, np.ndarray]:
    """Open-loop response to a step on the command inputs at t = 0, from rest.

    Parameters
    ----------
    d : DiscreteModel
        The plant.
    commands : ndarray of int, shape (n_u,)
        The input columns stepped together.
    rows : ndarray of int, shape (n_rows,)
        The output rows returned.
    amplitude : float
        Step size (input units: N for forces).
    duration : float
        Length of the record (s).

    Returns
    -------
    t : ndarray, shape (n_t,)
        Times (s), n_t = round(duration/dt) + 1.
    y : ndarray, shape (n_rows, n_t)
        The responses, in each output's unit.
    """
    n = int(round(duration / d.dt)) + 1
    u = np.zeros((d.Gamma.shape[1], n))
    u[commands, :] = amplitude
    y = simulate(d, u, method="recurrence")
    return np.arange(n) * d.dt, y[rows]


def ultimate_gain(
    d: DiscreteModel,
    commands: np.ndarray,
    rows: np.ndarray,
    k_max: float,
    k_min: float | None = None,
) -> Ultimate | None:
    """Ku, Tu of proportional feedback u = −k y[rows] (module docstring).

    One gain on every channel, the measurement one step old; Ku is bracketed on a
    logarithmic grid of 60 gains, then bisected to 1e-7 relative.

    Parameters
    ----------
    d : DiscreteModel
        The plant.
    commands : ndarray of int, shape (n,)
        The input columns the feedback sets.
    rows : ndarray of int, shape (n,)
        The output rows it reads, one per command.
    k_max : float
        Largest gain tried (input units per output unit).
    k_min : float, optional
        Smallest gain tried; k_max·1e-8 if omitted.

    Returns
    -------
    Ultimate or None
        Ku and Tu = 2π dt / arg μ of the eigenvalue μ that crosses the unit circle; None if
        the loop stays stable up to ``k_max``.

    Raises
    ------
    ValueError
        A loop already unstable at the smallest gain tried.

    References
    ----------
    J. G. Ziegler and N. B. Nichols, "Optimum settings for automatic controllers",
    Transactions of the ASME 64, 759–768, 1942.
    """
    selection = np.zeros((len(rows), d.C.shape[0]))
    selection[np.arange(len(rows)), rows] = 1.0

    def loop(k):
        form = LinearForm.static(-k * np.eye(len(rows))).reading(selection)
        return loop_stability(d, commands, form)

    k_min = k_min or k_max * 1e-8
    grid = np.geomspace(k_min, k_max, 60)
    unstable = next((k for k in grid if not loop(k).stable), None)
    if unstable is None:
        return None
    low = grid[max(0, int(np.searchsorted(grid, unstable)) - 1)]
    high = unstable
    if not loop(low).stable:
        raise ValueError(f"the loop is already unstable at the smallest gain tried ({low:g})")
    while high - low > 1e-7 * high:
        mid = 0.5 * (low + high)
        low, high = (mid, high) if loop(mid).stable else (low, mid)
    mu = loop(high).worst
    return Ultimate(float(high), float(2 * np.pi * d.dt / abs(np.angle(mu))))
