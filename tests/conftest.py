"""Test markers: ``sumo`` on every test that starts SUMO or one of its tools, ``slow`` on the long ones.

The marks are given here by module, so that ``pytest -m "not sumo"`` runs the planning core alone.
When no selected test is marked ``sumo``, starting SUMO fails the test that tries it (libsumo's
and traci's ``start``, a subprocess of a SUMO binary or of this package's command line, which
starts SUMO in turn): a module that starts SUMO must be listed in :data:`SUMO_MODULES`.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent

# test modules (relative to tests/) whose tests start SUMO, netconvert, netgenerate, randomTrips or
# this package's command line in a subprocess
SUMO_MODULES = frozenset({
    "batch/test_batch_plot.py", "batch/test_die_with_batch.py", "batch/test_engine.py",
    "batch/test_paths_agree.py", "batch/test_resume.py", "batch/test_run_set.py",
    "batch/test_sweep.py", "batch/test_trusted_runs.py", "bench/test_bench.py",
    "bench/test_networks.py", "paper/test_reproduce.py", "planning/test_junction.py",
    "results/test_run_outputs.py", "scenarios/test_city_lanes.py", "scenarios/test_corpus.py",
    "scenarios/test_demand_types.py", "scenarios/test_foreign.py",
    "scenarios/test_junction_types.py", "scenarios/test_lane_permissions.py",
    "scenarios/test_lanes.py", "scenarios/test_lanes_cosim.py", "scenarios/test_netread.py",
    "scenarios/test_networks.py", "scenarios/test_sumocfg_inputs.py", "sim/test_batched.py",
    "sim/test_determinism.py", "sim/test_grade_separation.py", "sim/test_junction_protocol.py",
    "sim/test_kinked_lane.py",
    "sim/test_lane_drop.py", "sim/test_merge_gaps.py", "sim/test_net_mutations.py",
    "sim/test_own_loop.py", "sim/test_paper_scenarios.py", "sim/test_pending_moves.py",
    "sim/test_planners.py", "sim/test_recovery.py", "sim/test_safe_following.py",
    "sim/test_session.py", "sim/test_signals.py", "sim/test_sizes.py", "sim/test_stops.py",
    "sim/test_sumo_command_quoting.py", "sim/test_sumocfg_runs.py", "sim/test_take_over_start.py",
    "sim/test_take_over_wait.py",
    "sim/test_traffic.py", "sim/test_turnaround.py", "sim/test_user_scenario.py",
    "sim/test_waiting_inside.py",
    "sim/test_versions.py", "test_api.py", "test_api_errors.py", "test_cli.py", "test_cli_out.py",
    "test_cli_signals.py", "test_cli_validate.py", "test_config_fuzz.py", "test_overrides_merge.py",
    "test_plot.py", "vehicle/test_batch.py",
})

# modules whose tests take minutes (whole sweeps, the paper's tables, the foreign networks)
SLOW_MODULES = frozenset({
    "batch/test_paths_agree.py", "bench/test_bench.py", "bench/test_networks.py",
    "paper/test_reproduce.py",
})

SUMO_TOOLS = frozenset({"sumo", "sumo-gui", "netconvert", "netgenerate", "duarouter",
                        "jtrrouter", "od2trips", "polyconvert"})


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    for item in items:
        rel = Path(item.path).resolve().relative_to(TESTS).as_posix()
        if rel in SUMO_MODULES:
            item.add_marker(pytest.mark.sumo)
        if rel in SLOW_MODULES:
            item.add_marker(pytest.mark.slow)


def _starts_sumo(args: object) -> bool:
    """Whether a subprocess command line runs a SUMO tool, randomTrips or this package."""
    argv = [args] if isinstance(args, str | os.PathLike) else list(args)  # type: ignore[arg-type]
    words = [str(a) for a in argv]
    if words and Path(words[0]).name.removesuffix(".exe") in SUMO_TOOLS:
        return True
    if any(Path(w).name == "randomTrips.py" for w in words):
        return True
    return any(a == "-m" and b.split(".")[0] == "sumo_cfs" for a, b in zip(words, words[1:], strict=False))


class SumoStartedError(AssertionError):
    """A test not marked ``sumo`` started SUMO."""


def _refuse(what: str):
    def refuse(*_args, **_kwargs):
        raise SumoStartedError(f"{what} in a test not marked sumo: list its module in SUMO_MODULES "
                          "(tests/conftest.py)")
    return refuse


@pytest.fixture(scope="session", autouse=True)
def _no_sumo_unless_marked(request: pytest.FixtureRequest):
    """When no selected test is marked ``sumo``, make every way of starting SUMO fail."""
    if any(item.get_closest_marker("sumo") for item in request.session.items):
        yield
        return
    import libsumo
    import traci

    popen_init = subprocess.Popen.__init__

    def guarded_init(self, args, *rest, **kwargs):
        if _starts_sumo(args):
            _refuse(f"subprocess {args!r}")()
        popen_init(self, args, *rest, **kwargs)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(libsumo, "start", _refuse("libsumo.start"))
        mp.setattr(libsumo, "load", _refuse("libsumo.load"))
        mp.setattr(traci, "start", _refuse("traci.start"))
        mp.setattr(subprocess.Popen, "__init__", guarded_init)
        yield
