"""The gateway's HTTP side: the pages, the JSON and CSV API, the run files, the static
files and the WebSocket, behind the access checks (`railride.gui.access`: origin, token,
message sizes; docs/security.md).

Pages: ``/`` operator GUI, ``/view`` 3D view alone (``?camera=cab|outside``,
``?fov=DEGREES`` horizontal, ``?wide=1``, ``?scale=0.5`` fixed render resolution, adaptive
without; ``?projection=dome`` for the dome screen, `railride.gui.dome`: a bad dome option
is refused with the page's 400 naming it), ``/api/dome`` a dome page's options,
``/api/line`` the line geometry, ``/api/config``, ``/api/status`` (what the status panel
shows), ``/api/export/samples.csv`` and ``pct.csv``, ``/files/`` the recordings and run
reports, ``/ws`` the WebSocket (JSON messages, `railride.gui.operator_requests` for the
operator's).
"""

from __future__ import annotations

import errno
import socket
import sys
from pathlib import Path

import tornado.escape
import tornado.netutil
import tornado.web
import tornado.websocket
from tornado.httpserver import HTTPServer

from railride.errors import InputError
from railride.files import to_json
from railride.gui.access import MAX_MESSAGE, Access, Guard, MessageError, parse_message
from railride.gui.clients import Client
from railride.gui.dome import QueryError, view_options
from railride.gui.export import pct_csv, samples_csv
from railride.gui.operator_requests import handle

STATIC = Path(__file__).parent / "static"
SEND_BUFFER = 64 * 1024  # bytes of kernel send buffer per browser (≈ 1 s of frames)


def serve_http(
    application: tornado.web.Application,
    http,
    fallback: bool = False,
    log=lambda text: print(text, file=sys.stderr, flush=True),
    token: str | None = None,
) -> tuple[HTTPServer, Access]:
    """Serve ``application`` on ``http`` (host, port; port 0 for any free one) behind the
    `Access` checks (``token``: see `Access.for_bind`): the server and its access; `InputError`
    naming --http if it cannot bind. With ``fallback`` a port in use is replaced by a free
    one (for the default port).

    Parameters
    ----------
    application : tornado.web.Application
        The application served.
    http : tuple of (str, int)
        Host and port.
    fallback : bool, optional
        Serve on a free port if ``http``'s is in use.
    log : callable, optional
        Takes one line (str); default stderr.
    token : str or None, optional
        The access token (`Access.for_bind`).

    Returns
    -------
    server : tornado.httpserver.HTTPServer
        The server, listening.
    access : Access
        Its checks (the port bound, the token).

    Raises
    ------
    InputError
        An address it cannot bind (key ``--http``).
    """
    try:
        sockets = tornado.netutil.bind_sockets(http[1], http[0])
    except OSError as exc:
        if not (fallback and exc.errno == errno.EADDRINUSE):
            raise InputError(
                f"cannot serve HTTP on {http[0]}:{http[1]}: {exc.strerror}", key="--http"
            ) from None
        log(f"gui: port {http[1]} is in use; serving on a free port instead")
        sockets = tornado.netutil.bind_sockets(0, http[0])
    host, port = sockets[0].getsockname()[:2]
    access = Access.for_bind(host, port, token)
    server = HTTPServer(Guard(application, access, log), max_body_size=MAX_MESSAGE)
    server.add_sockets(sockets)
    return server, access


def application(gateway) -> tornado.web.Application:
    """The gateway's pages, API, files and WebSocket (`Gateway`; the URLs in this module's
    docstring).

    Parameters
    ----------
    gateway : railride.gui.gateway.Gateway
        The gateway the pages talk to.

    Returns
    -------
    tornado.web.Application
        The application (not yet listening).
    """
    return tornado.web.Application(
        [
            (r"/", _Page, {"name": "gui.html"}),
            (r"/view", _ViewPage, {"dome": lambda: gateway.dome}),
            (r"/api/dome", _DomeOptions, {"dome": lambda: gateway.dome}),
            (r"/api/line", _Json, {"get": lambda: gateway.context.line_json}),
            (r"/api/config", _Json, {"get": lambda: to_json(gateway.config())}),
            (r"/api/status", _Json, {"get": lambda: to_json(gateway.status())}),
            (
                r"/api/export/samples.csv",
                _Csv,
                {"get": lambda: samples_csv(list(gateway.monitor.history))},
            ),
            (
                r"/api/export/pct.csv",
                _Csv,
                {"get": lambda: pct_csv(gateway.monitor.transitions.results)},
            ),
            (r"/files/(.*)", tornado.web.StaticFileHandler, {"path": str(gateway.outputs.folder)}),
            (r"/ws", _Socket, {"gateway": gateway}),
            (r"/static/(.*)", tornado.web.StaticFileHandler, {"path": str(STATIC)}),
        ],
        websocket_ping_interval=gateway.ping_s,
        websocket_ping_timeout=gateway.ping_s,
        compress_response=True,
        websocket_max_message_size=MAX_MESSAGE,
    )


