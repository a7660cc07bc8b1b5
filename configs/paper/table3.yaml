# Table III of the paper (RVO vs CFS-DMPC): the unstructured-road swap of N = 2, 4, 6 vehicles on
# the 20 m circle, each to its opposite point at 10 m/s, ideal tracking (no vehicle dynamics),
# H = 10, T_r = T_s = 0.1 s. Run by `sumo_cfs reproduce` (a sweep file).
base: ../unstructured.yaml
fixed: {planner.accel_bound: false, planner.restore_decel: 0.0, planner.fallback_keep_clear: false,
        sim.duration: 20.0}
runs:
  - {name: circle-N2, planner.kind: orca, vehicles: &N2 [
      {id: "1", x: 20.0, y: 0.0, speed: 10, goal: [-20.0, 0.0]},
      {id: "2", x: -20.0, y: 0.0, speed: 10, goal: [20.0, 0.0]}]}
  - {name: circle-N2, planner.kind: cfs-dmpc, vehicles: *N2}
  - {name: circle-N4, planner.kind: orca, vehicles: &N4 [
      {id: "1", x: 20.0, y: 0.0, speed: 10, goal: [-20.0, 0.0]},
      {id: "2", x: 0.0, y: 20.0, speed: 10, goal: [0.0, -20.0]},
      {id: "3", x: -20.0, y: 0.0, speed: 10, goal: [20.0, 0.0]},
      {id: "4", x: 0.0, y: -20.0, speed: 10, goal: [0.0, 20.0]}]}
  - {name: circle-N4, planner.kind: cfs-dmpc, vehicles: *N4}
  - {name: circle-N6, planner.kind: orca, vehicles: &N6 [
      {id: "1", x: 20.0, y: 0.0, speed: 10, goal: [-20.0, 0.0]},
      {id: "2", x: 10.0, y: 17.320508, speed: 10, goal: [-10.0, -17.320508]},
      {id: "3", x: -10.0, y: 17.320508, speed: 10, goal: [10.0, -17.320508]},
      {id: "4", x: -20.0, y: 0.0, speed: 10, goal: [20.0, 0.0]},
      {id: "5", x: -10.0, y: -17.320508, speed: 10, goal: [10.0, 17.320508]},
      {id: "6", x: 10.0, y: -17.320508, speed: 10, goal: [-10.0, 17.320508]}]}
  - {name: circle-N6, planner.kind: cfs-dmpc, vehicles: *N6}
