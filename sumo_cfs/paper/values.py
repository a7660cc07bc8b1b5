"""The numbers the paper reports in Tables I-III (Zhou & Liu, ICRA 2021), keyed by the number of
vehicles N, for the "paper" columns of the reproduced tables. Times in seconds, costs as printed.
"""

from __future__ import annotations

#: Table I: computation time [s]. Centralized: average and maximum per replanning; distributed:
#: average per vehicle, average total (sum over vehicles) and maximum total.
TABLE_I = {
    2: {"centr_avg": 0.1853, "centr_max": 0.2293, "distr_each": 0.0048, "distr_total": 0.0096,
        "distr_total_max": 0.0124},
    3: {"centr_avg": 0.4313, "centr_max": 0.4726, "distr_each": 0.0091, "distr_total": 0.0272,
        "distr_total_max": 0.0381},
    4: {"centr_avg": 0.7768, "centr_max": 1.1257, "distr_each": 0.0129, "distr_total": 0.0514,
        "distr_total_max": 0.0700},
    5: {"centr_avg": 1.2780, "centr_max": 1.7829, "distr_each": 0.0183, "distr_total": 0.0913,
        "distr_total_max": 0.1667},
}

#: Table II: total cost. w/ = with tracking errors (controller, T_r = 0.02 s, T_s = 0.1 s, 100 T_r),
#: w/o = ideal tracking (T_r = T_s = 0.1 s, 30 T_r); the third block is the distributed planner at
#: T_r = T_s = 0.02 s for 60 T_r, and the ratio is w/ over w/o.
TABLE_II = {
    2: {"w_centr": -19.41, "w_distr": -16.32, "wo_centr": -18.25, "wo_distr": -9.13,
        "fine_w": -11.22, "fine_wo": -18.12, "fine_ratio": 0.6193},
    3: {"w_centr": -34.99, "w_distr": -28.21, "wo_centr": -30.35, "wo_distr": -15.17,
        "fine_w": -25.82, "fine_wo": -37.98, "fine_ratio": 0.6799},
    4: {"w_centr": -55.44, "w_distr": -43.06, "wo_centr": -44.71, "wo_distr": -22.34,
        "fine_w": -49.30, "fine_wo": -67.92, "fine_ratio": 0.7258},
    5: {"w_centr": -81.49, "w_distr": -61.23, "wo_centr": -61.56, "wo_distr": -30.75,
        "fine_w": -83.80, "fine_wo": -110.10, "fine_ratio": 0.7612},
}

#: Table III: RVO vs CFS-DMPC on the unstructured road: average trajectory length per vehicle
#: [m], time until all reach their goals [s], average computation time per vehicle and step [s].
TABLE_III = {
    2: {"length_rvo": 42.57, "length_mpc": 41.61, "duration_rvo": 5.5, "duration_mpc": 5.3,
        "time_rvo": 0.0015, "time_mpc": 0.0022},
    4: {"length_rvo": 44.85, "length_mpc": 48.63, "duration_rvo": 8.2, "duration_mpc": 6.4,
        "time_rvo": 0.0022, "time_mpc": 0.0052},
    6: {"length_rvo": 43.97, "length_mpc": 45.85, "duration_rvo": 7.2, "duration_mpc": 5.7,
        "time_rvo": 0.0027, "time_mpc": 0.0083},
}
