"""The gateway's and the viewer's request checks, by real HTTP and WebSocket requests on
127.0.0.1: a Host or Origin that does not name the server, a missing or wrong access
token, files outside the allowed folders, oversized and deeply nested messages."""

from __future__ import annotations

import asyncio
import json
import logging
import re
import signal
import subprocess
import sys
import time
import urllib.error
import urllib.request
from contextlib import contextmanager
from pathlib import Path

import pytest
from tornado.httpclient import HTTPClientError, HTTPRequest
from tornado.httputil import HTTPHeaders, HTTPServerRequest, RequestStartLine
from tornado.websocket import WebSocketClosedError, websocket_connect

from railride.gui.access import LOG_LINE, MAX_DEPTH, MAX_MESSAGE, Access, depth
from railride.gui.commands import Settings
from railride.gui.gateway import Gateway
from railride.gui.viewer import RunFolder, application
from railride.gui.web import serve_http

from .conftest import wait_for

SETTINGS = Settings(
    line="jungang", vehicle="ttx", strategy="precedence", motion=False, compensation=0.65
)
TOKEN = "a-test-token-of-32-characters-xx"

ECHOED = re.compile(r"unknown line .*?: not")  # the echoed value of a refusal


def _get(port: int, path: str = "/", headers: dict | None = None) -> tuple[int, dict, str]:
    """GET http://127.0.0.1:port/path without following redirects: status, headers, body."""

    class NoRedirect(urllib.request.HTTPRedirectHandler):
        def redirect_request(self, *args, **kwargs):
            return None

    request = urllib.request.Request(f"http://127.0.0.1:{port}{path}", headers=headers or {})
    try:
        with urllib.request.build_opener(NoRedirect).open(request, timeout=10) as response:
            return response.status, dict(response.headers), response.read().decode()
    except urllib.error.HTTPError as exc:
        return exc.code, dict(exc.headers), exc.read().decode()


async def _in_thread(*args, **kwargs):
    """`_get` off the event loop the server runs in."""
    return await asyncio.get_running_loop().run_in_executor(None, lambda: _get(*args, **kwargs))


async def _ws(port: int, headers: dict | None = None, path: str = "/ws?kind=gui"):
    return await websocket_connect(
        HTTPRequest(f"ws://127.0.0.1:{port}{path}", headers=headers or {})
    )


async def _reply(ws, wanted: str) -> dict:
    while True:
        text = await asyncio.wait_for(ws.read_message(), 10)
        assert text is not None, "connection closed"
        message = json.loads(text)
        if message["type"] == wanted:
            return message


class _Gateway:
    def __init__(self, tmp_path: Path, token: str | None = None):
        self.lines: list[str] = []
        self.gateway = Gateway(SETTINGS, tmp_path, ("127.0.0.1", 0), [], log=self.lines.append)
        _, self.port = self.gateway.listen(("127.0.0.1", 0), token=token)


def test_host_and_origin_must_name_the_server(tmp_path):
    async def scenario():
        g = _Gateway(tmp_path)
        port = g.port
        try:
            assert (await _in_thread(port, "/api/config"))[0] == 200
            assert (await _in_thread(port, "/", {"Host": f"localhost:{port}"}))[0] == 200
            same = {"Origin": f"http://127.0.0.1:{port}"}
            assert (await _in_thread(port, "/api/status", same))[0] == 200
            # DNS rebinding: the attacker's name resolves to 127.0.0.1; Host and Origin agree
            rebound = {"Host": f"evil.example:{port}", "Origin": f"http://evil.example:{port}"}
            for headers in (
                rebound,
                {"Host": f"evil.example:{port}"},
                {"Host": f"127.0.0.1:{port + 1}"},
                {"Origin": "http://evil.example"},
                {"Origin": "null"},
                {"Origin": f"http://127.0.0.1:{port + 1}"},
            ):
                status, _, body = await _in_thread(port, "/api/config", headers)
                assert status == 403, headers
                assert "settings" not in body
            # a refused request's log line leaves out the query (where a token may be)
            await _in_thread(port, f"/api/config?token={TOKEN}", {"Host": f"evil.example:{port}"})
            with pytest.raises(HTTPClientError) as refused:
                await _ws(port, {"Origin": "http://evil.example"})
            assert refused.value.code == 403
            with pytest.raises(HTTPClientError):
                await _ws(port, rebound)
            ws = await _ws(port, same)
            assert (await _reply(ws, "hello"))["config"]["settings"]["line"] == "jungang"
            ws.close()
            assert all(len(line) <= LOG_LINE + 40 for line in g.lines)
            assert sum("refused GET" in line for line in g.lines) == 9
            assert all(TOKEN not in line for line in g.lines)
        finally:
            g.gateway.close()

    asyncio.run(scenario())


