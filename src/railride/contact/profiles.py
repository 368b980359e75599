"""Wheel and rail profiles: the shipped S1002 and 60E1, measured or worn profiles from files.

A profile is one curve z(s) in metres over a strictly increasing lateral coordinate s,
positive towards the field side (away from the track centre), origin at the taping line
(wheel) or the rail's axis (rail):

- rail: z = head height, up;
- wheel: z = radius increase over the taping-line radius (so the flange is large z, at s < 0).

Files use the field's conventions, converted here: two-column text/CSV or SIMPACK
``.prw``/``.prr``, lengths in mm, z positive downwards (towards the rail, for a wheel: larger
radius). Rails are read with y positive towards the field side; wheels are turned so that
their flange lies towards the track centre.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from railride.errors import InputError
from railride.jit import njit

SHIPPED = {
    "s1002": ("wheel", "s1002.toml"),
    "60e1": ("rail", "60e1.toml"),
    "uic60": ("rail", "60e1.toml"),
}


@dataclass(frozen=True)
class Profile:
    """One wheel or rail profile: s (m, increasing, + towards the field side), z (m), see module doc.

    Attributes
    ----------
    name : str
        The profile's name.
    kind : {"wheel", "rail"}
        Which it is.
    s : ndarray, shape (n,)
        Lateral coordinate (m), strictly increasing, + towards the field side.
    z : ndarray, shape (n,)
        Rail: head height, up (m); wheel: radius increase over the taping-line radius (m).
    source : str
        Where it was read from (a shipped name or a file).
    """

    name: str
    kind: str
    s: np.ndarray
    z: np.ndarray
    source: str

    def at(self, s: npt.ArrayLike) -> np.ndarray:
        """The profile's height, linear between its points.

        Parameters
        ----------
        s : array_like
            Lateral positions (m, + towards the field side).

        Returns
        -------
        ndarray
            z (m) at ``s``, its shape; NaN outside the profile.

        Examples
        --------
        >>> p = Profile("wedge", "rail", np.array([0.0, 0.01]), np.array([0.0, 0.001]), "")
        >>> p.at([0.005, 0.02]).tolist()
        [0.0005, nan]
        """
        return np.interp(np.asarray(s, dtype=float), self.s, self.z, left=np.nan, right=np.nan)

    def resampled(self, ds: float = 5e-5) -> tuple[float, float, np.ndarray]:
        """The profile on a uniform grid from its first point: what the contact kernels read.

        Parameters
        ----------
        ds : float, default 5e-5
            Grid spacing (m).

        Returns
        -------
        s0 : float
            The first point's s (m).
        ds : float
            The spacing (m).
        z : ndarray, shape (n,)
            z (m) at s0 + i·ds, up to the last point.
        """
        n = int(np.floor((self.s[-1] - self.s[0]) / ds)) + 1
        return float(self.s[0]), ds, np.interp(self.s[0] + ds * np.arange(n), self.s, self.z)

    def inclined(self, ratio: float) -> Profile:
        """The rail turned towards the track centre by 1:``ratio``.

        Parameters
        ----------
        ratio : float
            The inclination's 1:ratio (20 or 40 in practice); 0: unchanged.

        Returns
        -------
        Profile
            The inclined rail as a wheel sees it from above (a flank turned under the head
            becomes a wall).

        Raises
        ------
        ValueError
            The profile is a wheel's.
        InputError
            The inclined profile is not single-valued.
        """
        if self.kind != "rail":
            raise ValueError("only a rail is inclined")
        if not ratio:
            return self
        beta = np.arctan(1.0 / ratio)
        c, sn = np.cos(beta), np.sin(beta)
        s, z = _visible_from_above(self.s * c - self.z * sn, self.s * sn + self.z * c)
        check_points(s, z, f"{self.name} inclined 1:{ratio:g}")
        return Profile(f"{self.name} 1:{ratio:g}", "rail", s, z, self.source)


def _visible_from_above(s: np.ndarray, z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rail as a wheel sees it: a flank turned vertical or under the head (60E1's 1:20 flank
    at 1:20 inclination) becomes a wall below its upper edge, s nudged by 1 nm to stay increasing."""
    top = int(np.argmax(z))
    s = s.copy()
    s[: top + 1] = np.minimum.accumulate(s[: top + 1][::-1])[::-1]
    s[top:] = np.maximum.accumulate(s[top:])
    for i in range(top - 1, -1, -1):
        s[i] = min(s[i], s[i + 1] - 1e-9)
    for i in range(top + 1, s.size):
        s[i] = max(s[i], s[i - 1] + 1e-9)
    return s, z


