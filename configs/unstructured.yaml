# The paper's unstructured road: three vehicles on a 20 m circle drive to the opposite points in
# free space (ideal tracking), on the bundled "open" network: no road anywhere near.
network: open
# free_first: false: OSQP solves every QP, so that these runs give the paper tables' plans bit for bit
planner: {H: 10, T_s: 0.1, free_first: false}
sim: {T_r: 0.1, tracking: ideal, duration: 8.0}
vehicles:
  - {id: "1", x: 20.0, y: 0.0, speed: 10, goal: [-20.0, 0.0]}
  - {id: "2", x: -10.0, y: 17.320508, speed: 10, goal: [10.0, -17.320508]}
  - {id: "3", x: -10.0, y: -17.320508, speed: 10, goal: [10.0, 17.320508]}
