"""Native line files (TOML, with CSV for long tables): read, validate, write.

The format carries the units of the field, converted here at the edge: kilometre posts in
km, radius in m, cant in mm, gradient in ‰, speed in km/h. See ``docs/track.md``::

    format = "railride-line/1"
    [line]
    name = "…"
    start_km = 206.300          # post at s = 0 (posts increase along s)
    end_km = 216.900            # curves form: end of the line (default: last ETC)
    rail_spacing_mm = 1500      # G, distance between rail contact points
    transition = "clothoid"     # curves form: "clothoid" or "bloss"
    speed_kmh = 115             # optional constant line speed

    [[element]]                 # elements form, in order along the line
    type = "arc"                # straight | arc | clothoid | bloss
    length_m = 371.0            # or end_km = 206.840 (optionally start_km to check)
    radius_m = 400.0            # arcs; transitions: radius_start_m / radius_end_m (inf)
    direction = "left"          # transitions: direction, or direction_start / _end
    cant_mm = 80                # raises the outer rail (negative: adverse); transitions:
                                # cant_start_mm / cant_end_mm. Omitted transition values
                                # come from the neighbouring elements.
    [[curve]]                   # curves form (Table 4 of seed 000), instead of elements
    id = "1"
    btc_km = 206.405            # begin of transition, then bcc_km, ecc_km, etc_km
    radius_m = 400.0
    cant_mm = 80
    direction = "left"
    [[gradient]]                # piecewise constant from a post on
    from_km = 206.300
    gradient_permille = 0.0
    [[speed]]
    from_km = 206.300
    speed_kmh = 115
    [tables]                    # any of element/curve/gradient/speed as CSV, same columns
    curve = "curves.csv"        # (path relative to this file)
"""

from __future__ import annotations

import math
import tomllib
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from importlib import resources
from itertools import pairwise
from pathlib import Path
from typing import Any

from railride.errors import InputError
from railride.limits import bound
from railride.track.geometry import SHAPES, TRANSITIONS, Element, Line, direction_sign
from railride.track.tables import read_rows

FORMAT = "railride-line/1"
_LINE_KEYS = {
    "name",
    "description",
    "start_km",
    "end_km",
    "rail_spacing_mm",
    "transition",
    "speed_kmh",
}
_ELEMENT_KEYS = {
    "straight": {"id", "type", "length_m", "start_km", "end_km"},
    "arc": {"id", "type", "length_m", "start_km", "end_km", "radius_m", "direction", "cant_mm"},
}
_TRANSITION_KEYS = {
    "id",
    "type",
    "length_m",
    "start_km",
    "end_km",
    "radius_start_m",
    "radius_end_m",
    "direction",
    "direction_start",
    "direction_end",
    "cant_start_mm",
    "cant_end_mm",
}
_CURVE_KEYS = {
    "id",
    "btc_km",
    "bcc_km",
    "ecc_km",
    "etc_km",
    "radius_m",
    "cant_mm",
    "direction",
    "transition",
}
_TABLES = ("element", "curve", "gradient", "speed")
_POST_TOL_KM = 1e-9
# Tighter than the tightest tramway curves (~15 m): not a track. [reconstructed: a bound,
# not a design value; what it catches is a radius given in km or a typo like 1e-9]
MIN_RADIUS_M = 10.0

Row = Mapping[str, Any]  # one TOML table or CSV row of the file


class _Reader:
    """Typed access to one table of the file, with errors naming source, element and key."""

    def __init__(self, source: str | None, where: str, table: Row, allowed: set[str]):
        self.source, self.where, self.t = source, where, table
        unknown = sorted(set(table) - allowed)
        if unknown:
            raise self.error(f"unknown key; expected one of {sorted(allowed)}", unknown[0])

    def error(self, message: str, key: str) -> InputError:
        """An InputError naming the source and ``where.key``."""
        return InputError(
            message, source=self.source, key=f"{self.where}.{key}" if self.where else key
        )

    def has(self, key: str) -> bool:
        """Whether ``key`` is given (an empty CSV cell is not)."""
        return key in self.t and self.t[key] != ""

    def num(
        self,
        key: str,
        default: float | None = None,
        *,
        positive: bool = False,
        allow_inf: bool = False,
    ) -> float:
        """``key`` as a number (``default`` if absent; required without one)."""
        if not self.has(key):
            if default is None:
                raise self.error("missing; expected a number", key)
            return default
        raw = self.t[key]
        try:
            value = float(raw)
        except (TypeError, ValueError):
            raise self.error(f"expected a number, got {raw!r}", key) from None
        if math.isnan(value) or (math.isinf(value) and not allow_inf):
            raise self.error(f"expected a finite number, got {raw!r}", key)
        if positive and not value > 0:
            raise self.error(f"must be > 0, got {raw!r}", key)
        if key.startswith("radius") and not abs(value) >= MIN_RADIUS_M:
            raise self.error(
                f"a radius of {value:g} m is no railway curve (at least "
                f"{MIN_RADIUS_M:g} m; a straight is radius inf)",
                key,
            )
        return value

    def text(
        self, key: str, default: str | None = None, choices: Sequence[str] | None = None
    ) -> str:
        """``key`` as text, one of ``choices`` if given (``default`` if absent)."""
        if not self.has(key):
            if default is None:
                raise self.error(
                    f"missing; expected one of {choices}" if choices else "missing", key
                )
            return default
        value = str(self.t[key])
        if choices and value not in choices:
            raise self.error(f"expected one of {choices}, got {value!r}", key)
        return value