def load(spec: str, kind: str) -> Profile:
    """A shipped profile by name, or a profile file.

    Parameters
    ----------
    spec : str
        ``s1002`` (wheel), ``60e1`` or ``uic60`` (rail), or a path to a SIMPACK .prw/.prr
        or a two-column text/CSV file (mm).
    kind : {"wheel", "rail"}
        What the profile must be.

    Returns
    -------
    Profile
        s, z in m, in this module's conventions.

    Raises
    ------
    InputError
        A shipped profile of the other kind, no such file, or a file `read` refuses.

    Examples
    --------
    >>> p = load("s1002", "wheel")
    >>> p.kind, round(float(p.at(0.0)) * 1e3, 6)  # z = 0 at the taping line
    ('wheel', 0.0)
    """
    key = spec.lower()
    if key in SHIPPED:
        shipped_kind, filename = SHIPPED[key]
        if shipped_kind != kind:
            raise InputError(
                f"'{spec}' is a {shipped_kind} profile, expected a {kind}", key=kind.upper()
            )
        data = tomllib.loads(
            resources.files("railride.contact").joinpath("data", filename).read_text()
        )
        return _s1002(data) if kind == "wheel" else _rail_60e1(data)
    path = Path(spec)
    if not path.is_file():
        raise InputError(
            f"no such file, and not a shipped {kind} profile ({', '.join(k for k, v in SHIPPED.items() if v[0] == kind)})",
            source=spec,
        )
    return read(path, kind)


def read(path: Path, kind: str) -> Profile:
    """A measured or worn profile from a file.

    Parameters
    ----------
    path : Path
        A SIMPACK .prw/.prr or a two-column text/CSV file (y, z in mm, z down).
    kind : {"wheel", "rail"}
        How to turn it: a rail's z up, a wheel's flange towards the track centre.

    Returns
    -------
    Profile
        s, z in m, in this module's conventions.

    Raises
    ------
    InputError
        Fewer than 10 points, a span that is not mm of a wheel or rail, a non-number, a
        profile that crosses itself or is not single-valued in y.
    """
    text = path.read_text(errors="replace")
    if path.suffix.lower() in (".prw", ".prr"):
        y, z, mirror = _simpack_points(text, str(path))
    else:
        (y, z), mirror = _text_points(text, str(path)), False
    if y.size < 10:
        raise InputError(f"{y.size} profile points, expected at least 10", source=str(path))
    span = np.ptp(y)
    if span < 1.0:
        raise InputError(
            f"lateral span {span:g}: values look like metres, expected mm", source=str(path)
        )
    if span > 400.0:
        raise InputError(
            f"lateral span {span:g} mm is larger than any wheel or rail head (expected mm)",
            source=str(path),
        )
    s, z = (-y if mirror else y) * 1e-3, z * 1e-3
    first_crossing = _self_intersection(s, z)
    if first_crossing >= 0:
        raise InputError(
            f"the profile crosses itself at segment {first_crossing + 1} "
            f"(y = {y[first_crossing]:g} mm)",
            source=str(path),
        )
    if kind == "rail":
        z = -z  # files: z down; here: head height up
    elif s[np.argmax(z)] > 0.5 * (s[0] + s[-1]):
        s = -s  # flange towards the track centre (s < 0)
    if s[0] > s[-1]:
        s, z = s[::-1], z[::-1]
    check_points(s, z, str(path))
    return Profile(path.stem, kind, s, z, f"file {path}")


def check_points(s: np.ndarray, z: np.ndarray, source: str) -> None:
    """Refuse a profile that is not single-valued over s (a wheel or rail must be, for contact).

    Parameters
    ----------
    s, z : ndarray, shape (n,)
        The points (m).
    source : str
        What the error names.

    Raises
    ------
    InputError
        A non-finite value, or s not strictly increasing (the point named in mm).
    """
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(z))):
        raise InputError("profile has non-finite values", source=source)
    bad = np.flatnonzero(np.diff(s) <= 0)
    if bad.size:
        k = int(bad[0]) + 1
        raise InputError(
            f"not monotone in y at point {k + 1} (y = {s[k] * 1e3:g} mm after {s[k - 1] * 1e3:g} mm): "
            "a contact profile must have one z for each y",
            source=source,
        )


@njit(cache=True)
def _self_intersection(x: np.ndarray, y: np.ndarray) -> int:
    """Index of the first polyline segment that crosses a later non-adjacent one, or -1."""
    n = x.size - 1
    for i in range(n):
        ax, ay, bx, by = x[i], y[i], x[i + 1], y[i + 1]
        for j in range(i + 2, n):
            cx, cy, dx, dy = x[j], y[j], x[j + 1], y[j + 1]
            d1 = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax)
            d2 = (bx - ax) * (dy - ay) - (by - ay) * (dx - ax)
            d3 = (dx - cx) * (ay - cy) - (dy - cy) * (ax - cx)
            d4 = (dx - cx) * (by - cy) - (dy - cy) * (bx - cx)
            if d1 * d2 < 0.0 and d3 * d4 < 0.0:
                return i
    return -1


