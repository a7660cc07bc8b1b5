# The own-TraCI-loop example: SUMO's vehicles of vType av are taken over when they depart
# and planned by CFS-DMPC through the crossing; the caller's script runs SUMO and its signal.
sumocfg: crossing.sumocfg
controlled: {vtypes: [av], v_des: 12}
planner: {H: 20, T_s: 0.1, r: 2.5, time_gap: 1.0, sensing_radius: 60}
sim: {T_r: 0.1, tracking: controller, duration: 60.0, lane_keeping: true, road_bounds: false}
outputs: {plans: false}
