"""Reading CSV recordings in chunks, with strict validation (`read_csv_chunks`).

Accelerations in m/s², an optional time column in s. Bad input raises `InputError` naming
the file, line and column; nothing is dropped silently (gaps are an error unless the gap
policy "interpolate" is chosen). `railride.comfort.recording` streams the chunks into the
comfort report.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Iterator
from dataclasses import dataclass
from itertools import islice

import numpy as np

from railride.comfort.report import AXES
from railride.errors import InputError

TIME_NAMES = ("t", "time", "time_s", "t_s", "time [s]", "t [s]")
AXIS_NAMES = {f"{p}{a}": a for a in AXES for p in ("", "a", "a_", "acc_", "acc")}
GAP_POLICIES = ("error", "interpolate")
RATE_TOLERANCE = 0.01  # relative disagreement allowed between --rate and the time column
STEP_TOLERANCE = 0.5  # one time step may differ from 1/rate by this fraction (jitter)


@dataclass
class CsvLayout:
    """Columns of a CSV recording: names, which is time, which are evaluated and on which axis.

    Attributes
    ----------
    names : list of str
        Column names (the header's, or "1", "2", … without one).
    has_header : bool
        Whether the first line is a header.
    time_index : int or None
        The time column (s), if any.
    channels : dict of str to int
        Evaluated column name → its index.
    axes : dict of str to str
        Evaluated column name → its floor axis ("x", "y", "z").
    """

    names: list[str]
    has_header: bool
    time_index: int | None
    channels: dict[str, int]
    axes: dict[str, str]


Chunk = tuple[CsvLayout, float, dict[str, np.ndarray], dict[str, int]]
"""One chunk of `read_csv_chunks`: layout, rate (Hz), channel → values, filled cells."""


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _named(item: str) -> tuple[str, str | None]:
    """A --columns item "name=axis" as (name, axis), "name" as (name, None)."""
    name, sep, axis = item.partition("=")
    return (name, axis) if sep else (item, None)


def _layout(path: str, first_line: str, columns: str | None, time_column: str | None) -> CsvLayout:
    cells = [c.strip() for c in first_line.rstrip("\r\n").split(",")]
    has_header = not all(_is_number(c) for c in cells)
    names = cells if has_header else [str(i + 1) for i in range(len(cells))]
    if len(set(names)) != len(names):
        raise InputError("duplicate column names in the header", source=path, key="line 1")
    lower = [n.lower() for n in names]
    if time_column is not None:
        if time_column not in names:
            raise InputError(
                f"no time column {time_column!r}; columns are {names}",
                source=path,
                key="--time-column",
            )
        time_index: int | None = names.index(time_column)
    else:
        time_index = next((i for i, n in enumerate(lower) if n in TIME_NAMES), None)
    if columns:
        items = [c.strip() for c in columns.split(",") if c.strip()]
        given = [_named(item) for item in items]
        if any(axis is None for _, axis in given) and len(given) > 3:
            raise InputError(
                "more than three columns: give each an axis as name=x|y|z",
                source=path,
                key="--columns",
            )
        pairs = [(n, axis or AXES[i]) for i, (n, axis) in enumerate(given)]
    else:
        rest = [n for i, n in enumerate(names) if i != time_index]
        known = {n: AXIS_NAMES.get(n.lower(), "") for n in rest}
        if all(known.values()) and len(set(known.values())) == len(rest):
            pairs = list(known.items())
        elif len(rest) <= 3:
            pairs = [(n, AXES[i]) for i, n in enumerate(rest)]
        else:
            raise InputError(
                f"{len(rest)} data columns; choose with --columns name=x,…",
                source=path,
                key="--columns",
            )
    channels: dict[str, int] = {}
    axes: dict[str, str] = {}
    for name, axis in pairs:
        if name not in names:
            raise InputError(
                f"no column {name!r}; columns are {names}", source=path, key="--columns"
            )
        if name in channels:
            raise InputError(f"column {name!r} is given twice", source=path, key="--columns")
        if time_index is not None and names.index(name) == time_index:
            raise InputError(
                f"column {name!r} is the time column (s), not an acceleration; "
                "give --time-column if another column holds time",
                source=path,
                key="--columns",
            )
        if axis not in AXES:
            raise InputError(
                f"axis {axis!r} of column {name!r} is not one of {AXES}",
                source=path,
                key="--columns",
            )
        channels[name], axes[name] = names.index(name), axis
    return CsvLayout(names, has_header, time_index, channels, axes)


def _parse(path: str, lines: list[str], first_line_no: int, layout: CsvLayout) -> np.ndarray:
    """Float array (rows × used columns) of CSV lines; empty and 'nan' cells become NaN."""
    used = ([layout.time_index] if layout.time_index is not None else []) + list(
        layout.channels.values()
    )
    width = len(layout.names)
    try:
        data = np.loadtxt(lines, delimiter=",", usecols=used, ndmin=2, dtype=float)
        if not np.isinf(data).any() and all(ln.count(",") == width - 1 for ln in lines):
            return data
    except ValueError:
        pass
    rows = []
    for offset, line in enumerate(lines):
        cells = line.rstrip("\r\n").split(",")
        where = f"line {first_line_no + offset}"
        if len(cells) != width:
            raise InputError(f"{len(cells)} fields, expected {width}", source=path, key=where)
        row = []
        for j in used:
            cell = cells[j].strip()
            if cell == "" or cell.lower() == "nan":
                row.append(math.nan)
            elif _is_number(cell) and math.isfinite(float(cell)):
                row.append(float(cell))
            else:
                raise InputError(
                    f"column {layout.names[j]!r}: {cell!r} is not a finite number "
                    f"(acceleration in m/s², time in s)",
                    source=path,
                    key=where,
                )
        rows.append(row)
    return np.array(rows, dtype=float).reshape(len(lines), len(used))


def read_csv_chunks(
    path: str,
    rate: float | None = None,
    columns: str | None = None,
    time_column: str | None = None,
    gaps: str = "error",
    max_gap: float = 1.0,
    chunk_rows: int = 100_000,
    progress: Callable[[int], object] | None = None,
) -> Iterator[Chunk]:
    """Validated chunks of a CSV recording.

    The time column must increase, agree with ``rate`` within 1 % overall and each step
    within 50 %.

    Parameters
    ----------
    path : str
        The CSV file: accelerations in m/s², an optional time column in s.
    rate : float, optional
        Sampling rate (Hz); optional with a time column (then its first steps give it).
    columns : str, optional
        The channels, as in `railride.comfort.recording.evaluate_recording`.
    time_column : str, optional
        The time column's name, when it is not one of `TIME_NAMES`.
    gaps : {"error", "interpolate"}, default "error"
        Empty or NaN cells: an error, or filled linearly across gaps of at most ``max_gap``.
    max_gap : float, default 1.0
        Longest gap filled (s).
    chunk_rows : int, default 100000
        Lines read at a time.
    progress : callable, optional
        Called with the bytes read after each chunk.

    Yields
    ------
    layout : CsvLayout
        The columns.
    fs : float
        Sampling rate (Hz).
    chunk : dict of str to ndarray, shape (n_rows,)
        Channel → its values in the chunk (m/s²).
    filled : dict of str to int
        Channel → cells filled so far.

    Raises
    ------
    InputError
        Naming the file, line and column: a missing file or folder, not UTF-8 text, bad
        or missing cells, a time column that does not increase or disagrees with the rate,
        an unknown gap policy, a bad rate or gap length.

    References
    ----------
    EN 12299:2009, Railway applications — Ride comfort for passengers — Measurement and
    evaluation (the floor axes x, y, z the channels map to).

    Examples
    --------
    >>> import os, tempfile
    >>> import numpy as np
    >>> t = np.arange(1000) / 200.0  # 5 s at 200 Hz
    >>> path = os.path.join(tempfile.mkdtemp(), "ride.csv")
    >>> with open(path, "w") as fh:
    ...     _ = fh.write("t,az\\n" + "".join(f"{ti:.3f},{0.3 * np.sin(10 * np.pi * ti):.6f}\\n" for ti in t))
    >>> [(round(fs, 6), chunk["az"].size) for _, fs, chunk, _ in read_csv_chunks(path, chunk_rows=400)]
    [(200.0, 400), (200.0, 400), (200.0, 200)]
    """
    if gaps not in GAP_POLICIES:
        raise InputError(
            f"unknown gap policy {gaps!r}; expected one of {GAP_POLICIES}", key="--gaps"
        )
    if rate is not None and not (math.isfinite(rate) and rate > 0):
        raise InputError(f"must be a positive number of Hz, got {rate}", key="--rate")
    if not (math.isfinite(max_gap) and max_gap >= 0):
        raise InputError(f"must be a number of seconds >= 0, got {max_gap}", key="--max-gap")
    if os.path.isdir(path):
        raise InputError("is a folder; expected a CSV file", source=path)
    if not os.path.isfile(path):
        raise InputError("no such file", source=path)
    try:
        yield from _read_chunks(
            path, rate, columns, time_column, gaps, max_gap, chunk_rows, progress
        )
    except UnicodeDecodeError as exc:
        raise InputError(
            f"not UTF-8 text (byte {exc.start} of a chunk); expected a CSV file", source=path
        ) from None


def _read_chunks(
    path: str,
    rate: float | None,
    columns: str | None,
    time_column: str | None,
    gaps: str,
    max_gap: float,
    chunk_rows: int,
    progress: Callable[[int], object] | None,
) -> Iterator[Chunk]:
    with open(path, encoding="utf-8", newline="") as fh:
        first = fh.readline()
        if not first.strip():
            raise InputError("empty file (or empty first line)", source=path, key="line 1")
        layout = _layout(path, first, columns, time_column)
        line_no, read = (2, len(first)) if layout.has_header else (1, 0)
        pending: list[str] = [] if layout.has_header else [first]
        fs, n_done = rate, 0
        t_first: float | None = None
        t_last: float | None = None
        anchor: np.ndarray | None = None
        carry = np.zeros((0, len(layout.channels)))
        carry_line, filled = line_no, dict.fromkeys(layout.channels, 0)
        while True:
            new = list(islice(fh, chunk_rows))
            lines = pending + new
            k = len(lines)
            while k and not lines[k - 1].strip():
                k -= 1  # trailing blank lines wait until we know whether data follows
            lines, pending = lines[:k], (lines[k:] if new else [])
            blank = [i for i, ln in enumerate(lines) if not ln.strip()]
            if blank:
                raise InputError(
                    "empty line inside the data", source=path, key=f"line {line_no + blank[0]}"
                )
            eof = not new
            first_row = carry_line if len(carry) else line_no
            data = carry
            if lines:
                read += sum(len(ln) for ln in lines)
                block = _parse(path, lines, line_no, layout)
                if layout.time_index is not None:
                    t, block = block[:, 0], block[:, 1:]
                    fs, t_first, t_last = _check_time(path, t, line_no, fs, t_first, t_last, n_done)
                elif fs is None:
                    raise InputError(
                        "no time column: give the sampling rate (--rate)", source=path, key="--rate"
                    )
                n_done += len(lines)
                data = np.vstack((carry, block))
            if fs is None:
                raise InputError("no data rows", source=path)
            data, carry, anchor = _fill_gaps(
                path, data, first_row, layout, gaps, max_gap, fs, anchor, filled, eof
            )
            carry_line = first_row + len(data)
            line_no += len(lines)
            if data.size:
                yield (
                    layout,
                    float(fs),
                    {n: data[:, i].copy() for i, n in enumerate(layout.channels)},
                    filled,
                )
            if progress is not None:
                progress(read)
            if eof:
                return


def _check_time(
    path: str,
    t: np.ndarray,
    line_no: int,
    fs: float | None,
    t_first: float | None,
    t_last: float | None,
    n_done: int,
) -> tuple[float, float, float]:
    """The rate (given, or from the median step of the first chunk), the first and the last
    time (s), once the chunk's time column is checked against them."""
    if np.isnan(t).any():
        bad = int(np.flatnonzero(np.isnan(t))[0])
        raise InputError("empty or NaN time value", source=path, key=f"line {line_no + bad}")
    prev = np.concatenate(([t_last], t)) if t_last is not None else t
    dt = np.diff(prev)
    offset = 0 if t_last is not None else 1
    if (dt <= 0).any():
        bad = int(np.flatnonzero(dt <= 0)[0]) + offset
        raise InputError(
            f"time column does not increase ({prev[bad - offset]} then {prev[bad - offset + 1]} s)",
            source=path,
            key=f"line {line_no + bad}",
        )
    if fs is None:
        if dt.size == 0:
            raise InputError("cannot infer the rate from one sample; give --rate", source=path)
        fs = 1.0 / float(np.median(dt))
    step = 1.0 / fs
    off = np.abs(dt - step) > STEP_TOLERANCE * step
    if off.any():
        bad = int(np.flatnonzero(off)[0]) + offset
        raise InputError(
            f"time step {dt[bad - offset]:.6g} s disagrees with the rate "
            f"{fs:g} Hz (step {step:.6g} s): missing samples?",
            source=path,
            key=f"line {line_no + bad}",
        )
    t_first = t[0] if t_first is None else t_first
    n = n_done + t.size
    if n > 1:
        mean_rate = (n - 1) / (t[-1] - t_first)
        if abs(mean_rate / fs - 1.0) > RATE_TOLERANCE:
            raise InputError(
                f"time column gives a mean rate of {mean_rate:.6g} Hz, the given rate is {fs:g} Hz",
                source=path,
                key=f"line {line_no + t.size - 1}",
            )
    return fs, t_first, t[-1]


def _fill_gaps(
    path: str,
    data: np.ndarray,
    first_line: int,
    layout: CsvLayout,
    gaps: str,
    max_gap: float,
    fs: float,
    anchor: np.ndarray | None,
    filled: dict[str, int],
    eof: bool,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Interpolate (or reject) NaN cells; rows after the last complete row wait in `carry`."""
    names = list(layout.channels)
    nan = np.isnan(data)
    if not nan.any():
        return data, data[:0], (data[-1] if len(data) else anchor)
    if gaps == "error":
        r, c = np.argwhere(nan)[0]
        raise InputError(
            f"column {names[c]!r} is empty or NaN; use the gap policy 'interpolate' to fill gaps",
            source=path,
            key=f"line {first_line + r}",
        )
    complete = np.flatnonzero(~nan.any(axis=1))
    last = int(complete[-1]) if complete.size else -1
    if eof and last < len(data) - 1:
        r, c = np.argwhere(nan[last + 1 :])[0]
        raise InputError(
            f"column {names[c]!r}: gap at the end of the record cannot be interpolated",
            source=path,
            key=f"line {first_line + last + 1 + r}",
        )
    head, carry = data[: last + 1].copy(), data[last + 1 :]
    for c, name in enumerate(names):
        col = head[:, c]
        bad = np.isnan(col)
        if not bad.any():
            continue
        idx = np.arange(col.size)
        if anchor is None and bad[0]:
            raise InputError(
                f"column {name!r}: gap at the start of the record cannot be interpolated",
                source=path,
                key=f"line {first_line}",
            )
        x_known = np.concatenate(([-1], idx[~bad])) if anchor is not None else idx[~bad]
        y_known = np.concatenate(([anchor[c]], col[~bad])) if anchor is not None else col[~bad]
        steps = np.diff(x_known)
        j = int(np.argmax(steps))
        if (steps[j] - 1) / fs > max_gap:
            raise InputError(
                f"column {name!r}: gap of {steps[j] - 1} samples exceeds the "
                f"maximum of {max_gap} s",
                source=path,
                key=f"line {first_line + x_known[j] + 1}",
            )
        col[bad] = np.interp(idx[bad], x_known, y_known)
        filled[name] += int(bad.sum())
    return head, carry, (head[-1] if len(head) else anchor)
