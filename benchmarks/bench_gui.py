"""The GUI's cost to the real-time loop, and the delay from a vehicle state to its display.

`railride simulator` (default scenario: TTX on the Jungang line) with its GUI on loopback;
after a warm-up, four phases of equal length, the dynamics server's overrun count read
from its SUBSYSTEM_STATUS (through the gateway's /api/status) at the start and end of each:

1. no browser;
2. the operator GUI and the 3D view (adaptive resolution) open in headless Chromium (two
   windows) — the display delay is measured in the pages: from the dynamics server's
   send time of a VEHICLE_STATE (its CLOCK_MONOTONIC stamp moved to the wall clock) to
   the start of the frame after the first one that shows it (by then the browser has
   drawn that one: `render` and the readouts' update only queue the work);
3. browsers opened and closed, one every 3 s;
4. a stalled browser: a WebSocket client that never reads (the gateway skips its frames,
   then drops it when it misses the WebSocket pings);
5. the dome pages (docs/dome.md): the fisheye domemaster (180°, adaptive resolution) and
   the three projector pages of the shipped seed-000 calibration (four windows), frame
   rate and display delay measured as in phase 2, and how far the projector pages are
   apart: per page the median of (simulation time drawn − the frame's wall-clock time)
   from its frame log (``window.railride.drawn``), and the spread of those medians
   (the pages' clocks against each other; 0 when they draw the same instant together).

Chromium runs without the capability to raise its priority (as root it would lift its
GPU and browser processes to nice −8, above the real-time loop), at ``--browser-nice``
(0 by default): on this 2-core machine it shares the cores with the 1 kHz loop, where a
visualisation PC would be a host of its own. WebGL is software (SwiftShader). Prints
the figures of one run. Usage: python benchmarks/bench_gui.py [--phase 60]
[--phases 1,2,3,4,5]
"""

from __future__ import annotations

import argparse
import base64
import json
import os
import re
import signal
import socket
import stat
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

CHROMIUM, CHROMEDRIVER = "/usr/bin/chromium", "/usr/bin/chromedriver"
FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-dev-shm-usage",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows",
    "--window-size=1280,720",
]


def free_base(n: int = 6) -> int:
    for _ in range(50):
        probe = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        probe.bind(("127.0.0.1", 0))
        base = probe.getsockname()[1]
        probe.close()
        try:
            socks = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(n)]
            for i, s in enumerate(socks):
                s.bind(("127.0.0.1", base + i))
            for s in socks:
                s.close()
            return base
        except OSError:
            continue
    raise RuntimeError("no free ports")


def status(url: str) -> dict:
    with urllib.request.urlopen(url + "api/status", timeout=5) as r:
        return json.loads(r.read())


def overruns(url: str) -> int:
    return int(status(url)["dynamics"]["overruns"])


def cpu_seconds(pid: int) -> float:
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def browser(nice: int):
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    wrapper = Path(tempfile.gettempdir()) / f"railride-nice-chromium-{nice}.sh"
    # without CAP_SYS_NICE: as root, Chromium would raise its GPU and browser processes to
    # nice −8, above the real-time loop
    wrapper.write_text(
        f"#!/bin/sh\nexec setpriv --bounding-set -sys_nice --inh-caps -sys_nice "
        f'nice -n {nice} {CHROMIUM} "$@"\n'
    )
    wrapper.chmod(wrapper.stat().st_mode | stat.S_IXUSR)
    options = webdriver.ChromeOptions()
    options.binary_location = str(wrapper)
    for flag in FLAGS:
        options.add_argument(flag)
    return webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)


def stalled_client(url: str) -> socket.socket:
    """A WebSocket handshake, then never a read (receive buffer kept small)."""
    host, port = re.match(r"http://([^:/]+):(\d+)/", url).groups()
    sock = socket.socket()
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
    sock.connect((host, int(port)))
    key = base64.b64encode(os.urandom(16)).decode()
    sock.sendall(
        (
            f"GET /ws?kind=gui HTTP/1.1\r\nHost: {host}:{port}\r\nUpgrade: websocket\r\n"
            f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n"
        ).encode()
    )
    return sock


def percentiles(values) -> str:
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return "no samples"
    p50, p99, top = np.percentile(a, [50, 99, 100])
    return f"p50 {p50:.0f} ms, p99 {p99:.0f} ms, max {top:.0f} ms (n = {a.size})"


