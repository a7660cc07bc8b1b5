"""A controlled vehicle's life under the user's own TraCI loop, through libsumo and traci alike:
the user removes, reroutes, moves, slows or steers it between the bridge's steps, or SUMO removes
or teleports a vehicle; the bridge records why, lets go where the vehicle is no longer the
planners', follows a new route, and the user's simulation goes on."""

import contextlib
import itertools
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import libsumo
import pandas as pd
import pytest
import traci
import yaml

from sumo_cfs import Bridge
from sumo_cfs.scenarios.networks import bundled_net
from tests.sim.roads import write_sumocfg
from tests.sim.test_user_scenario import make_scenario
from tests.test_api import sumo_command

BACKENDS = ("libsumo", "traci")
_labels = itertools.count()


@contextlib.contextmanager
def user_sumo(backend: str, argv: list[str]) -> Iterator[Any]:
    """SUMO started by the user's script, through libsumo or traci (on a free port)."""
    if backend == "libsumo":
        libsumo.start(argv)
        conn = libsumo
    else:
        label = f"own-loop-{next(_labels)}"
        traci.start(argv, label=label)
        conn = traci.getConnection(label)
    try:
        yield conn
    finally:
        if backend == "libsumo":  # the bridge's last moves wait for a step (docs/usage/own-loop.md)
            with contextlib.suppress(libsumo.TraCIException):
                conn.simulationStep()
        conn.close()


def user_loop(conn: Any, config: Path, out: Path, steps: int,
              calls: dict[float, Callable[[Any], None]]) -> list[tuple]:
    """``steps`` simulationSteps of the user's, each followed by ``bridge.step()`` and then by
    ``calls[t](conn)`` where SUMO's time is ``t``; what SUMO had for av0 after each step:
    (time, front y, speed, edge, route)."""
    seen = []
    with Bridge(conn, config, out=out) as bridge:
        for _ in range(steps):
            conn.simulationStep()
            bridge.step()
            t = round(conn.simulation.getTime(), 6)
            if "av0" in conn.vehicle.getIDList():
                v = conn.vehicle
                seen.append((t, v.getPosition("av0")[1], v.getSpeed("av0"), v.getRoadID("av0"),
                             tuple(v.getRoute("av0"))))
            if t in calls:
                calls[t](conn)
    return seen


def events(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "events.csv", dtype={"vehicle_id": str, "other_id": str},
                       keep_default_na=False)


def trajectory(out: Path, vid: str) -> pd.DataFrame:
    traj = pd.read_csv(out / "trajectories.csv", dtype={"vehicle_id": str})
    return traj[traj.vehicle_id == vid].reset_index(drop=True)


def kinds(ev: pd.DataFrame, vid: str) -> list[tuple[float, str, str]]:
    rows = ev[ev.vehicle_id == vid]
    return list(zip(rows.time, rows.kind, rows.detail, strict=True))


@pytest.mark.parametrize("backend", BACKENDS)
def test_vehicles_the_user_removes_leave_the_bridge_and_the_simulation_goes_on(tmp_path, backend):
    """The controlled av0 at t = 3 s, SUMO's car0 at t = 4 s; av1 departs at t = 4 s."""
    config = make_scenario(tmp_path)
    remove = {3.0: lambda c: c.vehicle.remove("av0"), 4.0: lambda c: c.vehicle.remove("car0")}
    with user_sumo(backend, sumo_command(config)) as conn:
        user_loop(conn, config, tmp_path / "out", 60, remove)
        assert "av0" not in conn.vehicle.getAllSubscriptionResults()  # its subscription went
        assert conn.simulation.getTime() == pytest.approx(6.0)
    ev = events(tmp_path / "out")
    assert kinds(ev, "av0") == [(0.0, "taken_over", "type=av size=3.8x2 geometry=rectangles"),
                                (3.0, "removed_by_user", "")]
    assert kinds(ev, "car0") == [(4.0, "removed_by_user", "not controlled")]
    assert (ev[ev.vehicle_id == "av1"].kind == "taken_over").any()  # the bridge goes on too
    assert trajectory(tmp_path / "out", "av0").time.max() == pytest.approx(2.9)
    assert trajectory(tmp_path / "out", "car0").time.max() == pytest.approx(3.9)


