# Traffic density on the highway: demand from free flow to near capacity, penetration of controlled
# vehicles, CFS-DMPC against SUMO's own drivers, three seeds. `sumo_cfs batch
# configs/density_highway.yaml --workers 2`; `--quick` runs the small variant (tests, smoke runs).
base: traffic_highway.yaml
grid:
  traffic.demand: [400, 1000, 1600, 2000]   # veh/h per lane
  traffic.penetration: [0.1, 0.5, 1.0]
  planner.kind: [cfs-dmpc, sumo]
  sim.seed: [0, 1, 2]
fixed: {sim.duration: 180.0, traffic.warmup: 60.0}
quick:
  grid: {traffic.demand: [1000], traffic.penetration: [0.5], sim.seed: [0]}
  fixed: {sim.duration: 20.0, traffic.warmup: 5.0}
  timeout_s: 300
timeout_s: 3600
