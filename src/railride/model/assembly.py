"""Assembly: a `ModelDescription` becomes the second-order linear model

    M q̈ + C q̇ + K q = K_w w + C_w ẇ + B_f f

with q the free coordinates of all bodies, w the prescribed input displacements
(rails under the wheels, bolster tilt angles), ẇ their rates and f the actuator forces.
Every matrix comes from the same kinematic row of each element: δ = n·(u_b − u_a) =
D q − d_w w.

Preloads add the geometric stiffness of a constant force F at a point r (from the body's
CG) whose direction does not turn with the body: the potential −F·½Θ×(Θ×r) of the
rotation Θ has the Hessian H = (F·r)·I − ½(F rᵀ + r Fᵀ), added to K on the body's free
rotations (for a support below the CG, F·r < 0: the destabilising m·g·h of roll).

In a moving frame (``ModelDescription.frame``) the model becomes
M q̈ + C q̇ + K q = K_w w + C_w ẇ + B_f f + B_a a, with a the frame accelerations at each
body (`LinearModel.frame_inputs`) and B_a = −M on those coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
import numpy.typing as npt

from railride.constants import G
from railride.model.description import (
    DOF_NAMES,
    DOF_WORDS,
    BodyPoint,
    InputPoint,
    ModelDescription,
    MountedPoint,
    SpringDamper,
    unit,
)

ROTATIONS = ("roll", "pitch", "yaw")

GRAVITY = G  # m/s², the one standard gravity (railride.constants)


@dataclass(frozen=True)
class InputChannel:
    """A prescribed input channel (a rail under a wheel, a bolster angle).

    Attributes
    ----------
    name : str
        Channel name, as the elements' input ends give it.
    x : float
        Longitudinal position on the vehicle (m): when a track feature reaches it.
    rail : str
        "left", "right", or "" for an input that is not a rail.
    """

    name: str
    x: float
    rail: str


@dataclass(frozen=True)
class LinearModel:
    """Assembled matrices of M q̈ + C q̇ + K q = K_w w + C_w ẇ + B_f f (+ B_a a), SI.

    Attributes
    ----------
    name : str
        Model name.
    dofs : tuple of str
        The free coordinates q, "body.dof" (m or rad).
    dof_labels : tuple of str
        Readable names ("car body bounce").
    M, C, K : ndarray, shape (ndof, ndof)
        Mass (kg, kg·m², diagonal), damping (N·s/m) and stiffness (N/m) matrices.
    K_w, C_w : ndarray, shape (ndof, n_inputs)
        Generalised force per unit input displacement (N/m, N·m/rad) and rate (N·s/m).
    B_f : ndarray, shape (ndof, n_actuators)
        Generalised force per unit actuator force (1, or m for a moment arm).
    inputs : tuple of InputChannel
        The input channels, columns of K_w and C_w.
    actuators : tuple of str
        Actuator names, columns of B_f.
    description : ModelDescription
        What the model was assembled from.
    frame_inputs : tuple of InputChannel
        Coordinates driven by a moving frame ("body.dof"), columns of `B_a`.
    """

    name: str
    dofs: tuple[str, ...]  # "body.dof"
    dof_labels: tuple[str, ...]  # "car body bounce"
    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    K_w: np.ndarray  # ndof × n_inputs, N/m (or N·m/m)
    C_w: np.ndarray  # ndof × n_inputs, N·s/m
    B_f: np.ndarray  # ndof × n_actuators, 1 (N → generalised force)
    inputs: tuple[InputChannel, ...]
    actuators: tuple[str, ...]
    description: ModelDescription
    frame_inputs: tuple[InputChannel, ...] = ()  # "body.dof" driven by the moving frame

    @property
    def ndof(self) -> int:
        return len(self.dofs)

    @property
    def B_a(self) -> np.ndarray:
        """ndof × n_frame_inputs: generalised inertial load −m (−I) per unit frame
        acceleration (m/s², rad/s²) of each body coordinate in `frame_inputs`."""
        B = np.zeros((self.ndof, len(self.frame_inputs)))
        for j, channel in enumerate(self.frame_inputs):
            i = self.dof_index(channel.name)
            B[i, j] = -self.M[i, i]
        return B

    def dof_index(self, name: str) -> int:
        """The index in q of a coordinate.

        Parameters
        ----------
        name : str
            "body.dof", e.g. "car_body.z".

        Returns
        -------
        int
            Its position in `dofs`.

        Raises
        ------
        ValueError
            A coordinate the model does not have.
        """
        return self.dofs.index(name)

    def gravity_load(self) -> np.ndarray:
        """Generalised force of gravity: −m g on every free vertical coordinate.

        Returns
        -------
        ndarray, shape (ndof,)
            N on translations, N·m on rotations (zero there).
        """
        load = np.zeros(self.ndof)
        for body in self.description.bodies:
            if "z" in body.dofs:
                load[self.dof_index(f"{body.name}.z")] = -body.mass * GRAVITY
        return load

    def point_row(
        self, body: str, at: npt.ArrayLike, direction: str | tuple[float, float, float]
    ) -> np.ndarray:
        """Row D with D·q = displacement of point ``at`` on ``body`` along ``direction``.

        Parameters
        ----------
        body : str
            The body's name.
        at : array_like, shape (3,)
            The point (m, vehicle frame).
        direction : {"x", "y", "z"} or tuple of 3 floats
            An axis, or a direction (made a unit vector).

        Returns
        -------
        ndarray, shape (ndof,)
            Metres per unit of each coordinate (m/m, m/rad).
        """
        x, y, z = (float(v) for v in np.asarray(at, dtype=float))
        return _point_row(self, BodyPoint(body, (x, y, z)), unit(direction))

    def element_row(self, element_name: str) -> np.ndarray:
        """Row D with D·q = elongation of the named element when inputs are zero.

        Parameters
        ----------
        element_name : str
            A spring-damper or actuator of the model.

        Returns
        -------
        ndarray, shape (ndof,)
            Metres per unit of each coordinate (m/m, m/rad).
        """
        return _element_rows(self, self._element(element_name))[0]

    def element_input_row(self, element_name: str) -> np.ndarray:
        """Row d with elongation = D·q − d·w: which input (if any) the element's end a follows.

        Parameters
        ----------
        element_name : str
            A spring-damper or actuator of the model.

        Returns
        -------
        ndarray, shape (n_inputs,)
            The gain on the followed input channel (m/m or m/rad), zeros elsewhere.
        """
        row = np.zeros(len(self.inputs))
        _, gain, channel = _element_rows(self, self._element(element_name))
        if channel is not None:
            row[[c.name for c in self.inputs].index(channel)] = gain
        return row

    def input_reaction_rows(
        self, channel: str
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Rows of the generalised force that the elements attached to an input exert on it:
        Q·q + V·q̇ + W·w + Wd·ẇ.

        Parameters
        ----------
        channel : str
            The input channel's name.

        Returns
        -------
        Q, V : ndarray, shape (ndof,)
            Per coordinate and its rate (N/m, N·s/m; N·m per unit for a rotation).
        W, Wd : ndarray, shape (n_inputs,)
            Per input and its rate.
        """
        n, m = self.ndof, len(self.inputs)
        Q, V, W, Wd = np.zeros(n), np.zeros(n), np.zeros(m), np.zeros(m)
        j = [c.name for c in self.inputs].index(channel)
        for element in self.description.elements:
            D, gain, ch = _element_rows(self, element)
            if ch == channel:  # force on end a is +(kδ + cδ̇) n; its work on w is × gain
                Q += gain * element.stiffness * D
                V += gain * element.damping * D
                W[j] -= gain * gain * element.stiffness
                Wd[j] -= gain * gain * element.damping
        return Q, V, W, Wd

    def _element(self, name: str) -> SpringDamper:
        for element in self.description.elements:
            if element.name == name:
                return element
        raise KeyError(name)