class _Page(tornado.web.RequestHandler):
    def initialize(self, name: str):
        self.name = name

    def get(self):
        self.set_header("Content-Type", "text/html; charset=utf-8")
        self.set_header("Cache-Control", "no-cache")
        self.write((STATIC / self.name).read_bytes())


def _query(handler: tornado.web.RequestHandler) -> dict[str, str]:
    return {k: handler.get_query_argument(k) for k in handler.request.query_arguments}


class _ViewPage(_Page):
    """The 3D view; a bad dome option is a 400 page naming it (not a silent default)."""

    def initialize(self, dome):
        super().initialize("view.html")
        self.dome = dome

    def get(self):
        try:
            view_options(_query(self), self.dome())
        except QueryError as exc:
            self.set_status(400)
            self.set_header("Content-Type", "text/html; charset=utf-8")
            self.write(
                "<!doctype html><title>railride — 3D view: bad option</title>"
                f'<p id="error" style="font: 20px sans-serif; color: #b00">'
                f"{tornado.escape.xhtml_escape(str(exc))}</p>"
            )
            return
        super().get()


class _DomeOptions(tornado.web.RequestHandler):
    """What a dome page renders (`railride.gui.dome.view_options`), or 400 with the field."""

    def initialize(self, dome):
        self.dome = dome

    def get(self):
        self.set_header("Content-Type", "application/json")
        try:
            self.write(to_json(view_options(_query(self), self.dome())))
        except QueryError as exc:
            self.set_status(400)
            self.write(to_json({"field": exc.field, "message": exc.message}))


class _Json(tornado.web.RequestHandler):
    def initialize(self, get):
        self.getter = get

    def get(self):
        self.set_header("Content-Type", "application/json")
        self.write(self.getter())


class _Csv(tornado.web.RequestHandler):
    def initialize(self, get):
        self.getter = get

    def get(self):
        self.set_header("Content-Type", "text/csv; charset=utf-8")
        self.set_header(
            "Content-Disposition", f"attachment; filename={self.request.path.rsplit('/', 1)[-1]}"
        )
        self.write(self.getter())


class _Socket(tornado.websocket.WebSocketHandler):
    def initialize(self, gateway):
        self.gateway = gateway
        self.client: Client | None = None

    def open(self):
        kind = self.get_argument("kind", "gui")
        self.client = Client(self, "view" if kind == "view" else "gui", self.gateway.log)
        self.set_nodelay(True)
        stream = self.ws_connection.stream if self.ws_connection else None
        if stream is not None and stream.socket is not None:  # a stalled browser is seen in seconds
            stream.socket.setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER)
        self.gateway.clients.add(self.client)
        self.client.event(to_json(self.gateway.hello(), separators=(",", ":")))

    async def on_message(self, text):
        try:
            message = parse_message(text)
        except MessageError as exc:
            self.gateway.errors += 1
            self.gateway.log(f"gui: refused a message of {len(text)} characters: {exc}")
            reply = {"type": "error", "field": "message", "message": str(exc)}
        else:
            reply = await handle(self.gateway, self.client, message)
        if reply and self.client is not None:
            self.client.event(to_json(reply))

    def on_close(self):
        if self.client in self.gateway.clients:
            self.gateway.clients.discard(self.client)
            self.gateway.skipped_gone += self.client.skipped
            self.gateway.too_slow += self.client.dropped_reason is not None