def _simpack_points(text: str, source: str) -> tuple[np.ndarray, np.ndarray, bool]:
    """(y, z, mirrored) in the file's length unit converted to mm, from a SIMPACK profile file."""
    factor, mirror, inside = 1000.0, False, False
    rows: list[list[float]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("!", 1)[0].strip()
        if line.startswith("units.len.f"):
            factor = float(line.split("=")[1])
        elif line.startswith("mirror.y"):
            mirror = line.split("=")[1].strip() == "1"
        elif line == "point.begin":
            inside = True
        elif line == "point.end":
            inside = False
        elif inside and line:
            rows.append(_numbers(line, source, number)[:2])
    if not rows:
        raise InputError(
            "no points between point.begin and point.end (expected a SIMPACK profile)",
            source=source,
        )
    pts = np.array(rows) * (1000.0 / factor)
    return pts[:, 0], pts[:, 1], mirror


def _text_points(text: str, source: str) -> tuple[np.ndarray, np.ndarray]:
    rows: list[list[float]] = []
    for number, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line or line.startswith("!"):
            continue
        if not rows and not re.match(r"^[-+.\d]", line):
            continue  # one header line
        rows.append(_numbers(line, source, number)[:2])
    if not rows:
        raise InputError("no profile points (expected two columns y, z in mm)", source=source)
    pts = np.array(rows)
    return pts[:, 0], pts[:, 1]


def _numbers(line: str, source: str, number: int) -> list[float]:
    parts = [p for p in re.split(r"[,;\s]+", line) if p]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        raise InputError(
            f"line {number}: '{line}' is not numbers (expected y, z in mm)", source=source
        ) from None
    if len(values) < 2:
        raise InputError(f"line {number}: one column, expected two (y, z in mm)", source=source)
    return values


def _s1002(data: dict[str, Any]) -> Profile:
    """Evaluate the piecewise S1002 definition on a 0.05 mm grid."""
    S = np.linspace(data["section"][-1]["from_mm"], data["section"][0]["to_mm"], 2601)
    F = np.full_like(S, np.nan)
    for sec in data["section"]:
        inside = (S >= sec["from_mm"]) & (S <= sec["to_mm"])
        x = S[inside]
        if "poly" in sec:
            F[inside] = np.polynomial.polynomial.polyval(x, sec["poly"])
        else:
            a = sec["arc"]
            F[inside] = a["offset"] + a["sign"] * np.sqrt(
                np.maximum(a["radius"] ** 2 - (x + a["centre"]) ** 2, 0.0)
            )
    return Profile(data["name"], "wheel", S * 1e-3, F * 1e-3, data["source"])


def _rail_60e1(data: dict[str, Any]) -> Profile:
    """Three tangent arcs from the crown outwards, then the flank; mirrored about the axis."""
    (r1, r2, r3), (x1, x2, x3) = data["radii_mm"], data["breakpoints_mm"]
    f1 = np.arcsin(x1 / r1)
    c2 = np.array(
        [(r1 - r2) * np.sin(f1), r1 - (r1 - r2) * np.cos(f1)]
    )  # centre, depth positive down
    f2 = np.arcsin((x2 - c2[0]) / r2)
    c3 = c2 + (r2 - r3) * np.array([np.sin(f2), -np.cos(f2)])
    f3 = np.arcsin((x3 - c3[0]) / r3)
    parts = []
    for centre, r, a0, a1 in (
        (np.array([0.0, r1]), r1, 0.0, f1),
        (c2, r2, f1, f2),
        (c3, r3, f2, f3),
    ):
        a = np.linspace(a0, a1, max(8, int((a1 - a0) * r / 0.02)), endpoint=False)
        parts.append(np.column_stack([centre[0] + r * np.sin(a), centre[1] - r * np.cos(a)]))
    start = c3 + r3 * np.array([np.sin(f3), -np.cos(f3)])
    depth = np.linspace(0.0, data["flank_depth_mm"] - start[1], 200)
    parts.append(np.column_stack([start[0] + depth * data["flank_slope"], start[1] + depth]))
    half = np.vstack(parts)
    x = np.concatenate([-half[:0:-1, 0], half[:, 0]])
    d = np.concatenate([half[:0:-1, 1], half[:, 1]])
    s, z = x * 1e-3, -d * 1e-3
    check_points(s, z, data["name"])
    return Profile(data["name"], "rail", s, z, data["source"])
