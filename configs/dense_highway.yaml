# The dense-traffic check on the highway: 1600 and 2000 veh/h per lane, 50 % and 100 %
# penetration, CFS-DMPC against SUMO's own drivers, three seeds.
# `sumo_cfs batch configs/dense_highway.yaml --workers 2` (about 90 min on 2 cores: a 2000 veh/h,
# 100 % run takes 10 min); the table in docs/usage/mixed-traffic.md comes from it.
base: traffic_highway.yaml
grid:
  traffic.demand: [2000, 1600]   # veh/h per lane
  traffic.penetration: [0.5, 1.0]
  planner.kind: [cfs-dmpc, sumo]
  sim.seed: [0, 1, 2]
fixed: {sim.duration: 180.0, traffic.warmup: 60.0}
quick:
  grid: {traffic.demand: [2000], traffic.penetration: [0.5], sim.seed: [0]}
  fixed: {sim.duration: 20.0, traffic.warmup: 5.0}
  timeout_s: 300
timeout_s: 3600
