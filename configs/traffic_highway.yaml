# Mixed traffic on the 3.1 km highway: SUMO flows of 1200 veh/h per lane, 20 % of the departures
# (vType cav) taken over by CFS-DMPC on their own lane; the rest is SUMO's cars and trucks.
network: highway
planner: {H: 20, T_s: 0.1, r: 2.5, time_gap: 1.0, sensing_radius: 60}
sim: {T_r: 0.1, tracking: controller, duration: 300.0}
traffic: {demand: 1200, penetration: 0.2, warmup: 60.0, v_des: 30.0}
outputs: {plans: false, trajectories: controlled}
