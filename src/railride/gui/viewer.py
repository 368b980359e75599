"""The offline viewer: a `railride run` output folder in the browser — its summary.json
as a tree, its PNG plots, and every channel of timeseries.nc as an interactive chart.

Pages: ``/`` the viewer, ``/api/run`` (summary, images, channels), ``/api/series?name=``
(one channel: x values and one series per case), ``/files/NAME`` the folder's files.
"""

from __future__ import annotations

import asyncio
import json
import math
from pathlib import Path

import numpy as np
import tornado.web
import xarray as xr

from railride.errors import InputError
from railride.files import to_json
from railride.gui.serve import _until_stopped, announce
from railride.gui.web import STATIC, _Page, serve_http

MAX_POINTS = 20000  # points per series sent to the browser (a longer record is strided)


def _finite(values: np.ndarray) -> list:
    return [None if not math.isfinite(v) else float(v) for v in values.tolist()]


class RunFolder:
    """A `railride run` output folder: summary.json required, timeseries.nc and PNGs optional.

    Parameters
    ----------
    folder : Path
        The folder.

    Raises
    ------
    InputError
        No summary.json, or one that is not JSON, naming the folder.
    """

    def __init__(self, folder: Path):
        self.folder = Path(folder)
        summary = self.folder / "summary.json"
        if not summary.is_file():
            raise InputError(
                "not a `railride run` output folder: no summary.json", source=str(self.folder)
            )
        try:
            self.summary = json.loads(summary.read_text())
        except ValueError as exc:
            raise InputError(f"summary.json is not JSON ({exc})", source=str(self.folder)) from None
        path = self.folder / "timeseries.nc"
        self.data = xr.load_dataset(path) if path.is_file() else None

    def images(self) -> list[str]:
        """The PNG plots of the folder.

        Returns
        -------
        list of str
            Their file names, sorted.
        """
        return sorted(p.name for p in self.folder.glob("*.png"))

    def channels(self) -> list[dict]:
        """The numeric channels of timeseries.nc (none without it).

        Returns
        -------
        list of dict
            ``name``, ``units``, ``long_name`` and ``dims`` of each.
        """
        if self.data is None:
            return []
        out = []
        for name, var in self.data.data_vars.items():
            if var.ndim == 0 or not np.issubdtype(var.dtype, np.number):
                continue
            out.append(
                {
                    "name": name,
                    "units": var.attrs.get("units", ""),
                    "long_name": var.attrs.get("long_name", ""),
                    "dims": list(var.dims),
                }
            )
        return out

    def info(self) -> dict:
        """What the viewer's page shows first.

        Returns
        -------
        dict
            ``folder``, ``name`` (the scenario's, else the folder's), ``summary``, ``images``
            and ``channels``.
        """
        name = (
            self.summary.get("scenario", {}).get("name")
            if isinstance(self.summary.get("scenario"), dict)
            else None
        )
        return {
            "folder": str(self.folder),
            "name": name or self.folder.name,
            "summary": self.summary,
            "images": self.images(),
            "channels": self.channels(),
        }

    def series(self, name: str) -> dict:
        """One channel along its last dimension, one series per combination of the others.

        Parameters
        ----------
        name : str
            The channel (a data variable of timeseries.nc).

        Returns
        -------
        dict
            ``name``, ``units``, ``x_label``, ``x_units``, ``x`` and ``series`` (``label``,
            ``values``), thinned to at most `MAX_POINTS` points; NaN as None.

        Raises
        ------
        KeyError
            No such channel (or no timeseries.nc).
        """
        if self.data is None or name not in self.data.data_vars:
            raise KeyError(name)
        var = self.data[name]
        dim = var.dims[-1]
        x = var[dim].values if dim in var.coords else np.arange(var.shape[-1])
        stride = max(int(math.ceil(x.size / MAX_POINTS)), 1)
        others = var.dims[:-1]
        flat = var.values.reshape(-1, var.shape[-1])
        labels = []
        for index in np.ndindex(*var.shape[:-1]) if others else [()]:
            parts = []
            for d, i in zip(others, index, strict=True):
                parts.append(f"{d} {var[d].values[i]}" if d in var.coords else f"{d} {i}")
                for c, coord in var.coords.items():
                    if c != d and coord.dims == (d,):
                        value = coord.values[i]
                        parts.append(
                            f"{c} {value:.4g}"
                            if isinstance(value, (float, np.floating))
                            else f"{c} {value}"
                        )
            labels.append(", ".join(parts) or name)
        return {
            "name": name,
            "units": var.attrs.get("units", ""),
            "x_label": dim,
            "x_units": self.data[dim].attrs.get("units", "") if dim in self.data.coords else "",
            "x": _finite(np.asarray(x, dtype=float)[::stride]),
            "series": [
                {"label": label, "values": _finite(row[::stride])}
                for label, row in zip(labels, flat, strict=True)
            ],
        }


class _Api(tornado.web.RequestHandler):
    def initialize(self, run: RunFolder):
        self.run = run

    def get(self, what):
        self.set_header("Content-Type", "application/json")
        if what == "run":
            self.write(to_json(self.run.info()))
            return
        name = self.get_argument("name", "")
        try:
            self.write(to_json(self.run.series(name)))
        except KeyError:
            self.set_status(404)
            self.write(to_json({"error": f"name: no channel {name!r} in timeseries.nc"}))


def application(run: RunFolder) -> tornado.web.Application:
    """The viewer's page, its JSON API (``/api/run``, ``/api/series?name=``) and files.

    Parameters
    ----------
    run : RunFolder
        The folder shown.

    Returns
    -------
    tornado.web.Application
        The application (not yet listening).
    """
    return tornado.web.Application(
        [
            (r"/", _Page, {"name": "viewer.html"}),
            (r"/api/(run|series)", _Api, {"run": run}),
            (r"/files/(.*\.png)", tornado.web.StaticFileHandler, {"path": str(run.folder)}),
            (r"/static/(.*)", tornado.web.StaticFileHandler, {"path": str(STATIC)}),
        ],
        compress_response=True,
    )


def serve(folder: Path, http, token: str | None = None) -> None:
    """Serve ``folder`` on ``http`` (host, port) until Ctrl-C, behind the same checks as
    the gateway (`railride.gui.access`).

    Parameters
    ----------
    folder : Path
        A `railride run` output folder.
    http : tuple of (str, int)
        Host and port (port 0: any free one).
    token : str or None, optional
        The access token (`railride.gui.access.Access.for_bind`).

    Raises
    ------
    InputError
        Not a run folder (`RunFolder`), or an address it cannot bind.
    """
    run = RunFolder(folder)

    async def main():
        server, access = serve_http(application(run), http, token=token)
        announce(access, f"viewer: {run.folder}")
        try:
            await _until_stopped()
        finally:
            server.stop()

    asyncio.run(main())
