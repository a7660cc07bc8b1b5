"""The warm-up loads every compiled kernel the planners call, before anything is timed."""

from __future__ import annotations

from sumo_cfs.bench import cases
from sumo_cfs.planning import compiled
from sumo_cfs.planning.preload import warm_up
from sumo_cfs.planning.rollout import rollout

MODULES = [getattr(compiled, name) for name in compiled.__all__]


def test_warm_up_loads_the_kernels_the_planners_use():
    """After :func:`warm_up` no kernel gets a new compiled signature in the paper's platoon and
    crossing (either solver) nor in a rectangles case with a time gap: every kernel the
    planners call is loaded before the first timed replanning."""
    def signatures() -> dict[str, set[str]]:
        return {f"{module.__name__}.{name}": {str(sig) for sig in f.signatures}
                for module in MODULES for name, f in vars(module).items()
                if hasattr(f, "signatures")}

    warm_up()
    before = signatures()
    for solver in ("osqp", "daqp"):
        for case in (cases.platoon(3, steps=3, solver=solver),
                     cases.crossing(steps=3, solver=solver),
                     cases.platoon(3, steps=3, solver=solver, geometry="rectangles", margin=0.4,
                                   time_gap=1.0)):
            rollout(case.coordinator, case.states, case.steps)
    assert signatures() == before