def shipped_lines() -> list[str]:
    """Names of the lines shipped with railride (``railride/track/lines/*.toml``)."""
    return sorted(
        p.name[:-5]
        for p in resources.files("railride.track").joinpath("lines").iterdir()
        if p.name.endswith(".toml")
    )


def resolve_line(name_or_path: str) -> Line:
    """A shipped line by name, or a line file.

    Parameters
    ----------
    name_or_path : str
        A shipped line's name (`shipped_lines`), or a path to a native TOML line file or a
        railML file (``.xml``, ``.railml``, ``.railmlx``).

    Returns
    -------
    Line
        The line, SI inside (m, 1/m, m/m, m/s).

    Raises
    ------
    InputError
        No such file or shipped line, or a file `read_line` or
        `railride.track.railml.read_railml` refuses.

    Examples
    --------
    The shipped Jungang line, km 206.3 to 216.9 (seed 000, Table 4):

    >>> line = resolve_line("jungang")
    >>> line.start_km, line.length
    (206.3, 10600.0)
    """
    path = Path(name_or_path)
    if not path.exists() and name_or_path in shipped_lines():
        path = Path(
            str(resources.files("railride.track").joinpath("lines", f"{name_or_path}.toml"))
        )
    if not path.exists():
        raise InputError(
            f"no such line file, and not a shipped line {shipped_lines()}", source=name_or_path
        )
    if path.suffix.lower() in (".xml", ".railml", ".railmlx"):
        from railride.track.railml import read_railml

        return read_railml(path)
    return read_line(path)


def read_line(path: str | Path) -> Line:
    """Read and validate a native TOML line file.

    Parameters
    ----------
    path : str or Path
        The file (format ``railride-line/1``, module docstring); CSV tables it names are
        read relative to it.

    Returns
    -------
    Line
        The line, SI inside.

    Raises
    ------
    InputError
        The file cannot be read, is not UTF-8 or TOML, or `line_from_dict` refuses it.
    """
    path = Path(path)
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise InputError(f"cannot read line file: {exc.strerror}", source=str(path)) from None
    except UnicodeDecodeError as exc:
        raise InputError(
            f"not UTF-8 text (byte {exc.start}); expected a TOML line file", source=str(path)
        ) from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"not valid TOML: {exc}", source=str(path)) from None
    return line_from_dict(data, source=str(path), base=path.parent)


