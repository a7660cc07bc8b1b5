# The paper's crossing (Sec. IV-B): vehicles 1 and 2 swap the outer lanes.
# Paper lanes 0/1/2 are y = +4/0/-4 = SUMO lane indices 2/1/0.
network: highway
# free_first: false: OSQP solves every QP, so that these runs give the paper tables' plans bit for bit
planner: {H: 20, T_s: 0.1, n: 5, epsilon_1: 0.01, epsilon_2: 0.2, accel_bound: true, free_first: false}
sim: {T_r: 0.02, tracking: controller, duration: 4.0}
vehicles:
  - {id: "1", x: 0, y: -4, speed: 10, target_lane: 2}
  - {id: "2", x: 0, y: 4, speed: 10, target_lane: 0}
