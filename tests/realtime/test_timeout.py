"""TCU timeout: when tilt commands stop, the tilt returns to centre rate-limited and the
event is reported (in-process dynamics node, stepped without pacing)."""

from __future__ import annotations

import math
from itertools import pairwise

import pytest

from railride.realtime.car import RealtimeCar
from railride.realtime.link import Endpoint
from railride.realtime.protocol import MsgType, TiltCommand, VehicleFlag
from railride.realtime.sim_node import SimConfig, SimNode
from railride.scenario.curving import CurvingScenario


@pytest.fixture(scope="module")
def car():
    return RealtimeCar(CurvingScenario(kind="curving", vehicle="ttx", line="jungang"), None, 0.001)


@pytest.mark.slow
def test_tilt_returns_to_centre_rate_limited(car):
    tcu, view = Endpoint(), Endpoint()
    log = []
    node = SimNode(
        car,
        Endpoint(),
        SimConfig(tcu=[tcu.address], subscribers=[view.address]),
        None,
        log=log.append,
    )
    angle = math.radians(4.0)
    references, states = [], []
    for k in range(2500):  # 2.5 s: commands for the first second only
        node.tick()
        for packet in tcu.poll():
            if packet.header.type is MsgType.TCU_SENSOR and k < 1000:
                tcu.send(
                    TiltCommand(
                        echo_seq=packet.header.seq,
                        active=1,
                        echo_t_send_ns=packet.header.t_send_ns,
                        angle=(angle, angle),
                    ),
                    [node.link.address],
                    packet.header.sim_time,
                )
        references.append(car.servo[2, 0])  # the rate-limited reference
        states += [p.message for p in view.poll() if p.header.type is MsgType.VEHICLE_STATE]
    step = car.spec.max_rate * car.dt
    assert max(abs(b - a) for a, b in pairwise(references)) <= step * (1 + 1e-9)
    assert node.events == 1 and node.timed_out
    assert any("returning to centre" in line for line in log)
    peak = max(references)
    assert peak > math.radians(3.0)  # the commands were applied
    assert abs(car.bolster_angles()[0]) < math.radians(0.05)  # back at centre
    after = references.index(peak)
    assert references[after + 100] > 0.5 * peak  # not a jump: 0.1 s later still tilted
    flagged = [bool(s.flags & VehicleFlag.TCU_TIMEOUT) for s in states]
    assert not all(flagged) and flagged[-1]
    for e in (tcu, view, node.link):
        e.close()
