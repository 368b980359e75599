"""The active-suspension plant: the vehicle, its actuators' force lags, and every signal the
controllers and the report need, as one exact discrete model.

The actuator lag is part of the plant, not of the loop: each actuator force f obeys
τ ḟ = f_c − f (first-order lag, corner frequency f_b = 1/(2πτ)) with the command f_c held
over the step, so the exact discretisation of `railride.engine.discretize` covers it too.
In this plant the inputs "f:<actuator>" are the commanded forces (N); the applied forces
are states and appear as the outputs "force:<actuator>".

The sensor + computation delay L (s, measurement to force command at the actuator) is a
physical quantity of the loop, not of the integration step. The sampled loop
(`railride.control.interface.run_closed_loop`) already delays by 1.5 dt on average: its
measurement is one step old and its command is held over the next step (a zero-order hold
acts as dt/2). The rest, L − 1.5 dt, is a Padé approximant [`PADE_ORDER`/`PADE_ORDER`] on
each command before its lag, so the loop any controller or tuning sees has the delay L
whatever dt (L ≥ 1.5 dt is required). In a linear loop a delay on the command equals one on
the measurement. The approximant is an all-pass: through it a command bounded by the force
limit can overshoot the bound by its impulse response's excess area (the report gives the
peak applied force).

Output rows (names in `Plant.outputs`): the scenario's channels, then per actuator the car
body displacement, velocity and acceleration at its upper end ("car_body_displacement:…"
etc.), its stroke (elongation between its ends, m, "stroke:…") and stroke rate (m/s,
"stroke_rate:…"), its applied force ("force:…"), and last the full state x = [q, q̇, f]
("state:…"), which only an idealised full-state controller (LQR) reads.
"""

from __future__ import annotations

from dataclasses import dataclass
from math import factorial

import numpy as np

from railride.engine import DiscreteModel, StateSpace, discretize, state_space
from railride.model.assembly import LinearModel
from railride.model.outputs import Output

PADE_ORDER = 2  # [2/2]: phase error of e^(−sL) 0.02 rad at ωL = 1.75 (the ZN crossover at L = 5 ms)
HOLD_DELAY = 1.5  # steps of delay the sampled loop itself adds (one-step memory + hold)
QUANTITY = {
    "car_body_displacement": "displacement",
    "car_body_velocity": "velocity",
    "car_body_acceleration": "acceleration",
}


@dataclass(frozen=True)
class Plant:
    """The discrete plant with named output rows and the command inputs' columns.

    Attributes
    ----------
    discrete : DiscreteModel
        The exact discrete plant, actuator lags (and Padé delays) included.
    outputs : tuple of str
        Names of its output rows, in order (module docstring).
    actuators : tuple of str
        The actuator names.
    commands : ndarray of int, shape (n_actuators,)
        Input columns of the force commands (N).
    n_recorded : int
        How many of the first rows are the scenario's channels.

    Examples
    --------
    >>> from railride.vehicles import load
    >>> from railride.model.assembly import assemble
    >>> from railride.model.outputs import Output
    >>> model = assemble(load("seed-001").description)
    >>> plant = build_plant(model, [Output("a", "acceleration", "car_body")], 10.0, 1e-3)
    >>> plant.outputs[0], plant.commands.tolist(), plant.rows(["a_acceleration"]).tolist()
    ('a_acceleration', [16, 17, 18, 19], [0])
    >>> plant.signal("stroke")[:2]
    ('stroke:actuator_1_left', 'stroke:actuator_1_right')
    """

    discrete: DiscreteModel
    outputs: tuple[str, ...]
    actuators: tuple[str, ...]
    commands: np.ndarray  # input columns of the force commands
    n_recorded: int  # the first rows are the scenario's channels

    def rows(self, names) -> np.ndarray:
        """Indices of the named output rows.

        Parameters
        ----------
        names : iterable of str
            Names of `outputs`.

        Returns
        -------
        ndarray of int, shape (n,)
            Their rows.
        """
        return np.array([self.outputs.index(n) for n in names], dtype=int)

    def signal(self, kind: str) -> tuple[str, ...]:
        """Names of one kind of signal for every actuator, e.g. signal("stroke").

        Parameters
        ----------
        kind : str
            "stroke", "stroke_rate", "force", "car_body_velocity", …

        Returns
        -------
        tuple of str
            "<kind>:<actuator>" per actuator.
        """
        return tuple(f"{kind}:{a}" for a in self.actuators)

    @property
    def states(self) -> tuple[str, ...]:
        return tuple(n for n in self.outputs if n.startswith("state:"))


