"""The real-time commands of the README's 'What you can do' table (the rest:
test_readme_commands.py), run once as a user would: each exits 0 and what it prints is
read with a strict parser and checked against what was sent or asked for."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time

import pytest

from railride.realtime.link import free_port_block

from helpers.commands import Server, railride, strict

pytestmark = pytest.mark.slow


def test_gui(tmp_path):
    listen = free_port_block(1)
    server = Server(
        ["gui", "--listen", f"127.0.0.1:{listen}", "--http", "127.0.0.1:0"],
        tmp_path,
        r"gui: operator GUI at (http://\S+/) ",
    )
    try:
        assert b"<html" in server.get("/").lower()
        config = strict(server.get("/api/config").decode())
        assert config["settings"]["line"] == "jungang" and config["can_restart"] is False
    finally:
        assert server.stop() in (0, 130, -signal.SIGTERM)


def test_simulator_record_replay_decode(tmp_path):
    base = free_port_block(6)
    done = railride(
        "simulator",
        "--no-gui",
        "--autostart",
        "--duration",
        3,
        "--record",
        "cap.bin",
        "--base-port",
        base,
        cwd=tmp_path,
    )
    summary = next(line for line in done.stdout.splitlines() if line.startswith("summary sim "))
    sim = strict(summary.split(" ", 2)[2])
    assert sim["speed"] == pytest.approx(115 / 3.6)
    assert sim["s_end"] - sim["s_start"] == pytest.approx(sim["speed"] * sim["sim_time"], rel=0.02)
    recorded = railride("decode", "cap.bin", cwd=tmp_path).stdout.splitlines()
    states = sum(" VEHICLE_STATE " in line for line in recorded)
    assert states > 100
    port = free_port_block(1)
    recorder = subprocess.Popen(
        [sys.executable, "-m", "railride", "record", "again.bin", "--bind", f"127.0.0.1:{port}"],
        cwd=tmp_path,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        time.sleep(3.0)  # the recorder's import and bind
        railride("replay", "cap.bin", "--to", f"127.0.0.1:{port}", "--pace", 10, cwd=tmp_path)
        time.sleep(1.0)
    finally:
        recorder.send_signal(signal.SIGTERM)
        recorder.wait(timeout=30)
    again = railride("decode", "again.bin", cwd=tmp_path).stdout.splitlines()
    assert sum(" VEHICLE_STATE " in line for line in again) == states


def test_sim_and_tcu_alone(tmp_path):
    base = free_port_block(2)
    sim, tcu = f"127.0.0.1:{base}", f"127.0.0.1:{base + 1}"
    node = subprocess.Popen(
        [sys.executable, "-m", "railride", "tcu", "--bind", tcu, "--sim", sim],
        cwd=tmp_path,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        done = railride("sim", "--bind", sim, "--tcu", tcu, "--duration", 2, cwd=tmp_path)
    finally:
        node.send_signal(signal.SIGTERM)
        out, err = node.communicate(timeout=30)
    assert node.returncode in (0, 130), err
    commands = strict(
        next(line for line in out.splitlines() if line.startswith("summary tcu ")).split(" ", 2)[2]
    )
    sim_summary = strict(
        next(line for line in done.stdout.splitlines() if line.startswith("summary sim ")).split(
            " ", 2
        )[2]
    )
    assert commands["commands"] > 0 and sim_summary["timeouts"] == 0


def _sim_summary(text: str) -> dict:
    return strict(
        next(line for line in text.splitlines() if line.startswith("summary sim ")).split(" ", 2)[2]
    )


def test_operator(tmp_path):
    """The dynamics server waits READY at the start; `railride operator start` drives off."""
    moved = {}
    for start in (False, True):
        base = free_port_block(2)
        sim = f"127.0.0.1:{base}"
        node = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "railride",
                "sim",
                "--bind",
                sim,
                "--tcu",
                f"127.0.0.1:{base + 1}",
                "--internal-tcu",
                "--duration",
                "8",
            ],
            cwd=tmp_path,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        try:
            time.sleep(4.0)  # imports, the line's tables, the first steps
            if start:
                railride("operator", "start", "--sim", sim, cwd=tmp_path)
            out, err = node.communicate(timeout=120)
        finally:
            if node.poll() is None:
                node.kill()
        summary = _sim_summary(out)
        moved[start] = summary["s_end"] - summary["s_start"]
    assert moved[False] == 0.0  # READY: at rest until the operator starts the run
    assert moved[True] > 1.0  # m: started, it drives off along the line


def test_relay():
    """`railride relay` as the README shows it, with every datagram duplicated (100 %) and
    none lost: 10 datagrams sent through it arrive 20 times with their bytes unchanged, and
    Ctrl-C prints the route's counters (as JSON) and exits 0."""
    import socket

    listen = free_port_block(2)
    target = listen + 1
    receiver = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    receiver.bind(("127.0.0.1", target))
    receiver.settimeout(0.2)
    sender = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    relay = subprocess.Popen(
        [sys.executable, "-m", "railride", "relay", "--route",
         f"127.0.0.1:{listen}=127.0.0.1:{target}", "--delay", "2", "--duplicate", "100"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    got: list[bytes] = []
    try:
        deadline = time.monotonic() + 60
        while not got and time.monotonic() < deadline:  # until the relay is up
            sender.sendto(b"probe", ("127.0.0.1", listen))
            try:
                got.append(receiver.recv(2048))
            except TimeoutError:
                pass
        assert got, "the relay forwarded nothing"
        time.sleep(0.5)
        while True:  # the probes still in flight
            try:
                receiver.recv(2048)
            except TimeoutError:
                break
        payloads = [f"datagram {i}".encode() for i in range(10)]
        for p in payloads:
            sender.sendto(p, ("127.0.0.1", listen))
        got = []
        while True:
            try:
                got.append(receiver.recv(2048))
            except TimeoutError:
                break
    finally:
        relay.send_signal(signal.SIGINT)
        stdout, stderr = relay.communicate(timeout=30)
        sender.close()
        receiver.close()
    assert sorted(got) == sorted(payloads * 2)
    assert relay.returncode == 0, stderr
    line = next(x for x in stdout.splitlines() if x.startswith("summary relay "))
    (route,) = json.loads(line.removeprefix("summary relay "))["routes"]
    assert route["dropped"] == 0 and route["duplicated"] == route["received"] >= 10
    assert route["sent"] == 2 * route["received"]
