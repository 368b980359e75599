"""Stray and forged datagrams against the dynamics server and the reference TCU (issue 21):
each attack of the issue, then 10⁵ hostile datagrams per node with the node's state
checked against its limits after every batch, and the genuine stream taken up again."""

from __future__ import annotations

import math
import random
import struct
from itertools import islice

import pytest

from railride.realtime.car import RealtimeCar
from railride.realtime.link import Endpoint
from railride.realtime.protocol import (
    BOUNDS,
    LAYOUTS,
    PAYLOADS,
    VERSION,
    Action,
    MsgType,
    OperatorCommand,
    RunState,
    Set,
    TcuSensor,
    TiltCommand,
    TrackPreview,
    decode,
    encode,
)
from railride.realtime.sim_node import SimConfig, SimNode
from railride.realtime.tcu_node import build_tcu, serve
from railride.scenario.curving import CurvingScenario

SCENARIO = CurvingScenario(kind="curving", vehicle="ttx", line="jungang", start_km=206.39)
LINE_SPEED = 115 / 3.6  # m/s, the Jungang line's speed (lines/jungang.toml, issue 21)
MAX_TILT = math.radians(8.0)  # rad, TTX bolster end stop (vehicles/ttx.toml tilt.max_angle_deg)
FUZZ = 100_000


@pytest.fixture(scope="module")
def car():
    return RealtimeCar(SCENARIO, None, 0.001)


def _node(car, tcu):
    car.reset(float(car.line.s_at_km(206.39)), 20.0)
    log = []
    return SimNode(
        car, Endpoint(), SimConfig(tcu=[tcu.address], autostart=True), None, log=log.append
    ), log


def _answer(tcu, node, angle, seq=None):
    """The genuine TCU: answer every sensor packet waiting with ``angle``."""
    for packet in tcu.poll():
        if packet.header.type is MsgType.TCU_SENSOR:
            command = TiltCommand(
                echo_seq=packet.header.seq,
                active=1,
                echo_t_send_ns=packet.header.t_send_ns,
                angle=(angle, angle),
            )
            tcu.send(command, [node.link.address], packet.header.sim_time)


def test_line_speed_is_the_issue_line():
    assert max(v for _, v in RealtimeCar(SCENARIO, None, 0.001).line.speeds) == pytest.approx(
        LINE_SPEED
    )


def test_forged_seq_jump_does_not_take_over_the_tilt(car):
    """The real TCU's session with seq + 2³¹ − 10: the server goes on taking the genuine
    commands, no timeout."""
    tcu = Endpoint()
    node, _ = _node(car, tcu)
    angle = math.radians(3.0)
    for k in range(400):
        node.tick()
        _answer(tcu, node, angle)
        if k == 200:  # the forged datagram, after the genuine TCU's last seq
            seq = tcu._seq[MsgType.TILT_COMMAND] - 1 + 2**31 - 10
            tcu.send_raw(
                encode(TiltCommand(active=1, angle=(0.0, 0.0)), seq, tcu.session, 0, car.t),
                [node.link.address],
            )
    c = node.link.counters
    assert (c.jumps, c.lost, node.events) == (1, 0, 0) and not node.timed_out
    assert node.command == (angle, angle) and car.bolster_angles()[0] > math.radians(1.0)
    tcu.close()
    node.link.close()


def test_speed_setpoint_above_the_line_is_refused(car):
    """OPERATOR_COMMAND with 1e300 (refused by decode) and with 160 m/s (inside the
    protocol's bounds, above the line's 115 km/h: refused by the server)."""
    gui = Endpoint()
    node, log = _node(car, gui)
    for v in (1e300, 160.0, LINE_SPEED + 1e-3):
        gui.send(OperatorCommand(set=Set.SPEED, speed_setpoint=v), [node.link.address], 0.0)
        node.tick()
    assert node.follow_line and car.target == pytest.approx(LINE_SPEED)  # still the line's
    assert node.link.counters.malformed == 1 and node.link.counters.refused == 2
    assert any("31.9444 m/s" in line for line in log)
    for v in (25.0, LINE_SPEED):  # within the line's speed: taken
        gui.send(OperatorCommand(set=Set.SPEED, speed_setpoint=v), [node.link.address], 0.0)
        node.tick()
        assert not node.follow_line and car.target == v
    gui.close()
    node.link.close()


