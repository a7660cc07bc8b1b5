"""How the command line reports bad input."""

from __future__ import annotations

import click


def fail(message: str) -> None:
    """One line on stderr and exit status 2: the convention for bad input."""
    click.echo(f"sumo_cfs: error: {message}", err=True)
    raise SystemExit(2)