def step_offsets(pages: dict) -> str:
    """The projector pages against each other: each page's median of (simulation time
    drawn − wall-clock time) at its frames (ms, relative to the first page's), and the
    spread of the medians; "" for fewer than two pages."""
    medians = {}
    for name, data in pages.items():
        log = np.array(data.get("drawn") or [], dtype=float).reshape(-1, 3)
        if len(log):
            medians[name] = float(np.median(1e3 * log[:, 1] - log[:, 0]))
    if len(medians) < 2:
        return ""
    first = next(iter(medians.values()))
    rows = ", ".join(f"{name} {m - first:+.0f} ms" for name, m in medians.items())
    return f"median offsets {rows}; spread {max(medians.values()) - min(medians.values()):.0f} ms"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--phase", type=float, default=60.0, help="seconds per phase")
    parser.add_argument("--warmup", type=float, default=10.0, help="seconds before measuring")
    parser.add_argument("--browser-nice", type=int, default=0)
    parser.add_argument("--phases", default="1,2,3,4,5", help="which phases to run")
    args = parser.parse_args()
    chosen = {int(k) for k in args.phases.split(",")}
    base = free_base()
    total = args.warmup + len(chosen) * (args.phase + 60) + 300  # s; stopped at the end anyway
    log = tempfile.NamedTemporaryFile("w+", suffix=".log", delete=False)
    sim = subprocess.Popen(
        [
            sys.executable,
            "-m",
            "railride",
            "simulator",
            "--autostart",
            "--base-port",
            str(base),
            "--http",
            "127.0.0.1:0",
            "--duration",
            str(total),
        ],
        stdout=subprocess.DEVNULL,
        stderr=log,
        start_new_session=True,
    )
    try:
        url = None
        for _ in range(300):
            match = re.search(r"operator GUI at (http://\S+/) ", Path(log.name).read_text())
            if match:
                url = match.group(1)
                break
            time.sleep(0.2)
        assert url, Path(log.name).read_text()
        time.sleep(args.warmup)
        for _ in range(600):  # the dynamics server's first status (≤ 2 min on a loaded machine)
            if status(url)["dynamics"].get("overruns") is not None:
                break
            time.sleep(0.2)
        rows = []

        def phase(name, run, number):
            if number not in chosen:
                return
            o0, c0, t0 = overruns(url), cpu_seconds(sim.pid), time.monotonic()
            extra = run()
            o1, c1, t1 = overruns(url), cpu_seconds(sim.pid), time.monotonic()
            rows.append((name, o1 - o0, 100 * (c1 - c0) / (t1 - t0), extra))

        phase("no browser", lambda: time.sleep(args.phase), 1)

        def open_pages(pages):
            """Open ``pages`` (name → path), one window each; their figures."""
            driver = browser(args.browser_nice)
            try:
                handles = {}
                for name, path in pages.items():
                    if handles:
                        driver.switch_to.new_window("window")
                    driver.get(url + path)
                    handles[name] = driver.current_window_handle
                time.sleep(5.0)
                for handle in handles.values():
                    driver.switch_to.window(handle)
                    driver.execute_script(
                        "window.railride.delays.length = 0; window.railride.frames = 0;"
                        " window.railride.drawn.length = 0;"
                    )
                time.sleep(args.phase - 5.0)
                out = {}
                for name, handle in handles.items():
                    driver.switch_to.window(handle)
                    out[name] = driver.execute_script(
                        "return {delays: window.railride.delays, frames: window.railride.frames,"
                        " drawn: window.railride.drawn,"
                        " scale: window.railrideView ? window.railrideView.resolution.scale : null}"
                    )
                return out
            finally:
                driver.quit()

        phase("GUI + 3D view open", lambda: open_pages({"GUI": "", "3D view": "view"}), 2)

        def open_close():
            end = time.monotonic() + args.phase
            n = 0
            while time.monotonic() < end - 3:
                driver = browser(args.browser_nice)
                driver.get(url)
                time.sleep(1.5)
                driver.quit()
                n += 1
                time.sleep(1.5)
            time.sleep(max(end - time.monotonic(), 0))
            return {"browsers": n}

        phase("browsers opened and closed", open_close, 3)

        def stall():
            skipped = status(url)["gui"]["skipped"]
            sock = stalled_client(url)
            time.sleep(args.phase)
            gui = status(url)["gui"]
            sock.close()
            return {
                "frames skipped for it": gui["skipped"] - skipped,
                "still connected (dropped after the WebSocket ping timeout)": gui["clients"] > 0,
            }

        phase("stalled WebSocket client", stall, 4)
        dome_pages = {"dome 180°": "view?projection=dome"} | {
            f"proj. {name}": f"view?projection=dome&projector={name}"
            for name in ("centre", "left", "right")
        }
        phase("dome pages open", lambda: open_pages(dome_pages), 5)
        final = status(url)
    finally:
        sim.send_signal(signal.SIGINT)
        try:
            sim.wait(timeout=30)
        except subprocess.TimeoutExpired:
            sim.kill()
    phase_s = args.phase
    print(
        f"bench_gui: railride simulator (TTX, Jungang, 1 kHz) + gateway on loopback, "
        f"{phase_s:.0f} s per phase after {args.warmup:.0f} s warm-up, Chromium at nice {args.browser_nice}"
    )
    for name, n, cpu, extra in rows:
        print(f"  {name:28s} overruns {n:6d}   gateway CPU {cpu:5.1f} %")
        if isinstance(extra, dict) and all(isinstance(v, dict) for v in extra.values()):
            for page, data in extra.items():
                fps = data["frames"] / (phase_s - 5.0)
                scale = f" at {100 * data['scale']:.0f} % resolution" if data.get("scale") else ""
                print(
                    f"      {page:13s} display delay {percentiles(data['delays'])}; {fps:.1f} frames/s{scale}"
                )
            in_step = step_offsets({k: v for k, v in extra.items() if k.startswith("proj.")})
            if in_step:
                print(f"      projector pages in step: {in_step}")
        elif extra:
            print(f"      {extra}")
    d = final["dynamics"]
    print(
        f"  dynamics at the end: loop {d.get('loop_hz')} Hz, overruns {d.get('overruns')} in total, "
        f"step max {d.get('step_max_ms')} ms, state {d.get('state_hz')} Hz, lost {d.get('state_lost')}"
    )
    os.unlink(log.name)


if __name__ == "__main__":
    main()
