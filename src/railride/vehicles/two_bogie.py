"""The two-bogie, four-wheelset vertical vehicle (17 DOF) as bodies and elements.

DOFs: car body bounce, roll, pitch; each bogie bounce, roll, pitch; each wheelset
bounce, roll. Bogie 1 (front) is at x = +L_b, wheelsets 1–4 at x = L_b + L_d,
L_b − L_d, −L_b + L_d, −L_b − L_d. Heights: bogie CGs at z = 0, the secondary springs
at z = h2, the car body CG at z = h2 + h3, the wheelset centres (primary lateral
attachment) at z = −h1.

A vertical model: no lateral coordinates. By default no lateral spring components
either: roll is carried by the vertical springs alone, and the heights place the bodies
(for outputs at points and the lateral acceleration of a rolled body). A file may give
``lateral_stiffness`` / ``lateral_damping``: those springs then act with the lateral
motion held at zero — a constraint that raises the roll frequencies above what the
lateral–roll coupling gives (tests/model/test_roll.py), and `railride modes` says so under
its table. No shipped vehicle does: seed-001 leaves out the held-lateral roll terms of its
paper's eqs. 8 and 11 (docs/validation.md).
"""

from __future__ import annotations

from pydantic import Field

from railride.files import NonNegative, Positive, Strict
from railride.model.description import (
    SIDES,
    Actuator,
    Body,
    BodyPoint,
    InputPoint,
    ModelDescription,
    SpringDamper,
)


class CarBody(Strict):
    """[car_body] of a two-bogie-vertical file.

    Attributes
    ----------
    mass : float
        Mass (kg).
    roll_inertia, pitch_inertia : float
        Moments of inertia about the CG (kg·m²).
    """

    mass: float = Positive  # kg
    roll_inertia: float = Positive  # kg·m²
    pitch_inertia: float = Positive  # kg·m²


class Bogie(Strict):
    """[bogie] of a two-bogie-vertical file: each of the two bogies.

    Attributes
    ----------
    mass : float
        Mass (kg).
    roll_inertia, pitch_inertia : float
        Moments of inertia about the CG (kg·m²).
    """

    mass: float = Positive
    roll_inertia: float = Positive
    pitch_inertia: float = Positive


class Wheelset(Strict):
    """[wheelset] of a two-bogie-vertical file: each of the four wheelsets.

    Attributes
    ----------
    mass : float
        Mass (kg).
    roll_inertia : float
        Moment of inertia about the CG (kg·m²).
    """

    mass: float = Positive
    roll_inertia: float = Positive


class Geometry(Strict):
    """[geometry] of a two-bogie-vertical file (module docstring for the layout).

    Attributes
    ----------
    bogie_half_spacing : float
        L_b, half the distance between the bogie centres (m).
    wheelbase_half : float
        L_d, half the bogie wheelbase (m).
    contact_half_spacing : float
        a, half the lateral distance between the wheel–rail contact points (m).
    primary_half_spacing, secondary_half_spacing : float
        b1, b2, half the lateral spacing of the primary and secondary springs (m).
    primary_lateral_below_bogie_cg : float
        h1, the wheelset centres (primary lateral attachment) below the bogie CG (m).
    secondary_above_bogie_cg : float
        h2, the secondary springs above the bogie CG (m).
    secondary_below_car_body_cg : float
        h3, the secondary springs below the car body CG (m).
    """

    bogie_half_spacing: float = Positive  # L_b, m
    wheelbase_half: float = Positive  # L_d, m
    contact_half_spacing: float = Positive  # a, m
    primary_half_spacing: float = Positive  # b1, m
    secondary_half_spacing: float = Positive  # b2, m
    primary_lateral_below_bogie_cg: float = NonNegative  # h1, m
    secondary_above_bogie_cg: float = NonNegative  # h2, m
    secondary_below_car_body_cg: float = NonNegative  # h3, m


class Suspension(Strict):
    """[primary] or [secondary]: per spring (one each side of each wheelset, or of each
    bogie).

    Attributes
    ----------
    vertical_stiffness : float
        N/m.
    vertical_damping : float
        N·s/m.
    lateral_stiffness : float, default 0
        N/m, acting with the lateral motion held (module docstring).
    lateral_damping : float, default 0
        N·s/m.
    """

    vertical_stiffness: float = Positive  # N/m
    vertical_damping: float = NonNegative  # N·s/m
    lateral_stiffness: float = Field(default=0.0, ge=0)  # N/m, held-lateral (see above)
    lateral_damping: float = Field(default=0.0, ge=0)  # N·s/m


class Contact(Strict):
    """[contact]: linearised wheel–rail normal contact, per wheel.

    Attributes
    ----------
    vertical_stiffness : float
        N/m.
    vertical_damping : float
        N·s/m.
    """

    vertical_stiffness: float = Positive  # N/m
    vertical_damping: float = NonNegative  # N·s/m


