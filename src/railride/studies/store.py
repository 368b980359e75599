"""Study outputs on disk, each written atomically (a temporary file beside it, then
``os.replace``): part files per task, the results table, time series, study.json.
An interrupted write leaves only a hidden ``.*.tmp`` file, never a half-written table."""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq

from railride.files import to_json

STATUS_COLUMNS = ("status", "error", "finished_unix_s")


@contextmanager
def atomic(path: Path):
    """Yield a temporary path beside ``path``; it replaces ``path`` if the block succeeds.

    Parameters
    ----------
    path : Path
        The file to write (its folder is created).

    Yields
    ------
    Path
        The hidden temporary file ".<name>.<pid>.tmp", removed whatever happens.

    Examples
    --------
    >>> import pathlib, tempfile
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "out" / "results.txt"
    >>> with atomic(path) as tmp:
    ...     _ = tmp.write_text("done")
    >>> path.read_text(), sorted(p.name for p in path.parent.iterdir())
    ('done', ['results.txt'])
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        yield tmp
        os.replace(tmp, path)
    finally:
        tmp.unlink(missing_ok=True)


def table(rows: list[dict], columns: list[str]) -> pa.Table:
    """Rows as an Arrow table with ``columns`` in order; a column of mixed kinds
    (numbers and text) is stored as text.

    Parameters
    ----------
    rows : list of dict
        One dict per row; a missing key is a null.
    columns : list of str
        The columns, in order.

    Returns
    -------
    pyarrow.Table
        The table.

    Examples
    --------
    >>> table([{"case": "a", "wz": 2.5}, {"case": "b", "wz": "n/a"}], ["case", "wz"]).to_pydict()
    {'case': ['a', 'b'], 'wz': ['2.5', 'n/a']}
    """
    arrays = {}
    for name in columns:
        values = [row.get(name) for row in rows]
        try:
            arrays[name] = pa.array(values)
        except (pa.ArrowInvalid, pa.ArrowTypeError):
            arrays[name] = pa.array([None if v is None else str(v) for v in values])
    return pa.table(arrays)


def write_table(rows: list[dict], columns: list[str], path: Path) -> None:
    """Write `table` (rows, columns) as Parquet to ``path``, atomically.

    Parameters
    ----------
    rows : list of dict
        One dict per row.
    columns : list of str
        The columns, in order.
    path : Path
        The Parquet file.
    """
    with atomic(path) as tmp:
        pq.write_table(table(rows, columns), tmp)


def write_bytes(data: bytes, path: Path) -> None:
    """Write ``data`` to ``path``, atomically.

    Parameters
    ----------
    data : bytes
        The content.
    path : Path
        The file.
    """
    with atomic(path) as tmp:
        tmp.write_bytes(data)


def write_json(data: dict, path: Path) -> None:
    """Write ``data`` as indented JSON to ``path``, atomically (other objects as str).

    Parameters
    ----------
    data : dict
        The content.
    path : Path
        The file.
    """
    with atomic(path) as tmp:
        tmp.write_text(to_json(data, indent=2, default=str))


def read_parts(folder: Path, warn=lambda text: None) -> dict[str, dict]:
    """The best row per case hash from the part files: a finished row over a failed one,
    then the newer one.

    A part file that cannot be read (empty, cut short, not a table of cases) is renamed
    ``*.parquet.unreadable`` and ``warn(text)`` told: its cases run again.

    Parameters
    ----------
    folder : Path
        The folder of the part files (``*.parquet``).
    warn : callable, optional
        ``warn(text)`` is told of each unreadable part file.

    Returns
    -------
    dict of str to dict
        Per case hash, its row (with "status", "error", "finished_unix_s").
    """
    best: dict[str, dict] = {}
    for part in sorted(Path(folder).glob("*.parquet")):
        try:
            rows = pq.read_table(part).to_pylist()
            if rows and not {"case", "status", "finished_unix_s"} <= set(rows[0]):
                raise ValueError("not a table of cases")
        except (OSError, ValueError, pa.ArrowException) as exc:
            os.replace(part, part.with_name(part.name + ".unreadable"))
            warn(
                f"{part}: unreadable part file ({exc}); renamed to {part.name}.unreadable, "
                "its cases run again"
            )
            continue
        for row in rows:
            old = best.get(row["case"])
            if old is None or _rank(row) > _rank(old):
                best[row["case"]] = row
    return best


def _rank(row: dict) -> tuple:
    return (row["status"] == "ok", row["finished_unix_s"])
