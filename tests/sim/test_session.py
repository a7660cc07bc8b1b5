"""The SUMO command line and the libsumo/TraCI session, against real SUMO on the bundled networks.

Every test that starts libsumo closes it (fixture / ``with``), so that the next one can start.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import libsumo
import pytest

from sumo_cfs.scenarios.networks import bundled_net, sumo_binary
from sumo_cfs.sim.sumo import sumo_api
from sumo_cfs.sim.sumo.options import SumoOptions, build_command
from sumo_cfs.sim.sumo.session import SumoSession
from sumo_cfs.sim.sumo.sumo_api import (
    CONTROLLED_TYPE,
    LANE_CHANGE_MODE_ALL_OFF,
    LANE_CHANGE_MODE_DEFAULT,
    SPEED_MODE_ALL_CHECKS_OFF,
    SPEED_MODE_DEFAULT,
    LibsumoBusyError,
    SumoAPI,
    SumoError,
)

T = 0.1
HALF = 1.9  # half the controlled vehicle's length (3.8 m)


def _opts(net: str = "highway", **kw: object) -> SumoOptions:
    return SumoOptions(net_file=bundled_net(net), step_length=T, seed=42, **kw)


@pytest.fixture
def sumo() -> Iterator[SumoSession]:
    session = SumoSession.start(_opts())
    try:
        session.define_controlled_type()
        yield session
    finally:
        session.close()
    assert not libsumo.simulation.isLoaded()


# --- the command line ---------------------------------------------------------------------------
def _value(argv: list[str], option: str) -> str:
    assert argv.count(option) == 1, f"{option} given {argv.count(option)} times"
    return argv[argv.index(option) + 1]


def test_command_fixed_options() -> None:
    argv = build_command(_opts())
    assert argv[0] == sumo_binary("sumo")
    assert _value(argv, "-n") == str(bundled_net("highway"))
    assert _value(argv, "--step-length") == "0.1"
    assert _value(argv, "--seed") == "42"
    assert _value(argv, "--random") == "false"
    assert _value(argv, "--begin") == "0.0"
    assert _value(argv, "--collision.action") == "warn"
    assert _value(argv, "--collision.check-junctions") == "true"
    assert _value(argv, "--collision.mingap-factor") == "0"
    assert _value(argv, "--time-to-teleport") == "-1"
    assert _value(argv, "--no-step-log") == "true"
    assert _value(argv, "--duration-log.disable") == "true"
    for absent in ("--no-warnings", "-W", "--lateral-resolution", "-r", "-a", "-c", "--collision-output",
                   "--tripinfo-output", "--start", "--remote-port"):  # fmt: skip
        assert absent not in argv


def test_command_optional_parts(tmp_path: Path) -> None:
    cfg = tmp_path / "run.sumocfg"
    opts = SumoOptions(
        sumocfg=cfg, net_file="n.net.xml", route_files=["a.rou.xml", tmp_path / "b.rou.xml"],
        additional_files=("types.add.xml",), step_length=0.05, seed=0, lateral_resolution=0.8,
        begin=10, collision_output=tmp_path / "c.xml", tripinfo_output="t.xml",
        extra_args=("--fcd-output", "fcd.xml"),
    )  # fmt: skip
    argv = build_command(opts)
    assert _value(argv, "-c") == str(cfg)
    assert _value(argv, "-n") == str(Path("n.net.xml").resolve())
    assert _value(argv, "-r") == f"{Path('a.rou.xml').resolve()},{tmp_path / 'b.rou.xml'}"
    assert _value(argv, "-a") == str(Path("types.add.xml").resolve())
    assert _value(argv, "--lateral-resolution") == "0.8"
    assert _value(argv, "--begin") == "10.0"
    assert _value(argv, "--step-length") == "0.05"
    assert _value(argv, "--collision-output") == str(tmp_path / "c.xml")
    assert _value(argv, "--tripinfo-output") == str(Path("t.xml").resolve())
    assert argv[-2:] == ["--fcd-output", "fcd.xml"]
    assert opts.route_files == (Path("a.rou.xml"), tmp_path / "b.rou.xml")  # normalised


def test_command_gui() -> None:
    argv = build_command(_opts(gui=True))
    assert argv[0] == sumo_binary("sumo-gui")
    assert _value(argv, "--start") == "true"
    assert _value(argv, "--quit-on-end") == "true"


@pytest.mark.parametrize(
    "kw",
    [dict(step_length=0.0), dict(step_length=-1.0), dict(seed=-1), dict(seed=1.5),
     dict(lateral_resolution=0.0), dict(route_files=("a,b.rou.xml",)),
     dict(extra_args=("--seed", "3")), dict(extra_args=("--time-to-teleport=300",)),
     dict(extra_args=("-b", "5")), dict(extra_args=("--remote-port", "1")),
     dict(extra_args="--fcd-output x")],
)  # fmt: skip
def test_options_rejected(kw: dict) -> None:
    base = dict(net_file=bundled_net("highway"), step_length=T, seed=1)
    with pytest.raises((ValueError, TypeError)):
        SumoOptions(**{**base, **kw})


def test_options_need_a_network() -> None:
    with pytest.raises(ValueError, match="net_file or a sumocfg"):
        SumoOptions(step_length=T, seed=1)


def test_extra_args_values_may_look_like_options() -> None:
    opts = _opts(extra_args=("--emergencydecel.warning-threshold", "-1"))
    assert build_command(opts)[-1] == "-1"


# --- the API protocol ---------------------------------------------------------------------------
DOMAINS = {"simulation": sumo_api.SimulationDomain, "vehicle": sumo_api.VehicleDomain,
           "route": sumo_api.RouteDomain, "vehicletype": sumo_api.VehicleTypeDomain,
           "lane": sumo_api.LaneDomain, "trafficlight": sumo_api.TrafficLightDomain}


def test_libsumo_module_satisfies_the_protocol() -> None:
    assert isinstance(libsumo, SumoAPI)
    for name, protocol in DOMAINS.items():
        assert isinstance(getattr(libsumo, name), protocol), name


# --- controlled vehicles ------------------------------------------------------------------------
def test_insert_at_centre(sumo: SumoSession) -> None:
    assert sumo.backend == "libsumo" and sumo.command == build_command(_opts())
    sumo.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 10.0)
    assert sumo.step() == pytest.approx(T)
    assert sumo.departed() == ("ego",)
    st = sumo.states(["ego"])["ego"]
    assert st.x == pytest.approx(0.0, abs=1e-6)
    assert st.y == pytest.approx(0.0, abs=1e-6)
    assert st.theta == pytest.approx(0.0, abs=1e-9)
    assert st.speed == pytest.approx(10.0)
    assert st.lane_id == "highway_1"
    # SUMO itself holds the front bumper, 1.9 m ahead, and the navigational angle (east = 90)
    assert sumo.api.vehicle.getPosition("ego") == pytest.approx((HALF, 0.0))
    assert sumo.api.vehicle.getAngle("ego") == pytest.approx(90.0)
    assert sumo.api.vehicle.getSpeedMode("ego") == SPEED_MODE_ALL_CHECKS_OFF
    assert sumo.api.vehicle.getLaneChangeMode("ego") == LANE_CHANGE_MODE_ALL_OFF
    assert sumo.api.vehicle.getTypeID("ego") == CONTROLLED_TYPE
    assert sumo.controlled() == ("ego",)


def test_insert_heading_north_on_the_intersection() -> None:
    with SumoSession.start(_opts("intersection")) as sumo:
        sumo.define_controlled_type()
        sumo.add_controlled("n", ["S2C", "C2N"], 2.0, -50.0, math.pi / 2, 8.0)
        sumo.step()
        st = sumo.states()["n"]
        assert (st.x, st.y) == (pytest.approx(2.0, abs=1e-6), pytest.approx(-50.0, abs=1e-6))
        assert st.theta == pytest.approx(math.pi / 2)
        assert st.lane_id == "S2C_0"
        assert sumo.api.vehicle.getPosition("n") == pytest.approx((2.0, -50.0 + HALF))
        assert sumo.api.vehicle.getAngle("n") == pytest.approx(0.0)
        assert sumo.api.vehicle.getRoute("n") == ("S2C", "C2N")


def test_states_before_the_first_step_are_nan(sumo: SumoSession) -> None:
    sumo.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 10.0)
    st = sumo.states(["ego"])["ego"]
    assert math.isnan(st.x) and math.isnan(st.speed)


def test_lateral_move_between_lanes_is_exact(sumo: SumoSession) -> None:
    sumo.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 10.0)
    sumo.step()
    sumo.move("ego", 1.0, 2.0, 0.0, keep_route=2)  # onto the border of lanes 1 and 2
    before = sumo.states(["ego"])["ego"]
    assert before.y == pytest.approx(0.0)  # moveToXY acts in the next step
    sumo.step()
    st = sumo.states(["ego"])["ego"]
    assert st.x == pytest.approx(1.0, abs=1e-9)
    assert st.y == pytest.approx(2.0, abs=1e-9)
    assert st.theta == pytest.approx(0.0, abs=1e-12)
    assert st.lane_id in ("highway_1", "highway_2")
    sumo.move("ego", 2.0, 4.0, 0.1)
    sumo.step()
    st = sumo.states(["ego"])["ego"]
    assert (st.x, st.y, st.theta) == (pytest.approx(2.0), pytest.approx(4.0), pytest.approx(0.1))
    assert st.lane_id == "highway_2"
    assert sumo.lane_id("ego") == "highway_2"


def test_speed_is_reported_uncapped(sumo: SumoSession) -> None:
    sumo.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 50.0)
    # a SUMO default-type vehicle moved the same way, for contrast
    sumo.api.route.add("plain", ["highway"])
    sumo.api.vehicle.add("plain", "plain", departSpeed="10", departLane="2")
    sumo.move("plain", 0.0, 4.0, 0.0)
    sumo.step()
    for k in range(1, 6):  # 5 m per 0.1 s step = 50 m/s
        sumo.move("ego", 5.0 * k, 0.0, 0.0)
        sumo.move("plain", 8.0 * k, 4.0, 0.0)  # 80 m/s, above the 60 m/s limit
        sumo.step()
        assert sumo.states(["ego"])["ego"].speed == pytest.approx(50.0, abs=1e-9)
    capped = sumo.states(["plain"])["plain"].speed
    assert capped < 60.0  # min(maxSpeed 55.6, speedFactor x 60): SUMO caps what it reports
    for k in range(6, 9):
        sumo.move("ego", 25.0 + 8.0 * (k - 5), 0.0, 0.0)  # 80 m/s
        sumo.step()
    assert sumo.states(["ego"])["ego"].speed == pytest.approx(80.0, abs=1e-9)


def test_overlap_is_reported_once_per_contact(sumo: SumoSession) -> None:
    sumo.add_controlled("a", ["highway"], 0.0, 0.0, 0.0, 10.0)
    sumo.add_controlled("b", ["highway"], 10.0, 0.0, 0.0, 10.0)
    gaps = [10.0, 10.0, 2.0, 2.0, 2.0, 2.0, 10.0, 10.0, 2.0, 2.0]  # centre distances
    reported = []
    sumo.step()
    for k, gap in enumerate(gaps, 1):
        sumo.move("a", float(k), 0.0, 0.0)
        sumo.move("b", k + gap, 0.0, 0.0)
        sumo.step()
        reported.append(sumo.collisions())
        assert sumo.collisions() == reported[-1]  # reading twice does not consume
    counts = [len(r) for r in reported]
    assert counts == [0, 0, 1, 0, 0, 0, 0, 0, 1, 0]
    first = reported[2][0]
    assert {first.collider, first.victim} == {"a", "b"}
    assert first.type == "collision"
    assert first.lane == "highway_1"
    assert first.observed_at == pytest.approx(0.4)  # when the overlapping poses are visible
    assert first.time == pytest.approx(first.observed_at - T)  # SUMO's (collision-output) time
    assert len(sumo.collision_log) == 2
    sumo.reset_collisions()
    assert sumo.collision_log == []


def test_take_over_and_release_restore_the_modes(sumo: SumoSession) -> None:
    api = sumo.api
    api.route.add("bg", ["highway"])
    api.vehicle.add("bg", "bg", departSpeed="20", departLane="0", departPos="100")
    sumo.step()
    assert api.vehicle.getSpeedMode("bg") == SPEED_MODE_DEFAULT
    assert api.vehicle.getLaneChangeMode("bg") == LANE_CHANGE_MODE_DEFAULT
    max_speed, factor = api.vehicle.getMaxSpeed("bg"), api.vehicle.getSpeedFactor("bg")
    assert "bg" in sumo.background_states()

    sumo.take_over("bg")
    assert api.vehicle.getSpeedMode("bg") == SPEED_MODE_ALL_CHECKS_OFF == 32
    assert api.vehicle.getLaneChangeMode("bg") == LANE_CHANGE_MODE_ALL_OFF == 0
    assert api.vehicle.getMaxSpeed("bg") > 100
    assert sumo.controlled() == ("bg",)
    assert "bg" not in sumo.background_states()
    with pytest.raises(ValueError, match="controlled already"):
        sumo.take_over("bg")
    x0 = sumo.states(["bg"])["bg"].x
    sumo.move("bg", x0 + 7.0, -4.0, 0.0)  # 70 m/s: above the SUMO type's maxSpeed
    sumo.step()
    st = sumo.states(["bg"])["bg"]
    assert st.x == pytest.approx(x0 + 7.0) and st.speed == pytest.approx(70.0)

    sumo.release("bg")
    assert api.vehicle.getSpeedMode("bg") == SPEED_MODE_DEFAULT
    assert api.vehicle.getLaneChangeMode("bg") == LANE_CHANGE_MODE_DEFAULT
    assert api.vehicle.getMaxSpeed("bg") == pytest.approx(max_speed)
    assert api.vehicle.getSpeedFactor("bg") == pytest.approx(factor)
    assert sumo.controlled() == ()
    with pytest.raises(ValueError, match="not taken over"):
        sumo.release("bg")


def test_background_states_have_sizes(sumo: SumoSession) -> None:
    sumo.api.route.add("bg", ["highway"])
    sumo.api.vehicle.add("bg", "bg", departSpeed="20", departLane="2", departPos="50")
    sumo.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 10.0)
    sumo.step()
    bg = sumo.background_states()
    assert list(bg) == ["bg"]
    st = bg["bg"]
    assert (st.length, st.width) == (5.0, 1.8)  # SUMO's default passenger type
    assert st.x == pytest.approx(50.0 - 100.0 - 2.5)  # front at lane pos 50, lane starts at x = -100
    assert st.y == pytest.approx(4.0) and st.lane_id == "highway_2"


def test_remove_reports_arrival(sumo: SumoSession) -> None:
    sumo.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 10.0)
    sumo.step()
    sumo.remove("ego")
    assert sumo.controlled() == ()
    sumo.step()
    assert "ego" not in sumo.vehicle_ids()
    assert sumo.teleports().starting == () and len(sumo.teleports()) == 0


def test_unknown_vehicle_raises_sumo_error(sumo: SumoSession) -> None:
    sumo.step()
    sumo.step()
    with pytest.raises(SumoError) as info:
        sumo.move("ghost", 0.0, 0.0, 0.0)
    err = info.value
    assert err.vehicle == "ghost"
    assert err.time == pytest.approx(0.2)
    assert "'ghost'" in str(err) and "t = 0.2 s" in str(err)
    assert isinstance(err.__cause__, libsumo.TraCIException)
    with pytest.raises(SumoError, match="ghost"):
        sumo.states(["ghost"])
    with pytest.raises(SumoError, match="ghost"):
        sumo.take_over("ghost")
    # the readers' getters too, each naming SUMO's call
    for ask in (sumo.next_tls, sumo.waiting_time, sumo.min_gap, sumo.decel, sumo.stops):
        with pytest.raises(SumoError, match="ghost") as info:
            ask("ghost")
        assert info.value.vehicle == "ghost" and "vehicle.get" in str(info.value)
    with pytest.raises(SumoError, match="lane.getShape\\('nolane'\\) failed") as info:
        sumo.lane_shape("nolane")
    assert info.value.vehicle is None


def test_bad_route_raises_sumo_error(sumo: SumoSession) -> None:
    with pytest.raises(SumoError) as info:
        sumo.add_controlled("x", ["no_such_edge"], 0.0, 0.0, 0.0, 10.0)
    assert info.value.vehicle == "x" and info.value.time == 0.0


def test_second_libsumo_session_is_refused() -> None:
    first = SumoSession.start(_opts())
    try:
        with pytest.raises(LibsumoBusyError, match="already open"):
            SumoSession.start(_opts("intersection"))
        assert libsumo.simulation.isLoaded()
        assert first.step() == pytest.approx(T)  # the first one is untouched
    finally:
        first.close()
    first.close()  # idempotent
    assert first.closed
    with pytest.raises(SumoError, match="closed"):
        first.step()
    with SumoSession.start(_opts()) as second:  # free again
        assert second.step() == pytest.approx(T)


def test_start_errors() -> None:
    with pytest.raises(FileNotFoundError):
        SumoSession.start(SumoOptions(net_file="missing.net.xml", step_length=T, seed=1))
    with pytest.raises(ValueError, match="sumo-gui"):
        SumoSession.start(_opts(gui=True))
    with pytest.raises(ValueError, match="backend"):
        SumoSession.start(_opts(), backend="carla")  # type: ignore[arg-type]
    with pytest.raises(SumoError, match="could not start"):  # SUMO rejects the option
        SumoSession.start(_opts(extra_args=("--no-such-option", "1")))
    assert not libsumo.simulation.isLoaded()


# --- the TraCI backend (one test: a socket start is slower) ------------------------------------
def test_traci_backend() -> None:
    # not traci.exceptions.TraCIException: importing libsumo replaces that name with libsumo's class
    from traci.connection import TraCIException

    with SumoSession.start(_opts(), backend="traci") as sumo:
        assert sumo.backend == "traci"
        assert isinstance(sumo.api, SumoAPI)
        assert not libsumo.simulation.isLoaded()  # libsumo stays free
        sumo.define_controlled_type()
        sumo.add_controlled("a", ["highway"], 0.0, 0.0, 0.0, 10.0)
        sumo.add_controlled("b", ["highway"], 20.0, 0.0, 0.0, 10.0)
        sumo.step()
        st = sumo.states()
        assert (st["a"].x, st["a"].y, st["a"].speed) == (pytest.approx(0.0), pytest.approx(0.0), 10.0)
        counts = []
        for k in range(1, 5):
            sumo.move("a", float(k), 2.0, 0.0)
            sumo.move("b", k + (20.0 if k < 2 else 2.0), 2.0, 0.0)
            sumo.step()
            counts.append(len(sumo.collisions()))
        assert counts == [0, 1, 0, 0]
        st = sumo.states(["a"])["a"]
        assert (st.x, st.y) == (pytest.approx(4.0), pytest.approx(2.0))
        assert sumo.time == pytest.approx(0.5)
        with pytest.raises(SumoError) as info:
            sumo.move("ghost", 0.0, 0.0, 0.0)
        assert info.value.vehicle == "ghost" and isinstance(info.value.__cause__, TraCIException)
    assert sumo.closed
    sumo.close()


def test_traci_connects_to_a_running_sumo() -> None:
    import subprocess

    from sumolib.miscutils import getFreeSocketPort

    port = getFreeSocketPort()
    proc = subprocess.Popen([*build_command(_opts()), "--remote-port", str(port)])
    try:
        with SumoSession.start(None, backend="traci", port=port) as sumo:
            assert sumo.command is None
            sumo.define_controlled_type()
            sumo.add_controlled("a", ["highway"], 5.0, -4.0, 0.0, 3.0)
            sumo.step()
            assert sumo.states()["a"][:2] == (pytest.approx(5.0), pytest.approx(-4.0))
        assert proc.wait(timeout=10) == 0
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


def test_off_road_vehicle_is_removed_without_crashing_sumo(tmp_path: Path) -> None:
    """SUMO 1.28 segfaults removing an off-road vehicle with --tripinfo-output on; the session
    moves it back onto its route first and removes it after the next step."""
    session = SumoSession.start(_opts("open", tripinfo_output=tmp_path / "tripinfo.xml"))
    try:
        session.define_controlled_type()
        session.add_controlled("a", ["far"], 20.0, 0.0, math.pi, 10.0)
        session.add_controlled("b", ["far"], -20.0, 0.0, 0.0, 10.0)
        session.step()
        assert session.lane_id("a") == ""  # off the road
        session.remove("a")
        assert "a" not in session.vehicle_ids() and "a" not in session.background_states()
        session.move("b", -19.0, 0.0, 0.0)
        session.step()
        assert session.vehicle_ids() == ("b",) and session.collisions() == []
        session.move("b", -18.0, 0.0, 0.0)
        session.step()
    finally:
        session.close()
    assert "a" in (tmp_path / "tripinfo.xml").read_text()
