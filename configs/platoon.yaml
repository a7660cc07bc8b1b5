# The paper's platoon formation: four vehicles from the outer lanes form a platoon on Lane 1 (y = 0).
network: highway
# free_first: false: OSQP solves every QP, so that these runs give the paper tables' plans bit for bit
planner: {H: 20, T_s: 0.1, accel_bound: true, free_first: false}
sim: {T_r: 0.02, tracking: controller, duration: 4.0}
vehicles:
  - {id: "1", x: 0, y: -4, speed: 20, target_lane: 1}
  - {id: "2", x: 6, y: 4, speed: 20, target_lane: 1}
  - {id: "3", x: 12, y: -4, speed: 20, target_lane: 1}
  - {id: "4", x: 18, y: 4, speed: 20, target_lane: 1}