def build_plant(
    model: LinearModel,
    recorded: list[Output],
    bandwidth_hz: float,
    dt: float,
    delay: float | None = None,
) -> Plant:
    """The exact discrete plant with actuator lags and, if given, the loop delay.

    Parameters
    ----------
    model : LinearModel
        The vehicle, with actuators on the car body.
    recorded : list of Output
        The scenario's output channels (the first rows).
    bandwidth_hz : float
        Actuator corner frequency f_b (Hz), τ = 1/(2π f_b).
    dt : float
        Time step (s).
    delay : float, optional
        Sensor + computation delay L (s), ≥ 1.5 dt (module docstring); none if omitted.

    Returns
    -------
    Plant
        The plant at step ``dt``.

    Raises
    ------
    ValueError
        A model without actuators or with one not on the car body, a bandwidth not > 0,
        or a delay below 1.5 dt.
    """
    if not model.actuators:
        raise ValueError(f"the model {model.name!r} has no actuators")
    if not bandwidth_hz > 0:
        raise ValueError(f"actuator bandwidth must be > 0 Hz, got {bandwidth_hz}")
    if delay is not None and not delay >= HOLD_DELAY * dt * (1 - 1e-9):
        raise ValueError(
            f"the sensor and computation delay ({delay:g} s) must be at least "
            f"{HOLD_DELAY:g} time steps ({HOLD_DELAY * dt:g} s), the delay of the "
            "sampled loop itself; lower time_step or raise the delay"
        )
    actuators = model.description.actuators
    upper = []
    for kind in ("car_body_displacement", "car_body_velocity", "car_body_acceleration"):
        for a in actuators:
            if a.b.body != "car_body":
                raise ValueError(f"actuator {a.name} does not act on the car body")
            upper.append(Output(f"{kind}:{a.name}", QUANTITY[kind], "car_body", a.b.at, "z"))
    base = state_space(model, list(recorded) + upper, forces=True)
    pade = 0.0 if delay is None else max(delay - HOLD_DELAY * dt, 0.0)
    system = _with_lags(model, base, 1.0 / (2 * np.pi * bandwidth_hz), pade)
    names = (
        [f"{o.name}_{o.quantity}" for o in recorded]
        + [o.name for o in upper]
        + [f"{k}:{a.name}" for k in ("stroke", "stroke_rate", "force") for a in actuators]
        + [f"state:{s}" for s in system.states]
    )
    discrete = discretize(system, dt)
    return Plant(discrete, tuple(names), model.actuators, system.columns("f"), len(recorded))


