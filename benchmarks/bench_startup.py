"""Start-up of the command line: `railride --help`, `railride curve …` and `railride modes
seed-001` as a user runs them (a fresh interpreter each), against the floor a typer + rich
CLI pays (`python -c "import typer, rich"`) and against importing every command module, as
`railride.cli` did before the commands were registered lazily. Each figure is the best of
RUNS runs: wall time, and the process's CPU time (user + system, steadier on a shared
machine). A second floor is what a typer command that uses numpy cannot go below: typer
converts every parameter through pydantic (``typer._adapters``), and numpy's import. Run:

    PYTHONPATH=src .venv/bin/python benchmarks/bench_startup.py
"""

from __future__ import annotations

import os
import resource
import subprocess
import sys
import time

RUNS = 7
EAGER = (
    "import railride.cli; from railride.cli import COMMANDS; import importlib; "
    "[importlib.import_module('railride.cli.' + m) for m in set(COMMANDS.values())]"
)
CASES = {
    'python -c "import typer, rich"': ["-c", "import typer, rich"],
    # what any typer command with numpy pays: typer converts its parameters through pydantic
    'python -c "import typer, rich, numpy; typer._adapters"': [
        *("-c", "import typer, typer._adapters, rich.console, numpy"),
    ],
    "railride --help": ["-m", "railride", "--help"],
    "railride curve --radius 400 --cant 90 --speed 115": [
        *("-m", "railride", "curve", "--radius", "400", "--cant", "90", "--speed", "115"),
    ],
    "railride modes seed-001": ["-m", "railride", "modes", "seed-001"],
    "every command module imported (before)": ["-c", EAGER],
}


def run(args: list[str]) -> tuple[float, float]:
    """Best wall and CPU seconds of RUNS runs of ``python args``."""
    walls, cpus = [], []
    for _ in range(RUNS):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        start = time.perf_counter()
        subprocess.run([sys.executable, *args], check=True, capture_output=True, env=os.environ)
        walls.append(time.perf_counter() - start)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return min(walls), min(cpus)


def main() -> None:
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores; best of {RUNS}")
    results = {name: run(args) for name, args in CASES.items()}
    floor_wall, floor_cpu = results['python -c "import typer, rich"']
    print("| command | wall s | CPU s | wall / typer+rich |")
    print("|---|---|---|---|")
    for name, (wall, cpu) in results.items():
        print(f"| {name} | {wall:.3f} | {cpu:.3f} | {wall / floor_wall:.1f}× |")


if __name__ == "__main__":
    main()
