"""Batched rounds (``planner.batched``): the sequential round's exact result, planned layer by layer.

In a sequential round a vehicle's plan depends on another's only through its neighbour set: the
nearest ``max_neighbours`` within the sensing radius (and not behind, with ``ignore_behind``),
chosen from the measured positions, which do not change within the round. So the round's result
only needs, for every vehicle i and each neighbour j of it, j's new plan if j plans before i in the
priority order and j's old one if after. Each vehicle goes to the first layer after those of its
higher-priority neighbours, and not before any higher-priority vehicle that has it as a neighbour
(that one must still see its old plan); the vehicles of one layer do not depend on each other.

Per round, everything that does not depend on the ego is done once for all vehicles instead of
once per pair: the neighbour choice for all of them in one compiled pass, and every plan in one
table (:class:`Table`), updated once per layer for the vehicles that just planned.
Each vehicle then gets exactly the arrays the one-by-one round would build
(:func:`~sumo_cfs.planning.plans.neighbour_arrays`), so the plans are the same to the bit; its
QP is solved in turn (``replan_with``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import replace

import numpy as np

from . import compiled
from .cfs_dmpc import VehiclePlanner
from .geometry import Array, separation, signed_distance
from .params import PlannerParams
from .plans import Obstacle, Plan, PlanResult, PlanTable, resample
from .reference import route_arrays
from .replanning import Check, Setup
from .stopline import StopLine

Apart = Callable[[str, str], bool]  # two road users that cannot meet (different levels)


class Table:
    """Every road user's plan at ``t`` (:class:`~sumo_cfs.planning.plans.PlanTable`) with its
    centre and id: controlled vehicles first (in the coordinator's order), then the external
    obstacles."""

    def __init__(self, t: float, obstacles: Sequence[Obstacle], p: PlannerParams) -> None:
        self.ids = [o.id for o in obstacles]
        n = len(obstacles)
        self.position = np.array([o.position for o in obstacles], dtype=float).reshape(n, 2)
        self.plans = PlanTable(
            t, [o.plan for o in obstacles], [o.heading for o in obstacles],
            np.array([p.l if o.l is None else o.l for o in obstacles], dtype=float),
            np.array([p.w if o.w is None else o.w for o in obstacles], dtype=float), p.H)

    def update(self, rows: Sequence[int], plans: Sequence[Plan]) -> None:
        """The ``plans`` of ``rows`` are now theirs (broadcast during the round)."""
        for r, pl in zip(rows, plans, strict=True):
            self.plans.set(r, pl)

    def arrays(self, cols: Array) -> tuple[Array, Array, Array, Array]:
        """What ``neighbour_arrays`` returns for the neighbours ``cols``, from the table."""
        return self.plans.arrays(cols)


def choose_neighbours(table: Table, planners: Sequence[VehiclePlanner],
                      p: PlannerParams) -> list[Array]:
    """Per controlled vehicle (row i of the table), the table rows of its neighbours sorted by id:
    :meth:`~sumo_cfs.planning.cfs_dmpc.VehiclePlanner.select_neighbours` for all at once."""
    return neighbour_rows(table.position, table.ids, planners, p)


def same_level(rows: list[Array], ids: Sequence[str], apart: Apart | None) -> list[Array]:
    """Each controlled vehicle's neighbour ``rows`` without those ``apart`` from it (on a road
    that crosses its own without a junction: a bridge)."""
    if apart is None:
        return rows
    return [cols[[not apart(ids[i], ids[j]) for j in cols.tolist()]] if len(cols) else cols
            for i, cols in enumerate(rows)]


def neighbour_rows(position: Array, ids: Sequence[str], planners: Sequence[VehiclePlanner],
                   p: PlannerParams) -> list[Array]:
    """:func:`choose_neighbours` from the road users' centres ``position`` (T, 2) and ``ids``, the
    controlled vehicles' first, compiled (:func:`~sumo_cfs.planning.compiled.neighbours.neighbour_choice`):
    with a finite sensing radius only the road users in the 3 x 3 grid cells around each vehicle
    are tested, not all T (the grid case: 1000 x 3000 distances per step). A vehicle with a road
    user within rounding of ``ignore_behind``'s limit is chosen from all road users with numpy's
    matmul of the whole row deciding, as before the kernel, so every choice is the same."""
    n, T = len(planners), len(ids)
    if not T or not n:
        return [np.zeros(0, dtype=int) for _ in range(n)]
    position = np.ascontiguousarray(position, dtype=float)
    K = p.max_neighbours
    half_l = np.array([pl.l for pl in planners], dtype=float)
    tangent = _tangents(position[:n], planners) if p.ignore_behind else np.zeros((n, 2))
    out, count = np.empty((n, min(K, T)), dtype=np.int64), np.empty(n, dtype=np.int64)
    unsure = np.empty(n, dtype=np.bool_)
    by_id, rank = _id_order(ids)
    compiled.neighbours.neighbour_choice(position, n, float(p.sensing_radius), K, rank,
                                         bool(p.ignore_behind), tangent, half_l,
                                         bool(np.isfinite(p.sensing_radius)), out, count, unsure)
    for i in np.flatnonzero(unsure).tolist():  # numpy's matmul of the whole row decides
        rel = position - position[i]
        d = np.hypot(rel[:, 0], rel[:, 1])
        seen = d <= p.sensing_radius
        seen[i] = False
        seen &= np.matmul(rel, tangent[i]) >= -half_l[i]
        compiled.neighbours.nearest_rows(np.where(seen, d, np.inf)[None], seen[None], K, by_id,
                                         out[i:i + 1], count[i:i + 1])
    return [out[i, : count[i]] for i in range(n)]


def _tangents(x_c: Array, planners: Sequence[VehiclePlanner]) -> Array:
    """The unit tangent of each planner's reference path at the projection of its centre
    ``x_c[i]`` (``Path.project``, then ``Path.at``), (n, 2): one compiled call for all."""
    out = np.empty((len(planners), 2))
    compiled.reference.path_tangents(np.ascontiguousarray(x_c),
                                     *route_arrays([pl.route for pl in planners])[:9], out)
    return out


_ID_ORDER: list = [None, None, None]  # the last ids, their argsort and each one's place in it


def _id_order(ids: Sequence[str]) -> tuple[Array, Array]:
    """``np.argsort(np.array(ids))`` and its inverse (each column's place in id order), kept
    while the ids do not change (from round to round, mostly)."""
    ids = ids if isinstance(ids, list) else list(ids)
    if _ID_ORDER[0] != ids:
        by_id = np.argsort(np.array(ids))
        rank = np.empty(len(ids), dtype=np.int64)
        rank[by_id] = np.arange(len(ids))
        _ID_ORDER[:] = [ids.copy(), by_id, rank]
    return _ID_ORDER[1], _ID_ORDER[2]


def layers(order: Sequence[int], neighbours: Sequence[Array]) -> list[list[int]]:
    """The vehicles (controlled rows) of ``order`` in layers: each after the layers of its
    higher-priority neighbours, and not before a higher-priority vehicle that has it as one."""
    position = {i: k for k, i in enumerate(order)}
    layer: dict[int, int] = {}
    floor = dict.fromkeys(order, 0)
    for i in order:
        k = floor[i]
        for j in neighbours[i]:
            j = int(j)
            if j in layer:  # planned before i
                k = max(k, layer[j] + 1)
        layer[i] = k
        for j in neighbours[i]:
            j = int(j)
            if j in position and position[j] > position[i]:
                floor[j] = max(floor[j], k)
    out: list[list[int]] = [[] for _ in range(max(layer.values(), default=-1) + 1)]
    for i in order:
        out[layer[i]].append(i)
    return out


def previous_plans(t: float, planners: Sequence[VehiclePlanner], p: PlannerParams) -> list[Array]:
    """Each planner's previous plan resampled at ``t``, as its own ``setup`` does."""
    return [resample(pl.plan.points, (t - pl.plan.t0) / p.T_s, p.H) for pl in planners]


def linearise(planners: Sequence[VehiclePlanner], setups: Sequence[Setup]
              ) -> list[tuple[Array, Array] | None]:
    """``VehiclePlanner.linearise`` at each setup's ``x_k`` for a layer, in one geometry call per
    kind of rows (all elementwise, so the same numbers as one by one)."""
    out: list[tuple[Array, Array] | None] = [None] * len(planners)
    if len(planners) < 2:
        return out
    for geometry in ("paper", "rectangles"):
        ks = [k for k, pl in enumerate(planners) if pl.geometry == geometry]
        if not ks:
            continue
        sus = [setups[k] for k in ks]
        n = [len(su.obs) for su in sus]
        H = sus[0].obs.shape[1]
        x = np.concatenate([np.broadcast_to(su.x_k, (m, H, 2)) for su, m in zip(sus, n, strict=True)])
        obs = np.concatenate([su.obs for su in sus])
        heading = np.concatenate([su.heading for su in sus])
        hl = np.concatenate([np.broadcast_to(su.half_l, (m, H)) for su, m in zip(sus, n, strict=True)])
        hw = np.concatenate([np.broadcast_to(su.half_w, (m, H)) for su, m in zip(sus, n, strict=True)])
        if geometry == "paper":
            sd, grad = signed_distance(x, obs, heading, hl, hw)
        else:
            own = np.concatenate([np.broadcast_to(su.own, (m, H, 2)) for su, m in zip(sus, n, strict=True)])
            l1 = np.concatenate([np.full((m, H), planners[k].l) for k, m in zip(ks, n, strict=True)])
            w1 = np.concatenate([np.full((m, H), planners[k].w) for k, m in zip(ks, n, strict=True)])
            sd, grad = separation(x, own, l1, w1, obs, heading, hl, hw)
        ends = np.cumsum(n)
        for k, a, b in zip(ks, ends - n, ends, strict=True):
            out[k] = (sd[a:b], grad[a:b])
    return out


def _plan_layer(t: float, group: list[int], pls: list[VehiclePlanner], neighbours: list[Array],
                table: Table, states: dict, stops: dict[str, StopLine] | None, p: PlannerParams,
                start: float, results: dict[int, PlanResult], check: Check | None) -> None:
    """Plan the vehicles ``group`` of one layer: their previous plans resampled and their rows
    linearised together, then each QP; ``start``: the layer's start, less its vehicles' share of
    the round's common work."""
    began = time.perf_counter()
    members = [pls[i] for i in group]
    x_k = previous_plans(t, members, p)
    setups, own = [], []
    for i, x in zip(group, x_k, strict=True):
        t0 = time.perf_counter()
        cols, pl = neighbours[i], pls[i]
        st = states[pl.id]
        setups.append(pl.setup(t, np.asarray(st.position, dtype=float), st.v,
                               tuple(table.ids[c] for c in cols), *table.arrays(cols),
                               st.theta, (stops or {}).get(pl.id), 0.0, x))
        own.append(time.perf_counter() - t0)
    first = linearise(members, setups)
    # the shared work of the layer (its plans resampled, its rows linearised), shared out
    common = (time.perf_counter() - began - sum(own)) / len(group) + began - start
    for i, su, f, d in zip(group, setups, first, own, strict=True):
        su = replace(su, start=time.perf_counter() - d - common)
        results[i] = _checked(pls[i], pls[i].finish(su, f), check)


def _checked(pl: VehiclePlanner, res: PlanResult, check: Check | None) -> PlanResult:
    """``res`` through the round's ``check`` (the coordinator's), if any."""
    return res if check is None else check(pl.id, res)


def batched_round(t: float, planners: dict[str, VehiclePlanner], snapshot: list[Obstacle],
                  external: list[Obstacle], order: Sequence[str], states: dict,
                  stops: dict[str, StopLine] | None, p: PlannerParams,
                  check: Check | None = None, apart: Apart | None = None) -> dict[str, PlanResult]:
    """The replanning of every vehicle in ``order``, layer by layer: the same results as planning
    them one by one in that order (``sequential``) or all against the round's snapshot
    (``synchronous``, one layer). ``snapshot``: the controlled vehicles' obstacles, in the order of
    ``planners``."""
    start = time.perf_counter()
    table = Table(t, [*snapshot, *external], p)
    pls = list(planners.values())
    row = {vid: k for k, vid in enumerate(planners)}
    neighbours = same_level(choose_neighbours(table, pls, p), table.ids, apart)
    rows = [row[v] for v in order]
    groups = layers(rows, neighbours) if p.update_order == "sequential" else [rows]
    # the table and the neighbour choice shared out over all vehicles, each layer's table update
    # over those of the next layer
    base, shared = (time.perf_counter() - start) / max(len(rows), 1), 0.0
    results: dict[int, PlanResult] = {}
    for k, group in enumerate(groups):
        began = time.perf_counter()
        if len(group) == 1:  # nothing to share: the vehicle's own path
            i = group[0]
            cols, pl = neighbours[i], pls[i]
            st = states[pl.id]
            results[i] = pl.replan_with(t, np.asarray(st.position, dtype=float), st.v,
                                        tuple(table.ids[c] for c in cols), *table.arrays(cols),
                                        st.theta, (stops or {}).get(pl.id),
                                        began - base - shared)
            results[i] = _checked(pl, results[i], check)
        else:
            _plan_layer(t, group, pls, neighbours, table, states, stops, p, began - base - shared,
                        results, check)
        if p.update_order == "sequential" and k + 1 < len(groups):
            began = time.perf_counter()
            table.update(group, [pls[i].plan for i in group])
            shared = (time.perf_counter() - began) / len(groups[k + 1])
    return {pls[i].id: results[i] for i in rows}
