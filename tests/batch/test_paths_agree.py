"""A batch run (a worker process) and ``sumo_cfs.run`` in this process give the same results, bit
for bit (timing columns aside): the project's determinism standard across the two run paths.

The scene is the bench's (``sumo_cfs bench networks``): the foreign motorway with randomTrips
demand and a 50 % cav share, the planner and sim keys of ``configs/traffic_highway.yaml``; the
in-process run reads the batch run's own resolved ``config.yaml`` (its YAML round trip included).
"""

import shutil

import pandas as pd
import yaml

from sumo_cfs import run
from sumo_cfs.batch.engine import OK, run_batch
from sumo_cfs.batch.sweep import load_sweep
from sumo_cfs.bench.networks import SIM_KEYS, TRAFFIC
from sumo_cfs.scenarios import foreign

DURATION = 12.0  # [s]: the first cavs are taken over and planned among SUMO's vehicles
TIMING = ["planning_ms", "solver_ms"]


def test_a_batch_worker_and_an_in_process_run_agree_bit_for_bit(tmp_path):
    sumocfg = foreign.build("motorway", tmp_path / "scenario", penetration=0.5, end=DURATION)
    traffic = yaml.safe_load(TRAFFIC.read_text())
    base = {"sumocfg": str(sumocfg.relative_to(tmp_path)), "controlled": {"vtypes": [foreign.CAV]},
            "planner": traffic["planner"],
            "sim": {**{k: traffic["sim"][k] for k in SIM_KEYS}, "duration": DURATION, "seed": 0},
            "outputs": {"plans": True, "trajectories": "all"}}
    (tmp_path / "base.yaml").write_text(yaml.safe_dump(base, sort_keys=False))
    (tmp_path / "sweep.yaml").write_text(yaml.safe_dump(
        {"base": "base.yaml", "runs": [{"name": "paths", "planner.kind": "cfs-dmpc"}],
         "timeout_s": 300}, sort_keys=False))
    sweep = load_sweep(tmp_path / "sweep.yaml")
    res = run_batch(sweep, tmp_path / "batch", workers=1, progress=False)
    assert (res.ok, res.failed) == (1, 0), (tmp_path / "batch" / "summary.csv").read_text()
    batch = tmp_path / "batch" / "runs" / sweep.runs[0].id
    assert pd.read_csv(tmp_path / "batch" / "summary.csv").status.tolist() == [OK]

    resolved = tmp_path / "resolved.yaml"  # beside base.yaml: its relative sumocfg resolves alike
    shutil.copy(batch / "config.yaml", resolved)
    here = run(resolved, out=tmp_path / "in_process").path

    events = pd.read_csv(batch / "events.csv")
    assert (events.kind == "taken_over").sum() >= 2  # planned vehicles, not just SUMO's
    for table in ("trajectories.csv", "plans.csv", "events.csv"):
        assert (batch / table).read_bytes() == (here / table).read_bytes(), table
    a, b = (pd.read_csv(d / "planner.csv").drop(columns=TIMING) for d in (batch, here))
    pd.testing.assert_frame_equal(a, b)
    assert (batch / "sumo_command.txt").read_text().replace(str(batch), "OUT") \
        == (here / "sumo_command.txt").read_text().replace(str(here), "OUT")