class _HasDofs(Protocol):
    """What the row builders need: the coordinate names and the description."""

    @property
    def dofs(self) -> tuple[str, ...]: ...

    @property
    def description(self) -> ModelDescription: ...


def _point_row(model_dofs: _HasDofs, point: BodyPoint, n: np.ndarray) -> np.ndarray:
    """n·u for a point: translations give n, rotations give (r × n)."""
    body = model_dofs.description.body(point.body)
    r = np.asarray(point.at, dtype=float) - np.asarray(body.cg, dtype=float)
    per_dof = dict(zip(DOF_NAMES, np.concatenate([n, np.cross(r, n)]), strict=True))
    row = np.zeros(len(model_dofs.dofs))
    for dof in body.dofs:
        row[model_dofs.dofs.index(f"{body.name}.{dof}")] = per_dof[dof]
    return row


def _element_rows(
    model_dofs: _HasDofs, element: SpringDamper
) -> tuple[np.ndarray, float, str | None]:
    """(D, gain, channel): elongation = D·q − gain·w[channel] (channel None: no input)."""
    n = unit(element.direction)
    D = _point_row(model_dofs, element.b, n)
    a = element.a
    if isinstance(a, InputPoint):
        return D, 1.0, a.channel
    D = D - _point_row(model_dofs, BodyPoint(a.body, a.at), n)
    if isinstance(a, MountedPoint):
        r = np.asarray(a.at, dtype=float) - np.asarray(a.centre, dtype=float)
        return D, float(np.cross(r, n)[ROTATIONS.index(a.axis)]), a.channel
    return D, 0.0, None


