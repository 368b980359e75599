"""Nothing the operator must see is dropped: a browser that stops reading (its TCP window
closed, the gateway's writes pending) misses plot samples but gets every event — every
run-state change and every P_CT result, in order — once it reads again; one that falls
further behind than the event queue's bound is disconnected and told why."""

from __future__ import annotations

import asyncio
import base64
import json
import os
import socket
import struct
import time

import pytest
from tornado.websocket import websocket_connect

from railride.gui import clients, web
from railride.gui.commands import Settings
from railride.gui.gateway import Gateway
from railride.gui.geometry import line_payload
from railride.realtime.link import Endpoint
from railride.realtime.protocol import RunState, VehicleFlag, VehicleState
from railride.track.linefile import resolve_line

SETTINGS = Settings(
    line="jungang", vehicle="ttx", strategy="precedence", motion=False, compensation=0.65
)
STEP = 2.0  # m between the vehicle states sent
TOGGLE = 50  # vehicle states between run-state changes


class RawClient:
    """A WebSocket client on a plain socket with a 4 kB receive buffer, read only when
    asked: while it does not read, the gateway's writes to it stay pending."""

    def __init__(self, port: int):
        self.sock = socket.socket()
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
        self.sock.connect(("127.0.0.1", port))
        key = base64.b64encode(os.urandom(16)).decode()
        self.sock.sendall(
            (
                f"GET /ws?kind=gui HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
                "Upgrade: websocket\r\nConnection: Upgrade\r\n"
                f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
            ).encode()
        )
        self.buffer = b""
        while b"\r\n\r\n" not in self.buffer:
            self.buffer += self.sock.recv(4096)
        head, self.buffer = self.buffer.split(b"\r\n\r\n", 1)
        assert head.startswith(b"HTTP/1.1 101"), head

    def _take(self, n: int) -> bytes:
        while len(self.buffer) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError
            self.buffer += chunk
        data, self.buffer = self.buffer[:n], self.buffer[n:]
        return data

    def frame(self) -> tuple[int, bytes]:
        """(opcode, payload) of the next frame (server frames are not masked)."""
        b0, b1 = self._take(2)
        n = b1 & 0x7F
        if n == 126:
            n = struct.unpack(">H", self._take(2))[0]
        elif n == 127:
            n = struct.unpack(">Q", self._take(8))[0]
        return b0 & 0x0F, self._take(n)

    def read_all(self, seconds: float) -> tuple[list[dict], tuple | None]:
        """Every message that arrives within ``seconds``; and the close frame's (code,
        reason) if one came."""
        end = time.monotonic() + seconds
        messages = []
        try:
            while time.monotonic() < end:
                self.sock.settimeout(max(end - time.monotonic(), 0.01))
                opcode, payload = self.frame()
                if opcode == 8:
                    self.sock.close()
                    return messages, (struct.unpack(">H", payload[:2])[0], payload[2:].decode())
                if opcode == 1:
                    messages.append(json.loads(payload))
                elif opcode == 9:  # ping: pong, masked as a client must
                    mask = os.urandom(4)
                    self.sock.sendall(
                        bytes([0x8A, 0x80 | len(payload)])
                        + mask
                        + bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
                    )
        except (TimeoutError, EOFError):
            pass
        return messages, None