def line_from_dict(
    data: dict[str, Any], source: str | None = None, base: Path | None = None
) -> Line:
    """Build a Line from the parsed TOML tables.

    Parameters
    ----------
    data : dict
        The tables (module docstring: ``line``, ``element`` or ``curve``, ``gradient``,
        ``speed``, ``tables``), in the field's units (km, m, mm, ‰, km/h).
    source : str, optional
        What errors name.
    base : Path, optional
        Folder the CSV tables are read from (default: the working folder).

    Returns
    -------
    Line
        The line, SI inside.

    Raises
    ------
    InputError
        An unknown or missing key, a value out of range, posts out of order, overlapping
        or gapped elements, both or neither of elements and curves, a line too long.

    Examples
    --------
    A straight, then a clothoid into a 500 m right-hand curve (its start from the
    straight): the curvature halfway along is half of −1/500 m.

    >>> line = line_from_dict({"element": [{"type": "straight", "length_m": 100.0},
    ...     {"type": "clothoid", "length_m": 50.0, "radius_end_m": 500.0,
    ...      "direction": "right"}]})
    >>> line.length, round(float(line.evaluate([125.0]).curvature[0]), 12)
    (150.0, -0.001)
    """
    top = _Reader(source, "", data, {"format", "line", "tables", *_TABLES})
    if top.text("format", FORMAT) != FORMAT:
        raise top.error(f"expected {FORMAT!r}", "format")
    head = _Reader(source, "line", data.get("line", {}), _LINE_KEYS)
    tables = {name: list(data.get(name, [])) for name in _TABLES}
    for name, ref in _Reader(source, "tables", data.get("tables", {}), set(_TABLES)).t.items():
        csv_path = (base or Path(".")) / ref
        tables[name] += read_rows(csv_path)
    if tables["element"] and tables["curve"]:
        raise top.error("give either [[element]] or [[curve]] tables, not both", "curve")
    start_km = head.num("start_km", 0.0 if tables["element"] else None)
    spacing = head.num("rail_spacing_mm", 1500.0, positive=True) / 1e3
    if tables["curve"]:
        elements = _curves(source, tables["curve"], start_km, head, spacing)
    elif tables["element"]:
        elements = _elements(source, tables["element"], start_km)
    else:
        raise top.error("no [[element]] or [[curve]] tables", "element")
    gradients = [
        (1e3 * (r.num("from_km") - start_km), r.num("gradient_permille") / 1e3)
        for r in _rows(source, "gradient", tables["gradient"], {"from_km", "gradient_permille"})
    ]
    speeds = [
        (1e3 * (r.num("from_km") - start_km), r.num("speed_kmh", positive=True) / 3.6)
        for r in _rows(source, "speed", tables["speed"], {"from_km", "speed_kmh"})
    ]
    if head.has("speed_kmh"):
        if speeds:
            raise head.error("give a constant speed_kmh or [[speed]] tables, not both", "speed_kmh")
        speeds = [(0.0, head.num("speed_kmh", positive=True) / 3.6)]
    check_extent(elements, source)
    return Line(
        elements,
        start_km=start_km,
        gradients=gradients,
        speeds=speeds,
        rail_spacing=spacing,
        name=head.text("name", ""),
        source=source,
    )


def check_extent(elements: list[Element], source: str | None) -> None:
    """Refuse a line longer than the limit RAILRIDE_MAX_LINE_KM, naming its longest element.

    Parameters
    ----------
    elements : list of Element
        The line's elements.
    source : str or None
        What the error names.

    Raises
    ------
    InputError
        The line is longer than the limit.
    """
    total_km = sum(e.length for e in elements) / 1e3
    longest = max(elements, key=lambda e: e.length, default=None)
    where = f"{longest.name}.length_m" if longest is not None and longest.name else "line"
    bound(
        total_km,
        "RAILRIDE_MAX_LINE_KM",
        f"the line is so many km long (longest "
        f"element {longest.length / 1e3 if longest else 0:.3g} km)",
        source=source,
        key=where,
    )


def _rows(source: str | None, table: str, rows: list[Row], allowed: set[str]) -> list[_Reader]:
    return [_Reader(source, f"{table}[{n}]", row, allowed) for n, row in enumerate(rows, start=1)]


def _elements(source: str | None, rows: list[Row], start_km: float) -> list[Element]:
    """Elements form: position each element, then fill transition ends from neighbours."""
    specs: list[tuple[_Reader, str, float]] = []
    km = start_km
    for n, row in enumerate(rows, start=1):
        label = f"element {row['id']}" if row.get("id", "") != "" else f"element[{n}]"
        kind = str(row.get("type", ""))
        if kind not in SHAPES:
            raise InputError(
                f"expected one of {tuple(SHAPES)}, got {kind!r}", source=source, key=f"{label}.type"
            )
        r = _Reader(source, label, row, _ELEMENT_KEYS.get(kind, _TRANSITION_KEYS))
        if r.has("start_km"):
            given = r.num("start_km")
            if given < km - _POST_TOL_KM:
                raise r.error(
                    f"overlaps the previous element by {1e3 * (km - given):.3f} m (previous ends at km {km:.6f})",
                    "start_km",
                )
            if given > km + _POST_TOL_KM:
                raise r.error(
                    f"leaves a gap of {1e3 * (given - km):.3f} m after the previous element (ends at km {km:.6f})",
                    "start_km",
                )
        if r.has("length_m") == r.has("end_km"):
            raise r.error("give exactly one of length_m or end_km", "length_m")
        if r.has("end_km"):
            end = r.num("end_km")
            if not end > km + _POST_TOL_KM:
                raise r.error(
                    f"kilometre posts out of order: end_km {end} is not after km {km:.6f}", "end_km"
                )
            length = round(1e3 * (end - km), 9)
        else:
            length = r.num("length_m", positive=True)
        km += length / 1e3
        specs.append((r, kind, length))
    return _resolve(specs)