def _geometric(
    model_dofs: _HasDofs,
    element: SpringDamper,
    channel_index: dict[str, int],
    K: np.ndarray,
    K_w: np.ndarray,
) -> None:
    """Add the geometric stiffness of ``element``'s preload to K (and, for an end on a
    tilting mount, the coupling of the mount's rotation into K_w)."""
    force = element.preload * unit(element.direction)
    ends: list[tuple[BodyPoint | MountedPoint, np.ndarray]] = [(element.b, force)]
    if not isinstance(element.a, InputPoint):
        ends.append((element.a, -force))
    for end, f in ends:
        body = model_dofs.description.body(end.body)
        rows = [
            model_dofs.dofs.index(f"{body.name}.{d}") if d in body.dofs else None for d in ROTATIONS
        ]
        H = _hessian(f, np.asarray(end.at, dtype=float) - np.asarray(body.cg, dtype=float))
        for i, ri in enumerate(rows):
            for j, rj in enumerate(rows):
                if ri is not None and rj is not None:
                    K[ri, rj] += H[i, j]
        if isinstance(end, MountedPoint):
            r = np.asarray(end.at, dtype=float) - np.asarray(end.centre, dtype=float)
            coupling = _hessian(f, r)[:, ROTATIONS.index(end.axis)]
            for i, ri in enumerate(rows):
                if ri is not None:
                    K_w[ri, channel_index[end.channel]] -= coupling[i]


def _hessian(f: np.ndarray, r: np.ndarray) -> np.ndarray:
    """Hessian of −f·½Θ×(Θ×r) in the rotation Θ: (f·r)·I − ½(f rᵀ + r fᵀ)."""
    return float(f @ r) * np.eye(3) - 0.5 * (np.outer(f, r) + np.outer(r, f))


@dataclass(frozen=True)
class _Dofs:
    dofs: tuple[str, ...]
    description: ModelDescription


def assemble(description: ModelDescription) -> LinearModel:
    """Build M, C, K and the input maps of a described vehicle.

    Every matrix comes from one kinematic row D per element (module docstring):
    K = Σ k DᵀD, C = Σ c DᵀD, the input maps from the same rows, the geometric stiffness
    of the preloads added.

    Parameters
    ----------
    description : ModelDescription
        Bodies, elements and actuators (SI).

    Returns
    -------
    LinearModel
        M, C, K, K_w, C_w, B_f with the names of rows and columns.

    Examples
    --------
    A 1000 kg mass on a spring of 1 MN/m and a damper of 2 kN·s/m over a rail:

    >>> from railride.model.description import (
    ...     Body, BodyPoint, InputPoint, ModelDescription, SpringDamper)
    >>> from railride.model.assembly import assemble
    >>> body = Body("mass", "mass", 1000.0, (1.0, 1.0, 1.0), (0.0, 0.0, 0.5), ("z",))
    >>> spring = SpringDamper("spring", "primary", InputPoint("rail", 0.0, "left"),
    ...                       BodyPoint("mass", (0.0, 0.0, 0.0)), (0.0, 0.0, 1.0), 1e6, 2e3)
    >>> model = assemble(ModelDescription("mass-on-spring", (body,), (spring,)))
    >>> model.dofs, [c.name for c in model.inputs]
    (('mass.z',), ['rail'])
    >>> print(model.M, model.K, model.K_w, model.C_w)
    [[1000.]] [[1000000.]] [[1000000.]] [[2000.]]
    """
    dofs = tuple(f"{b.name}.{d}" for b in description.bodies for d in b.dofs)
    labels = tuple(f"{b.label} {DOF_WORDS[d]}" for b in description.bodies for d in b.dofs)
    index = _Dofs(dofs, description)
    n = len(dofs)

    M = np.diag([b.inertia_of(d) for b in description.bodies for d in b.dofs]).astype(float)

    channels: dict[str, InputChannel] = {}
    for element in description.elements:
        a = element.a
        if isinstance(a, InputPoint) and a.channel not in channels:
            channels[a.channel] = InputChannel(a.channel, a.x, a.rail)
        if isinstance(a, MountedPoint) and a.channel not in channels:
            channels[a.channel] = InputChannel(a.channel, a.at[0], "")
    inputs = tuple(channels.values())
    channel_index = {c.name: i for i, c in enumerate(inputs)}

    K = np.zeros((n, n))
    C = np.zeros((n, n))
    K_w = np.zeros((n, len(inputs)))
    C_w = np.zeros((n, len(inputs)))
    for element in description.elements:
        D, gain, channel = _element_rows(index, element)
        K += element.stiffness * np.outer(D, D)
        C += element.damping * np.outer(D, D)
        if channel is not None:
            j = channel_index[channel]
            K_w[:, j] += gain * element.stiffness * D
            C_w[:, j] += gain * element.damping * D
        if element.preload:
            _geometric(index, element, channel_index, K, K_w)

    B_f = np.zeros((n, len(description.actuators)))
    for j, actuator in enumerate(description.actuators):
        direction = unit(actuator.direction)
        B_f[:, j] = _point_row(index, actuator.b, direction) - _point_row(
            index, actuator.a, direction
        )

    return LinearModel(
        name=description.name,
        dofs=dofs,
        dof_labels=labels,
        M=M,
        C=C,
        K=K,
        K_w=K_w,
        C_w=C_w,
        B_f=B_f,
        inputs=inputs,
        actuators=tuple(a.name for a in description.actuators),
        description=description,
        frame_inputs=tuple(
            InputChannel(f"{b.name}.{d}", b.cg[0], "")
            for b in description.bodies
            for d in b.dofs
            if d in description.frame
        ),
    )
