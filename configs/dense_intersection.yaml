# The dense-traffic check of the junction protocol: the all-way stop at 200-600 veh/h
# per approach, 50 % and 100 % penetration, CFS-DMPC against SUMO's own drivers, three seeds.
# `sumo_cfs batch configs/dense_intersection.yaml --workers 2` (about 30 min on 2 cores); the
# table in docs/usage/signals-and-junctions.md comes from it. `--quick`: one short point.
base: traffic_intersection.yaml
grid:
  traffic.demand: [600, 400, 300, 200]   # veh/h per approach
  traffic.penetration: [0.5, 1.0]
  planner.kind: [cfs-dmpc, sumo]
  sim.seed: [0, 1, 2]
fixed: {sim.duration: 240.0, traffic.warmup: 60.0}
quick:
  grid: {traffic.demand: [600], traffic.penetration: [0.5], sim.seed: [0]}
  fixed: {sim.duration: 30.0, traffic.warmup: 5.0}
  timeout_s: 300
timeout_s: 3600
