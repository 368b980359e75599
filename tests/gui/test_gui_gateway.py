"""The gateway between the protocol and the browsers, without a browser: vehicle states in
over UDP become samples on the WebSocket; operator requests become OPERATOR_COMMAND
packets, and bad ones an error naming the field with nothing sent."""

from __future__ import annotations

import asyncio
import json
import time

import pytest
from tornado.websocket import websocket_connect

from railride.gui.commands import Settings
from railride.gui.gateway import Gateway
from railride.realtime.link import Endpoint
from railride.realtime.protocol import MsgType, Set, VehicleFlag, VehicleState

pytestmark = [pytest.mark.network]

SETTINGS = Settings(
    line="jungang", vehicle="ttx", strategy="precedence", motion=False, compensation=0.65
)


async def _replies(ws, wanted: str, timeout: float = 10.0) -> dict:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        text = await asyncio.wait_for(ws.read_message(), timeout)
        message = json.loads(text)
        if message["type"] == wanted:
            return message
    raise AssertionError(f"no {wanted!r} message")


async def _scenario():
    sim = Endpoint()  # stands for the dynamics server: sends states, receives commands
    gateway = Gateway(SETTINGS, None, ("127.0.0.1", 0), [sim.address])
    _, port = gateway.listen(("127.0.0.1", 0))
    ws = await websocket_connect(f"ws://127.0.0.1:{port}/ws?kind=gui")
    try:
        hello = await _replies(ws, "hello")
        assert hello["config"]["settings"]["line"] == "jungang"
        assert hello["config"]["can_restart"] is False
        flags = int(VehicleFlag.RUNNING | VehicleFlag.TILT_ENABLED | VehicleFlag.TCU_EXTERNAL)
        for k in range(40):
            state = VehicleState(
                s=100.0 + k,
                km=206.4,
                speed=31.9,
                track_accel=1.0,
                seat_force=(0.0, -0.7, -9.81),
                body_ay=0.4,
                flags=flags,
            )
            sim.send(state, [gateway.link.address], 0.005 * k)
            await asyncio.sleep(0.005)
        sample = (await _replies(ws, "sample"))["d"]
        assert sample["v"] == pytest.approx(31.9) and sample["ay"] == pytest.approx(
            0.4
        )  # the floor's
        assert sample["aq1"] == pytest.approx(0.35) and abs(sample["tw"] / 1e3 - time.time()) < 60

        await ws.write_message(json.dumps({"type": "set", "speed_kmh": 90, "id": 1}))
        reply = await _replies(ws, "ack")
        assert reply["id"] == 1 and reply["settings"]["speed"] == pytest.approx(25.0)
        await asyncio.sleep(0.2)
        commands = [p.message for p in sim.poll() if p.header.type is MsgType.OPERATOR_COMMAND]
        assert len(commands) == 1
        assert commands[0].set == Set.SPEED and commands[0].speed_setpoint == pytest.approx(25.0)

        for message, field in (
            ({"type": "set", "speed_kmh": 500}, "speed_kmh"),
            ({"type": "set", "warp": 9}, "warp"),
            ({"type": "scenario", "strategy": "nulling"}, "strategy"),
            ({"type": "launch"}, "type"),
        ):
            await ws.write_message(json.dumps({**message, "id": 2}))
            reply = await _replies(ws, "error")
            assert reply["field"] == field and reply["message"].startswith(f"{field}: ")
            if field == "strategy":  # a restart this gateway cannot do
                assert "railride simulator" in reply["message"]
        await asyncio.sleep(0.2)
        assert not [p for p in sim.poll() if p.header.type is MsgType.OPERATOR_COMMAND]
        assert gateway.gateway_status()["errors"] == 4
    finally:
        ws.close()
        gateway.close()
        sim.close()


@pytest.mark.slow
def test_gateway_bridges_protocol_and_websocket():
    asyncio.run(_scenario())


