"""Who may talk to the gateway and the offline viewer, checked on every HTTP and WebSocket
request before any handler runs (`Guard`).

- **Host**: the request's ``Host`` header names the bound address and port (DNS
  rebinding sends the attacker's own name, which is refused).
- **Origin**, when the browser sends one: the same check (a page from elsewhere is refused).
- **Token**: required when the server is bound beyond loopback (or a token file is given):
  ``?token=`` once (answered with a cookie and a redirect to the same page without it),
  then the cookie, or an ``Authorization: Bearer`` header for programs. Compared in
  constant time.

Also the bounds on what a browser sends: message size (`MAX_MESSAGE`), JSON nesting
(`MAX_DEPTH`), and the length of any log line quoting it (`clip`).
"""

from __future__ import annotations

import hmac
import ipaddress
import json
import secrets
import socket
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import parse_qsl, urlencode, urlsplit

import tornado.routing
import tornado.web

from railride.errors import InputError

MAX_MESSAGE = 64 * 1024  # bytes: the largest WebSocket message or HTTP body accepted
MAX_DEPTH = 8  # nesting of arrays and objects in a browser message (they are flat)
LOG_LINE = 300  # characters: a log line quoting what a browser sent is cut to this
TOKEN_BYTES = 24  # random bytes of a generated token (32 URL-safe characters)
MIN_TOKEN = 16  # characters a token read from a file must have at least
WILDCARDS = ("0.0.0.0", "::", "")


class MessageError(ValueError):
    """A browser message refused before it is parsed: too deep, or not a JSON object."""


def clip(text: str, limit: int = LOG_LINE) -> str:
    """``text`` cut to ``limit`` characters, saying how long it was.

    Parameters
    ----------
    text : str
        The text, e.g. a message a browser sent.
    limit : int, optional
        Characters kept (default `LOG_LINE`).

    Returns
    -------
    str
        ``text`` itself when short enough, else its first ``limit`` characters and its
        length.

    Examples
    --------
    >>> clip("abcdef", 3)
    'abc… (6 characters)'
    """
    if len(text) <= limit:
        return text
    return f"{text[:limit]}… ({len(text)} characters)"


def depth(text: str, limit: int = MAX_DEPTH) -> int:
    """Nesting depth of the arrays and objects of JSON ``text`` (brackets inside strings
    not counted), scanning no further than the first level past ``limit``.

    Parameters
    ----------
    text : str
        JSON text.
    limit : int, optional
        Depth past which the scan stops (default `MAX_DEPTH`).

    Returns
    -------
    int
        The deepest nesting found: 0 for a scalar; at most ``limit + 1``.

    Examples
    --------
    >>> depth('{"a": [1, "]]"]}')
    2
    """
    deepest = level = 0
    in_string = escaped = False
    for char in text:
        if in_string:
            if escaped:
                escaped = False
            elif char == "\\":
                escaped = True
            elif char == '"':
                in_string = False
        elif char == '"':
            in_string = True
        elif char in "[{":
            level += 1
            deepest = max(deepest, level)
            if deepest > limit:
                return deepest
        elif char in "]}":
            level -= 1
    return deepest


def parse_message(text) -> dict:
    """A browser's WebSocket message as a dict; `MessageError` if it is nested deeper than
    `MAX_DEPTH` or is not a JSON object (never a RecursionError).

    Parameters
    ----------
    text : str or bytes
        The WebSocket message as received (bytes for a binary frame).

    Returns
    -------
    dict
        The JSON object.

    Raises
    ------
    MessageError
        A binary frame, JSON nested deeper than `MAX_DEPTH`, or text that is not a JSON
        object.
    """
    if isinstance(text, bytes):
        raise MessageError("message: expected a text frame with a JSON object")
    if depth(text) > MAX_DEPTH:
        raise MessageError(f"message: JSON nested deeper than {MAX_DEPTH} levels")
    try:
        message = json.loads(text)
    except ValueError:
        message = None
    if not isinstance(message, dict):
        raise MessageError("message: not a JSON object")
    return message


