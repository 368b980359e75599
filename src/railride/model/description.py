"""A vehicle described as data: rigid bodies and the elements between points on them.

Small-displacement kinematics: a point at position p (vehicle frame, m) on a body with
centre of gravity c moves by u = t + θ × (p − c), where t = (x, y, z) and
θ = (roll, pitch, yaw) are the body's generalised coordinates. Axes: x forward, y left,
z up; roll about x, pitch about y, yaw about z (right-handed). Only the coordinates a
body lists in ``dofs`` are free; the others are held at zero.

Elements act along a fixed unit direction n between two ends; an end is a point on a
body, a prescribed input (a rail), or a point on a body that a prescribed rotation
(a tilting bolster) also moves. The elongation is δ = n·(u_b − u_a); a spring-damper adds
the force −(kδ + cδ̇) on end b and the opposite on end a; an actuator adds +f on b and −f
on a. A spring-damper may carry a static ``preload`` (the load it transmits, e.g. the
weight on a support): its direction stays fixed while the bodies rotate, which adds the
geometric (pendulum) stiffness of that load.

A model may run in a moving reference frame (``frame``: e.g. the track-following frame of
a curving vehicle): every body with a free coordinate listed there is then driven by that
frame's acceleration at the body's own position, as the inertial load −m·a (−I·α).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

DOF_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
DOF_WORDS = {
    "x": "longitudinal",
    "y": "lateral",
    "z": "bounce",
    "roll": "roll",
    "pitch": "pitch",
    "yaw": "yaw",
}
AXES = {"x": (1.0, 0.0, 0.0), "y": (0.0, 1.0, 0.0), "z": (0.0, 0.0, 1.0)}
SIDES = (("left", 1.0), ("right", -1.0))  # rail or spring side and the sign of its y


@dataclass(frozen=True)
class Body:
    """A rigid body.

    Attributes
    ----------
    name : str
        Identifier ("car_body"), used by elements and outputs.
    label : str
        Readable name for mode labels ("car body").
    mass : float
        Mass (kg).
    inertia : tuple of 3 floats
        Principal moments of inertia about the CG (kg·m²): roll Ixx, pitch Iyy, yaw Izz.
    cg : tuple of 3 floats
        Centre of gravity (m, vehicle frame).
    dofs : tuple of str
        Free coordinates, of "x", "y", "z", "roll", "pitch", "yaw".
    """

    name: str
    label: str
    mass: float
    inertia: tuple[float, float, float]  # roll (Ixx), pitch (Iyy), yaw (Izz)
    cg: tuple[float, float, float]
    dofs: tuple[str, ...]

    def inertia_of(self, dof: str) -> float:
        """Mass (translations) or moment of inertia (rotations) that goes with ``dof``.

        Parameters
        ----------
        dof : {"x", "y", "z", "roll", "pitch", "yaw"}
            The coordinate.

        Returns
        -------
        float
            kg, or kg·m² about the CG.
        """
        index = DOF_NAMES.index(dof)
        return self.mass if index < 3 else self.inertia[index - 3]


@dataclass(frozen=True)
class BodyPoint:
    """A point fixed to a body.

    Attributes
    ----------
    body : str
        The body's name.
    at : tuple of 3 floats
        Position (m, vehicle frame).
    """

    body: str
    at: tuple[float, float, float]


@dataclass(frozen=True)
class InputPoint:
    """A prescribed motion along the element direction (e.g. the rail under a wheel).

    Attributes
    ----------
    channel : str
        Names the input (a column of K_w, C_w).
    x : float
        Longitudinal position on the vehicle (m): when a track feature reaches it.
    rail : str
        "left" or "right".
    """

    channel: str
    x: float
    rail: str


@dataclass(frozen=True)
class MountedPoint:
    """A point on a body that a prescribed rotation also moves (a tilting bolster on a
    bogie): u = u_body(at) + θ e_axis × (at − centre).

    Attributes
    ----------
    body : str
        The body carrying the rotating part.
    at : tuple of 3 floats
        The point (m, vehicle frame).
    channel : str
        The input θ (rad).
    axis : {"roll", "pitch", "yaw"}
        Axis of the rotation.
    centre : tuple of 3 floats
        Centre of the rotation (m, vehicle frame).
    """

    body: str
    at: tuple[float, float, float]
    channel: str
    axis: str
    centre: tuple[float, float, float]


End = BodyPoint | InputPoint | MountedPoint


@dataclass(frozen=True)
class SpringDamper:
    """A linear spring and viscous damper in parallel along ``direction``.

    Attributes
    ----------
    name : str
        Identifier ("secondary_1_left").
    group : str
        Suspension stage or kind ("primary", "secondary", "contact").
    a : BodyPoint, InputPoint or MountedPoint
        End a: a point on a body, a prescribed input, or a point a prescribed rotation
        also moves.
    b : BodyPoint
        End b, on a body.
    direction : tuple of 3 floats
        Unit direction n of the elongation δ = n·(u_b − u_a).
    stiffness : float
        k (N/m).
    damping : float
        c (N·s/m).
    preload : float
        Static force on end b along +direction (N): a support's load, whose geometric
        stiffness the assembly adds.
    """

    name: str
    group: str
    a: End
    b: BodyPoint
    direction: tuple[float, float, float]
    stiffness: float
    damping: float
    preload: float = 0.0  # N, static force on end b along +direction (a support's load)


@dataclass(frozen=True)
class Actuator:
    """A force generator along ``direction``: +f (N) on end b, −f on end a.

    Attributes
    ----------
    name : str
        Identifier (a column of B_f, the FMU's "f.<name>" input).
    a, b : BodyPoint
        Its ends.
    direction : tuple of 3 floats
        Direction of the force.
    """

    name: str
    a: BodyPoint
    b: BodyPoint
    direction: tuple[float, float, float]


@dataclass(frozen=True)
class ModelDescription:
    """Bodies and the elements between them.

    Attributes
    ----------
    name : str
        Model name.
    bodies : tuple of Body
        The rigid bodies.
    elements : tuple of SpringDamper
        Springs, dampers and contacts between them and the inputs.
    actuators : tuple of Actuator
        Force generators.
    source : str
        Where it came from (a vehicle file).
    notes : tuple of str
        Remarks carried to the results.
    frame : tuple of str
        Coordinates measured in a moving frame ("y", "roll", "yaw").
    """

    name: str
    bodies: tuple[Body, ...]
    elements: tuple[SpringDamper, ...]
    actuators: tuple[Actuator, ...] = ()
    source: str = ""
    notes: tuple[str, ...] = field(default_factory=tuple)
    frame: tuple[str, ...] = ()  # coordinates measured in a moving frame ("y", "roll", "yaw")

    def body(self, name: str) -> Body:
        """The body of that name.

        Parameters
        ----------
        name : str
            The body's name.

        Returns
        -------
        Body
            It.

        Raises
        ------
        KeyError
            No body of that name.
        """
        for body in self.bodies:
            if body.name == name:
                return body
        raise KeyError(name)


def unit(direction: str | tuple[float, float, float] | np.ndarray) -> np.ndarray:
    """The direction as a unit vector.

    Parameters
    ----------
    direction : {"x", "y", "z"} or array_like of 3 floats
        An axis name or any non-zero vector.

    Returns
    -------
    ndarray, shape (3,)
        The unit vector.

    Examples
    --------
    >>> unit("y").tolist(), unit((3.0, 0.0, 4.0)).tolist()
    ([0.0, 1.0, 0.0], [0.6, 0.0, 0.8])
    """
    n = np.asarray(AXES[direction] if isinstance(direction, str) else direction, dtype=float)
    return n / np.linalg.norm(n)