def test_a_token_is_needed_on_every_request_when_configured(tmp_path):
    async def scenario():
        g = _Gateway(tmp_path, token=TOKEN)
        port = g.port
        try:
            assert g.gateway.access.page_url("127.0.0.1") == f"http://127.0.0.1:{port}/"  # a file's
            for path, headers in (
                ("/api/config", {}),
                ("/api/config?token=wrong", {}),
                ("/", {"Authorization": "Bearer wrong"}),
                ("/static/gui.js", {"Cookie": f"railride_token_{port}=wrong"}),
                ("/api/line", {"Cookie": f"railride_token_{port + 1}={TOKEN}"}),
            ):
                status, _, body = await _in_thread(port, path, headers)
                assert status == 401 and "access token" in body, (path, headers)
            status, headers, _ = await _in_thread(port, f"/view?token={TOKEN}&camera=cab")
            assert status == 302 and headers["Location"] == "/view?camera=cab"
            cookie = headers["Set-Cookie"].split(";")[0]
            assert (
                cookie == f"railride_token_{port}={TOKEN}" and "HttpOnly" in headers["Set-Cookie"]
            )
            assert (await _in_thread(port, "/view?camera=cab", {"Cookie": cookie}))[0] == 200
            bearer = {"Authorization": f"Bearer {TOKEN}"}
            assert json.loads((await _in_thread(port, "/api/config", bearer))[2])["settings"]
            for headers in ({}, {"Cookie": f"railride_token_{port}=wrong"}):
                with pytest.raises(HTTPClientError) as refused:
                    await _ws(port, headers)
                assert refused.value.code == 401
            ws = await _ws(port, {"Cookie": cookie})
            assert (await _reply(ws, "hello"))["type"] == "hello"
            ws.close()
            assert all(TOKEN not in line for line in g.lines)
        finally:
            g.gateway.close()

    asyncio.run(scenario())


def _request(host: str, origin: str | None = None, uri: str = "/") -> HTTPServerRequest:
    headers = HTTPHeaders({"Host": host, **({"Origin": origin} if origin else {})})
    return HTTPServerRequest(start_line=RequestStartLine("GET", uri, "HTTP/1.1"), headers=headers)


@pytest.mark.parametrize("bound", ["192.168.7.20", "0.0.0.0", "10.1.2.3"])
def test_beyond_loopback_a_token_is_made_and_checked(bound):
    access = Access.for_bind(bound, 8470)
    assert access.token is not None and len(access.token) >= 32
    assert access.page_url("192.168.7.20") == f"http://192.168.7.20:8470/?token={access.token}"
    assert Access.for_bind(bound, 8470).token != access.token  # random, not a constant
    host = bound if bound != "0.0.0.0" else "192.168.7.20"
    assert access.refusal(_request(f"{host}:8470"))[0] == 401
    assert access.refusal(_request(f"{host}:8470", uri="/?token=nope"))[0] == 401
    assert access.refusal(_request(f"{host}:8470", uri=f"/?token={access.token}")) is None
    assert access.refusal(_request("evil.example:8470", uri=f"/?token={access.token}"))[0] == 403
    assert (
        access.refusal(
            _request(f"{host}:8470", "http://evil.example:8470", uri=f"/?token={access.token}")
        )[0]
        == 403
    )
    assert Access.for_bind("127.0.0.1", 8470).token is None
    assert Access.for_bind("127.0.0.1", 8470, TOKEN).token == TOKEN
    assert Access.for_bind("::1", 8470).token is None


def test_scenario_files_only_from_the_allowed_folders(tmp_path):
    (tmp_path / "mine.toml").write_text("not a line file")

    async def scenario():
        g = _Gateway(tmp_path)
        ws = await _ws(g.port)
        try:
            await _reply(ws, "hello")
            messages = []
            for value in (
                "/etc/passwd",
                "/etc/no-such-file",
                "../../../../etc/passwd",
                "../../../../etc/no-such-file",
                str(tmp_path / ".." / "x.toml"),
            ):
                await ws.write_message(json.dumps({"type": "scenario", "line": value, "id": 1}))
                reply = await _reply(ws, "error")
                assert reply["field"] == "line"
                # the echoed value (shortened with … when long) is the only part that may differ
                messages.append(ECHOED.sub("unknown line VALUE: not", reply["message"]))
            assert len(set(messages)) == 1 and "not a shipped one" in messages[0]
            # a file in the scenario's folder passes the check (this gateway then refuses
            # the restart it would need)
            await ws.write_message(json.dumps({"type": "scenario", "line": "mine.toml", "id": 2}))
            assert "does not own them" in (await _reply(ws, "error"))["message"]
        finally:
            ws.close()
            g.gateway.close()

    asyncio.run(scenario())


