# The paper's overtaking: vehicle 1 at 50 m/s passes three vehicles at 10 m/s.
network: highway
# free_first: false: OSQP solves every QP, so that these runs give the paper tables' plans bit for bit
planner: {H: 25, T_s: 0.1, accel_bound: true, free_first: false}
sim: {T_r: 0.02, tracking: controller, duration: 3.0}
vehicles:
  - {id: "1", x: 0, y: 0, speed: 50, target_lane: 1}
  - {id: "2", x: 15, y: 0, speed: 10, target_lane: 1}
  - {id: "3", x: 20, y: -4, speed: 10, target_lane: 0}
  - {id: "4", x: 25, y: 0, speed: 10, target_lane: 1}
