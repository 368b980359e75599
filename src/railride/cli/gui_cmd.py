"""`railride gui` — the operator GUI gateway alone, for a simulator on other hosts;
`railride viewer RESULT` — a `railride run` output folder in the browser (docs/gui.md)."""

from __future__ import annotations

from pathlib import Path

import typer

from railride.cli import app
from railride.errors import InputError
from railride.gui import GUI_HTTP_PORT
from railride.realtime.link import parse_address
from railride.realtime.protocol import MOTION_PORT, SIM_PORT, TCU_PORT

SCENARIO = typer.Argument(
    None,
    help="The curving scenario the simulator runs (default: TTX on "
    "the Jungang line): the line and car the pages draw.",
)
OUTPUT = typer.Option(
    Path("simulator-runs"),
    help="Folder for the GUI's recordings and run reports (made when first needed).",
)
HTTP = typer.Option(
    f"127.0.0.1:{GUI_HTTP_PORT}",
    help="HTTP address (HOST:PORT; port 0 picks a "
    "free one; 0.0.0.0 for other hosts, which "
    "then need the access token).",
)
TOKEN_FILE = typer.Option(
    None,
    help="File holding the access token every request must carry "
    "(default: none on loopback; beyond it a new one, printed).",
)
DOME = typer.Option(
    None,
    "--dome",
    help="Dome calibration file (projectors, lenses, regions, blend; docs/dome.md) for the "
    "dome pages (/view?projection=dome); default: the shipped seed-000 dome.",
)
ALLOW_DIR = typer.Option(
    [],
    help="Folder whose line and vehicle files the GUI may load "
    "(repeatable; the scenario file's folder always may).",
)


def token(path: Path | None) -> str | None:
    """The access token in ``path`` (None: none given).

    Parameters
    ----------
    path : Path or None
        The ``--token-file`` given, or None.

    Returns
    -------
    str or None
        The token, or None without a file.

    Raises
    ------
    InputError
        An unreadable or empty token file (`railride.gui.access.read_token`).
    """
    from railride.gui.access import read_token

    return None if path is None else read_token(path)


def folders(paths: list[Path]) -> list[Path]:
    """``--allow-dir`` folders, each checked to be one.

    Parameters
    ----------
    paths : list of Path
        The ``--allow-dir`` values.

    Returns
    -------
    list of Path
        The same folders.

    Raises
    ------
    InputError
        A path that is not a folder, naming ``--allow-dir``.
    """
    for path in paths:
        if not path.is_dir():
            raise InputError(f"{str(path)!r} is not a folder", key="--allow-dir")
    return list(paths)


def dome(path: Path | None):
    """The dome calibration of ``--dome`` (None: the shipped one), checked now.

    Parameters
    ----------
    path : Path or None
        The ``--dome`` file, or None for the shipped calibration.

    Returns
    -------
    railride.gui.dome.CalibrationFile
        The calibration read.

    Raises
    ------
    InputError
        A file that does not load as a dome calibration.
    """
    from railride.gui.dome import load_calibration

    return load_calibration() if path is None else load_calibration(path)


def address(text: str, option: str) -> tuple[str, int]:
    """HOST:PORT of ``option``; a bad one is an error naming the option.

    Parameters
    ----------
    text : str
        The option's value, ``HOST:PORT``.
    option : str
        The option's name (``--bind``), named in the error.

    Returns
    -------
    tuple of (str, int)
        Host and port.

    Raises
    ------
    InputError
        Text that is no ``HOST:PORT``, naming ``option``.
    """
    try:
        return parse_address(text)
    except InputError as exc:
        raise InputError(str(exc).split(": ", 1)[-1], key=option) from None