def test_bolster_command_beyond_the_end_stop_is_refused(car):
    tcu = Endpoint()
    node, _ = _node(car, tcu)
    for k in range(100):
        node.tick()
        _answer(tcu, node, MAX_TILT * 1.01 if k < 50 else MAX_TILT)
    assert node.link.counters.refused >= 20 and node.command == (MAX_TILT, MAX_TILT)
    tcu.close()
    node.link.close()


def _hostile(rng: random.Random, session: int):
    """Datagrams for a node: messages of every type with values anywhere inside the
    protocol's bounds (or just outside, or NaN), random or replayed seqs, one of a few
    sessions, byte flips."""
    sessions = [session, session ^ 1, rng.randrange(1, 2**32)]
    sent: list[bytes] = []
    while True:
        mtype = rng.choice(
            (
                MsgType.TILT_COMMAND,
                MsgType.OPERATOR_COMMAND,
                MsgType.TCU_SENSOR,
                MsgType.TRACK_PREVIEW,
                MsgType.TILT_COMMAND,
            )
        )
        values = []
        for name, (code, count, *_rest, enum) in LAYOUTS[mtype].items():
            given = BOUNDS[mtype][name]
            for lo, hi in given if isinstance(given, list) else [given] * count:
                if enum is not None:
                    values.append(rng.choice([e.value for e in enum]))
                elif code not in "fd":
                    hi = min(hi, 2 ** (8 * struct.calcsize(code)) - 1)
                    values.append(
                        rng.randint(max(lo, 0), int(hi))
                        if rng.random() < 0.9
                        else rng.randrange(2 ** (8 * struct.calcsize(code)))
                    )
                else:
                    r = rng.random()
                    x = (
                        rng.uniform(lo, hi)
                        if r < 0.8
                        else (lo, hi)[rng.randrange(2)]
                        if r < 0.9
                        else rng.choice((math.nan, 2.0 * hi + 1.0, 1e30))
                    )
                    values.append(
                        struct.unpack("<f", struct.pack("<f", x))[0]
                        if code == "f" and abs(x) < 3e38
                        else x
                    )
        if mtype is MsgType.OPERATOR_COMMAND and values[0] == Action.PAUSE:
            values[0] = Action.NONE  # a paused server takes no steps: nothing to check
        try:
            payload = PAYLOADS[mtype].pack(*values)
        except (struct.error, OverflowError):
            continue
        seq = rng.randrange(2**32) if rng.random() < 0.5 else rng.randrange(100)
        data = bytearray(
            struct.pack(
                "<4sHHIIQd",
                b"TTXS",
                VERSION,
                mtype,
                seq,
                rng.choice(sessions),
                rng.randrange(2**64),
                rng.uniform(-10, 1e3),
            )
            + payload
        )
        if rng.random() < 0.1:
            data[rng.randrange(len(data))] = rng.randrange(256)
        if sent and rng.random() < 0.1:
            data = bytearray(rng.choice(sent))  # a replay
        sent = (sent + [bytes(data)])[-50:]
        yield bytes(data)


