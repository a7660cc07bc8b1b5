"""The ``sumo_cfs`` command line."""

from __future__ import annotations

from pathlib import Path

import click

from .cli_bench import bench, networks
from .cli_errors import fail as _fail


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sumo-cfs")
def main() -> None:
    """SUMO co-simulation with distributed CFS-based MPC planners (CFS-DMPC)."""


main.add_command(bench)
main.add_command(networks)


def _load(config: Path, overrides: dict | None = None, steps: int | None = None,
          gui: bool | None = None):
    """The config, its network, its configured vehicles and its number of steps, after every check
    that needs no SUMO (:func:`sumo_cfs.scenarios.checks.check_scenario`); bad input exits with
    one line. The notes on a user's sumocfg (:func:`sumo_cfs.scenarios.outputs.input_notes`; ``gui``
    None: for ``validate``) go to stderr."""
    from .config import ConfigError
    from .scenarios.checks import check_scenario
    from .scenarios.files import load
    from .scenarios.outputs import input_notes
    from .scenarios.routes import ScenarioError
    from .scenarios.sumocfg import read_sumocfg, run_window

    try:
        cfg, net = load(config, overrides or None)
        specs = check_scenario(cfg, config, net)
        own = read_sumocfg((config.parent / cfg.sumocfg).resolve()) if cfg.sumocfg else None
        sim = cfg.sim
        _, total = run_window(sim.duration, "duration" in sim.model_fields_set, sim.T_r, own)
    except ConfigError as exc:
        _fail(str(exc))
    except ScenarioError as exc:
        _fail(f"{config}: {exc}")
    for line in input_notes(cfg, config, gui):
        click.echo(line, err=True)
    if steps is not None and steps > total:
        what = ("sim.duration" if own is None
                else f"the run from the sumocfg's begin {own.begin:g} s")
        _fail(f"{config}: --steps {steps}: more than the {total} steps of {what} "
              f"({total * sim.T_r:g} s at T_r = {sim.T_r:g} s)")
    return cfg, net, specs, total


def _overrides(sets: tuple[str, ...], seed: int | None) -> dict:
    """``--set KEY=VALUE`` (the value read as YAML) and ``--seed`` (applied last) as overrides,
    validated with the config (``sim.seed`` included)."""
    import yaml

    out: dict = {}
    for item in sets:
        key, eq, text = item.partition("=")
        if not eq or not key.strip():
            _fail(f"--set {item}: expected KEY=VALUE, e.g. --set sim.duration=20")
        try:
            out[key.strip()] = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            _fail(f"--set {item}: the value is not valid YAML: {getattr(exc, 'problem', exc)}")
    if seed is not None:
        out["sim.seed"] = seed
    return out


@main.command("config-docs")
def config_docs() -> None:
    """Print the config reference (docs/config.md), generated from the config models."""
    from .docs_config import markdown

    click.echo(markdown(), nl=False)


@main.command("validate")
@click.argument("config", type=click.Path(path_type=Path))
def validate(config: Path) -> None:
    """Check CONFIG without starting SUMO: keys, types and ranges, files, the network and the
    demand files (well-formed, their edges on the network, something for ``controlled`` to
    select), the vehicles' placement and that their initial footprints are apart. A sweep file
    (one with a ``base``) is checked run by run."""
    from .yaml_input import ConfigError, read_mapping

    try:
        _, raw = read_mapping(config)
    except ConfigError as exc:
        _fail(str(exc))
    if "base" in raw:
        from .batch.sweep import SweepError, load_sweep

        try:
            sweep = load_sweep(config)
        except SweepError as exc:
            _fail(str(exc))
        click.echo(f"{config}: ok (a sweep of {len(sweep.runs)} runs of {sweep.base.name})")
        return
    cfg, net, specs, _ = _load(config)
    chosen = (" + SUMO's vehicles selected by controlled" if cfg.controlled
              else " + the cav share of the traffic" if cfg.traffic else "")
    click.echo(f"{config}: ok ({len(specs)} controlled vehicles{chosen} on {net.name})")


@main.command("run")
@click.argument("config", type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="Output folder [default: results/<config name>/]; replaced only if it is empty "
                   "or an earlier run's.")
@click.option("--gui", is_flag=True, help="Watch in sumo-gui (through TraCI).")
@click.option("--seed", type=int, default=None, help="Override sim.seed (0 to 2^31 - 1).")
@click.option("--steps", type=click.IntRange(1), default=None,
              help="Run this many steps only (at most those of sim.duration).")
