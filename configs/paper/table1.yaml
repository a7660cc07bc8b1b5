# Table I of the paper (computation time): platoon formation of N = 2..5 vehicles with the tracking
# controller, H = 20, T_r = 0.02 s, T_s = 0.1 s, 100 T_r; centralized (MCCFS) and distributed
# (CFS-DMPC). Its runs also give Table II's "w/" columns. Run by `sumo_cfs reproduce` (a sweep file).
base: ../platoon.yaml
fixed: {planner.accel_bound: false, planner.restore_decel: 0.0, planner.fallback_keep_clear: false,
        planner.H: 20, planner.T_s: 0.1, sim.T_r: 0.02, sim.tracking: controller, sim.duration: 2.0,
        outputs.plans: false}
runs:
  - {name: platoon-N2, planner.kind: mccfs, vehicles: &N2 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}]}
  - {name: platoon-N2, planner.kind: cfs-dmpc, vehicles: *N2}
  - {name: platoon-N3, planner.kind: mccfs, vehicles: &N3 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}, {id: "3", x: 12, y: -4, speed: 20, target_lane: 1}]}
  - {name: platoon-N3, planner.kind: cfs-dmpc, vehicles: *N3}
  - {name: platoon-N4, planner.kind: mccfs, vehicles: &N4 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}, {id: "3", x: 12, y: -4, speed: 20, target_lane: 1}, {id: "4", x: 18, y: 4, speed: 20, target_lane: 1}]}
  - {name: platoon-N4, planner.kind: cfs-dmpc, vehicles: *N4}
  - {name: platoon-N5, planner.kind: mccfs, vehicles: &N5 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}, {id: "3", x: 12, y: -4, speed: 20, target_lane: 1}, {id: "4", x: 18, y: 4, speed: 20, target_lane: 1}, {id: "5", x: 24, y: -4, speed: 20, target_lane: 1}]}
  - {name: platoon-N5, planner.kind: cfs-dmpc, vehicles: *N5}
