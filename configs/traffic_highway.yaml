# Mixed traffic on the 3.1 km highway: SUMO flows of 1200 veh/h per lane, 20 % of the departures
# (vType cav) taken over by CFS-DMPC, each keeping its own lane's centreline (lane_keeping: the
# planners coordinate speeds and gaps; with the whole road open, plans weave across lanes at 30 m/s
# and deadlock breaking raises desired speeds up to 2.5x: collisions from 1000 veh/h per lane at
# 50 % penetration, see docs/usage/mixed-traffic.md); the rest is SUMO's cars and trucks.
# Two departures from the paper's parameters, for traffic: r = 2.5 m (beside a 2.5 m wide truck in
# the next 4 m lane there are 2.75 m, which r = 3 would count as a violation), and every neighbour's
# footprint reaches 1 s of its speed back (time_gap): r alone would let a controlled vehicle follow
# 0.6 m bumper to bumper at 30 m/s. And neighbours behind a vehicle are left out of its QP
# (ignore_behind): they keep clear of it; squeezed between a leader's time gap and a close follower,
# its QP was infeasible, it braked hard, and the follower ran into it.
network: highway
planner: {H: 20, T_s: 0.1, r: 2.5, time_gap: 1.0, ignore_behind: true, sensing_radius: 60}
sim: {T_r: 0.1, tracking: controller, duration: 300.0, lane_keeping: true, road_bounds: false}
traffic: {demand: 1200, penetration: 0.2, warmup: 60.0, v_des: 30.0}
outputs: {plans: false, trajectories: controlled}