def test_oversized_and_deeply_nested_messages_are_refused(tmp_path, caplog):
    async def scenario():
        g = _Gateway(tmp_path)
        try:
            ws = await _ws(g.port)
            await _reply(ws, "hello")
            deep = "[" * 10_000 + "]" * 10_000
            await ws.write_message(deep)
            reply = await _reply(ws, "error")
            assert reply["field"] == "message" and f"deeper than {MAX_DEPTH}" in reply["message"]
            nested = json.dumps({"type": "set", "tilt": [[[[[[[[[True]]]]]]]]]})
            await ws.write_message(nested)
            assert (await _reply(ws, "error"))["field"] == "message"
            big = json.dumps({"type": "set", "speed_kmh": "9" * (MAX_MESSAGE - 100), "id": 3})
            await ws.write_message(big)
            reply = await _reply(ws, "error")
            assert reply["field"] == "speed_kmh"
            assert max(len(line) for line in g.lines) <= LOG_LINE + 40  # not the 64 kB sent
            try:  # the gateway closes the connection after the frame's header, unread
                await ws.write_message(json.dumps({"type": "run", "action": "x" * (9 << 20)}))
            except WebSocketClosedError:
                pass
            assert await asyncio.wait_for(ws.read_message(), 10) is None
            assert ws.close_code in (1009, None)
            assert max(len(line) for line in g.lines) <= LOG_LINE + 40
            ws = await _ws(g.port)  # the gateway serves on
            assert (await _reply(ws, "hello"))["type"] == "hello"
            ws.close()
            assert g.gateway.gateway_status()["errors"] == 3
        finally:
            g.gateway.close()

    with caplog.at_level(logging.ERROR):
        asyncio.run(scenario())
    assert not [r for r in caplog.records if r.exc_info], "an uncaught exception was logged"


def test_depth_ignores_brackets_in_strings():
    assert depth('{"a": "[[[[[[[[[[[[", "b": [1, {"c": "\\"]]]"}]}') == 3
    assert depth("[]") == 1 and depth('"x"') == 0


def test_viewer_checks_host_and_origin(tmp_path):
    (tmp_path / "summary.json").write_text(json.dumps({"scenario": {"name": "t"}}))

    async def scenario():
        lines = []
        server, access = serve_http(
            application(RunFolder(tmp_path)), ("127.0.0.1", 0), log=lines.append
        )
        try:
            assert access.token is None
            port = access.port
            status, _, body = await _in_thread(port, "/api/run")
            assert status == 200 and json.loads(body)["name"] == "t"
            for headers in ({"Host": f"evil.example:{port}"}, {"Origin": "http://evil.example"}):
                assert (await _in_thread(port, "/api/run", headers))[0] == 403
            assert len(lines) == 2
        finally:
            server.stop()

    asyncio.run(scenario())


@contextmanager
def _serving(args: list[str], log: Path, pattern: str):
    """`railride ARGS` serving until the end of the block; the match of ``pattern`` in
    what it prints (its address)."""
    proc = subprocess.Popen([sys.executable, "-m", "railride", *args], stderr=open(log, "w"))
    try:
        end = time.monotonic() + 120
        while not (match := re.search(pattern, log.read_text())):
            assert time.monotonic() < end and proc.poll() is None, log.read_text()
            time.sleep(0.2)
        yield match
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)


@pytest.mark.slow
def test_token_file_is_checked_and_used_by_the_command(tmp_path):
    """`railride viewer --token-file`: a missing or short file is one line naming the
    option, exit 2; a good one guards every request and is never printed."""
    (tmp_path / "summary.json").write_text("{}")
    for content in (None, "short"):
        path = tmp_path / "token.txt"
        if content is not None:
            path.write_text(content)
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "railride",
                "viewer",
                str(tmp_path),
                "--token-file",
                str(path),
                "--http",
                "127.0.0.1:0",
            ],
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == 2 and done.stderr.count("\n") == 1, done.stderr
        assert "--token-file" in done.stderr and "Traceback" not in done.stderr
    (tmp_path / "token.txt").write_text(TOKEN + "\n")
    log = tmp_path / "viewer.stderr"
    with _serving(
        [
            "viewer",
            str(tmp_path),
            "--token-file",
            str(tmp_path / "token.txt"),
            "--http",
            "127.0.0.1:0",
        ],
        log,
        r"at http://127\.0\.0\.1:(\d+)/",
    ) as match:
        port = int(match.group(1))
        assert TOKEN not in log.read_text()
        assert _get(port, "/api/run")[0] == 401
        assert _get(port, "/api/run", {"Authorization": f"Bearer {TOKEN}"})[0] == 200


@pytest.mark.slow
def test_a_browser_gets_in_with_the_token_once(tmp_path, browser):
    """`railride gui --token-file`: the page refuses a browser without the token; opened
    once with ?token=, it lands on the page without it, holds the cookie, and its
    WebSocket connects."""
    (tmp_path / "token.txt").write_text(TOKEN)
    with _serving(
        [
            "gui",
            "--listen",
            "127.0.0.1:0",
            "--http",
            "127.0.0.1:0",
            "--token-file",
            str(tmp_path / "token.txt"),
        ],
        tmp_path / "gui.stderr",
        r"operator GUI at (http://\S+/) ",
    ) as match:
        url = match.group(1)
        browser.get(url)
        assert "access token is needed" in browser.find_element("tag name", "body").text
        browser.get(f"{url}?token={TOKEN}")
        wait_for(browser, "document.body.innerText.includes('connected')", 30)
        assert browser.current_url == url
        cookie = browser.get_cookie(f"railride_token_{url.rsplit(':', 1)[1].strip('/')}")
        assert cookie["value"] == TOKEN and cookie["httpOnly"] and cookie["sameSite"] == "Strict"
