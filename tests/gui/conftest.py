"""Fixtures for the GUI tests: free loopback ports, `railride simulator` with its GUI on a
test line, headless Chromium (Debian's chromium + chromium-driver, software WebGL),
and a folder for the screenshots kept as test artefacts (tests/gui/artifacts/)."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from railride.realtime.link import free_port_block

HERE = Path(__file__).parent
ARTIFACTS = HERE / "artifacts"
CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"
CHROMEDRIVER = shutil.which("chromedriver") or "/usr/bin/chromedriver"
CHROME_FLAGS = [
    "--headless=new",
    "--no-sandbox",
    "--disable-dev-shm-usage",
    "--disable-gpu",
    "--enable-unsafe-swiftshader",
    "--disable-background-timer-throttling",
    "--disable-renderer-backgrounding",
    "--disable-backgrounding-occluded-windows",
    "--window-size=1500,1100",
]
URL = re.compile(r"gui: operator GUI at (http://\S+/) ")


def _children(pid: int) -> list[int]:
    """Processes whose parent is ``pid`` (from /proc)."""
    out = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
            except OSError:
                continue
            if int(fields[1]) == pid:
                out.append(int(entry.name))
    return out


class Simulator:
    """`railride simulator` on a free base port with the GUI on a free HTTP port."""

    def __init__(self, scenario: Path, logs: Path, duration: float = 400.0):
        self.base = free_port_block(6)
        self.stderr_path = logs / "simulator.stderr"
        self.stdout_path = logs / "simulator.stdout"
        self.output = logs / "output"  # recordings and run reports
        self.proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "railride",
                "simulator",
                str(scenario),
                "--base-port",
                str(self.base),
                "--http",
                "127.0.0.1:0",
                "--duration",
                str(duration),
                "--output",
                str(logs / "output"),
            ],
            stdout=open(self.stdout_path, "w"),
            stderr=open(self.stderr_path, "w"),
            start_new_session=True,
        )
        self.url = self._wait_url(60.0)
        self.children = _children(self.proc.pid)

    def _wait_url(self, timeout: float) -> str:
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            match = URL.search(self.stderr_path.read_text())
            if match:
                return match.group(1)
            if self.proc.poll() is not None:
                break
            time.sleep(0.2)
        raise RuntimeError(
            "the simulator printed no GUI address:\n" + self.stderr_path.read_text()[-3000:]
        )

    def log(self) -> str:
        return self.stderr_path.read_text()

    def stop(self) -> int:
        """SIGINT, wait; whatever it or its children left running is killed."""
        children = set(self.children) | set(_children(self.proc.pid))
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            code = self.proc.wait(timeout=30)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            code = self.proc.wait()
        for pid in children:
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        return code

    def stop_cleanly(self) -> None:
        """Stop; it must exit 0 without a traceback in its log."""
        code = self.stop()
        assert "Traceback" not in self.log(), self.log()[-3000:]
        assert code == 0, self.log()[-3000:]


class GatewayAlone(Simulator):
    """`railride gui` on a scenario with no simulator behind it: the pages get the line
    and the car, and a test gives the 3D view its vehicle states itself (in the page, or
    as datagrams to ``self.udp``, the gateway's UDP address)."""

    def __init__(self, scenario: Path, logs: Path):
        self.stderr_path = logs / "gui.stderr"
        self.stdout_path = logs / "gui.stdout"
        port = free_port_block(2)
        silent = f"127.0.0.1:{port + 1}"  # nobody listens: commands go nowhere
        self.udp = ("127.0.0.1", port)
        bind = f"{self.udp[0]}:{self.udp[1]}"
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "railride", "gui", str(scenario), "--bind", bind]
            + ["--sim", silent, "--tcu", silent, "--motion", "", "--http", "127.0.0.1:0"]
            + ["--output", str(logs / "output")],
            stdout=open(self.stdout_path, "w"),
            stderr=open(self.stderr_path, "w"),
            start_new_session=True,
        )
        self.url = self._wait_url(60.0)
        self.children = []


@pytest.fixture(scope="module")
def gateway_alone(scenario, tmp_path_factory):
    gateway = GatewayAlone(scenario, tmp_path_factory.mktemp("gui-alone"))
    yield gateway
    gateway.stop_cleanly()


@pytest.fixture(scope="session")
def artifacts() -> Path:
    ARTIFACTS.mkdir(exist_ok=True)
    print(f"\nGUI test screenshots in {ARTIFACTS}")
    return ARTIFACTS


@pytest.fixture(scope="module")
def scenario(tmp_path_factory) -> Path:
    """TTX with precedence tilt (C = 0.65) on the long test curve at 130 km/h."""
    folder = tmp_path_factory.mktemp("gui-scenario")
    path = folder / "long-curve.toml"
    path.write_text(
        f'kind = "curving"\nname = "gui-test"\nvehicle = "ttx"\n'
        f'line = "{(HERE / "data" / "long-curve.toml").as_posix()}"\n'
        '[tilt]\nstrategy = "precedence"\ncompensation = 0.65\n'
    )
    return path


@pytest.fixture(scope="module")
def simulator(scenario, tmp_path_factory):
    sim = Simulator(scenario, tmp_path_factory.mktemp("gui-logs"))
    yield sim
    sim.stop_cleanly()


def chrome():
    """Headless Chromium through chromedriver (both from Debian; .ci/run installs them). A
    missing browser fails the test: the GUI is not checked without one."""
    missing = [p for p in (CHROMIUM, CHROMEDRIVER) if not os.path.exists(p)]
    assert not missing, (
        f"the browser tests need Debian's chromium and chromium-driver "
        f"(apt-get install chromium chromium-driver); missing: {missing}"
    )
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    options = webdriver.ChromeOptions()
    options.binary_location = CHROMIUM
    for flag in CHROME_FLAGS:
        options.add_argument(flag)
    driver = webdriver.Chrome(service=Service(CHROMEDRIVER), options=options)
    driver.set_script_timeout(30)
    return driver


@pytest.fixture(scope="module")
def browser():
    driver = chrome()
    yield driver
    driver.quit()


def wait_for(driver, script: str, timeout: float = 30.0, poll: float = 0.2):
    """Evaluate ``script`` (a JS expression) until it is truthy; its value."""
    end = time.monotonic() + timeout
    value = None
    while time.monotonic() < end:
        value = driver.execute_script(f"return ({script});")
        if value:
            return value
        time.sleep(poll)
    raise AssertionError(f"not true within {timeout} s: {script} (last {value!r})")