@click.option("--set", "sets", multiple=True, metavar="KEY=VALUE",
              help="Override a dotted config key (the value is YAML), e.g. --set sim.duration=20; "
                   "repeatable.")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def run_cmd(config: Path, out: Path | None, gui: bool, seed: int | None, steps: int | None,
            sets: tuple[str, ...], quiet: bool) -> None:
    """Co-simulate CONFIG in SUMO with the controlled vehicles planned by CFS-DMPC.

    Ctrl-C (SIGINT) or SIGTERM stops the run at once: nothing is written (an earlier result in
    the output folder stays as it was), exit status 130 or 143.
    """
    from .interrupt import Interrupted, stop_on_signals

    with stop_on_signals():
        target: list[Path] = []  # the output folder, once known
        try:
            _run(config, out, gui, seed, steps, sets, quiet, target)
        except Interrupted as exc:
            if exc.written:
                said = f"after the run ended; results complete in {target[0]}/"
            else:
                when = "before the run started" if exc.t is None else f"at t = {exc.t:.2f} s"
                said = f"{when}; nothing written" + (f" to {target[0]}" if target else "")
            click.echo(f"sumo_cfs: interrupted ({exc.name}) {said}", err=True)
            raise SystemExit(exc.exit_status) from None


def _run(config: Path, out: Path | None, gui: bool, seed: int | None, steps: int | None,
         sets: tuple[str, ...], quiet: bool, target: list[Path]) -> None:
    """The run command's work; appends the output folder to ``target`` once it is known."""
    import sys

    from tqdm import tqdm

    from .batch.lock import refuse_live_batch
    from .results.writer import OutputError, check_out
    from .scenarios.routes import ScenarioError
    from .sim.cosim import run
    from .sim.sumo.session import SumoError

    cfg, net, _, total = _load(config, _overrides(sets, seed), steps, gui)
    out = out if out is not None else Path("results") / (cfg.name or config.stem)
    target.append(out)
    try:
        refuse_live_batch(out)
        check_out(out)
    except OutputError as exc:
        _fail(str(exc))
    bar = tqdm(total=steps or total, unit="step",
               disable=quiet or not sys.stderr.isatty(), desc=cfg.name, leave=False)

    def progress(done: int, total: int) -> None:
        bar.update(done - bar.n)

    from .scenarios.files import resolve_files

    sumocfg, route_files = resolve_files(cfg, config)
    try:
        summary = run(cfg, net, out, steps=steps, backend="traci" if gui else "libsumo", gui=gui,
                      progress=progress, sumocfg=sumocfg, route_files=route_files)
    except ScenarioError as exc:
        _fail(f"{config}: {exc}")
    except SumoError as exc:
        _fail(f"{config}: {exc}" if str(exc).startswith("SUMO") else f"{config}: SUMO: {exc}")
    except OutputError as exc:
        click.echo(f"sumo_cfs: error: {exc}", err=True)
        raise SystemExit(1 if exc.during_run else 2) from None
    finally:
        bar.close()
    click.echo(summary.line())
    click.echo(f"results in {out}/")


@main.command("batch")
@click.argument("sweep", type=click.Path(path_type=Path))
@click.option("--workers", type=click.IntRange(1), default=None,
              help="Concurrent runs on this machine [default: the CPU count].")
@click.option("--scheduler", metavar="ADDRESS", default=None,
              help="Run on a dask distributed cluster instead, e.g. tcp://host:8786 (its workers "
                   "need this package and the same paths).")
@click.option("--resume", is_flag=True,
              help="Complete the batch in --out: skip its complete runs, re-run the rest.")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=None,
              help="Batch folder [default: results/<sweep name>/].")
@click.option("--quick", is_flag=True, help="Apply the sweep file's quick section (smoke runs).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def batch_cmd(sweep: Path, workers: int | None, scheduler: str | None, resume: bool,
              out: Path | None, quick: bool, quiet: bool) -> None:
    """Run every run of the SWEEP file, each in its own process, into one batch folder.

    Results in DIR/runs/<run id>/, one row per run in DIR/summary.csv. Exit status 0 if every run
    is ok, 1 if some failed or timed out (the summary is still written), 2 for bad input (a folder
    another batch is running in too), 130 / 143 after SIGINT / SIGTERM.
    """
    from .batch.engine import BatchError, BatchTerminated, run_batch
    from .batch.sweep import SweepError, load_sweep

    if workers is not None and scheduler is not None:
        _fail("--workers applies to local runs; with --scheduler the cluster's workers run them")
    try:
        plan = load_sweep(sweep, quick=quick)
    except SweepError as exc:
        _fail(str(exc))
    out = out or Path("results") / plan.name
    try:
        result = run_batch(plan, out, workers=workers, scheduler=scheduler, resume=resume,
                           progress=not quiet)
    except BatchError as exc:
        _fail(str(exc))
    except (KeyboardInterrupt, BatchTerminated) as exc:
        what = "terminated (SIGTERM)" if isinstance(exc, BatchTerminated) else "interrupted"
        click.echo(f"sumo_cfs: {what}; summary so far in {out}/summary.csv; pass --resume to "
                   "complete the batch", err=True)
        raise SystemExit(143 if isinstance(exc, BatchTerminated) else 130) from None
    click.echo(result.line())
    if result.failed:
        raise SystemExit(1)