def _end(
    r: _Reader, radius_key: str, direction_key: str, cant_key: str
) -> tuple[float | None, float | None]:
    """(κ, D) of one end of an element, or None for values not given."""
    k: float | None = None
    d: float | None = None
    if r.has(radius_key):
        radius = r.num(radius_key, positive=True, allow_inf=True)
        sign = (
            direction_sign(r.text(direction_key), r.where, direction_key)
            if math.isfinite(radius)
            else 0.0
        )
        k = sign / radius
    if r.has(cant_key):
        d = r.num(cant_key) / 1e3
    return k, d


@dataclass(frozen=True)
class _Transition:
    """A transition as given: (κ, D) at each end, None where the neighbours supply it."""

    r: _Reader
    kind: str
    length: float
    k0: float | None
    d0: float | None
    k1: float | None
    d1: float | None


def _resolve(specs: list[tuple[_Reader, str, float]]) -> list[Element]:
    """The elements, transitions' missing ends from their neighbours: the one before as
    resolved, the one after as given."""
    given: list[Element | _Transition] = []
    for r, kind, length in specs:
        if kind == "straight":
            given.append(Element(kind, length, name=r.where))
        elif kind == "arc":
            sign = direction_sign(
                r.text("direction", choices=("left", "right")), r.where, "direction"
            )
            k = sign / r.num("radius_m", positive=True)
            d = sign * r.num("cant_mm", 0.0) / 1e3
            given.append(Element(kind, length, k, k, d, d, name=r.where))
        else:
            single = "direction" if r.has("direction") else None
            k0, d0 = _end(r, "radius_start_m", single or "direction_start", "cant_start_mm")
            k1, d1 = _end(r, "radius_end_m", single or "direction_end", "cant_end_mm")
            given.append(_Transition(r, kind, length, k0, d0, k1, d1))
    elements: list[Element] = []
    for n, item in enumerate(given):
        if isinstance(item, Element):
            elements.append(item)
            continue
        before = elements[-1] if elements else None
        prev = (before.curvature_end, before.cant_end) if before else (0.0, 0.0)
        after = given[n + 1] if n + 1 < len(given) else None
        nxt: tuple[float | None, float | None] = (
            (after.curvature_start, after.cant_start)
            if isinstance(after, Element)
            else (after.k0, after.d0)
            if after is not None
            else (0.0, 0.0)
        )
        k0 = prev[0] if item.k0 is None else item.k0
        k1 = nxt[0] if item.k1 is None else item.k1
        if k1 is None:
            raise item.r.error(
                "two transitions in a row need explicit radius_start_m/radius_end_m",
                "radius_start_m",
            )
        d0 = _signed_cant(item.r, item.d0, prev[1], k0, k1)
        d1 = _signed_cant(item.r, item.d1, nxt[1], k1, k0)
        elements.append(Element(item.kind, item.length, k0, k1, d0, d1, name=item.r.where))
    return elements


def _signed_cant(
    r: _Reader,
    given_mm_as_m: float | None,
    neighbour: float | None,
    k_here: float,
    k_other: float,
) -> float:
    """A transition end's cant: from the neighbour if not given, else signed by the direction
    at this end (or at the other end where this end is straight)."""
    if given_mm_as_m is None:
        if neighbour is None:
            raise r.error(
                "two transitions in a row need explicit cant_start_mm/cant_end_mm", "cant_start_mm"
            )
        return neighbour
    sign = math.copysign(1.0, k_here) if k_here else math.copysign(1.0, k_other) if k_other else 1.0
    return sign * given_mm_as_m


