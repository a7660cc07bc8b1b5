# Traffic density at the all-way-stop intersection: demand per approach from free flow to the
# junction's capacity (SUMO's drivers carry about 1800 veh/h in all, 450 per approach: at 600 the
# queues grow), penetration of controlled vehicles, CFS-DMPC against SUMO's own drivers, three seeds.
# `sumo_cfs batch configs/density_intersection.yaml --workers 2`; `--quick`: the small variant.
base: traffic_intersection.yaml
grid:
  traffic.demand: [200, 400, 600]   # veh/h per approach
  traffic.penetration: [0.1, 0.5, 1.0]
  planner.kind: [cfs-dmpc, sumo]
  sim.seed: [0, 1, 2]
fixed: {sim.duration: 240.0, traffic.warmup: 60.0}
quick:
  grid: {traffic.demand: [400], traffic.penetration: [0.5], sim.seed: [0]}
  fixed: {sim.duration: 30.0, traffic.warmup: 5.0}
  timeout_s: 300
timeout_s: 3600
