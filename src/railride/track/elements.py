"""Alignment elements of a line, signed by the conventions of `railride.track.geometry`
(κ > 0 to the left, cant D > 0 with the right rail higher): straights, circular arcs and
transitions (`SHAPES`); the checks that a sequence of them is a track (`check_elements`);
and the curves it forms (`find_curves`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from railride.errors import InputError

#: Shape polynomials f(ξ) = a1 ξ + a2 ξ² + a3 ξ³ of the change κ0 → κ1 over an element.
SHAPES = {
    "straight": (0.0, 0.0, 0.0),
    "arc": (0.0, 0.0, 0.0),
    "clothoid": (1.0, 0.0, 0.0),
    "bloss": (0.0, 3.0, -2.0),
}
TRANSITIONS = ("clothoid", "bloss")

#: Distance between rail contact points for standard gauge, 1500 mm (seed 000 Table 6,
#: "G ≈ 1500 mm between rail contact points"; 1435 mm gauge plus a rail-head width).
RAIL_SPACING = 1.5

#: Continuity tolerances between elements: curvature (1/m) and cant (m).
_KAPPA_TOL = 1e-9
_CANT_TOL = 1e-6


@dataclass(frozen=True)
class Element:
    """One alignment element, signed by the conventions of this module.

    Attributes
    ----------
    kind : {"straight", "arc", "clothoid", "bloss"}
        Shape of the change of curvature and cant along the element (`SHAPES`).
    length : float
        Length along the centreline (m), > 0 (checked by `Line`).
    curvature_start, curvature_end : float
        Curvature κ at the two ends (1/m), positive to the left.
    cant_start, cant_end : float
        Cant D at the two ends (m), positive with the right rail higher.
    name : str
        Names the element in errors.

    Examples
    --------
    >>> straight(100.0)
    Element(kind='straight', length=100.0, curvature_start=0.0, curvature_end=0.0, cant_start=0.0, cant_end=0.0, name='straight')
    """

    kind: str
    length: float
    curvature_start: float = 0.0
    curvature_end: float = 0.0
    cant_start: float = 0.0
    cant_end: float = 0.0
    name: str = "element"


def straight(length: float, name: str = "straight") -> Element:
    """A straight without cant.

    Parameters
    ----------
    length : float
        Length (m).
    name : str, default "straight"
        Names the element in errors.

    Returns
    -------
    Element
        Kind "straight", zero curvature and cant.

    Examples
    --------
    >>> straight(250.0).length
    250.0
    """
    return Element("straight", length, name=name)


def arc(
    length: float, radius: float, direction: str, cant: float = 0.0, name: str = "arc"
) -> Element:
    """A circular arc.

    Parameters
    ----------
    length : float
        Arc length (m).
    radius : float
        Radius R (m), > 0.
    direction : {"left", "right"}
        Which way it turns.
    cant : float, default 0.0
        Unsigned cant (m), raising the outer rail.
    name : str, default "arc"
        Names the element in errors.

    Returns
    -------
    Element
        Curvature ±1/R and cant ±D, signed by the module's conventions (left positive).

    Raises
    ------
    InputError
        A radius not > 0 or a direction other than "left" or "right".

    Examples
    --------
    >>> element = arc(200.0, 400.0, "right", 0.09)
    >>> element.curvature_start, element.cant_start
    (-0.0025, -0.09)
    """
    sign = direction_sign(direction, name, "direction")
    if not radius > 0:
        raise InputError(f"radius must be > 0 m, got {radius}", key=f"{name}.radius")
    k = sign / radius
    return Element("arc", length, k, k, sign * cant, sign * cant, name=name)


def transition(
    kind: str,
    length: float,
    curvature_start: float,
    curvature_end: float,
    cant_start: float,
    cant_end: float,
    name: str = "transition",
) -> Element:
    """A clothoid or Bloss transition between signed curvatures and cants.

    Parameters
    ----------
    kind : {"clothoid", "bloss"}
        Curvature and cant linear in s (clothoid) or the Bloss cubic 3ξ² − 2ξ³.
    length : float
        Length (m).
    curvature_start, curvature_end : float
        Signed curvature at the ends (1/m), positive to the left.
    cant_start, cant_end : float
        Signed cant at the ends (m), positive with the right rail higher.
    name : str, default "transition"
        Names the element in errors.

    Returns
    -------
    Element
        The transition.

    Raises
    ------
    InputError
        A ``kind`` other than "clothoid" or "bloss", naming ``name``.

    Examples
    --------
    >>> transition("spiral", 50.0, 0.0, 1 / 400, 0.0, 0.09)
    Traceback (most recent call last):
    railride.errors.InputError: transition: unknown transition 'spiral'; expected one of ('clothoid', 'bloss')
    """
    if kind not in TRANSITIONS:
        raise InputError(f"unknown transition {kind!r}; expected one of {TRANSITIONS}", key=name)
    return Element(kind, length, curvature_start, curvature_end, cant_start, cant_end, name=name)


def direction_sign(direction: str, where: str, key: str) -> float:
    """The sign of curvature and cant of a curve turning ``direction``.

    Parameters
    ----------
    direction : str
        "left" or "right".
    where, key : str
        Where the direction was read (an element, a curve) and its field: the error names
        ``where.key``.

    Returns
    -------
    float
        +1.0 for "left", −1.0 for "right".

    Raises
    ------
    InputError
        Any other direction.

    Examples
    --------
    >>> direction_sign("right", "curve 3", "direction")
    -1.0
    """
    if direction == "left":
        return 1.0
    if direction == "right":
        return -1.0
    raise InputError(
        f"direction must be 'left' or 'right', got {direction!r}", key=f"{where}.{key}"
    )


def check_elements(elements: list[Element], rail_spacing: float, source: str | None) -> None:
    """Check each element's form and that curvature and cant join from one to the next.

    Parameters
    ----------
    elements : list of Element
        The elements in order along the line.
    rail_spacing : float
        G, distance between the rail contact points (m): |cant| must stay below it.
    source : str or None
        The file they came from, named by the errors.

    Raises
    ------
    InputError
        An unknown kind, a length not > 0, a straight with curvature, a straight or arc
        whose curvature or cant changes, |cant| ≥ G, or curvature (cant) that jumps by more
        than 1e-9 1/m (1e-6 m) from one element to the next; the key names the element.

    Examples
    --------
    >>> check_elements([straight(100.0), arc(50.0, 400.0, "left")], 1.5, "line.toml")
    Traceback (most recent call last):
    railride.errors.InputError: line.toml: arc.radius: curvature jumps from 0 to 0.0025 1/m after straight; insert a transition
    """

    def error(message: str, key: str) -> InputError:
        return InputError(message, source=source, key=key)

    for e in elements:
        if e.kind not in SHAPES:
            raise error(
                f"unknown element type {e.kind!r}; expected {tuple(SHAPES)}", f"{e.name}.type"
            )
        if not (math.isfinite(e.length) and e.length > 0):
            raise error(f"length must be > 0 m, got {e.length}", f"{e.name}.length")
        if e.kind == "straight" and (e.curvature_start or e.curvature_end):
            raise error("a straight has zero curvature", f"{e.name}.radius")
        if e.kind in ("straight", "arc") and (
            e.curvature_start != e.curvature_end or e.cant_start != e.cant_end
        ):
            raise error("curvature and cant are constant on this element", f"{e.name}.cant")
        for key, c in (("cant_start", e.cant_start), ("cant_end", e.cant_end)):
            if not abs(c) < rail_spacing:
                raise error(
                    f"|cant| must be < rail spacing {rail_spacing} m, got {c}",
                    f"{e.name}.{key}",
                )
    for a, b in pairwise(elements):
        if abs(a.curvature_end - b.curvature_start) > _KAPPA_TOL:
            raise error(
                f"curvature jumps from {a.curvature_end:.6g} to {b.curvature_start:.6g} 1/m "
                f"after {a.name}; insert a transition",
                f"{b.name}.radius",
            )
        if abs(a.cant_end - b.cant_start) > _CANT_TOL:
            raise error(
                f"cant jumps from {a.cant_end * 1e3:.1f} to {b.cant_start * 1e3:.1f} mm after {a.name}",
                f"{b.name}.cant",
            )


@dataclass(frozen=True)
class Curve:
    """A curve of the line found from its elements (`find_curves`, `railride.track.geometry.Line.curves`).

    Attributes
    ----------
    btc, bcc, ecc, etc : float
        Distances s (m) of the beginning of the first transition, of the circular curve, its
        end and the end of the last transition; bcc = ecc = btc on a curve without an arc.
    radius : float
        Smallest radius of its arcs (m, unsigned); of its transitions when it has no arc.
    direction : {"left", "right"}
        Which way it turns.
    cant : float
        Largest cant along it (m, unsigned).

    Examples
    --------
    >>> from railride.track.geometry import Line
    >>> line = Line([straight(100.0), transition("clothoid", 50.0, 0.0, 1 / 400, 0.0, 0.09),
    ...              arc(200.0, 400.0, "left", 0.09),
    ...              transition("bloss", 50.0, 1 / 400, 0.0, 0.09, 0.0), straight(100.0)])
    >>> line.curves()
    [Curve(btc=100.0, bcc=150.0, ecc=350.0, etc=400.0, radius=400.0, direction='left', cant=0.09)]
    """

    btc: float
    bcc: float
    ecc: float
    etc: float
    radius: float
    direction: str
    cant: float


def find_curves(starts: list[float], elements: list[Element]) -> list[Curve]:
    """The curves of a line: runs of elements with curvature turning the same way.

    Parameters
    ----------
    starts : list of float
        Distance s (m) at which each element starts.
    elements : list of Element
        The elements in order along the line.

    Returns
    -------
    list of Curve
        In order along the line (`Curve` has an example).
    """
    out: list[Curve] = []
    run: list[tuple[float, Element, float]] = []
    for s0, e in zip(starts, elements, strict=True):
        k = e.curvature_start if abs(e.curvature_start) > abs(e.curvature_end) else e.curvature_end
        side = np.sign(k)
        if run and side != run[0][2]:
            out.append(_curve_from(run))
            run = []
        if side:  # straights and cant ramps on straight track (κ = 0) end a curve
            run.append((s0, e, side))
    if run:
        out.append(_curve_from(run))
    return out


def _curve_from(run: list[tuple[float, Element, float]]) -> Curve:
    """The curve of a run of (s0, element, side) turning the same way."""
    arcs = [(s0, e) for s0, e, _ in run if e.kind == "arc"]
    first_s, last_s, last_e = run[0][0], run[-1][0], run[-1][1]
    if arcs:
        bcc, ecc = arcs[0][0], arcs[-1][0] + arcs[-1][1].length
        radius = min(1.0 / abs(e.curvature_start) for _, e in arcs)
    else:
        bcc = ecc = first_s
        radius = min(1.0 / max(abs(e.curvature_start), abs(e.curvature_end)) for _, e, _ in run)
    cant = max(max(abs(e.cant_start), abs(e.cant_end)) for _, e, _ in run)
    return Curve(
        first_s,
        bcc,
        ecc,
        last_s + last_e.length,
        radius,
        "left" if run[0][2] > 0 else "right",
        cant,
    )
