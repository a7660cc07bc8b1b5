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


def _fail(message: str) -> None:
    """One line on stderr and exit status 2: the convention for bad input."""
    click.echo(f"sumo_cfs: error: {message}", err=True)
    raise SystemExit(2)


def _load(config: Path, seed: int | None = None):
    from .config import ConfigError, load

    try:
        return load(config, {"sim.seed": seed} if seed is not None else None)
    except ConfigError as exc:
        _fail(str(exc))


@main.command("validate")
@click.argument("config", type=click.Path(path_type=Path))
def validate(config: Path) -> None:
    """Check CONFIG (keys, types, ranges, files) and the vehicles' placement on the network."""
    from .scenarios.routes import ScenarioError, build_vehicles

    cfg, net = _load(config)
    try:
        build_vehicles(cfg, net)
    except ScenarioError as exc:
        _fail(f"{config}: {exc}")
    chosen = " + SUMO's vehicles selected by controlled" if cfg.controlled else ""
    click.echo(f"{config}: ok ({len(cfg.vehicles)} controlled vehicles{chosen} on {net.name})")


@main.command("run")
@click.argument("config", type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Output folder [default: results/<config name>/].")
@click.option("--gui", is_flag=True, help="Watch in sumo-gui (through TraCI).")
@click.option("--seed", type=click.IntRange(0), default=None, help="Override sim.seed.")
@click.option("--steps", type=click.IntRange(1), default=None, help="Run this many steps only.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run_cmd(config: Path, out: Path | None, gui: bool, seed: int | None, steps: int | None,
            quiet: bool) -> None:
    """Co-simulate CONFIG in SUMO with the controlled vehicles planned by CFS-DMPC."""
    import sys

    from tqdm import tqdm

    from .scenarios.routes import ScenarioError
    from .sim.cosim import run
    from .sim.session import SumoError

    cfg, net = _load(config, seed)
    out = out or Path("results") / (cfg.name or config.stem)
    bar = tqdm(total=steps or int(round(cfg.sim.duration / cfg.sim.T_r)), unit="step",
               disable=quiet or not sys.stderr.isatty(), desc=cfg.name, leave=False)

    def progress(done: int, total: int) -> None:
        bar.update(done - bar.n)

    from .config import resolve_files

    sumocfg, route_files = resolve_files(cfg, config)
    try:
        summary = run(cfg, net, out, steps=steps, backend="traci" if gui else "libsumo", gui=gui,
                      progress=progress, sumocfg=sumocfg, route_files=route_files)
    except ScenarioError as exc:
        _fail(f"{config}: {exc}")
    except SumoError as exc:
        _fail(f"{config}: SUMO: {exc}")
    finally:
        bar.close()
    click.echo(summary.line())
    click.echo(f"results in {out}/")


@main.command("plot")
@click.argument("run_dir", type=click.Path(file_okay=False, path_type=Path))
@click.option("--out", type=click.Path(dir_okay=False, path_type=Path), default=None,
              help="PNG to write [default: RUN_DIR/trajectories.png].")
def plot_cmd(run_dir: Path, out: Path | None) -> None:
    """Draw a run's trajectories like the paper's figures (PNG)."""
    from .results.plot import PlotError, plot_run

    try:
        click.echo(plot_run(run_dir, out))
    except PlotError as exc:
        _fail(str(exc))


if __name__ == "__main__":
    main()
