"""Running the gateway: inside `railride simulator` (owning the processes, so that scenario
changes restart them) or alone as `railride gui` (a subscriber on any host)."""

from __future__ import annotations

import asyncio
import signal
import sys

from railride.errors import InputError
from railride.gui.access import Access
from railride.gui.commands import CommandError, Settings
from railride.gui.gateway import Gateway
from railride.gui.supervisor import Ports, Simulator

CHECK_PERIOD = 0.5  # s between checks that the dynamics server still runs


def _log(text: str) -> None:
    print(text, file=sys.stderr, flush=True)


def announce(access: Access, what: str = "gui: operator GUI") -> None:
    """Print where the pages are (the operator GUI and the 3D view), with the access
    token when one is needed.

    Parameters
    ----------
    access : Access
        The server's checks (`railride.gui.web.serve_http`).
    what : str, optional
        What serves, ``"gui: operator GUI"`` or ``"viewer: FOLDER"``.
    """
    shown = "127.0.0.1" if access.host in ("0.0.0.0", "::") else access.host
    url = access.page_url(shown)
    view = f" ; 3D view at {url.split('?')[0]}view" if what.startswith("gui") else ""
    _log(f"{what} at {url}{view}")
    if access.token is not None:
        where = (
            "opening the address above once sets it"
            if access.generated
            else "the token file's: open …/?token=TOKEN once"
        )
        _log(f"{what.split(':')[0]}: every request needs the access token ({where} in the browser)")


def _platform(motion: bool):
    if not motion:
        return None
    from railride.motion.platform import load_platform

    return load_platform()


async def _until_stopped(check=lambda: False) -> None:
    """Return on SIGINT or SIGTERM, or once ``check()`` is true."""
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGINT, signal.SIGTERM):
        loop.add_signal_handler(sig, stop.set)
    while not stop.is_set() and not check():
        try:
            await asyncio.wait_for(stop.wait(), CHECK_PERIOD)
        except TimeoutError:
            pass


def _gateway(settings: Settings, base, listen, targets, **kwargs) -> Gateway:
    """The gateway; the scenario's faults as `InputError` naming the field."""
    try:
        platform = _platform(settings.motion)
        return Gateway(settings, base, listen, targets, platform=platform, **kwargs)
    except CommandError as exc:
        raise InputError(exc.message, key=exc.field) from None


def _output(folder) -> dict:
    return {} if folder is None else {"output": folder}


def run_simulator(
    simulator: Simulator,
    settings: Settings,
    ports: Ports,
    http,
    record,
    fallback: bool = False,
    output=None,
    token: str | None = None,
    folders=(),
    key: bytes | None = None,
    dome=None,
) -> None:
    """Start the processes and the gateway on base + 5; serve until Ctrl-C or until the
    dynamics server ends (its ``--duration``); then stop everything.

    Parameters
    ----------
    simulator : railride.gui.supervisor.Simulator
        The processes' owner.
    settings : Settings
        The operator's settings at the start.
    ports : railride.gui.supervisor.Ports
        The UDP ports, base + 0 … 5.
    http : tuple of (str, int)
        HTTP host and port of the pages.
    record : Path or None
        The view port's capture file (then the gateway relays to base + 3).
    fallback : bool, optional
        Serve on a free port if ``http``'s is in use.
    output : Path or None, optional
        Folder for the GUI's recordings and run reports (default `Gateway`'s).
    token : str or None, optional
        The access token.
    folders : iterable of Path, optional
        Folders whose files a browser may name.
    key : bytes or None, optional
        The shared key of a keyed simulator.
    dome : railride.gui.dome.CalibrationFile or None, optional
        The dome calibration (default the shipped one).

    Raises
    ------
    InputError
        A scenario the gateway cannot use, or an HTTP address it cannot bind.
    """

    async def main():
        relay = [(ports.host, ports.base + 3)] if record is not None else []
        gateway = _gateway(
            settings,
            simulator.base,
            (ports.host, ports.base + 5),
            [(ports.host, ports.base + i) for i in (0, 1, 2)],
            relay=relay,
            restart=simulator.restart,
            folders=folders,
            key=key,
            dome=dome,
            **_output(output),
        )
        names = simulator.first(settings)
        _log(f"simulator: starting {', '.join(names)} (ports {ports.base}–{ports.base + 5})")
        try:
            gateway.listen(http, fallback, token)
            announce(gateway.access)
            await _until_stopped(simulator.processes.sim_exited)
        finally:
            gateway.close()
            await asyncio.get_running_loop().run_in_executor(None, simulator.processes.close)

    asyncio.run(main())


def run_gateway(
    settings: Settings,
    base,
    listen,
    targets,
    http,
    output=None,
    token: str | None = None,
    folders=(),
    key: bytes | None = None,
    dome=None,
) -> None:
    """The gateway alone: subscribe on ``listen``, command ``targets``, serve ``http``.

    Parameters
    ----------
    settings : Settings
        The operator's settings at the start.
    base : Path or None
        The scenario file's folder (its files a browser may name).
    listen : tuple of (str, int)
        UDP host and port this gateway receives on.
    targets : list of tuple of (str, int)
        The dynamics server, TCU and motion base addresses (commands go there).
    http : tuple of (str, int)
        HTTP host and port of the pages.
    output : Path or None, optional
        Folder for the GUI's recordings and run reports.
    token : str or None, optional
        The access token.
    folders : iterable of Path, optional
        Folders whose files a browser may name.
    key : bytes or None, optional
        The shared key of a keyed simulator.
    dome : railride.gui.dome.CalibrationFile or None, optional
        The dome calibration (default the shipped one).

    Raises
    ------
    InputError
        A scenario the gateway cannot use, or an HTTP address it cannot bind.
    """

    async def main():
        gateway = _gateway(
            settings,
            base,
            listen,
            targets,
            folders=folders,
            key=key,
            dome=dome,
            **_output(output),
        )
        try:
            gateway.listen(http, token=token)
            announce(gateway.access)
            _log(
                f"gui: subscribed on {gateway.link.address[0]}:{gateway.link.address[1]}, "
                f"commands to {', '.join(f'{h}:{p}' for h, p in targets)}"
            )
            await _until_stopped()
        finally:
            gateway.close()

    asyncio.run(main())
