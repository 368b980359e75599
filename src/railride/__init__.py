"""railride: railway vehicle dynamics and ride comfort.

SI units inside (m, s, kg, N, rad). Axes: x forward, y left, z up; roll about x,
pitch about y, yaw about z (right-handed).
"""

from __future__ import annotations


def __getattr__(name: str) -> str:
    """``railride.__version__``, read on first use: importlib.metadata costs 20–40 ms of
    start-up that only ``railride --version`` needs."""
    if name != "__version__":
        raise AttributeError(f"module 'railride' has no attribute {name!r}")
    from importlib.metadata import PackageNotFoundError, version

    try:  # the one version source is pyproject.toml, read back from the installed metadata
        return version("railride")
    except PackageNotFoundError:  # sources on the path, package not installed
        return "0+unknown"