def is_loopback(host: str) -> bool:
    """Whether ``host`` is a loopback address or ``localhost``.

    Parameters
    ----------
    host : str
        An IP address or host name.

    Returns
    -------
    bool
        True for 127.0.0.0/8, ::1 and ``localhost``.

    Examples
    --------
    >>> is_loopback("127.0.0.2"), is_loopback("0.0.0.0")
    (True, False)
    """
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return host == "localhost"


def _ip(name: str) -> bool:
    try:
        ipaddress.ip_address(name)
    except ValueError:
        return False
    return True


def read_token(path: Path) -> str:
    """The access token in file ``path`` (surrounding white space stripped).

    Parameters
    ----------
    path : Path
        The token file (``--token-file``).

    Returns
    -------
    str
        The token.

    Raises
    ------
    InputError
        A file that cannot be read, or does not hold one token of at least `MIN_TOKEN`
        characters without spaces (key ``--token-file``).
    """
    try:
        token = Path(path).read_text().strip()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(
            f"cannot read the token file {str(path)!r}: {exc}", key="--token-file"
        ) from None
    if len(token) < MIN_TOKEN or any(c.isspace() for c in token):
        raise InputError(
            f"{str(path)!r} must hold one token of at least {MIN_TOKEN} characters without spaces",
            key="--token-file",
        )
    return token


def new_token() -> str:
    """A new random access token: `TOKEN_BYTES` random bytes, URL-safe (32 characters).

    Returns
    -------
    str
        The token.
    """
    return secrets.token_urlsafe(TOKEN_BYTES)


@dataclass(frozen=True)
class Access:
    """The checks for a server bound on ``host``:``port``; ``token`` None: none needed.

    Attributes
    ----------
    host : str
        The address the server is bound on (a wildcard ``0.0.0.0`` or ``::`` too).
    port : int
        Its TCP port.
    token : str or None
        The token every request must carry, or None.
    generated : bool
        Whether the token was made here (then printed in the address), not read from a file.
    """

    host: str
    port: int
    token: str | None = None
    generated: bool = False  # made here (then printed in the address), not read from a file

    @classmethod
    def for_bind(cls, host: str, port: int, token: str | None = None) -> Access:
        """Loopback needs no token unless one is given; anything else gets ``token`` or a
        new random one.

        Parameters
        ----------
        host : str
            The address the server is bound on.
        port : int
            Its TCP port.
        token : str or None, optional
            A token read from a file.

        Returns
        -------
        Access
            The checks.
        """
        if token is None and not is_loopback(host):
            return cls(host, port, new_token(), generated=True)
        return cls(host, port, token)

    @property
    def cookie(self) -> str:
        return f"railride_token_{self.port}"

    def names(self, name: str) -> bool:
        """Whether host name ``name`` (from Host or Origin) addresses this server.

        Parameters
        ----------
        name : str
            A host name or IP literal (brackets of an IPv6 literal allowed).

        Returns
        -------
        bool
            Whether it names this server.
        """
        name = name.lower().strip("[]")
        bound = self.host.lower()
        if name == bound or (name == "localhost" and bound in ("127.0.0.1", "::1")):
            return True
        if bound in WILDCARDS:  # any address of the machine: IP literals and its own names
            return _ip(name) or name in ("localhost", *_own_names())
        return not is_loopback(bound) and name in _own_names()

    def _authority(self, text: str) -> bool:
        """Whether ``host[:port]`` names this server's address and port."""
        try:
            parts = urlsplit("//" + text)
            port = parts.port if parts.port is not None else 80
        except ValueError:
            return False
        return parts.hostname is not None and port == self.port and self.names(parts.hostname)

    def refusal(self, request) -> tuple[int, str] | None:
        """(HTTP status, reason) if ``request`` must be refused, else None.

        Parameters
        ----------
        request : tornado.httputil.HTTPServerRequest
            The request.

        Returns
        -------
        tuple of (int, str) or None
            403 for a Host or Origin that does not name this server, 401 without the token; None
            for a request that passes.
        """
        host = request.headers.get("Host", "")
        if not self._authority(host):
            return (
                403,
                f"Host {clip(host, 80)!r} does not name this server ({self.host}:{self.port})",
            )
        origin = request.headers.get("Origin")
        if origin is not None:
            parts = urlsplit(origin)
            if parts.scheme not in ("http", "ws") or not self._authority(parts.netloc):
                return 403, f"Origin {clip(origin, 80)!r} is not this server"
        if self.token is not None and not self.authorised(request):
            return 401, (
                "an access token is needed: open the address the server printed at "
                "start (…/?token=…)"
            )
        return None

    def presented(self, request) -> str | None:
        """The token the request carries: query, Authorization header or cookie.

        Parameters
        ----------
        request : tornado.httputil.HTTPServerRequest
            The request.

        Returns
        -------
        str or None
            The token presented, or None.
        """
        query = dict(parse_qsl(request.query)).get("token")
        if query is not None:
            return query
        auth = request.headers.get("Authorization", "")
        if auth.startswith("Bearer "):
            return auth[len("Bearer ") :].strip()
        cookie = request.cookies.get(self.cookie)
        return None if cookie is None else cookie.value

    def authorised(self, request) -> bool:
        """Whether ``request`` presents this server's token (compared in constant time).

        Parameters
        ----------
        request : tornado.httputil.HTTPServerRequest
            The request.

        Returns
        -------
        bool
            False too when no token is set.
        """
        given, token = self.presented(request), self.token
        return (
            given is not None
            and token is not None
            and hmac.compare_digest(given.encode(), token.encode())
        )

    def page_url(self, shown: str) -> str:
        """The address to print: with the token when it was made here (one from a file
        the user has already).

        Parameters
        ----------
        shown : str
            The host to show (an IPv6 literal gets its brackets).

        Returns
        -------
        str
            ``http://HOST:PORT/``, with ``?token=`` when the token was generated.
        """
        host = f"[{shown}]" if ":" in shown else shown
        return f"http://{host}:{self.port}/" + (f"?token={self.token}" if self.generated else "")