@app.command()
def gui(
    scenario: Path = SCENARIO,
    bind: str = typer.Option(
        f"127.0.0.1:{SIM_PORT + 5}",
        help="UDP address this gateway receives on (give it to `railride sim --to`).",
    ),
    listen: str = typer.Option(None, "--listen", hidden=True, help="Old name of --bind."),
    sim: str = typer.Option(f"127.0.0.1:{SIM_PORT}", help="Dynamics server address."),
    tcu: str = typer.Option(f"127.0.0.1:{TCU_PORT}", help="TCU address."),
    motion: str = typer.Option(
        f"127.0.0.1:{MOTION_PORT}", help="Motion base address ('' for none)."
    ),
    http: str = HTTP,
    output: Path = OUTPUT,
    token_file: Path = TOKEN_FILE,
    allow_dir: list[Path] = ALLOW_DIR,
    key_file: Path = typer.Option(
        None,
        "--key",
        help="Shared key file of a keyed simulator: sign the commands, drop datagrams "
        "without a valid tag (docs/security.md).",
    ),
    dome_file: Path = DOME,
) -> None:
    """The operator GUI and 3D view for a running simulator: subscribes to the protocol,
    sends operator commands. Scenario changes that need a restart are refused (the
    processes are not its own); runtime settings work.
    \f

    Parameters
    ----------
    scenario : Path or None
        SCENARIO: the curving scenario the simulator runs (default: TTX on the Jungang
        line), whose line and car the pages draw.
    bind : str
        ``--bind``: the UDP ``HOST:PORT`` this gateway receives on.
    listen : str or None
        ``--listen``: the old, hidden name of ``--bind``.
    sim : str
        ``--sim``: the dynamics server's ``HOST:PORT``.
    tcu : str
        ``--tcu``: the TCU's ``HOST:PORT``.
    motion : str
        ``--motion``: the motion base's ``HOST:PORT``, ``''`` for none.
    http : str
        ``--http``: the HTTP ``HOST:PORT`` of the pages (port 0 picks a free one).
    output : Path
        ``--output``: folder for the GUI's recordings and run reports.
    token_file : Path or None
        ``--token-file``: the file holding the access token every request must carry.
    allow_dir : list of Path
        ``--allow-dir``: folders whose line and vehicle files the GUI may load.
    key_file : Path or None
        ``--key``: shared key file of a keyed simulator.
    dome_file : Path or None
        ``--dome``: dome calibration file of the dome pages; default the shipped one.

    Raises
    ------
    InputError
        A bad address, token file, folder, dome calibration or scenario.
    """
    from railride.cli.realtime_cmd import _scenario
    from railride.gui.commands import scenario_settings
    from railride.gui.serve import run_gateway
    from railride.realtime.link import read_key
    from railride.vehicles import resolve, shipped

    shared_key = None if key_file is None else read_key(key_file)
    sc, base = _scenario(scenario)
    targets = [address(sim, "--sim"), address(tcu, "--tcu")] + (
        [address(motion, "--motion")] if motion else []
    )
    vehicle = sc.vehicle if sc.vehicle in shipped() else str(resolve(sc.vehicle, base).resolve())
    settings = scenario_settings(sc, vehicle, bool(motion))
    run_gateway(
        settings,
        base,
        address(listen or bind, "--listen" if listen else "--bind"),
        targets,
        address(http, "--http"),
        output,
        token(token_file),
        folders(allow_dir),
        shared_key,
        dome(dome_file),
    )


@app.command()
def viewer(
    result: Path = typer.Argument(..., help="A `railride run` output folder."),
    http: str = HTTP,
    token_file: Path = TOKEN_FILE,
) -> None:
    """A `railride run` output folder in the browser: summary, plots, every channel.
    \f

    Parameters
    ----------
    result : Path
        RESULT: a ``railride run`` output folder.
    http : str
        ``--http``: the HTTP ``HOST:PORT`` of the pages (port 0 picks a free one).
    token_file : Path or None
        ``--token-file``: the file holding the access token every request must carry.

    Raises
    ------
    InputError
        A folder that is no ``railride run`` output, a bad address or token file.
    """
    from railride.gui.viewer import serve

    serve(result, address(http, "--http"), token(token_file))