@pytest.mark.parametrize("action", ["remove", "teleport"])
def test_a_vehicle_sumo_removes_or_teleports_at_a_collision_is_not_taken_for_the_users(
        tmp_path, action):
    """The user parks a car 30 m ahead of av0 at t = 2 s and moves it onto av0's front at
    t = 3 s. SUMO keeps the remote-controlled av0 (it says so) and removes or teleports the car:
    a collision, no removal by the user, av0 still the planners'. Through traci only: once SUMO
    has kept a remote-controlled collision participant, libsumo crashes at its next start in the
    same process (SUMO's own, without the bridge too)."""
    backend = "traci"
    config = make_scenario(tmp_path)
    argv = sumo_command(config)
    argv[argv.index("--collision.action") + 1] = action

    def park(c: Any) -> None:
        c.vehicle.add("block", "north", typeID="car",
                      departPos=str(c.vehicle.getLanePosition("av0") + 30), departSpeed="0")
        c.vehicle.setSpeed("block", 0)

    def crash(c: Any) -> None:
        c.vehicle.moveTo("block", "S2C_0", c.vehicle.getLanePosition("av0") + 2.0)

    with user_sumo(backend, argv) as conn:
        user_loop(conn, config, tmp_path / "out", 50, {2.0: park, 3.0: crash})
        assert conn.simulation.getTime() == pytest.approx(5.0)
    ev = events(tmp_path / "out")
    assert "removed_by_user" not in set(ev.kind)
    assert {"collision_sumo", "collision_own"} & set(ev[ev.time == 3.0].kind)
    left = {"removed_by_user", "taken_by_user", "arrived", "collision_removed", "teleported",
            "handed_back"}  # av0 stays the planners' (it may brake, or have a plan rejected)
    assert "taken_over" in {k for _, k, _ in kinds(ev, "av0")}
    assert not {k for _, k, _ in kinds(ev, "av0")} & left
    av0 = trajectory(tmp_path / "out", "av0")
    assert (av0.controlled == 1).all() and av0.time.max() == pytest.approx(4.9)


def route_west(c: Any) -> None:
    c.route.add("west", ["S2C", "C2W"])
    c.vehicle.setRouteID("av0", "west")


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(("call", "edge"), [
    (lambda c: c.vehicle.changeTarget("av0", "C2E"), "C2E"),
    (lambda c: c.vehicle.setRoute("av0", ["S2C", "C2W"]), "C2W"),
    (route_west, "C2W"),
], ids=["changeTarget", "setRoute", "setRouteID"])
def test_a_route_the_user_changes_is_followed_and_kept_at_the_release(tmp_path, backend, call,
                                                                       edge):
    """av0 goes north (S2C C2N); at t = 3 s the user sends it east or west: the planner takes it
    onto the new edge, releases it there, and SUMO drives it on along the user's route."""
    config = make_scenario(tmp_path)
    with user_sumo(backend, sumo_command(config)) as conn:
        seen = user_loop(conn, config, tmp_path / "out", 600, {3.0: call})
    ev = events(tmp_path / "out")
    life = [(t, k, d) for t, k, d in kinds(ev, "av0") if k in ("rerouted", "released")]
    assert life == [(3.0, "rerouted", f"route=S2C {edge}"), (life[-1][0], "released",
                                                              f"lane={edge}_0")]
    av0 = trajectory(tmp_path / "out", "av0")
    assert "C2N_0" not in set(av0.lane_id)
    assert (av0[av0.lane_id == f"{edge}_0"].controlled == 1).any()  # the planner drove it there
    after = [route for t, *_, route in seen if t > 3.0]
    # the user's route holds (not undone at the release) up to the junction, and its destination
    # throughout: inside the junction SUMO may start the route at another movement's incoming edge,
    # where the bridge's keepRoute=2 move put the car on that movement's internal lane
    assert after and all(route[-1] == edge for route in after)
    assert after[0] == ("S2C", edge)
    assert seen[-1][3] == edge and len(seen) < 600  # SUMO drove it to the user's destination


def move_ahead(c: Any) -> None:
    x, y = c.vehicle.getPosition("av0")
    c.vehicle.moveToXY("av0", "", -1, x, y + 30.0, keepRoute=2)


