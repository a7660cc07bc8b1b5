# Mixed traffic at the all-way-stop intersection: SUMO flows of 400 veh/h per approach (20 % right,
# 60 % straight, 20 % left), 20 % of the departures (vType cav) taken over by CFS-DMPC, which keep
# their lane's centreline through the junction; SUMO's own vehicles obey the all-way stop. The
# paper's intersection parameters, plus the 1 s time gap of traffic_highway.yaml, and the
# rectangles geometry (each vehicle's rectangle 0.4 m from the others', in place of the centre
# circle r = 2.5 and mutual_margin): in 60 s runs it had the same collisions (none at 20 %
# penetration), fewer fallbacks at 50 % and higher speeds and throughput (see docs/usage/mixed-traffic.md).
network: intersection
planner: {H: 10, T_s: 0.1, n: 2, epsilon_1: 0.15, epsilon_2: 2.0, r: 2.5, geometry: rectangles,
          margin: 0.4, time_gap: 1.0, sensing_radius: 50,
          accel_bound: true}  # a plan cannot jump from standing to 8 m/s at a junction's line
sim: {T_r: 0.1, tracking: ideal, duration: 300.0, lane_keeping: true, road_bounds: false,
      deadlock_at_junction_exit: true}
traffic: {demand: 400, penetration: 0.2, warmup: 60.0, v_des: 10.0}
outputs: {plans: false, trajectories: controlled}
