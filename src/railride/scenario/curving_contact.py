"""The tilting car on wheel–rail contact (``contact = "wheel-rail"`` in a curving scenario).

The car body, bogies and tilting bolsters are those of `railride.vehicles.tilting`; the
four wheelsets become bodies with lateral and yaw freedom, their roll tied to their lateral
position by rigid contact, guided by the contact package's tables (profiles, Hertz, Kalker
creep saturated at μN) — the full vehicle's compiled right-hand side and RK4
(`railride.multibody.dynamics`), not a second implementation.

The kernel works in the frame that follows the track at the car centre with a constant
curvature κ and cant angle θ (docs/multibody.md). Along the line the run advances in
chunks of CHUNK_S, each with κ, θ, the frame's roll and yaw accelerations and the tilt
load taken at the car centre at the chunk's middle:

- the frame loads, as the follow model's (`railride.scenario.curving.track_inputs`):
  +m·h·α on each lateral coordinate, −I·α on each roll, −I·V²κ' on each yaw (α the cant
  angle's acceleration −V²φ'', h the body's CG height); V²κ − gθ on the lateral ones is
  the kernel's own;
- the tilt: K_w·φ_b + C_w·φ̇_b of the bolster inputs, φ_b the commands the tilt loop gave
  on the follow model (`curving.run`), replayed: the controller sees the follow model's
  sensors, not this one's (a one-pass coupling);
- each wheelset's track: the kernel reads its offset from the car-centre arc κx²/2 in a
  table; it holds the exact offset of the track at the wheelset, ∫₀ˣ(x − u)κ(s_c + u)du
  − κx²/2 (the transitions' cubic term, 4 mm at 10 m on a 100 m clothoid to R = 400 m),
  plus the alignment irregularity, with their slopes along the line.

Not in this model (in the follow one): the vertical and cross-level irregularities, the
twist of the transitions (the wheel loads carry the static load and the suspension's roll
moment only), each body's own frame (the bogies see the car centre's κ and θ).

Records every CHUNK_S: the comfort channels of `curving.outputs_for` (floor specific
force 1.1 m above rail, car roll and roll rate relative to the track plane) and the safety ones (`railride.multibody.analysis.curving.wheel_safety`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from railride.errors import InputError
from railride.model.assembly import GRAVITY, assemble
from railride.multibody.analysis.curving import wheel_safety
from railride.multibody.dynamics import kernel
from railride.multibody.dynamics.step import choose_step
from railride.multibody.dynamics.system import Dynamics, build
from railride.multibody.vehicle.full import contact_guidance
from railride.track.frame import frame_motion_along
from railride.vehicles import tilting

CHUNK_S = 0.01  # s: records and piecewise-constant curve, tilt and frame loads (100 Hz)
QUADRATURE = 9  # Simpson nodes of the track's offset integral over the wheelset's distance
GRID_M = 0.05  # m: curvature and alignment tabulated along the line, linear between
WHEELSETS = tuple(f"wheelset_{n}" for n in range(1, 5))


@dataclass(frozen=True)
class ContactCar:
    """The car on contact: its dynamics and the loads the kernel takes as a force."""

    dynamics: Dynamics
    tilt_k: np.ndarray  # (ndof, n_bolsters) N/rad, N·m/rad: K_w of the bolster inputs
    tilt_c: np.ndarray  # (ndof, n_bolsters) N·s/rad: C_w
    roll_load: np.ndarray  # (ndof,) generalised force per unit frame roll acceleration
    yaw_load: np.ndarray  # (ndof,) per unit frame yaw acceleration
    floor_dz: float  # m, the floor point above the car body CG (negative: below)
    nadal: float  # Nadal's Y/Q limit at the flange's steepest angle and μ


def contact_car(vehicle, source: str, floor_height: float) -> ContactCar:
    """The tilting ``vehicle`` (a `railride.vehicles` record) on its wheelsets and contact.

    Parameters
    ----------
    vehicle : railride.vehicles.Vehicle
        Layout "tilting-lateral" with ``[wheelset]`` and ``[contact]`` sections.
    source : str
        The scenario file, named by the error.
    floor_height : float
        Height of the floor point above rail (m).

    Returns
    -------
    ContactCar

    Raises
    ------
    InputError
        The vehicle lacks a ``[wheelset]`` or ``[contact]`` section (key ``contact``).

    Examples
    --------
    >>> from railride.vehicles import load
    >>> car = contact_car(load("ttx"), "s.toml", 1.1)
    >>> car.dynamics.wheelsets[0], round(car.nadal, 2)
    ('wheelset_1', 1.35)
    """
    p = vehicle.parameters
    missing = [name for name in ("wheelset", "contact") if getattr(p, name, None) is None]
    if missing:
        raise InputError(
            f'contact = "wheel-rail" needs a vehicle with wheel and rail profiles; '
            f"{vehicle.path} has no [{'] or ['.join(missing)}] section",
            source=source,
            key="contact",
        )
    description = tilting.build(p, vehicle.description.name, on_contact=True)
    guidance = contact_guidance(p.contact, p.axle_load() / 2)
    dynamics = build(
        description, guidance, WHEELSETS, p.axle_load(), wall=p.contact.rail_lateral_stiffness
    )
    model = assemble(description)
    free = [model.dof_index(d) for d in dynamics.dofs]
    bolsters = [i for i, c in enumerate(model.inputs) if c.name.startswith("bolster_")]
    roll_load, yaw_load = np.zeros(len(free)), np.zeros(len(free))
    for i, dof in enumerate(dynamics.dofs):
        body, _, axis = dof.partition(".")
        m = model.M[free[i], free[i]]
        if axis == "y":
            roll_load[i] = m * description.body(body).cg[2]
        elif axis == "roll":
            roll_load[i] = -m
        elif axis == "yaw":
            yaw_load[i] = -m
    delta = float(np.max(guidance.angle_left))
    mu = guidance.friction
    return ContactCar(
        dynamics,
        model.K_w[np.ix_(free, bolsters)],
        model.C_w[np.ix_(free, bolsters)],
        roll_load,
        yaw_load,
        floor_height - vehicle.parameters.car_cg_height(),
        (math.tan(delta) - mu) / (1.0 + mu * math.tan(delta)),
    )


@dataclass(frozen=True)
class Records:
    """A run on contact: times (s) from the section's start every CHUNK_S, the comfort
    channels by name (``curving.outputs_for``'s), the safety quantities by name (per
    wheelset and wheel, `wheel_safety`) and the limits."""

    t: np.ndarray
    outputs: dict[str, np.ndarray]
    safety: dict[str, np.ndarray]
    limits: dict[str, float]


def run_on_contact(car: ContactCar, line, irregularity, s0: float, v: float, commands, dt):
    """The car on contact from the line's ``s0`` (m) at ``v`` (m/s) for as long as the
    bolster ``commands`` (n_bolsters, n_t) rad every ``dt`` s last; ``irregularity`` (a
    `railride.track.irregularities` profile or None) gives the alignment.

    Returns
    -------
    Records
    """
    dyn = car.dynamics
    n_t = commands.shape[1]
    sub = max(1, math.ceil(CHUNK_S / choose_step(dyn, v)))
    n_rec = int((n_t - 1) * dt / CHUNK_S) + 1
    t_rec = CHUNK_S * np.arange(n_rec)
    mid = s0 + v * (t_rec + 0.5 * CHUNK_S)
    state = line.evaluate(mid)
    *_, alpha, _, yaw_acc = frame_motion_along(
        v,
        state.curvature,
        state.curvature_rate,
        state.cant,
        state.cant_rate,
        state.cant_rate2,
        line.rail_spacing,
        GRAVITY,
    )
    kappa, theta = state.curvature, line.cant_angle(mid)
    t_cmd = dt * np.arange(n_t)
    phi = np.array([np.interp(t_rec + 0.5 * CHUNK_S, t_cmd, c) for c in commands])
    phi_rate = np.array([np.gradient(p, CHUNK_S) if n_rec > 1 else 0 * p for p in phi])
    force = (
        np.outer(alpha, car.roll_load)
        + np.outer(yaw_acc, car.yaw_load)
        + (car.tilt_k @ phi + car.tilt_c @ phi_rate).T
    )
    track = _TrackTable(dyn, line, irregularity, s0, s0 + v * t_rec[-1] + v * CHUNK_S, v)
    args = list(dyn.args(v, 0.0, 0.0, 0.0))
    geo = args[11]
    x = np.zeros(dyn.nstate)
    dx = np.empty(dyn.nstate)
    states, rates = np.empty((n_rec, dyn.nstate)), np.empty((n_rec, dyn.nstate))
    wheels = np.empty((n_rec, len(dyn.wheelsets), 4))
    for k in range(n_rec):
        geo[11], geo[12] = kappa[k], theta[k]
        args[20] = force[k]
        args[13], geo[7], geo[8] = track.at(s0 + v * t_rec[k], kappa[k])
        if k:
            x = kernel.rk4(x, CHUNK_S / sub, sub, sub, *args)[-1]
        kernel.derivative(CHUNK_S if k else 0.0, x, dx, *args)
        states[k], rates[k], wheels[k] = x, dx, args[-1]
    return _records(car, t_rec, states, rates, wheels, kappa, theta, v)


def replay(car: ContactCar, run, line, irregularity, s0: float, v: float, dt: float, progress):
    """The follow model's ``run`` (a `curving.Run`) again on contact, with its bolster
    commands: a `curving.Run` whose outputs are this model's (interpolated to the run's
    ``dt`` grid), the follow model's floor as "floor_ay_follow", the records in
    ``contact``."""
    from railride.scenario.curving import Run

    progress(f"wheel-rail contact: {run.strategy}")
    n_t = run.command.size
    commands = np.array(
        [run.outputs[f"bolster_{j + 1}"] for j in range(car.tilt_k.shape[1])]
    ).reshape(-1, n_t)
    records = run_on_contact(car, line, irregularity, s0, v, commands, dt)
    t = dt * np.arange(n_t)
    outputs = {name: np.interp(t, records.t, y) for name, y in records.outputs.items()}
    outputs.update({k: y for k, y in run.outputs.items() if k.startswith("bolster_")})
    outputs["floor_ay_follow"] = run.outputs["floor_ay"]
    return Run(run.strategy, outputs, run.command, run.hits, run.margins, run.loop, records)


def _records(car, t, states, rates, wheels, kappa, theta, v) -> Records:
    dyn = car.dynamics
    n = dyn.ndof
    i_y, i_roll = dyn.index("car_body.y"), dyn.index("car_body.roll")
    a_nc = v * v * kappa - GRAVITY * theta  # the kernel's
    floor = (
        rates[:, n + i_y] - car.floor_dz * rates[:, n + i_roll] + a_nc + GRAVITY * states[:, i_roll]
    )
    outputs = {
        "floor_ay": floor,
        "car_roll": states[:, i_roll],
        "car_roll_rate": states[:, n + i_roll],
    }
    safety: dict[str, list] = {}
    for k in range(t.size):
        q = wheel_safety(dyn, states[k], wheels[k], kappa[k])
        for w in range(len(dyn.wheelsets)):
            for j, side in enumerate(("left", "right")):
                load = q["q"][w, j]  # N; none: the wheel lifts, Y/Q undefined (NaN)
                safety.setdefault(f"y_over_q_{w + 1}_{side}", []).append(
                    q["y"][w, j] / load if load > 0 else np.nan
                )
                safety.setdefault(f"unloading_{w + 1}_{side}", []).append(
                    (q["q0"] - q["q"][w, j]) / q["q0"]
                )
            safety.setdefault(f"sum_y_{w + 1}", []).append(q["sum_y"][w])
            safety.setdefault(f"attack_{w + 1}", []).append(q["angle_of_attack"][w])
    limits = {"nadal": car.nadal, "prudhomme_N": 10e3 + float(dyn.load[0]) / 3.0}
    return Records(t, outputs, {k: np.array(v_) for k, v_ in safety.items()}, limits)


class _TrackTable:
    """Each wheelset's track offset from the kernel's car-centre arc, chunk by chunk: the
    table the kernel reads at s_lead − wx (s_lead = V·t from the chunk's start)."""

    def __init__(self, dyn: Dynamics, line, irregularity, s_from, s_to, v):
        self.x = dyn.lead_x - dyn.wx  # m, each wheelset ahead of the car centre
        reach = float(np.abs(self.x).max()) + 1.0
        self.grid = np.arange(s_from - reach, s_to + reach + GRID_M, GRID_M)
        state = line.evaluate(self.grid)
        self.kappa, self.kappa_rate = state.curvature, state.curvature_rate
        if irregularity is None:
            self.align = self.align_slope = np.zeros_like(self.grid)
        else:
            self.align, self.align_slope = irregularity.component_and_slope("alignment", self.grid)
        self.lead, self.wx = dyn.lead_x, dyn.wx
        self.ds = 0.5 * v * CHUNK_S
        self.start = -float(self.wx.max()) - self.ds
        count = int(np.ceil((v * CHUNK_S + self.ds - self.start) / self.ds)) + 1
        self.nodes = self.start + self.ds * np.arange(count)
        near = np.abs(self.nodes[None, :] + self.wx[:, None] - 0.5 * v * CHUNK_S)
        self.owner = np.argmin(near, axis=0)  # the wheelset reading each node
        self.used = near[self.owner, np.arange(count)] <= 0.5 * v * CHUNK_S + 1.5 * self.ds
        self.tau = np.linspace(0.0, 1.0, QUADRATURE)
        w = np.ones(QUADRATURE)
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0
        self.weights = w * (1.0 - self.tau) / (3.0 * (QUADRATURE - 1))

    def at(self, s_car: float, kappa: float) -> tuple[np.ndarray, float, float]:
        """(table (2, n), s0, ds) of the chunk starting with the car centre at ``s_car``."""
        x = self.x[self.owner[self.used]]
        s_abs = s_car + self.lead + self.nodes[self.used]
        s_c = s_abs - x
        u = s_c[:, None] + x[:, None] * self.tau[None, :]
        k = np.interp(u, self.grid, self.kappa)
        k1 = np.interp(u, self.grid, self.kappa_rate)
        table = np.zeros((2, self.nodes.size))
        table[0, self.used] = x * x * (k @ self.weights - 0.5 * kappa)
        table[0, self.used] += np.interp(s_abs, self.grid, self.align)
        table[1, self.used] = x * x * (k1 @ self.weights)
        table[1, self.used] += np.interp(s_abs, self.grid, self.align_slope)
        return table, self.start, self.ds
