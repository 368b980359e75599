"""railML import and export of the horizontal alignment, cant and gradient of one track.

railML 2.x (railML 2 wiki ``IS:radiusChange``, schema 2.3 ``aRadiusChange``):
``<radiusChange pos radius superelevation geometryElementDescription/>``, radius in m,
superelevation in mm, valid from this point to the next radiusChange; a
``geometryElementDescription`` naming a transition (clothoid, curveBloss, …) makes the
section up to the next radiusChange a transition between the two points' values.
``<gradientChange pos slope/>`` with slope in ‰ holds to the next gradientChange. Positions
``pos`` are in m from ``trackBegin``; ``trackBegin/@absPos`` (m) gives the kilometre post.
Radius 0 is straight. The radius sign is read as in railML 3, negative = left (this
convention is **unverified** for railML 2; railML 2 superelevation is taken unsigned and
given the direction of the curve it serves).

railML 3 (railML 3 wiki ``IS:horizontalCurve``): ``<horizontalCurve curveType radius length>``
in document order, radius in m, **negative = left, positive = right, 0 = straight**, length
in m; curveType arc, straight, clothoide or curveBloss (other types are refused).
Transitions connect the curvature of their neighbours. ``<gradientCurve gradient length>``
(‰, m) gives a piecewise constant gradient. Cant is not read from railML 3 (how railML 3
stores it is not covered by the sources used here): an imported railML 3 line has no cant.

Elements are found by name anywhere in the document (any namespace); only the first
track of a railML 2 file is read.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

from railride.errors import InputError
from railride.track.geometry import Element, Line
from railride.track.linefile import check_extent
from railride.track.lineforms import MIN_RADIUS_M

_TRANSITION_NAMES = {
    "clothoid": "clothoid",
    "clothoide": "clothoid",
    "transition": "clothoid",
    "bloss": "bloss",
    "curvebloss": "bloss",
}
NS2 = "http://www.railml.org/schemas/2013"
NS3 = "https://www.railml.org/schemas/3.2"


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _find_all(root: ET.Element, name: str) -> list[ET.Element]:
    return [e for e in root.iter() if _local(e.tag) == name]


def _attr(source: str, el: ET.Element, key: str, where: str, default: float | None = None) -> float:
    """Attribute ``key`` of ``el`` as a finite number (a radius: 0 or a railway curve's);
    ``default`` when it is absent, or an `InputError` naming ``where`` without a default."""
    raw = el.get(key)
    if raw is None:
        if default is None:
            raise InputError(f"missing attribute {key!r}", source=source, key=f"{where}.{key}")
        return default
    try:
        value = float(raw)
    except ValueError:
        raise InputError(
            f"expected a number, got {raw!r}", source=source, key=f"{where}.{key}"
        ) from None
    if not math.isfinite(value):
        raise InputError(
            f"expected a finite number, got {raw!r}", source=source, key=f"{where}.{key}"
        )
    if key == "radius" and value != 0 and not abs(value) >= MIN_RADIUS_M:
        raise InputError(
            f"a radius of {value:g} m is no railway curve (at least {MIN_RADIUS_M:g} m; "
            "0 is straight)",
            source=source,
            key=f"{where}.{key}",
        )
    return value


def _curvature(radius: float) -> float:
    """railML signed radius (negative left, 0 straight) → κ (> 0 left)."""
    return 0.0 if radius == 0 else -1.0 / radius


def _signed(cant: float, k: float, k_other: float) -> float:
    """Unsigned railML superelevation → signed cant: the direction of the curve it serves
    (this point's curvature, else the other end's of a transition)."""
    return math.copysign(cant, k or k_other or 1.0)


def read_railml(path: str | Path) -> Line:
    """Read a railML 2.x or 3.x file into a :class:`Line`.

    Parameters
    ----------
    path : str or Path
        The railML file: version 2 radiusChanges (with superelevation and gradientChanges)
        or version 3 horizontalCurves (with gradientCurves).

    Returns
    -------
    Line
        Its alignment: curvature (1/m, > 0 left), cant (m), gradients (m/m).

    Raises
    ------
    InputError
        The file cannot be read or parsed, an attribute is missing or not a number, a
        radius is no railway curve, positions are out of order, or the line is too long.
    """
    path = Path(path)
    source = str(path)
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as exc:
        raise InputError(f"cannot read railML: {exc}", source=source) from None
    line = _read3(root, source) if _find_all(root, "horizontalCurve") else None
    if line is not None:
        check_extent(line.elements, source)
        return line
    tracks = [t for t in _find_all(root, "track") if _find_all(t, "radiusChange")]
    if not tracks:
        raise InputError(
            "no radiusChange (railML 2) or horizontalCurve (railML 3) elements", source=source
        )
    line = _read2(tracks[0], source)
    check_extent(line.elements, source)
    return line


def _read2(track: ET.Element, source: str) -> Line:
    begin = next(iter(_find_all(track, "trackBegin")), None)
    end = next(iter(_find_all(track, "trackEnd")), None)
    start_km = _attr(source, begin, "absPos", "trackBegin", 0.0) / 1e3 if begin is not None else 0.0
    points: list[tuple[float, float, float, str | None, str]] = []
    for n, rc in enumerate(_find_all(track, "radiusChange"), start=1):
        where = f"radiusChange {rc.get('id') or n}"
        pos = _attr(source, rc, "pos", where)
        if points and pos < points[-1][0]:
            raise InputError(
                f"positions out of order: {pos} m is before {points[-1][0]} m",
                source=source,
                key=f"{where}.pos",
            )
        k = _curvature(_attr(source, rc, "radius", where))
        cant = abs(_attr(source, rc, "superelevation", where, 0.0)) / 1e3
        desc = (rc.get("geometryElementDescription") or "").lower()
        points.append((pos, k, cant, _TRANSITION_NAMES.get(desc), where))
    length = _attr(source, end, "pos", "trackEnd") if end is not None else points[-1][0]
    if length < points[-1][0]:
        raise InputError(
            f"trackEnd at {length} m is before the last radiusChange",
            source=source,
            key="trackEnd.pos",
        )
    if points[0][0] > 0:
        points.insert(0, (0.0, 0.0, 0.0, None, "trackBegin"))
    elements = []
    for (p0, k0, c0, kind, where), (p1, k1, c1, _, _) in zip(
        points, points[1:] + [(length, None, None, None, None)], strict=True
    ):
        if p1 - p0 <= 1e-9:
            continue
        if kind and k1 is not None and c1 is not None:  # c1 is None only past the end
            elements.append(
                Element(kind, p1 - p0, k0, k1, _signed(c0, k0, k1), _signed(c1, k1, k0), name=where)
            )
        else:
            d = _signed(c0, k0, 0.0)
            elements.append(Element("arc" if k0 else "straight", p1 - p0, k0, k0, d, d, name=where))
    gradients = [
        (
            _attr(source, g, "pos", f"gradientChange {g.get('id') or n}"),
            _attr(source, g, "slope", f"gradientChange {g.get('id') or n}") / 1e3,
        )
        for n, g in enumerate(_find_all(track, "gradientChange"), start=1)
    ]
    return Line(
        elements,
        start_km=start_km,
        gradients=gradients,
        name=track.get("name") or track.get("id") or "",
        source=source,
    )


@dataclass
class _Spec:
    """A railML 3 horizontal curve as read: a transition's curvatures (None) come from its
    neighbours."""

    kind: str
    length: float
    k0: float | None
    k1: float | None
    where: str


def _read3(root: ET.Element, source: str) -> Line:
    specs = []
    for n, hc in enumerate(_find_all(root, "horizontalCurve"), start=1):
        where = f"horizontalCurve {hc.get('id') or n}"
        ctype = (hc.get("curveType") or "").lower()
        length = _attr(source, hc, "length", where)
        if not length > 0:
            raise InputError(
                f"length must be > 0 m, got {length}", source=source, key=f"{where}.length"
            )
        if ctype in ("arc", "straight"):
            k = _curvature(_attr(source, hc, "radius", where, 0.0)) if ctype == "arc" else 0.0
            if ctype == "arc" and k == 0:
                raise InputError(
                    "an arc needs a radius other than 0", source=source, key=f"{where}.radius"
                )
            specs.append(_Spec("arc" if k else "straight", length, k, k, where))
        elif ctype in _TRANSITION_NAMES:
            specs.append(_Spec(_TRANSITION_NAMES[ctype], length, None, None, where))
        else:
            raise InputError(
                f"unsupported curveType {hc.get('curveType')!r}; expected arc, straight, clothoide "
                "or curveBloss",
                source=source,
                key=f"{where}.curveType",
            )
    elements: list[Element] = []
    k1 = 0.0
    for i, spec in enumerate(specs):  # a transition runs from the curvature before to the next
        k0 = spec.k0 if spec.k0 is not None else k1
        following = specs[i + 1].k0 if i + 1 < len(specs) else None
        k1 = spec.k1 if spec.k1 is not None else (following if following is not None else 0.0)
        elements.append(Element(spec.kind, spec.length, k0, k1, name=spec.where))
    gradients, s = [], 0.0
    for n, gc in enumerate(_find_all(root, "gradientCurve"), start=1):
        where = f"gradientCurve {gc.get('id') or n}"
        gradients.append((s, _attr(source, gc, "gradient", where, 0.0) / 1e3))
        s += _attr(source, gc, "length", where)
    return Line(elements, gradients=gradients, name="railML 3 import", source=source)


def _radius(k: float) -> float:
    return 0.0 if k == 0 else -1.0 / k


def _write(root: ET.Element, path: str | Path) -> None:
    ET.indent(root)
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


def write_railml2(line: Line, path: str | Path) -> None:
    """Write the line as one railML 2.3 track: radiusChanges at every element start (and the
    end), superelevation unsigned in mm, gradientChanges.

    Parameters
    ----------
    line : Line
        The alignment to write.
    path : str or Path
        The file written (UTF-8, with an XML declaration).
    """
    ET.register_namespace("", NS2)

    def q(name: str) -> str:
        return f"{{{NS2}}}{name}"

    root = ET.Element(q("railml"), version="2.3")
    tracks = ET.SubElement(ET.SubElement(root, q("infrastructure")), q("tracks"))
    track = ET.SubElement(tracks, q("track"), id="tr1", name=line.name)
    topo = ET.SubElement(track, q("trackTopology"))
    ET.SubElement(topo, q("trackBegin"), id="tb1", pos="0", absPos=repr(line.start_km * 1e3))
    ET.SubElement(topo, q("trackEnd"), id="te1", pos=repr(line.length))
    te = ET.SubElement(track, q("trackElements"))
    rcs = ET.SubElement(te, q("radiusChanges"))
    names = {"clothoid": "clothoid", "bloss": "curveBloss"}
    for n, (s0, e) in enumerate(zip(line.element_starts, line.elements, strict=True), start=1):
        attrs = {
            "id": f"rc{n}",
            "pos": repr(s0),
            "radius": repr(_radius(e.curvature_start)),
            "superelevation": repr(abs(e.cant_start) * 1e3),
        }
        if e.kind in names:
            attrs["geometryElementDescription"] = names[e.kind]
        ET.SubElement(rcs, q("radiusChange"), attrs)
    last = line.elements[-1]
    ET.SubElement(
        rcs,
        q("radiusChange"),
        id=f"rc{len(line.elements) + 1}",
        pos=repr(line.length),
        radius=repr(_radius(last.curvature_end)),
        superelevation=repr(abs(last.cant_end) * 1e3),
    )
    gcs = ET.SubElement(te, q("gradientChanges"))
    for n, (s0, grad) in enumerate(line.gradients, start=1):
        ET.SubElement(gcs, q("gradientChange"), id=f"gc{n}", pos=repr(s0), slope=repr(grad * 1e3))
    _write(root, path)


def write_railml3(line: Line, path: str | Path) -> None:
    """Write the line's horizontal curves and gradient curves as railML 3.2 (no cant).

    Parameters
    ----------
    line : Line
        The alignment to write; a transition is written with the larger of its end
        curvatures as its radius.
    path : str or Path
        The file written (UTF-8, with an XML declaration).
    """
    ET.register_namespace("", NS3)

    def q(name: str) -> str:
        return f"{{{NS3}}}{name}"

    root = ET.Element(q("railML"), version="3.2")
    geometry = ET.SubElement(ET.SubElement(root, q("infrastructure")), q("geometry"))
    hcs = ET.SubElement(geometry, q("horizontalCurves"))
    names = {"straight": "straight", "arc": "arc", "clothoid": "clothoide", "bloss": "curveBloss"}
    for n, e in enumerate(line.elements, start=1):
        k = e.curvature_start if abs(e.curvature_start) > abs(e.curvature_end) else e.curvature_end
        ET.SubElement(
            hcs,
            q("horizontalCurve"),
            id=f"hc{n}",
            curveType=names[e.kind],
            radius=repr(_radius(k)),
            length=repr(e.length),
        )
    gcs = ET.SubElement(geometry, q("gradientCurves"))
    steps = line.gradients or [(0.0, 0.0)]
    bounds = [s for s, _ in steps[1:]] + [line.length]
    for n, ((s0, grad), s1) in enumerate(zip(steps, bounds, strict=True), start=1):
        ET.SubElement(
            gcs,
            q("gradientCurve"),
            id=f"gc{n}",
            curveType="straight",
            gradient=repr(grad * 1e3),
            length=repr(s1 - max(s0, 0.0)),
        )
    _write(root, path)