@pytest.mark.parametrize("backend", BACKENDS)
@pytest.mark.parametrize(("call", "detail", "slowest"), [
    (move_ahead, "moved 29.00 m from the commanded pose", None),
    (lambda c: c.vehicle.setSpeed("av0", 2.0), "speed 2.00 m/s, progress 10.00 m/s", 2.0),
    # 0.8 m/s in its first step, then SUMO's own decel (4.5 m/s^2) until the 1 s are over
    (lambda c: c.vehicle.slowDown("av0", 2.0, 1.0), "speed 9.20 m/s, progress 10.00 m/s", 4.7),
], ids=["moveToXY", "setSpeed", "slowDown"])
def test_a_users_move_or_speed_command_takes_the_vehicle_over(tmp_path, backend, call, detail,
                                                               slowest):
    """The vehicle is released where SUMO has it, with SUMO's checks back on and the user's
    command in force; trajectories.csv shows what SUMO had, the jump included."""
    config = make_scenario(tmp_path)
    with user_sumo(backend, sumo_command(config)) as conn:
        seen = user_loop(conn, config, tmp_path / "out", 60, {3.0: call})
        assert conn.vehicle.getSpeedMode("av0") == 31  # SUMO's default, as it had it
    ev = events(tmp_path / "out")
    assert kinds(ev, "av0")[1:] == [(3.0, "taken_by_user", detail)]
    av0 = trajectory(tmp_path / "out", "av0")
    assert list(av0.controlled) == [1] * 30 + [0] * 30
    sumo_y = pd.Series([y for _, y, *_ in seen]) - 3.8 / 2  # SUMO's front, to the centre
    assert (av0.y - sumo_y).abs().max() < 1e-6
    if call is move_ahead:
        assert av0.y[30] - av0.y[29] == pytest.approx(30.0, abs=0.1)
        assert av0.speed[31] == pytest.approx(10.0, abs=0.5)  # its speed, not the jump's 300 m/s
    else:
        assert min(v for t, _, v, *_ in seen if t > 3.0) == pytest.approx(slowest)  # the user's


HIGHWAY_DEMAND = """<routes>
    <vType id="av" length="3.8" width="2.0" maxSpeed="15"/>
    <vehicle id="av0" type="av" depart="0" departSpeed="10" departPos="20" departLane="1">
        <route edges="highway"/>
    </vehicle>
</routes>
"""


def highway_scenario(tmp_path: Path) -> Path:
    """The user scenario's config (its planner, sim and selection) on the three-lane highway,
    with av0 on the middle lane."""
    cfg = yaml.safe_load(make_scenario(tmp_path).read_text())
    write_sumocfg(tmp_path, "user", bundled_net("highway"), HIGHWAY_DEMAND)
    path = tmp_path / "highway.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_users_lane_change_takes_the_vehicle_over(tmp_path, backend):
    """The user's changeLane to the left lane at t = 3 s: released, and SUMO changes the lane."""
    config = highway_scenario(tmp_path)
    change = {3.0: lambda c: c.vehicle.changeLane("av0", 2, 5.0)}
    with user_sumo(backend, sumo_command(config)) as conn:
        user_loop(conn, config, tmp_path / "out", 50, change)
        assert conn.vehicle.getLaneID("av0") == "highway_2"
    assert kinds(events(tmp_path / "out"), "av0")[1:] == [(3.0, "taken_by_user",
                                                           "lane change requested")]


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_users_move_to_is_undone_by_the_bridges_move(tmp_path, backend):
    """SUMO applies a moveTo at once; the move that the bridge set in the step before puts the
    vehicle back at the next simulationStep: no jump, no event, still the planners'."""
    config = make_scenario(tmp_path)
    move = {3.0: lambda c: c.vehicle.moveTo("av0", "S2C_0", c.vehicle.getLanePosition("av0") + 30)}
    with user_sumo(backend, sumo_command(config)) as conn:
        user_loop(conn, config, tmp_path / "out", 40, move)
    assert [k for _, k, _ in kinds(events(tmp_path / "out"), "av0")] == ["taken_over"]
    av0 = trajectory(tmp_path / "out", "av0")
    assert (av0.controlled == 1).all() and av0.y.diff().max() == pytest.approx(1.0, abs=0.01)