class TwoBogieVehicle(Strict):
    """A two-bogie-vertical vehicle file's parameters (layout "two-bogie-vertical").

    Attributes
    ----------
    car_body : CarBody
        The car body.
    bogie : Bogie
        Each bogie.
    wheelset : Wheelset
        Each wheelset.
    geometry : Geometry
        Spacings and heights.
    primary, secondary : Suspension
        The suspension stages.
    contact : Contact
        Wheel–rail contact.

    Examples
    --------
    Wheelsets at x = L_b + L_d, L_b − L_d, −L_b + L_d, −L_b − L_d (m):

    >>> from railride.vehicles import load
    >>> load("seed-001").parameters.wheelset_x()
    (7.4, 4.6, -4.6, -7.4)
    """

    car_body: CarBody
    bogie: Bogie
    wheelset: Wheelset
    geometry: Geometry
    primary: Suspension
    secondary: Suspension
    contact: Contact

    def wheelset_x(self) -> tuple[float, float, float, float]:
        """Positions x of the four wheelsets (m), front to rear.

        Returns
        -------
        tuple of 4 floats
            L_b + L_d, L_b − L_d, −L_b + L_d, −L_b − L_d.
        """
        lb, ld = self.geometry.bogie_half_spacing, self.geometry.wheelbase_half
        return (lb + ld, lb - ld, -lb + ld, -lb - ld)


BOGIE_NAMES = ("front bogie", "rear bogie")


def build(v: TwoBogieVehicle, name: str, source: str = "") -> ModelDescription:
    """Bodies, suspension, contact and the four secondary actuators of the vehicle.

    Parameters
    ----------
    v : TwoBogieVehicle
        The parameters (SI).
    name : str
        The model's name.
    source : str, default ""
        The file, for error messages.

    Returns
    -------
    ModelDescription
        Seven bodies (car body, two bogies, four wheelsets; 17 DOF), the springs and
        dampers, and the actuators beside the secondary springs.

    Examples
    --------
    >>> from railride.vehicles import load
    >>> description = build(load("seed-001").parameters, "seed-001")
    >>> [b.name for b in description.bodies][:3], sum(len(b.dofs) for b in description.bodies)
    (['car_body', 'bogie_1', 'wheelset_1'], 17)
    """
    g = v.geometry
    h1, h2, h3 = (
        g.primary_lateral_below_bogie_cg,
        g.secondary_above_bogie_cg,
        g.secondary_below_car_body_cg,
    )
    car = Body(
        "car_body",
        "car body",
        v.car_body.mass,
        (v.car_body.roll_inertia, v.car_body.pitch_inertia, 0.0),
        (0.0, 0.0, h2 + h3),
        ("z", "roll", "pitch"),
    )
    bodies = [car]
    elements: list[SpringDamper] = []
    actuators: list[Actuator] = []
    xw = v.wheelset_x()
    for i, xb in enumerate((g.bogie_half_spacing, -g.bogie_half_spacing)):
        bogie = f"bogie_{i + 1}"
        bodies.append(
            Body(
                bogie,
                BOGIE_NAMES[i],
                v.bogie.mass,
                (v.bogie.roll_inertia, v.bogie.pitch_inertia, 0.0),
                (xb, 0.0, 0.0),
                ("z", "roll", "pitch"),
            )
        )
        for side, sign in SIDES:
            y = sign * g.secondary_half_spacing
            upper = BodyPoint("car_body", (xb, y, h2))
            lower = BodyPoint(bogie, (xb, y, h2))
            elements.append(
                SpringDamper(
                    f"secondary_{i + 1}_{side}",
                    "secondary vertical",
                    lower,
                    upper,
                    (0, 0, 1),
                    v.secondary.vertical_stiffness,
                    v.secondary.vertical_damping,
                )
            )
            if v.secondary.lateral_stiffness or v.secondary.lateral_damping:
                elements.append(
                    SpringDamper(
                        f"secondary_lateral_{i + 1}_{side}",
                        "secondary lateral",
                        lower,
                        upper,
                        (0, 1, 0),
                        v.secondary.lateral_stiffness,
                        v.secondary.lateral_damping,
                    )
                )
            actuators.append(Actuator(f"actuator_{i + 1}_{side}", lower, upper, (0, 0, 1)))
        for j in (2 * i, 2 * i + 1):
            wheelset = f"wheelset_{j + 1}"
            bodies.append(
                Body(
                    wheelset,
                    f"wheelset {j + 1}",
                    v.wheelset.mass,
                    (v.wheelset.roll_inertia, 0.0, 0.0),
                    (xw[j], 0.0, -h1),
                    ("z", "roll"),
                )
            )
            for side, sign in SIDES:
                y = sign * g.primary_half_spacing
                elements.append(
                    SpringDamper(
                        f"primary_{j + 1}_{side}",
                        "primary vertical",
                        BodyPoint(wheelset, (xw[j], y, -h1)),
                        BodyPoint(bogie, (xw[j], y, -h1)),
                        (0, 0, 1),
                        v.primary.vertical_stiffness,
                        v.primary.vertical_damping,
                    )
                )
                if v.primary.lateral_stiffness or v.primary.lateral_damping:
                    elements.append(
                        SpringDamper(
                            f"primary_lateral_{j + 1}_{side}",
                            "primary lateral",
                            BodyPoint(wheelset, (xw[j], y, -h1)),
                            BodyPoint(bogie, (xw[j], y, -h1)),
                            (0, 1, 0),
                            v.primary.lateral_stiffness,
                            v.primary.lateral_damping,
                        )
                    )
                contact_y = sign * g.contact_half_spacing
                elements.append(
                    SpringDamper(
                        f"contact_{j + 1}_{side}",
                        "wheel-rail contact",
                        InputPoint(f"rail_{j + 1}_{side}", xw[j], side),
                        BodyPoint(wheelset, (xw[j], contact_y, -h1)),
                        (0, 0, 1),
                        v.contact.vertical_stiffness,
                        v.contact.vertical_damping,
                    )
                )
    return ModelDescription(name, tuple(bodies), tuple(elements), tuple(actuators), source)