@main.command("check")
@click.argument("path", type=click.Path(path_type=Path))
def check_cmd(path: Path) -> None:
    """Verify a run folder, or every run of a batch folder, against its manifest.json.

    One line per bad run (a file missing, truncated or changed since the run, no manifest, a run
    of another config than the batch's); exit status 0 if all are good, 1 if any is bad, 2 if
    PATH is neither a run folder nor a batch folder.
    """
    from .results.manifest import check

    try:
        bad, total = check(path)
    except ValueError as exc:
        _fail(str(exc))
    for line in bad:
        click.echo(line)
    runs = f"{total} run{'s' if total != 1 else ''}"
    if bad:
        click.echo(f"{path}: {len(bad)} of {runs} bad", err=True)
        raise SystemExit(1)
    click.echo(f"{path}: ok ({runs})")


@main.command("reproduce")
@click.option("--out", type=click.Path(file_okay=False, path_type=Path), default=Path("results/paper"),
              show_default=True, help="Folder for the runs, the tables and the figures.")
@click.option("--workers", type=click.IntRange(1), default=1, show_default=True,
              help="Concurrent runs (more than 1 inflates the measured computation times).")
@click.option("--resume", is_flag=True, help="Keep the complete runs of an earlier reproduce in --out.")
@click.option("--quiet", is_flag=True, help="No progress bars.")
def reproduce_cmd(out: Path, workers: int, resume: bool, quiet: bool) -> None:
    """Re-run the paper's Tables I-III (configs/paper/) and its section IV figures.

    Writes OUT/table_i|ii|iii.csv and .md (our numbers beside the paper's), OUT/tables.md with the
    checks of the paper's claims, and OUT/figures/<scenario>.png.
    """
    from .batch.engine import BatchError
    from .paper.reproduce import reproduce

    try:
        written = reproduce(out, workers=workers, resume=resume, quiet=quiet)
    except BatchError as exc:
        _fail(str(exc))
    except RuntimeError as exc:
        click.echo(f"sumo_cfs: {exc}", err=True)
        raise SystemExit(1) from None
    for path in written:
        click.echo(path)


@main.command("plot")
@click.argument("run_dir", type=click.Path(path_type=Path))
@click.option("--out", type=click.Path(path_type=Path), default=None,
              help="Image to write, in the format its suffix names (png, jpg, pdf, svg, ...) "
                   "[default: RUN_DIR/trajectories.png; RUN_DIR/summary.png for a batch folder].")
@click.option("--x", "x_key", default=None, metavar="KEY",
              help="Batch folder: the swept key on the x axis [default: a demand key, else the "
                   "first numeric non-seed one].")
@click.option("--metric", "metrics", multiple=True, metavar="COLUMN",
              help="Batch folder: a summary column to plot; repeatable [default: a standard set].")
def plot_cmd(run_dir: Path, out: Path | None, x_key: str | None, metrics: tuple[str, ...]) -> None:
    """Draw a run's trajectories like the paper's figures, or a batch folder's metrics.

    A batch folder (sweep.yaml and summary.csv, from ``sumo_cfs batch``) gets one subplot per
    metric against a swept key: one line per planner (and other swept keys), the median over seeds
    with a min-max band.
    """
    from .results.plot import PlotError, plot_run

    try:
        if (run_dir / "sweep.yaml").is_file() and (run_dir / "summary.csv").is_file():
            from .results.batch_plot import plot_batch

            click.echo(plot_batch(run_dir, out, x=x_key, metrics=metrics))
        elif x_key or metrics:
            _fail(f"{run_dir}: --x and --metric apply to a batch folder (with sweep.yaml) only")
        else:
            click.echo(plot_run(run_dir, out))
    except PlotError as exc:
        _fail(str(exc))
    except OSError as exc:  # a folder that cannot even be listed, say
        _fail(f"{exc.filename or run_dir}: {exc.strerror or exc}")


if __name__ == "__main__":
    main()
