# The paper's merge: 1 and 2 drive on Lane 1 (y = 0); 3 and 4 on Lane 0 (y = +4) merge into it.
network: highway
# free_first: false: OSQP solves every QP, so that these runs give the paper tables' plans bit for bit
planner: {H: 25, T_s: 0.1, n: 5, epsilon_1: 0.01, epsilon_2: 0.2, accel_bound: true, restore_decel: 3.0,
          free_first: false}
sim: {T_r: 0.02, tracking: controller, duration: 6.0}
vehicles:
  - {id: "1", x: 0, y: 0, speed: 10, target_lane: 1}
  - {id: "2", x: 6, y: 0, speed: 10, target_lane: 1}
  - {id: "3", x: 0, y: 4, speed: 10, target_lane: 1}
  - {id: "4", x: 6, y: 4, speed: 10, target_lane: 1}
