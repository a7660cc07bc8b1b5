"""What the loop records after each SUMO step: every vehicle's trajectory row, the traffic
meter's and the stop meter's counts, and the own footprint check (a collaborator of the
co-simulation loop, :mod:`sumo_cfs.sim.loop`)."""

from __future__ import annotations

import numpy as np

from ..config import ScenarioConfig
from ..results.metrics import Footprints, min_circle_to_rectangle, overlaps
from ..results.traffic import TrafficMeter
from ..results.writer import RunWriter
from .bodies import Bodies
from .fleet import Fleet
from .levels import Levels
from .stats import RunStats
from .stops import StopMeter
from .sumo.session import SumoSession
from .sumo.sumo_api import Traffic


class Recorder:
    """The trajectories and measurements of each step, and the footprints overlapping now."""

    def __init__(self, cfg: ScenarioConfig, sumo: SumoSession, w: RunWriter, fleet: Fleet,
                 meter: TrafficMeter, stops: StopMeter, stats: RunStats,
                 bodies: Bodies | None = None, levels: Levels | None = None) -> None:
        self.cfg, self.sumo, self.w, self.fleet = cfg, sumo, w, fleet
        self.meter, self.stops, self.stats, self.bodies = meter, stops, stats, bodies
        self.levels = levels  # sim.grade_separation: vehicles on roads crossing without a junction
        self.sumo_drives = cfg.planner.kind == "sumo"
        self.seen_background: set[str] = set()
        self.overlapping: set[tuple[str, str]] = set()

    def record(self, t: float, bg: Traffic) -> list[tuple]:
        """Trajectories of every vehicle at time ``t`` (``bg``: SUMO's), and the own footprint
        check: one pass over the states, as columns (the controlled vehicles first, then SUMO's)."""
        fleet = self.fleet
        self.seen_background.update(bg.ids)
        ids, x, y, theta, speed = fleet.state_columns()
        fleet.add_path_lengths(ids, x, y, self.stats.path_length)
        lanes = self.sumo.lane_ids(ids)
        keep = self.cfg.outputs.trajectories
        cmd, fleet.command_columns = fleet.command_columns, None  # the tracking's of this step
        if keep != "none" and ids:
            if cmd is not None and cmd[0] == ids:
                acc, steer = cmd[1], cmd[2]
            else:
                none = ("", "") if self.sumo_drives else (0.0, 0.0)
                commands = [fleet.commands.get(vid, none) for vid in ids]
                acc, steer = [c[0] for c in commands], [c[1] for c in commands]
            # the time's text made once (the csv module writes a float as its repr)
            self.w.columns("trajectories", ([repr(t)] * len(ids), ids, [1] * len(ids), x, y, speed,
                                            theta, lanes, acc, steer))
        n_bg = len(bg.ids)
        if keep == "all" and n_bg:
            self.w.columns("trajectories", ([repr(t)] * n_bg, bg.ids, [0] * n_bg, bg.x, bg.y, bg.speed,
                                            bg.theta, bg.lanes, [""] * n_bg, [""] * n_bg))
        self.meter.count_arrivals(t, len(self.sumo.arrived()))
        all_ids = ids + bg.ids
        if not all_ids:
            return []
        hl, hw = fleet.half_sizes(ids)
        body = self.bodies.place(bg) if self.bodies else bg  # SUMO's bodies along their trails
        fp = Footprints(all_ids, np.column_stack([np.concatenate([x, body.x]), np.concatenate([y, body.y])]),
                        np.concatenate([theta, body.theta]), np.concatenate([hl, body.length / 2]),
                        np.concatenate([hw, bg.width / 2]), np.arange(len(all_ids)) < len(ids))
        self.meter.update(t, all_ids, fp.centres, np.concatenate([speed, bg.speed]), fp.controlled)
        self.meter.update_edges(t, all_ids, lanes + bg.lanes)
        self.stops.update(t, ids, speed.tolist())
        self.stats.min_distance = min(self.stats.min_distance, min_circle_to_rectangle(fp))
        now = set(overlaps(fp, self.cfg.sim.collision_radius))
        if self.levels is not None and now:  # a bridge over a road is no collision
            apart = self.levels.pair_test(all_ids, lanes + bg.lanes, fp.centres)
            now = {pair for pair in now if not apart(*pair)}
        events = [(t, "collision_own", a, b, "footprints overlap")
                  for a, b in sorted(now - self.overlapping) if (a, b) not in self.stats.collided_own]
        self.stats.collided_own |= now
        self.overlapping = now
        return events
