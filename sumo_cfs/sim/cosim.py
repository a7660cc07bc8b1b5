"""Running a config: :func:`run` starts SUMO, opens the co-simulation loop
(:class:`~sumo_cfs.sim.loop.Loop`) on it, drives it for the run's steps and writes the run folder;
:func:`open_loop` and :func:`finish` are the parts the own-loop :class:`~sumo_cfs.sim.bridge.Bridge`
shares.
"""

from __future__ import annotations

import os
import shlex
import sys
import time
from collections.abc import Callable, Iterable
from pathlib import Path

import yaml

from ..config import ScenarioConfig
from ..interrupt import Interrupted, checkpoint
from ..results.manifest import config_hash
from ..results.writer import OutputError, RunWriter
from ..scenarios.routes import ControlledSpec, build_vehicles
from ..scenarios.sumocfg import read_sumocfg, run_window, written_copy
from ..scenarios.traffic import write_demand
from .loop import Loop
from .planners import warm_up_for
from .summary import RunSummary
from .sumo.options import SumoOptions
from .sumo.prefix import unprefix
from .sumo.session import SumoSession
from .sumo.versions import checked_versions


def run(cfg: ScenarioConfig, net_file: Path, out: Path, steps: int | None = None,
        backend: str = "libsumo", gui: bool = False,
        progress: Callable[[int, int], None] | None = None, sumocfg: Path | None = None,
        route_files: tuple[Path, ...] = ()) -> RunSummary:
    """Run ``cfg`` for ``steps`` steps (default and at most: its duration) and write the results
    to ``out``, covering [begin, begin + steps T_r] in SUMO's time.

    ``sumocfg`` / ``route_files``: a user's own SUMO scenario (see ``scenarios.files.resolve_files``),
    whose vehicles selected by ``cfg.controlled`` are taken over when they depart. The run begins at
    the sumocfg's begin and ends at its end or after ``sim.duration`` (:func:`run_window`); without
    ``gui``, the sumocfg's GUI-only options are left out of a copy in the run folder.
    """
    warm_up_for(cfg)  # a start-up cost like the imports: before SUMO starts and the wall clock
    wall0 = time.perf_counter()
    sim = cfg.sim
    T_r = sim.T_r
    own = read_sumocfg(sumocfg) if sumocfg is not None else None
    begin, total = run_window(sim.duration, "duration" in sim.model_fields_set, T_r, own)
    n_steps = total if steps is None else min(steps, total)
    specs = build_vehicles(cfg, net_file)
    loop: Loop | None = None
    try:
        with RunWriter(out, plans=cfg.outputs.plans) as writer:
            extra: tuple[str, ...] = ()
            if cfg.traffic is not None:
                demand = writer.tmp / "demand.rou.xml"
                try:
                    write_demand(cfg, net_file, demand, n_steps * T_r)
                except OSError as exc:
                    raise OutputError(f"{demand}: cannot write: {exc.strerror}") from None
                route_files = (*route_files, demand)
                if cfg.traffic.ssm:
                    extra = ("--device.ssm.file", str(writer.tmp / "ssm.xml"),
                             "--device.ssm.measures", "TTC", "--device.ssm.thresholds",
                             repr(cfg.traffic.ttc_threshold), "--device.ssm.trajectories", "false")
            if own is not None and own.gui_only and not gui:
                sumocfg = written_copy(own, writer.tmp / f"{sumocfg.stem}.nogui.sumocfg",
                                       own.gui_only)
            opts = SumoOptions(net_file=net_file, sumocfg=sumocfg, route_files=route_files,
                               step_length=T_r, seed=sim.seed, begin=begin,
                               lateral_resolution=sim.lateral_resolution, gui=gui,
                               collision_output=writer.tmp / "sumo_collisions.xml",
                               tripinfo_output=writer.tmp / "tripinfo.xml", extra_args=extra)
            with SumoSession.start(opts, backend=backend) as sumo:
                # the paths as they will be once the run is complete, not the partial folder's
                command = shlex.join(a.replace(f"{writer.tmp}{os.sep}", f"{writer.out}{os.sep}")
                                     for a in sumo.command)
                loop = open_loop(cfg, net_file, specs, sumo, writer, command,
                                 own.step_length() if own else None)
                loop.start()
                drive(loop, range(n_steps), progress and (lambda k: progress(k, n_steps)))
                summary = finish(loop, wall0)
    except Interrupted as exc:
        exc.t = None if loop is None else loop.t
        exc.written = loop is not None and loop.w.committed  # it came during the final rename
        raise
    return summary


def open_loop(cfg: ScenarioConfig, net_file: Path, specs: list[ControlledSpec],
              sumo: SumoSession, writer: RunWriter, command: str,
              sumocfg_step: float | None = None) -> Loop:
    """The loop of a run on ``sumo``, its SUMO command and config written into the run folder;
    :meth:`Loop.start` comes next (it inserts the configured vehicles and steps SUMO once)."""
    warm_up_for(cfg)  # the Bridge's path: before its first timed replanning
    versions = checked_versions(sumo.version(), sumo.backend)  # refuses a mismatched SUMO
    writer.text("sumo_command.txt", command + "\n")
    writer.text("config.yaml", yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False))
    loop = Loop(cfg, net_file, specs, sumo, writer, cfg.planner.params(cfg.sim.T_r),
                 sumocfg_step=sumocfg_step)
    loop.versions = versions
    return loop


def drive(loop: Loop, steps: Iterable[int], progress: Callable[[int], None] | None = None) -> None:
    """Step ``loop`` once per ``k`` in ``steps``, until they end or no controlled vehicle is
    left (and none can come: no ``controlled:`` or traffic selection); ``progress(k + 1)`` after
    each."""
    t_loop = time.perf_counter()
    try:
        for k in steps:
            checkpoint()  # an interrupt swallowed on its way stops the run here
            if not loop.step():
                break
            if progress:
                progress(k + 1)
    finally:
        loop.stats.time_loop = time.perf_counter() - t_loop


def finish(loop: Loop, wall0: float) -> RunSummary:
    """Close the session (an own SUMO then flushes its outputs, tripinfo and SSM, which the
    summary reads), write ``summary.csv`` and the manifest and move the run folder into place."""
    loop.sumo.close()
    unprefix(loop.w.tmp)  # a sumocfg's output-prefix renamed them
    summary = loop.summary(time.perf_counter() - wall0)
    cfg = loop.cfg
    loop.w.commit(summary.values, {"config_sha256": config_hash(cfg.model_dump(mode="json")),
                                   "seed": cfg.sim.seed, "versions": loop.versions,
                                   "backend": loop.sumo.backend, "command": sys.orig_argv})
    return summary