def pade(delay: float, order: int = PADE_ORDER):
    """State space of the [order/order] Padé approximant of e^(−s·delay).

    The companion form in the time t/delay: entries of order 1/delay, states of the
    input's size, so that the Riccati solver of the LQR stays well conditioned.

    Parameters
    ----------
    delay : float
        The delay (s), > 0.
    order : int, default `PADE_ORDER`
        Degree of numerator and denominator.

    Returns
    -------
    a : ndarray, shape (order, order)
        System matrix (1/s).
    b : ndarray, shape (order, 1)
        Input matrix (1/s).
    c : ndarray, shape (1, order)
        Output matrix.
    d : ndarray, shape (1, 1)
        Feedthrough, (−1)^order.

    Examples
    --------
    An all-pass of unit static gain whose phase at ωL = 1 is close to −1 rad:

    >>> import numpy as np
    >>> a, b, c, d = pade(0.005)
    >>> H = lambda s: (c @ np.linalg.solve(s * np.eye(2) - a, b) + d)[0, 0]
    >>> round(float(abs(H(0.0))), 12), round(float(abs(H(200j))), 12), round(float(np.angle(H(200j))), 4)
    (1.0, 1.0, -0.9987)
    """
    k = np.arange(order + 1)
    den = np.array(
        [
            factorial(2 * order - i)
            * factorial(order)
            / (factorial(2 * order) * factorial(i) * factorial(order - i))
            for i in k
        ]
    )
    den = den / den[-1]  # monic, ascending powers of s·delay
    num = den * (-1.0) ** k
    a = np.zeros((order, order))
    a[:-1, 1:] = np.eye(order - 1)
    a[-1] = -den[:-1]
    b = np.zeros((order, 1))
    b[-1] = 1.0
    c = (num[:-1] - num[-1] * den[:-1])[None, :]
    return a / delay, b / delay, c, np.array([[num[-1]]])


def _with_lags(model: LinearModel, base: StateSpace, tau: float, delay: float) -> StateSpace:
    """``base`` with the actuator forces made states behind first-order lags of ``tau`` s
    (after Padé delays of ``delay`` s on the commands if ``delay`` > 0), and the stroke,
    stroke-rate, force and full-state output rows appended."""
    n, p, ndof = base.A.shape[0], len(model.actuators), model.ndof
    f = base.columns("f")
    eye = np.eye(p)
    if delay > 0:  # command → delay → lag input
        a, b, c, d = pade(delay)
        Ad, Bd, Cd, Dd = (np.kron(eye, M) for M in (a, b, c, d))
    else:
        Ad, Bd, Cd, Dd = np.zeros((0, 0)), np.zeros((0, p)), np.zeros((p, 0)), eye
    nd = Ad.shape[0]
    A = np.block(
        [
            [base.A, np.zeros((n, nd)), base.B[:, f]],
            [np.zeros((nd, n)), Ad, np.zeros((nd, p))],
            [np.zeros((p, n)), Cd / tau, -eye / tau],
        ]
    )
    B = np.vstack([base.B, np.zeros((nd + p, base.B.shape[1]))])
    B[:, f] = 0.0
    B[n : n + nd, f] = Bd
    B[n + nd :, f] = Dd / tau
    C = np.hstack([base.C, np.zeros((base.C.shape[0], nd)), base.D[:, f]])
    D = base.D.copy()
    D[:, f] = 0.0
    stroke = np.array([_stroke_row(model, a) for a in model.description.actuators])
    zeros = np.zeros((p, ndof))
    rest = np.zeros((p, nd + p))
    rows = [
        np.hstack([stroke, zeros, rest]),
        np.hstack([zeros, stroke, rest]),
        np.hstack([np.zeros((p, n + nd)), eye]),
        np.eye(n + nd + p),
    ]
    C = np.vstack([C, *rows])
    D = np.vstack([D, np.zeros((C.shape[0] - D.shape[0], D.shape[1]))])
    states = (
        base.states
        + tuple(f"delay{i}:{a}" for a in model.actuators for i in range(nd // p))
        + tuple(f"force:{a}" for a in model.actuators)
    )
    return StateSpace(A, B, C, D, states, base.inputs, base.input_hold, base.outputs)


def _stroke_row(model: LinearModel, actuator) -> np.ndarray:
    """Row D with D·q = elongation of the actuator (m) along its direction."""
    n = actuator.direction  # point_row takes it to a unit vector
    return model.point_row(actuator.b.body, actuator.b.at, n) - model.point_row(
        actuator.a.body, actuator.a.at, n
    )
