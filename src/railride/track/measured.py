"""Measured irregularities: the four two-rail components read from a CSV file
(docs/track.md), values held at the ends outside the measured range. Reached from
`railride.track.irregularities` too.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from railride.errors import InputError
from railride.track.sampled import _Table, _TwoRail
from railride.track.spectra import COMPONENTS
from railride.track.tables import numeric_columns, read_rows


class MeasuredProfile(_TwoRail):
    """Irregularities measured along s, read from CSV by :meth:`from_csv`.

    Parameters
    ----------
    tables : dict of str to _Table
        Component name (`railride.track.spectra.COMPONENTS`) → its table of values (m) and
        slopes (m/m) at the measured positions; the components not given are zero.
    spacing : float
        The largest spacing of the measured positions (m).
    source : str or None, optional
        The file read, for messages; None: not from a file.
    """

    extent = None  # held at the end values beyond the samples

    def __init__(self, tables: dict[str, _Table], spacing: float, source: str | None = None):
        self.tables, self.source, self._spacing = tables, source, spacing

    @property
    def shortest_wavelength(self) -> float:
        """Twice the largest sample spacing (m): the shortest wavelength the samples resolve."""
        return 2.0 * self._spacing

    @classmethod
    def from_csv(cls, path: str | Path) -> MeasuredProfile:
        """Read measured irregularities from a CSV file. Values are held at the ends
        outside the measured range.

        Parameters
        ----------
        path : str or Path
            A CSV with a position column ``s_m`` (m) or ``km`` (km, from the first row)
            and irregularities in mm: per rail (``z_left_mm``, ``z_right_mm``,
            ``y_left_mm``, ``y_right_mm``) or as components (``vertical_mm``,
            ``cross_level_mm``, ``alignment_mm``, ``gauge_mm``).

        Returns
        -------
        MeasuredProfile
            The components (m), values and slopes anywhere.

        Raises
        ------
        InputError
            Fewer than two rows, no position or irregularity column, positions that do
            not increase, one rail of a pair, a component given twice, a non-number.
        """
        rows = read_rows(path)
        header = set(rows[0]) if rows else set()
        if len(rows) < 2:
            raise InputError("need at least two rows of samples", source=str(path))
        pos_key = "s_m" if "s_m" in header else "km" if "km" in header else None
        if pos_key is None:
            raise InputError(
                "needs a position column 's_m' (m) or 'km' (km)", source=str(path), key="s_m"
            )
        s = numeric_columns(path, rows, [pos_key])[pos_key] * (1000.0 if pos_key == "km" else 1.0)
        if pos_key == "km":
            s = s - s[0]
        if np.any(np.diff(s) <= 0):
            bad = int(np.argmax(np.diff(s) <= 0)) + 2
            raise InputError(
                "positions must increase", source=str(path), key=f"row {bad}.{pos_key}"
            )
        comps: dict[str, np.ndarray] = {}
        for pair, (a, b) in {
            ("vertical", "cross_level"): ("z_left_mm", "z_right_mm"),
            ("alignment", "gauge"): ("y_left_mm", "y_right_mm"),
        }.items():
            if a in header or b in header:
                if not (a in header and b in header):
                    raise InputError(
                        f"give both {a} and {b}", source=str(path), key=a if a not in header else b
                    )
                col = numeric_columns(path, rows, [a, b])
                left, right = col[a] / 1e3, col[b] / 1e3
                if pair[0] == "vertical":
                    comps.update(vertical=(left + right) / 2, cross_level=right - left)
                else:
                    comps.update(alignment=(left + right) / 2, gauge=left - right)
        for name in COMPONENTS:
            key = f"{name}_mm"
            if key in header:
                if name in comps:
                    raise InputError(
                        f"given twice (per rail and as {key})", source=str(path), key=key
                    )
                comps[name] = numeric_columns(path, rows, [key])[key] / 1e3
        if not comps:
            raise InputError(
                "no irregularity columns; expected z_left_mm/z_right_mm, vertical_mm, …",
                source=str(path),
            )
        tables = {name: _Table(s, v, np.gradient(v, s)) for name, v in comps.items()}
        return cls(tables, float(np.max(np.diff(s))), source=str(path))
