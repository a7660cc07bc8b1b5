"""Long stops told apart from waits at a red light (``sim/stops.py``), on real SUMO: a netgenerate
grid with traffic lights, three cars queued at a light held red for 60 s (they arrive at about
15 s), and a car stopped on a free road with one queued behind it."""

import subprocess

from sumo_cfs.sim.options import SumoOptions
from sumo_cfs.sim.session import SumoSession
from sumo_cfs.sim.stops import StopMeter


def test_waits_at_red_and_in_its_queue_are_not_stops(tmp_path):
    net = tmp_path / "grid.net.xml"
    subprocess.run(["netgenerate", "--grid", "--grid.number", "3", "--grid.length", "200", "-L",
                    "1", "--default-junction-type", "traffic_light", "-o", str(net)],
                   check=True, capture_output=True)
    with SumoSession.start(SumoOptions(net_file=net, step_length=0.1, seed=0)) as sumo:
        api = sumo.api
        api.route.add("r", ["A1B1", "B1C1"])
        api.route.add("free", ["A0B0", "B0C0"])
        for k, vid in enumerate(("q0", "q1", "q2")):
            api.vehicle.add(vid, "r", depart=str(2 * k), departSpeed="5")
        api.vehicle.add("s", "free", depart="0", departSpeed="5")
        api.vehicle.add("behind", "free", depart="3", departSpeed="5")
        links = len(api.trafficlight.getControlledLinks("B1"))
        meter = StopMeter(api)
        ids = ["q0", "q1", "q2", "s", "behind"]
        for k in range(800):
            t = 0.1 * (k + 1)
            if k == 0:
                api.trafficlight.setRedYellowGreenState("B1", "r" * links)  # red until 60 s
            if k == 600:
                api.trafficlight.setRedYellowGreenState("B1", "G" * links)
            if k == 60:
                api.vehicle.setSpeed("s", 0.0)  # stands on its free road for the rest
            sumo.step()
            present = [v for v in ids if v in api.vehicle.getIDList()]
            meter.update(t, present, [api.vehicle.getSpeed(v) for v in present])
    assert meter.stopped_signal == {"q0", "q1", "q2"}  # waited > 30 s at the red light / behind
    assert meter.stopped == {"s", "behind"}  # 74 s without a light
    assert meter.values() == {"stopped_30s": 2, "stopped_30s_signal": 3}