async def _choose_a_scenario_file(folder):
    (folder / "mine.toml").write_text(
        'kind = "curving"\nname = "my-run"\nvehicle = "ttx"\n'
        'line = "jungang"\nend_km = 210.0\n'
        "[irregularity]\nenabled = false\n"
        '[tilt]\nstrategy = "nulling"\ncompensation = 0.5\n'
    )
    (folder / "other.toml").write_text('kind = "study"\n')  # not a curving scenario: not offered
    sim = Endpoint()
    restarts = []
    gateway = Gateway(
        SETTINGS,
        folder,
        ("127.0.0.1", 0),
        [sim.address],
        restart=lambda settings, scenario=None: restarts.append((settings, scenario)),
    )
    _, port = gateway.listen(("127.0.0.1", 0))
    ws = await websocket_connect(f"ws://127.0.0.1:{port}/ws?kind=gui")
    try:
        offered = (await _replies(ws, "hello"))["config"]["scenarios"]
        label = f"{folder.name}/mine.toml"
        assert offered == [
            "examples/jungang-nontilting.toml",
            "examples/jungang-tilting.toml",
            label,
        ]
        await ws.write_message(
            json.dumps({"type": "scenario", "file": "../../etc/passwd", "id": 3})
        )
        reply = await _replies(ws, "error")
        assert (
            reply["field"] == "file" and "is not one of the scenarios offered" in reply["message"]
        )
        await ws.write_message(json.dumps({"type": "scenario", "file": label, "id": 4}))
        config = (await _replies(ws, "scenario"))["config"]
        assert config["scenario_file"] == label
        s = config["settings"]
        assert (s["name"], s["strategy"], s["compensation"], s["irregularity"], s["end_km"]) == (
            "my-run",
            "nulling",
            0.5,
            "none",
            210.0,
        )
        [(settings, (scenario, base))] = restarts
        assert settings.name == "my-run" and scenario.name == "my-run" and base == folder.resolve()
        line_start_km = json.loads(gateway.context.line_json)["start_km"]
        assert config["run_end"] == pytest.approx((210.0 - line_start_km) * 1000.0, abs=1.0)
    finally:
        ws.close()
        gateway.close()
        sim.close()


def test_a_scenario_file_is_chosen_from_the_examples_and_the_folder(tmp_path):
    asyncio.run(_choose_a_scenario_file(tmp_path))


async def _stream_at_100_hz():
    sim = Endpoint()
    gateway = Gateway(SETTINGS, None, ("127.0.0.1", 0), [sim.address])
    _, port = gateway.listen(("127.0.0.1", 0))
    ws = await websocket_connect(f"ws://127.0.0.1:{port}/ws?kind=view")

    async def samples(quiet: float = 0.3) -> list[dict]:
        """The samples received until none came for ``quiet`` s."""
        out = []
        try:
            while True:
                message = json.loads(await asyncio.wait_for(ws.read_message(), quiet))
                if message["type"] == "sample":
                    out.append(message["d"])
        except TimeoutError:
            return out

    def state(k: int) -> VehicleState:
        return VehicleState(s=100.0 + k, km=206.4, speed=1.0, flags=int(VehicleFlag.RUNNING))

    try:
        await _replies(ws, "hello")
        # 100 Hz of simulation time: below the 127 Hz the comfort filters need
        for k in range(100):
            sim.send(state(k), [gateway.link.address], 0.01 * k)
            await asyncio.sleep(0.002)
        await samples()
        assert gateway.link.counters.received == 100  # every one, not the first 20
        assert gateway.monitor.comfort.refused is not None
        assert "127 Hz" in gateway.monitor.comfort.refused
        assert [e for e in gateway.log_book.entries.values() if "Cc not computed" in e["text"]]
        # a burst of 10 states between two drains: the sample forwarded is the newest
        for k in range(100, 110):
            sim.send(state(k), [gateway.link.address], 0.01 * k)
        burst = await samples()
        assert burst and len(burst) <= 2 and burst[-1]["s"] == pytest.approx(209.0)
        assert burst[-1]["cy"] is None  # no Cc from a stream too slow for it
        assert gateway.link.counters.received == 110
    finally:
        ws.close()
        gateway.close()
        sim.close()


@pytest.mark.slow
def test_a_100_hz_stream_goes_on_and_the_newest_state_is_forwarded():
    """A stream too slow for the Cc filters gets no Cc (and a log line saying why) but
    goes on: the filters' refusal once ended the gateway's UDP loop at the 20th state
    (the rate is estimated from 20). A burst between two drains of the socket is
    forwarded as its newest state, not its oldest."""
    asyncio.run(_stream_at_100_hz())


async def _a_failing_drain_is_logged_once():
    sim = Endpoint()
    lines: list[str] = []
    gateway = Gateway(SETTINGS, None, ("127.0.0.1", 0), [sim.address], log=lines.append)
    gateway.listen(("127.0.0.1", 0))
    handled = gateway.monitor.packet
    failures = iter(range(3))

    def packet(p, now):  # the first three packets fail, as a bug in handling them would
        if next(failures, None) is not None:
            raise ValueError("planted")
        handled(p, now)

    gateway.monitor.packet = packet
    try:
        for k in range(10):
            sim.send(VehicleState(s=100.0 + k, speed=1.0), [gateway.link.address], 0.005 * k)
            await asyncio.sleep(0.03)  # one drain per state
        await asyncio.sleep(0.2)
        assert gateway.errors == 3
        assert [line for line in lines if "planted" in line] == [
            "gui: error handling datagrams: ValueError: planted"
        ]
        assert gateway.monitor.latest is not None and gateway.monitor.latest["s"] == 109.0
    finally:
        gateway.close()
        sim.close()


@pytest.mark.slow
def test_a_failure_handling_datagrams_is_logged_once_and_the_subscription_goes_on():
    asyncio.run(_a_failing_drain_is_logged_once())
