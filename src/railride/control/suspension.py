"""An active suspension as one `Controller`: sensors (with optional noise) → any controller →
actuator limits (`railride.control.actuator`), recording when the limits acted.

Sensor noise is white and Gaussian, one standard deviation per kind of signal (SI units of
the signal), drawn from a generator seeded at every ``reset``, so runs repeat exactly.

A controller with an affine law (PID, LQR, linear skyhook: ``affine(dt)``) runs the whole
record in one compiled loop (`run_compiled`); any other goes step by step.
"""

from __future__ import annotations

import numpy as np

from railride.control.actuator import Actuators
from railride.control.affine_loop import run_affine
from railride.control.linear import LinearForm
from railride.control.plant import Plant


class ActiveSuspension:
    """A `Controller` wrapped with sensor noise and the actuators' limits (module docstring).

    Its measurements are the inner controller's, then the actuator strokes; after a run
    ``demanded``, ``saturated`` and ``stroke_cut`` hold, per step, what the controller
    asked for (N) and where the force limit and the end-of-stroke cut acted.

    Parameters
    ----------
    plant : Plant
        The plant whose output rows the controller reads.
    controller : Controller
        The inner controller; it must set ``plant``'s force commands, in their order.
    actuators : Actuators
        Force, bandwidth and stroke limits.
    noise : dict of str to float, optional
        Standard deviation per signal kind, in its SI unit, e.g.
        {"car_body_velocity": 1e-3} (m/s); none if omitted.
    seed : int, default 0
        Seed of the noise generator, drawn again at every ``reset``.

    Raises
    ------
    ValueError
        A controller that does not set the plant's commands in order.
    """

    def __init__(
        self,
        plant: Plant,
        controller,
        actuators: Actuators,
        noise: dict[str, float] | None = None,
        seed: int = 0,
    ):
        self.plant, self.inner, self.actuators = plant, controller, actuators
        self.commands = tuple(plant.discrete.system.inputs[i] for i in plant.commands)
        if tuple(controller.commands) != self.commands:
            raise ValueError(f"the controller must set {self.commands}, in that order")
        self.measurements = tuple(controller.measurements) + plant.signal("stroke")
        noise = noise or {}
        self._std = np.array([noise.get(name.split(":")[0], 0.0) for name in self.measurements])
        self.seed = seed
        self.reset()

    def reset(self) -> None:
        """The inner controller reset, the noise generator seeded again, the records cleared."""
        self.inner.reset()
        self._rng = np.random.default_rng(self.seed)
        self.saturated: list[np.ndarray] = []
        self.stroke_cut: list[np.ndarray] = []
        self.demanded: list[np.ndarray] = []

    def step(self, measured: np.ndarray, dt: float) -> np.ndarray:
        """Noise added, the inner controller stepped, its demand limited by the actuators.

        Parameters
        ----------
        measured : ndarray, shape (n_measurements,)
            The measurements of the previous step, in the order of ``measurements``.
        dt : float
            The loop's step (s).

        Returns
        -------
        ndarray, shape (n_commands,)
            The applied forces (N).
        """
        if self._std.any():
            measured = measured + self._std * self._rng.standard_normal(self._std.size)
        n = len(self.inner.measurements)
        demand = np.asarray(self.inner.step(measured[:n], dt), dtype=float)
        applied, saturated, cut = self.actuators.limit(demand, measured[n:])
        self.demanded.append(demand)
        self.saturated.append(saturated)
        self.stroke_cut.append(cut)
        return applied

    def run_compiled(
        self, discrete, u: np.ndarray, measured: np.ndarray, commanded: np.ndarray, xi0: np.ndarray
    ) -> np.ndarray | None:
        """The whole record in the compiled loop (`railride.control.affine_loop`), the
        same arithmetic as ``step`` (noise drawn in the same order), if the inner
        controller has an affine law.

        Parameters
        ----------
        discrete : DiscreteModel
            The plant.
        u : ndarray, shape (n_inputs, n_t)
            The plant's inputs; the commanded columns get the applied forces (N).
        measured : ndarray of int
            Output rows read: the inner controller's, then the strokes.
        commanded : ndarray of int, shape (n_commands,)
            The force command columns.
        xi0 : ndarray, shape (n_states,)
            Initial shifted state.

        Returns
        -------
        ndarray, shape (n_outputs, n_t) or None
            All the plant's outputs; None without an affine law.
        """
        law = getattr(self.inner, "affine", lambda dt: None)(discrete.dt)
        if law is None:
            return None
        self.reset()
        n_t = u.shape[1]
        noise = (
            self._std * self._rng.standard_normal((n_t, self._std.size))
            if self._std.any()
            else np.zeros((n_t, self._std.size))
        )
        y, demanded, saturated, cut = run_affine(
            discrete,
            law,
            u,
            measured,
            commanded,
            xi0,
            noise,
            self.actuators.stroke_limit,
            self.actuators.force_limit,
        )
        self.demanded, self.saturated, self.stroke_cut = demanded, saturated, cut
        return y

    def linear(self, dt: float) -> LinearForm | None:
        """The inner controller's linear form reading the plant's rows, if it has one.

        Parameters
        ----------
        dt : float
            The loop's step (s).

        Returns
        -------
        LinearForm or None
            Reading all the plant's output rows (`LinearForm.reading`).
        """
        form = getattr(self.inner, "linear", lambda dt: None)(dt)
        if form is None:
            return None
        rows = self.plant.rows(self.inner.measurements)
        selection = np.zeros((rows.size, len(self.plant.outputs)))
        selection[np.arange(rows.size), rows] = 1.0
        return form.reading(selection)