def _own_names() -> tuple[str, ...]:
    names = {socket.gethostname().lower(), socket.getfqdn().lower()}
    return tuple(n for n in names if n)


class _Refused(tornado.web.RequestHandler):
    def initialize(self, status: int, reason: str, log):
        self.status, self.reason, self.log = status, reason, log

    def prepare(self):  # the path without its query, where a token may be
        self.log(
            clip(
                f"gui: refused {self.request.method} {self.request.path} from "
                f"{self.request.remote_ip}: {self.reason}"
            )
        )
        self.set_status(self.status)
        self.set_header("Content-Type", "text/plain; charset=utf-8")
        self.finish(self.reason + "\n")


class _TokenCookie(tornado.web.RequestHandler):
    """A request carrying ``?token=``: the cookie set, then the same address without it."""

    def initialize(self, access: Access):
        self.access = access

    def prepare(self):
        self.set_cookie(self.access.cookie, self.access.token, httponly=True, samesite="Strict")
        rest = [(k, v) for k, v in parse_qsl(self.request.query) if k != "token"]
        self.redirect(self.request.path + (f"?{urlencode(rest)}" if rest else ""))


class Guard(tornado.routing.Router):
    """``application`` behind the `Access` checks: every request passes them first.

    Parameters
    ----------
    application : tornado.web.Application
        The application guarded.
    access : Access
        The checks.
    log : callable
        Takes one line (str) saying what was refused.
    """

    def __init__(self, application: tornado.web.Application, access: Access, log):
        self.application, self.access, self.log = application, access, log

    def find_handler(self, request, **kwargs):
        """The handler of ``request``: a refusal, the token cookie's redirect, or the application's.

        Parameters
        ----------
        request : tornado.httputil.HTTPServerRequest
            The request.
        **kwargs
            Passed to the application's `find_handler`.

        Returns
        -------
        tornado.web._HandlerDelegate
            The delegate handling the request.
        """
        refused = self.access.refusal(request)
        if refused is not None:
            return self.application.get_handler_delegate(
                request, _Refused, {"status": refused[0], "reason": refused[1], "log": self.log}
            )
        upgrade = request.headers.get("Upgrade", "").lower() == "websocket"
        if (
            self.access.token is not None
            and not upgrade
            and request.method == "GET"
            and "token" in dict(parse_qsl(request.query))
        ):
            return self.application.get_handler_delegate(
                request, _TokenCookie, {"access": self.access}
            )
        return self.application.find_handler(request, **kwargs)
