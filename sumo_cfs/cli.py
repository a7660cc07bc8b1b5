"""The ``sumo_cfs`` command line."""

from __future__ import annotations

from pathlib import Path

import click


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sumo-cfs")
def main() -> None:
    """SUMO co-simulation with distributed CFS-based MPC planners (CFS-DMPC)."""


@main.group()
def bench() -> None:
    """Benchmarks that print figures (a table, then one line of JSON)."""


@bench.command("planner")
@click.option("--repeats", default=3, show_default=True, type=click.IntRange(1, 100),
              help="Runs of each case, pooled.")
def bench_planner(repeats: int) -> None:
    """Per-vehicle replanning time of CFS-DMPC without SUMO."""
    from .bench.planner import main as run

    run(repeats)


@main.group()
def networks() -> None:
    """The bundled SUMO networks."""


@networks.command("build")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Write the .net.xml files here instead of rebuilding them in place.")
def networks_build(out: Path | None) -> None:
    """Rebuild every bundled .net.xml from its plain-XML sources with netconvert."""
    from .scenarios.networks import build_all

    for path in build_all(out):
        click.echo(path)
