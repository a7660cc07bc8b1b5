# The paper's four-way intersection: lane keeping, deadlock distance measured to the junction exit,
# ideal tracking (T_r = T_s).
network: intersection
# free_first: false: OSQP solves every QP, so that these runs give the paper tables' plans bit for bit
planner: {H: 10, T_s: 0.1, n: 2, epsilon_1: 0.15, epsilon_2: 2.0, r: 2.5, mutual_margin: true,
          free_first: false}
sim: {T_r: 0.1, tracking: ideal, duration: 8.0, lane_keeping: true, road_bounds: false,
      deadlock_at_junction_exit: true}
vehicles:
  - {id: "1", x: 2, y: 0, speed: 10}
  - {id: "2", x: -2, y: 50, speed: 10}
  - {id: "3", x: -25, y: 23, speed: 10}
  - {id: "4", x: 25, y: 27, speed: 10}
