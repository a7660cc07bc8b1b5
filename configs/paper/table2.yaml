# Table II of the paper (total cost) without tracking errors: ideal tracking, H = 20,
# T_r = T_s = 0.1 s, 30 T_r, centralized and distributed; and the third block, the distributed
# planner at T_r = T_s = 0.02 s for 60 T_r with and without the tracking controller. The "w/"
# columns come from Table I's runs. Run by `sumo_cfs reproduce` (a sweep file).
base: ../platoon.yaml
fixed: {planner.accel_bound: false, planner.restore_decel: 0.0, planner.fallback_keep_clear: false,
        planner.H: 20, outputs.plans: false}
runs:
  - {name: platoon-N2-ideal, planner.kind: mccfs, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: &N2 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}]}
  - {name: platoon-N2-ideal, planner.kind: cfs-dmpc, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: *N2}
  - {name: platoon-N3-ideal, planner.kind: mccfs, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: &N3 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}, {id: "3", x: 12, y: -4, speed: 20, target_lane: 1}]}
  - {name: platoon-N3-ideal, planner.kind: cfs-dmpc, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: *N3}
  - {name: platoon-N4-ideal, planner.kind: mccfs, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: &N4 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}, {id: "3", x: 12, y: -4, speed: 20, target_lane: 1}, {id: "4", x: 18, y: 4, speed: 20, target_lane: 1}]}
  - {name: platoon-N4-ideal, planner.kind: cfs-dmpc, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: *N4}
  - {name: platoon-N5-ideal, planner.kind: mccfs, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: &N5 [{id: "1", x: 0, y: -4, speed: 20, target_lane: 1}, {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}, {id: "3", x: 12, y: -4, speed: 20, target_lane: 1}, {id: "4", x: 18, y: 4, speed: 20, target_lane: 1}, {id: "5", x: 24, y: -4, speed: 20, target_lane: 1}]}
  - {name: platoon-N5-ideal, planner.kind: cfs-dmpc, planner.T_s: 0.1, sim.T_r: 0.1, sim.tracking: ideal, sim.duration: 3.0, vehicles: *N5}
  - {name: platoon-N2-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: controller, sim.duration: 1.2, vehicles: *N2}
  - {name: platoon-N2-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: ideal, sim.duration: 1.2, vehicles: *N2}
  - {name: platoon-N3-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: controller, sim.duration: 1.2, vehicles: *N3}
  - {name: platoon-N3-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: ideal, sim.duration: 1.2, vehicles: *N3}
  - {name: platoon-N4-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: controller, sim.duration: 1.2, vehicles: *N4}
  - {name: platoon-N4-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: ideal, sim.duration: 1.2, vehicles: *N4}
  - {name: platoon-N5-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: controller, sim.duration: 1.2, vehicles: *N5}
  - {name: platoon-N5-fine, planner.kind: cfs-dmpc, planner.T_s: 0.02, sim.T_r: 0.02, sim.tracking: ideal, sim.duration: 1.2, vehicles: *N5}
