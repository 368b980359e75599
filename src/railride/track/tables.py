"""CSV tables with a header row: the long tables of line files and measured profiles.

Column names carry their unit (``btc_km``, ``radius_m``, ``cant_mm``, ``z_left_mm``); blank
lines and lines starting with ``#`` are skipped. Errors name the file, the row and the column.
"""

from __future__ import annotations

import csv
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from railride.errors import InputError


def read_rows(path: str | Path) -> list[dict[str, str]]:
    """Rows of a CSV file as dicts keyed by the stripped header names.

    Parameters
    ----------
    path : str or Path
        The CSV file (UTF-8): a header row, then rows of as many fields.

    Returns
    -------
    list of dict of str to str
        One dict per data row, values stripped, in file order.

    Raises
    ------
    InputError
        The file cannot be read, has no header, or a row has another number of fields
        (naming the file and the row).

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "curves.csv"
    >>> _ = path.write_text("# curves\\nbtc_km, radius_m\\n1.2, 800\\n\\n3.4, 1200\\n")
    >>> read_rows(path)
    [{'btc_km': '1.2', 'radius_m': '800'}, {'btc_km': '3.4', 'radius_m': '1200'}]
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except OSError as exc:
        raise InputError(f"cannot read CSV table: {exc.strerror}", source=str(path)) from None
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise InputError("empty CSV table; expected a header row", source=str(path))
    reader = csv.reader(lines)
    header = [h.strip() for h in next(reader)]
    rows = []
    for n, row in enumerate(reader, start=1):
        if len(row) != len(header):
            raise InputError(
                f"has {len(row)} fields, header has {len(header)}", source=str(path), key=f"row {n}"
            )
        rows.append({h: v.strip() for h, v in zip(header, row, strict=True)})
    return rows


def numeric_columns(
    path: str | Path, rows: list[dict[str, str]], names: Iterable[str]
) -> dict[str, np.ndarray]:
    """The named columns of ``rows`` as float arrays.

    Parameters
    ----------
    path : str or Path
        The file the rows came from, for error messages.
    rows : list of dict of str to str
        Rows as `read_rows` returns them.
    names : iterable of str
        The columns to convert; each must be in every row.

    Returns
    -------
    dict of str to ndarray, each of shape (len(rows),)
        The values of each named column, in the unit its name carries.

    Raises
    ------
    InputError
        A value that is not a number, naming the file, the row and the column.

    Examples
    --------
    >>> numeric_columns("curves.csv", [{"radius_m": "800"}, {"radius_m": "1200"}], ["radius_m"])
    {'radius_m': array([ 800., 1200.])}
    >>> numeric_columns("curves.csv", [{"radius_m": "tight"}], ["radius_m"])
    Traceback (most recent call last):
    railride.errors.InputError: curves.csv: row 1.radius_m: expected a number, got 'tight'
    """
    out = {}
    for name in names:
        values = []
        for n, row in enumerate(rows, start=1):
            try:
                values.append(float(row[name]))
            except ValueError:
                raise InputError(
                    f"expected a number, got {row[name]!r}", source=str(path), key=f"row {n}.{name}"
                ) from None
        out[name] = np.array(values)
    return out
