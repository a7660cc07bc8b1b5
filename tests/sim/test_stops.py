"""Long stops told apart from waits at a red light (``sim/stops.py``), on real SUMO: a netgenerate
grid with traffic lights, three cars queued at a light held red for 60 s (they arrive at about
15 s), and a car stopped on a free road with one queued behind it."""

import subprocess

import numpy as np

from sumo_cfs.results.traffic import STUCK_SPEED
from sumo_cfs.scenarios.networks import sumo_binary
from sumo_cfs.sim.stops import StopMeter
from sumo_cfs.sim.sumo.options import SumoOptions
from sumo_cfs.sim.sumo.session import SumoSession


def test_waits_at_red_and_in_its_queue_are_not_stops(tmp_path):
    net = tmp_path / "grid.net.xml"
    subprocess.run([sumo_binary("netgenerate"), "--grid", "--grid.number", "3", "--grid.length", "200", "-L",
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
        meter = StopMeter(sumo)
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


def _update_one_by_one(meter: StopMeter, t, ids, speeds) -> None:
    """The per-vehicle update the one-pass :meth:`StopMeter.update` replaced (the reference): each
    vehicle in turn, a fast one out of both stretches, a slow one through :meth:`StopMeter.note_slow`."""
    memo: dict[str, bool] = {}
    present = set(ids)
    for vid, v in zip(ids, speeds, strict=True):
        if v >= STUCK_SPEED:
            meter._since.pop(vid, None)
            meter._slow_since.pop(vid, None)
        else:
            meter.note_slow(vid, t, memo)
    for d in (meter._since, meter._slow_since):
        for vid in [v for v in d if v not in present]:
            del d[vid]


class _Signals:
    """The session's two answers the meter asks for: the vehicles named ``r*`` stand at a red
    line, nobody leads."""

    def next_tls(self, vid):
        return [("B1", 0, 2.0, "r")] if vid.startswith("r") else []

    def leader(self, vid, dist):
        return None


def test_update_equals_the_one_by_one_reference():
    """Random fleets that come and go, stop, wait at a red line and move again: the same stop
    stretches (their insertion order too) and the same stopped vehicles as the reference."""
    rng = np.random.default_rng(9)
    new, ref = StopMeter(_Signals()), StopMeter(_Signals())
    names = [f"{'r' if k % 3 == 0 else 'c'}{k}" for k in range(40)]
    for k in range(900):
        t = 0.1 * (k + 1)
        # the first ten always there and standing for 40 s at a time, the others come and go
        ids = [v for i, v in enumerate(names) if i < 10 or rng.random() < 0.9]
        stand = np.array([names.index(v) < 10 and k % 800 < 400 for v in ids])
        speeds = np.where(stand | (rng.random(len(ids)) < 0.5), 0.0, rng.uniform(0.0, 10.0, len(ids)))
        new.update(t, ids, speeds)
        _update_one_by_one(ref, t, ids, speeds.tolist())
        assert list(new._since.items()) == list(ref._since.items())
        assert list(new._slow_since.items()) == list(ref._slow_since.items())
    assert new.stopped == ref.stopped and new.stopped_signal == ref.stopped_signal
    assert new.stopped and new.stopped_signal  # both kinds exercised
