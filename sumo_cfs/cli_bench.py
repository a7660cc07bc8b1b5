"""The ``sumo_cfs bench`` and ``sumo_cfs networks`` command groups: the benchmarks that print
figures and the rebuild of the bundled networks."""

from __future__ import annotations

from pathlib import Path

import click

from .cli_errors import fail


@click.group()
def bench() -> None:
    """Benchmarks that print figures (a table, then one line of JSON)."""


@bench.command("planner")
@click.option("--repeats", default=3, show_default=True, type=click.IntRange(1, 100),
              help="Runs of each case, pooled.")
@click.option("--solver", "solvers", multiple=True, type=click.Choice(["osqp", "daqp"]),
              help="QP solver to measure (repeatable)  [default: osqp and daqp, side by side].")
@click.option("--quick", is_flag=True, help="One case of each kind (tests and smoke runs).")
def bench_planner(repeats: int, solvers: tuple[str, ...], quick: bool) -> None:
    """Per-vehicle replanning time of CFS-DMPC (and MCCFS) without SUMO, per QP solver."""
    from .bench.planner import main as run

    run(repeats, tuple(dict.fromkeys(solvers)) or ("osqp", "daqp"), quick)


@bench.command("sim")
@click.option("--quick", is_flag=True, help="Small sizes and few steps (tests and smoke runs).")
@click.option("--against", "against", multiple=True, metavar="REV",
              help="A git revision of this repository whose bridge time (case 1) is measured "
                   "beside this code's, in the same run; repeatable.")
def bench_sim(quick: bool, against: tuple[str, ...]) -> None:
    """Co-simulation step time and its SUMO / planning / bridge shares.

    Against controlled and background vehicles, the sublane model's cost, and the real-time
    factor of the mixed-traffic highway."""
    from .bench.sim import main as run

    run(quick, against)


@bench.command("batch")
@click.option("--runs", default=None, type=click.IntRange(1, 10_000),
              help="Runs in the sweep  [default: 40, 4 with --quick].")
@click.option("--quick", is_flag=True, help="Short runs, 4 of them unless --runs says otherwise.")
def bench_batch(runs: int | None, quick: bool) -> None:
    """Wall time of a sweep of short runs on 1 and on 2 local workers, and their ratio."""
    from .bench.batch import main as run

    run(runs or (4 if quick else 40), quick)


@bench.command("inputs")
@click.option("--size-mb", default=100.0, show_default=True, type=click.FloatRange(0.1, 10_000),
              help="Size of the generated route file [MB of XML].")
@click.option("--quick", is_flag=True, help="A 10 MB file (tests and smoke runs).")
def bench_inputs(size_mb: float, quick: bool) -> None:
    """Seconds per 10 MB and resident memory growth of validating a large route file.

    The file (plain and gzipped) is generated in a temporary folder and removed afterwards."""
    from .bench.inputs import main as run

    run(10.0 if quick else size_mb)


def _csv_list(value: tuple[str, ...]) -> list[str]:
    """A repeatable option's values, each of which may be a comma-separated list."""
    return [v.strip() for item in value for v in item.split(",") if v.strip()]


@bench.command("networks")
@click.option("--quick", is_flag=True,
              help="Short runs (15 s unless --duration says otherwise), no dense grid.")
@click.option("--duration", type=click.FloatRange(min=0, min_open=True), default=None,
              help="Simulated seconds per run  [default: 300, 15 with --quick].")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path),
              default=Path("results/bench_networks"), show_default=True,
              help="Folder for the scenarios, the runs and the tables (an earlier bench's runs of "
                   "the same sweep are kept).")
@click.option("--network", "--networks", "names", multiple=True, metavar="NAME[,NAME...]",
              help="Only these corpus networks; repeatable  [default: all of them].")
@click.option("--penetration", "--penetrations", "pens", multiple=True, metavar="P[,P...]",
              help="Penetrations in (0, 1]; repeatable  [default: 0.2, 0.3, 0.5].")
@click.option("--grid-steps", type=click.IntRange(min=0), default=None,
              help="Measured steps of bench sim's dense grid at 250 + 500 and 1000 + 2000 "
                   "vehicles; 0: leave it out  [default: 100, 0 with --quick].")
@click.option("--workers", type=click.IntRange(1, 64), default=2, show_default=True,
              help="Runs at once, each its own process.")
def bench_networks(quick: bool, duration: float | None, out: Path, names: tuple[str, ...],
                   pens: tuple[str, ...], grid_steps: int | None, workers: int) -> None:
    """The corpus of SUMO networks, each at 20 / 30 / 50 % penetration, cfs-dmpc against sumo.

    Prints one row per network and penetration with the judgement's criteria (tracebacks,
    collisions, red-light entries, stopped cars, hand-backs, insertions, speed and time-loss
    ratios to SUMO's drivers on the same files) and the dense grid's rows, then one line of
    JSON; the table also goes to OUT/bench_networks.csv."""
    from .batch.engine import BatchError
    from .bench.networks import main as run
    from .scenarios.corpus import names as corpus_names

    known, chosen = corpus_names(), _csv_list(names)
    for n in chosen:
        if n not in known:
            fail(f"--network: unknown corpus network {n!r}; known: {', '.join(known)}")
    try:
        penetrations = tuple(float(p) for p in _csv_list(pens))
    except ValueError:
        fail(f"--penetration: not a number in {', '.join(pens)}")
    if any(not 0 < p <= 1 for p in penetrations):
        fail("--penetration: each must be in (0, 1]")
    try:
        run(out, duration, quick, tuple(chosen), penetrations, grid_steps, workers)
    except BatchError as exc:
        fail(str(exc))


@click.group()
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
