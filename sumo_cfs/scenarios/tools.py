"""SUMO's own command-line tools as the scenario builders run them: the installation they come
from, and one checked call that says which tool failed and what it printed."""

from __future__ import annotations

import subprocess
from pathlib import Path


def sumo_home() -> Path:
    """The SUMO installation of the ``eclipse-sumo`` package (its ``tools/`` and ``data/``)."""
    import sumo

    return Path(sumo.SUMO_HOME)


def call(argv: list[str], what: str, cwd: Path | None = None) -> None:
    """Run ``argv`` (the tool ``what``) in ``cwd``; a non-zero exit raises ``RuntimeError`` with
    the command line and the end of the tool's output."""
    done = subprocess.run(argv, capture_output=True, text=True, check=False, cwd=cwd)
    if done.returncode != 0:
        raise RuntimeError(f"{what} failed (exit {done.returncode}):\n{' '.join(argv)}\n"
                           f"{done.stdout[-2000:]}{done.stderr[-2000:]}")
