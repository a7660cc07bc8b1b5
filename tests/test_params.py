"""The planner's parameters are defined once (planning/params.py); the YAML model extends them and
re-declares only the keys a config may leave unset."""

import math

import pytest
from pydantic import ValidationError

from sumo_cfs.config import UNSET_EXTENSIONS, PlannerConfig
from sumo_cfs.planning.params import PlannerParams, PlannerSettings
from sumo_cfs.scenarios.files import load
from tests.test_config import MERGE


def test_the_yaml_model_re_declares_only_what_a_config_may_leave_unset():
    own = {k for k, f in PlannerConfig.model_fields.items()
           if repr(f) != repr(PlannerSettings.model_fields.get(k))}
    assert own == {"kind", "mccfs", "orca", "junction", "sensing_radius", "geometry",
                   "deadlock_cap", *UNSET_EXTENSIONS}
    assert set(PlannerParams.model_fields) == set(PlannerSettings.model_fields) | {"T_r"}


@pytest.mark.parametrize("key, value", [("H", 2), ("r", math.inf), ("n", 30), ("solver", "x"),
                                        ("T_r", 0.0), ("c_o", 0.0), ("max_neighbours", 65)])
def test_the_planning_core_refuses_what_a_config_refuses(key, value):
    with pytest.raises(ValidationError, match=key if key != "n" else "horizon"):
        PlannerParams(**{key: value})
    if key != "T_r":
        with pytest.raises(ValidationError):
            PlannerConfig(**{key: value})


def test_a_configs_parameters_are_valid_as_they_are():
    cfg, _ = load(MERGE, {"planner.sensing_radius": 40.0})
    p = cfg.planner.params(cfg.sim.T_r)
    again = PlannerParams.model_validate(p.model_dump())
    assert again == p and p.T_r == cfg.sim.T_r and p.sensing_radius == 40.0
    assert all(type(getattr(again, k)) is type(getattr(p, k)) for k in PlannerParams.model_fields)
    assert PlannerConfig().params(0.1).sensing_radius == math.inf