def _curves(
    source: str | None, rows: list[Row], start_km: float, head: _Reader, spacing: float
) -> list[Element]:
    """Curves form: straight – transition – arc – transition – straight … from the posts."""
    shape = head.text("transition", "clothoid", choices=TRANSITIONS)
    elements: list[Element] = []
    km = start_km
    for n, row in enumerate(rows, start=1):
        label = f"curve {row['id']}" if row.get("id", "") != "" else f"curve[{n}]"
        r = _Reader(source, label, row, _CURVE_KEYS)
        posts = [r.num(k) for k in ("btc_km", "bcc_km", "ecc_km", "etc_km")]
        names = ("btc_km", "bcc_km", "ecc_km", "etc_km")
        for (a, name_a), (b, name_b) in pairwise(zip(posts, names, strict=True)):
            if b < a - _POST_TOL_KM:
                raise r.error(
                    f"kilometre posts out of order: {name_b} {b} is before {name_a} {a}", name_b
                )
        if posts[0] < km - _POST_TOL_KM:
            what = "the line start" if not elements else "the previous curve's ETC"
            raise r.error(f"overlaps {what} at km {km:.6f}", "btc_km")
        sign = direction_sign(r.text("direction", choices=("left", "right")), label, "direction")
        k = sign / r.num("radius_m", positive=True)
        d = sign * r.num("cant_mm", 0.0) / 1e3
        kind = r.text("transition", shape, choices=TRANSITIONS)
        lengths = [round(1e3 * (b - a), 9) for a, b in pairwise([km, *posts])]
        pieces = [
            ("straight", 0.0, 0.0, 0.0, 0.0, f"{label} approach"),
            (kind, 0.0, k, 0.0, d, f"{label} entry transition"),
            ("arc", k, k, d, d, f"{label} arc"),
            (kind, k, 0.0, d, 0.0, f"{label} exit transition"),
        ]
        for length, (typ, k0, k1, d0, d1, name) in zip(lengths, pieces, strict=True):
            if length > 1e-6:
                elements.append(Element(typ, length, k0, k1, d0, d1, name=name))
            elif typ in TRANSITIONS:
                raise r.error(
                    "zero-length transition: curvature and cant would jump",
                    "bcc_km" if k1 else "etc_km",
                )
        km = posts[-1]
    end_km = head.num("end_km", km)
    if end_km < km - _POST_TOL_KM:
        raise head.error(
            f"kilometre posts out of order: end_km {end_km} is before the last ETC {km}", "end_km"
        )
    if end_km > km + _POST_TOL_KM:
        elements.append(Element("straight", round(1e3 * (end_km - km), 9), name="final straight"))
    return elements


def _fmt(x: float) -> str:
    """A number as TOML writes it (inf for infinity)."""
    return "inf" if math.isinf(x) else repr(float(x))


def dump_line(line: Line) -> str:
    """The line as native TOML (elements form, explicit values, lengths in m).

    Parameters
    ----------
    line : Line
        The line to write.

    Returns
    -------
    str
        The file's text; `line_from_dict` of its TOML gives the same line back.

    Examples
    --------
    >>> line = line_from_dict({"element": [{"type": "straight", "length_m": 100.0}]})
    >>> line_from_dict(tomllib.loads(dump_line(line))).length
    100.0
    """
    out = [
        f'format = "{FORMAT}"',
        "",
        "[line]",
        f"name = {line.name!r}".replace("'", '"'),
        f"start_km = {_fmt(line.start_km)}",
        f"rail_spacing_mm = {_fmt(line.rail_spacing * 1e3)}",
    ]
    for e in line.elements:
        out += ["", "[[element]]", f'type = "{e.kind}"', f"length_m = {_fmt(e.length)}"]
        if e.kind == "arc":
            side = "left" if e.curvature_start > 0 else "right"
            sign = 1.0 if e.curvature_start > 0 else -1.0
            out += [
                f"radius_m = {_fmt(1 / abs(e.curvature_start))}",
                f'direction = "{side}"',
                f"cant_mm = {_fmt(sign * e.cant_start * 1e3 + 0.0)}",
            ]
        elif e.kind in TRANSITIONS:
            for end, k, d, other in (
                ("start", e.curvature_start, e.cant_start, e.curvature_end),
                ("end", e.curvature_end, e.cant_end, e.curvature_start),
            ):
                out.append(f"radius_{end}_m = {_fmt(1 / abs(k) if k else math.inf)}")
                if k:
                    out.append(f'direction_{end} = "{"left" if k > 0 else "right"}"')
                sign = math.copysign(1.0, k) if k else math.copysign(1.0, other) if other else 1.0
                out.append(f"cant_{end}_mm = {_fmt(sign * d * 1e3 + 0.0)}")
    for table, rows, scale, key in (
        ("gradient", line.gradients, 1e3, "gradient_permille"),
        ("speed", line.speeds, 3.6, "speed_kmh"),
    ):
        for s, value in rows:
            out += [
                "",
                f"[[{table}]]",
                f"from_km = {_fmt(line.start_km + s / 1e3)}",
                f"{key} = {_fmt(value * scale)}",
            ]
    return "\n".join(out) + "\n"


def write_line(line: Line, path: str | Path) -> None:
    """Write ``line`` to ``path`` as native TOML (`dump_line`).

    Parameters
    ----------
    line : Line
        The line to write.
    path : str or Path
        The file written (UTF-8).
    """
    Path(path).write_text(dump_line(line), encoding="utf-8")
