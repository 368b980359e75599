"""The component interface every controller implements — active suspension, tilt control,
a user's own, or an external unit over the network — and the loop that drives one.

At each step k the loop reads the measurements y[k−1] (outputs of the previous step: a
sampled controller cannot see the outputs its own command produces), asks the
controller for commands, holds them over the step (zero-order hold) and advances the
exact discrete plant.
"""

from __future__ import annotations

from typing import Protocol, runtime_checkable

import numpy as np

from railride.engine.simulation import Simulation


@runtime_checkable
class Controller(Protocol):
    """Measurements in, commands out, at a fixed step dt (s)."""

    measurements: tuple[str, ...]  # names of the plant outputs it reads, in order
    commands: tuple[str, ...]  # names of the plant inputs it sets, in order

    def reset(self) -> None:
        """Forget all internal state (integrators, filters, delays)."""
        ...

    def step(self, measured: np.ndarray, dt: float) -> np.ndarray:
        """Commands for this step from the latest measurements (same order as declared)."""
        ...


def run_closed_loop(
    sim: Simulation,
    controller: Controller,
    u_track: np.ndarray,
    measured: np.ndarray,
    commanded: np.ndarray,
    compiled: bool = True,
) -> tuple[np.ndarray, np.ndarray]:
    """Drive ``sim`` over a record with ``controller`` in the loop, from rest on the rails
    where the record starts.

    A controller with ``run_compiled(discrete, u, measured, commanded, ξ0)`` (e.g.
    `railride.control.suspension.ActiveSuspension`) may run the whole record in one
    compiled loop with the same arithmetic; ``compiled=False`` always steps it here.

    Parameters
    ----------
    sim : Simulation
        The discrete plant; it is reset to the equilibrium on the first rail inputs.
    controller : Controller
        Reads ``measured`` outputs of the previous step, sets the ``commanded`` inputs.
    u_track : ndarray, shape (n_inputs, n_t)
        The exogenous inputs (rails: m, m/s), zeros where the commands go.
    measured : ndarray of int, shape (n_measured,)
        Rows of the plant's outputs the controller reads, in its order.
    commanded : ndarray of int, shape (n_commands,)
        Columns of the plant's inputs it sets (actuator forces, N).
    compiled : bool, default True
        Let a controller with ``run_compiled`` run the record in one compiled loop.

    Returns
    -------
    outputs : ndarray, shape (n_outputs, n_t)
        The plant's outputs at each step, in each output's unit.
    commands : ndarray, shape (n_commands, n_t)
        The commands applied (as limited by the controller).

    Examples
    --------
    A controller that commands nothing leaves the car at rest on level rails:

    >>> import numpy as np
    >>> from railride.vehicles import load
    >>> from railride.model.assembly import assemble
    >>> from railride.model.outputs import Output
    >>> from railride.engine import Simulation, discretize, state_space
    >>> system = state_space(assemble(load("seed-001").description),
    ...                      [Output("a", "acceleration", "car_body")])
    >>> commanded = system.columns("f")
    >>> class Passive:
    ...     measurements, commands = ("a",), tuple(system.inputs[i] for i in commanded)
    ...     def reset(self): pass
    ...     def step(self, measured, dt): return np.zeros(len(commanded))
    >>> y, f = run_closed_loop(Simulation(discretize(system, 1e-3)), Passive(),
    ...                        np.zeros((len(system.inputs), 5)), np.array([0]), commanded)
    >>> y.shape, f.shape, float(np.abs(y).max())
    ((1, 5), (4, 5), 0.0)
    """
    n_t = u_track.shape[1]
    u = np.array(u_track, dtype=float)
    x0 = sim.model.equilibrium(u[:, 0])  # at rest on the rails
    fast = getattr(controller, "run_compiled", None) if compiled else None
    outputs = (
        fast(sim.model, u, measured, commanded, sim.model.shifted(x0, u[:, 0])) if fast else None
    )
    if outputs is not None:
        return outputs, u[commanded]
    sim.reset(x0, u0=u[:, 0])
    controller.reset()
    y_prev = np.zeros(sim.model.C.shape[0])
    outputs = np.empty((sim.model.C.shape[0], n_t))
    commands = np.empty((len(commanded), n_t))
    for k in range(n_t):
        command = controller.step(y_prev[measured], sim.model.dt)
        u[commanded, k] = command
        y_prev = sim.step(u[:, k])
        outputs[:, k], commands[:, k] = y_prev, command
    return outputs, commands