@pytest.mark.slow
def test_fuzz_dynamics_server_stays_within_limits(car):
    """10⁵ hostile datagrams in batches, a tick after each: the speed target never above
    the line's, the applied bolster commands within the end stop, the car's speed within
    the line's, every number finite; afterwards a genuine TCU session is followed again."""
    rng = random.Random(16)
    attacker, tcu = Endpoint(), Endpoint()
    node, _ = _node(car, tcu)
    node.config.timeout = math.inf  # a forged command never times out: the worst case
    datagrams = _hostile(rng, tcu.session)
    for _ in range(FUZZ // 100):
        for data in islice(datagrams, 100):
            attacker.send_raw(data, [node.link.address])
        node.tick()
        assert 0.0 <= car.target <= LINE_SPEED + 1e-9
        assert max(map(abs, node._tilt())) <= MAX_TILT * (1 + 1e-9)
        assert max(map(abs, car.bolster_angles())) <= MAX_TILT * (1 + 1e-9)
        assert -1e-9 <= car.v <= LINE_SPEED + 1.0 and math.isfinite(car.s)
    c = node.link.counters
    assert c.received + c.dropped >= FUZZ * 0.99  # the loopback lost next to nothing
    assert min(c.malformed, c.refused, c.duplicate + c.out_of_order, c.jumps) > 0
    # what the forged OPERATOR_COMMANDs could legitimately change (only a key keeps them
    # out, docs/security.md) is set back, as the operator would
    node.run_state, node.external = RunState.RUNNING, True
    angle = math.radians(2.0)
    for _ in range(300):  # the genuine TCU, a new session: followed from its first packet
        node.tick()
        _answer(tcu, node, angle)
    assert node.command == (angle, angle)
    for e in (attacker, tcu, node.link):
        e.close()


def _old_version(data: bytes) -> bytes:
    """``data`` as a peer on the previous protocol version sends it (header bytes 4–5)."""
    return data[:4] + (VERSION - 1).to_bytes(2, "little") + data[6:]


def test_a_tcu_on_another_protocol_version_is_not_obeyed(car):
    """A TCU answering in version 2: every command dropped and counted, the server stays
    in its safe state (TCU_TIMEOUT, bolsters centred); the version-3 TCU then takes over.
    Sequence: timed out → tilting."""
    tcu = Endpoint()
    node, _ = _node(car, tcu)
    angle = math.radians(3.0)
    sent, old, timed_out = 0, 0, []
    for k in range(600):
        node.tick()
        timed_out.append(node.timed_out)
        for packet in tcu.poll():
            if packet.header.type is MsgType.TCU_SENSOR:
                command = TiltCommand(echo_seq=packet.header.seq, active=1, angle=(angle, angle))
                data = encode(command, sent, tcu.session, 0, packet.header.sim_time)
                tcu.send_raw(data if k >= 300 else _old_version(data), [node.link.address])
                sent, old = sent + 1, old + (k < 300)
    c = node.link.counters
    assert c.version == old > 0 and sent - old - 1 <= c.received <= sent - old  # one in flight
    assert all(timed_out[:300]) and max(map(abs, car.bolster_angles())) > math.radians(0.5)
    sequence = [x for i, x in enumerate(timed_out) if i == 0 or timed_out[i - 1] != x]
    assert sequence == [True, False]


def test_the_tcu_ignores_a_server_on_another_protocol_version():
    tcu, link, server = _tcu(), Endpoint(), Endpoint()
    for k, version in enumerate((VERSION - 1, VERSION)):
        data = encode(_sensor(k), k, server.session, 0, 0.0)
        server.send_raw(data if version == VERSION else _old_version(data), [link.address])
        link.wait_readable(1.0)
        answered = serve(tcu, link, [server.address])
        assert (answered is None) == (version != VERSION)
    assert link.counters.version == 1 and link.counters.received == 1
    server.wait_readable(1.0)
    assert [p.header.type for p in server.poll()] == [MsgType.TILT_COMMAND]
    for e in (link, server):
        e.close()


def _tcu():
    return build_tcu(SCENARIO, None, 0.002)


def _sensor(k: int) -> TcuSensor:
    """A car entering a left-hand curve at 30 m/s (values a TCU sees)."""
    ay = 0.8 * min(k / 200, 1.0)
    return TcuSensor(s=1000.0 + 0.06 * k, speed=30.0, bogie_ay=ay, body_ay=ay * 0.8, body_roll=0.01)


def test_tcu_recovers_from_one_extreme_sensor_packet():
    """One TCU_SENSOR at the protocol's bound (|body_ay| = |bogie_ay| = 100 m/s²): the
    command stays within the end stop and returns to the undisturbed one once the packet
    has left the controller's precedence buffer and filter (before the fix: −2e296 rad on
    every later packet, from 1e300)."""
    clean, hit = _tcu(), _tcu()
    a, b = [], []
    for k in range(3000):  # 6 s at 500 Hz
        m = _sensor(k)
        a.append(clean.command(m, k, 0).angle[0])
        if k == 300:
            m = TcuSensor(s=m.s, speed=m.speed, bogie_ay=100.0, body_ay=100.0, body_roll=0.5)
        b.append(hit.command(m, k, 0).angle[0])
    assert max(map(abs, b)) <= MAX_TILT
    assert max(abs(x - y) for x, y in zip(a[300:], b[300:], strict=True)) > 1e-3  # it did act
    # the precedence strategy's 0.5 Hz critically damped filter (ttx.toml) forgets an
    # impulse as (1 + ωt)·e^(−ωt), ω = π rad/s: 7e-7 of it at ωt = 17 (5.4 s later)
    peak = max(abs(x - y) for x, y in zip(a, b, strict=True))
    assert max(abs(x - y) for x, y in zip(a[2990:], b[2990:], strict=True)) < 1e-4 * peak


def test_tcu_preview_with_zero_spacing_is_refused():
    with pytest.raises(Exception, match="ds"):
        decode(encode(TrackPreview(ds=0.0), 1, 1, 0, 0.0))


@pytest.mark.slow
def test_fuzz_tcu_commands_stay_within_the_end_stop():
    """10⁵ hostile datagrams to the TCU's link in batches, served as `run_tcu` serves
    them: every command it sends within ±8° and finite, the compensation within 0–1."""
    rng = random.Random(17)
    tcu, link, attacker, sim = _tcu(), Endpoint(), Endpoint(), Endpoint()
    datagrams = _hostile(rng, 5)
    answered = 0
    for _ in range(FUZZ // 100):
        for data in islice(datagrams, 100):
            attacker.send_raw(data, [link.address])
        answered += serve(tcu, link, [sim.address]) is not None
        for packet in sim.poll():
            assert all(math.isfinite(x) and abs(x) <= MAX_TILT for x in packet.message.angle)
        assert 0.0 <= tcu.controller.settings.compensation <= 1.0
    c = link.counters
    assert answered >= 20 and c.received + c.dropped >= FUZZ * 0.99
    for e in (link, attacker, sim):
        e.close()


def test_tcu_command_held_at_the_end_stop_under_a_sustained_extreme():
    """2 s of bogie_ay = body_ay = 100 m/s² (inside the protocol's bounds, ten times any
    curve): the command rises to the bolster's end stop and stays there, never beyond."""
    tcu = _tcu()
    angles = [
        tcu.command(
            TcuSensor(s=1000.0 + 0.06 * k, speed=30.0, bogie_ay=100.0, body_ay=100.0), k, 0
        ).angle[0]
        for k in range(1000)
    ]
    assert max(map(abs, angles)) == pytest.approx(MAX_TILT, rel=1e-12)
    assert abs(angles[-1]) == pytest.approx(MAX_TILT, rel=1e-12)


def test_speed_limit_of_a_line_without_a_speed_table_is_the_protocols(car):
    from railride.realtime.car import LINE_SPEED as COLUMN

    saved = car.track[:, COLUMN].copy()
    try:
        car.track[:, COLUMN] = 0.0  # a line without a speed table (car.py fills zeros)
        assert car.speed_max == 160.0  # the protocol's SPEED bound, not a column index
    finally:
        car.track[:, COLUMN] = saved
    assert car.speed_max == pytest.approx(LINE_SPEED)