def _states(n: int):
    """Vehicle states along the Jungang line from s = 0, run state toggled every `TOGGLE`."""
    flags = int(VehicleFlag.RUNNING | VehicleFlag.TILT_ENABLED | VehicleFlag.TCU_EXTERNAL)
    for k in range(n):
        state = RunState.RUNNING if (k // TOGGLE) % 2 == 0 else RunState.PAUSED
        yield (
            k,
            VehicleState(
                s=STEP * k,
                km=206.4,
                speed=30.0,
                track_accel=1.0,
                body_ay=0.5 + 0.001 * (k % 7),
                seat_rate=(0.01, 0.0, 0.0),
                flags=flags,
                run_state=int(state),
            ),
        )


async def _feed(sim: Endpoint, gateway: Gateway, n: int, batch: int = 100, pause: float = 0.04):
    """``n`` states in batches (well within the gateway's UDP buffer), then a second to
    settle (some 3 s in all on a quiet machine)."""
    for k, state in _states(n):
        sim.send(state, [gateway.link.address], 0.005 * k)
        if k % batch == batch - 1:
            await asyncio.sleep(pause)
    await asyncio.sleep(0.5)


async def _every_event_arrives_after_a_stall():
    line = line_payload(resolve_line("jungang"))
    n = int(line["length"] / STEP)
    sim = Endpoint()
    gateway = Gateway(SETTINGS, None, ("127.0.0.1", 0), [sim.address])
    gateway.ping_s = 120.0  # the raw client answers pings only while it reads: a browser's
    # network stack answers them while its page stalls, so no ping timeout may end the stall
    _, port = gateway.listen(("127.0.0.1", 0))
    fast = await websocket_connect(f"ws://127.0.0.1:{port}/ws?kind=gui")  # reads all along
    seen_fast: list[dict] = []

    async def read_fast():
        while True:
            text = await fast.read_message()
            if text is None:
                return
            seen_fast.append(json.loads(text))

    reader = asyncio.ensure_future(read_fast())
    stalled = await asyncio.get_running_loop().run_in_executor(None, RawClient, port)
    try:
        await _feed(sim, gateway, n)
        client = next(c for c in gateway.clients if c.skipped > 0)  # the stalled one
        assert client.pending is not None and not client.pending.done()  # still behind
        got, closed = await asyncio.get_running_loop().run_in_executor(None, stalled.read_all, 3.0)
    finally:
        reader.cancel()
        fast.close()
        gateway.close()
        sim.close()
    assert closed is None

    def events(messages, kind):
        return [m for m in messages if m["type"] == kind]

    # the line's transitions, all seen from their beginning: one P_CT each, in order
    expected = [(t["curve"], t["which"]) for t in line["transitions"]]
    assert len(expected) == 18
    for messages in (got, seen_fast):
        assert [(r["d"]["curve"], r["d"]["which"]) for r in events(messages, "pct")] == expected
    # every run-state change: RUNNING, PAUSED, RUNNING, … one per `TOGGLE` states
    changes = [m["state"] for m in events(got, "run") if m["connected"]]
    assert changes == [m["state"] for m in events(seen_fast, "run") if m["connected"]]
    assert changes == ["RUNNING" if i % 2 == 0 else "PAUSED" for i in range(len(changes))]
    assert len(changes) == -(-n // TOGGLE)
    # and it missed plot samples: the stall was real
    assert len(events(got, "sample")) < len(events(seen_fast, "sample"))


@pytest.fixture(autouse=True)
def small_send_buffer(monkeypatch):
    """The gateway's kernel send buffer per browser at its minimum: the stall shows within
    a few frames, not after the usual 64 kB."""
    monkeypatch.setattr(web, "SEND_BUFFER", 4096)


@pytest.mark.slow
def test_a_stalled_browser_gets_every_event():
    asyncio.run(_every_event_arrives_after_a_stall())


async def _too_slow_is_disconnected():
    sim = Endpoint()
    gateway = Gateway(SETTINGS, None, ("127.0.0.1", 0), [sim.address])
    _, port = gateway.listen(("127.0.0.1", 0))
    stalled = await asyncio.get_running_loop().run_in_executor(None, RawClient, port)
    try:
        await _feed(sim, gateway, 5000)
        got, closed = await asyncio.get_running_loop().run_in_executor(None, stalled.read_all, 3.0)
        assert closed is not None, got[-3:]
        await asyncio.sleep(0.5)
        assert gateway.gateway_status()["too_slow"] == 1 and not gateway.clients
    finally:
        gateway.close()
        sim.close()
    code, reason = closed
    assert code == clients.TOO_SLOW
    assert reason.startswith("disconnected by the gateway: 20 events waiting (limit 20)")


@pytest.mark.slow
def test_a_browser_that_cannot_keep_up_is_disconnected_and_told_why(monkeypatch):
    monkeypatch.setattr(clients, "EVENT_QUEUE", 20)
    asyncio.run(_too_slow_is_disconnected())
