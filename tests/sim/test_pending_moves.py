"""libsumo holds a ``moveToXY`` until the next step, in a table that its ``close()`` keeps: a
simulation closed with moves pending crashes the next one in the process where a moved vehicle's
id comes back (SUMO 1.28). The session applies them before it closes its own simulation, and
warns when it lets go of a user's with moves pending."""

from __future__ import annotations

import subprocess
import sys
import textwrap

import libsumo
import pytest

from sumo_cfs.scenarios.networks import bundled_net
from sumo_cfs.sim.sumo.options import SumoOptions, build_command
from sumo_cfs.sim.sumo.session import SumoSession

_TWICE = textwrap.dedent("""
    import libsumo
    from sumo_cfs.scenarios.networks import bundled_net
    from sumo_cfs.sim.sumo.options import SumoOptions, build_command
    from sumo_cfs.sim.sumo.session import SumoSession

    opts = SumoOptions(net_file=bundled_net("highway"), step_length=0.1, seed=42)
    session = SumoSession.start(opts)
    session.define_controlled_type()
    session.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 10.0)
    session.step()
    session.move("ego", 1.0, 0.0, 0.0)  # pending at the close
    session.close()
    libsumo.start(build_command(opts))  # the next simulation, without "ego"
    libsumo.simulationStep()  # a move left in libsumo's table is handled here: SUMO warns
    libsumo.close()
    print("two runs")
""")


def test_an_own_simulation_closed_with_moves_pending_does_not_crash_the_next() -> None:
    res = subprocess.run([sys.executable, "-c", _TWICE], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 0 and res.stdout.strip() == "two runs", (res.returncode, res.stderr)
    # where the vehicle's id came back, SUMO would have followed the old pointer instead
    assert "though being controlled by TraCI" not in res.stderr, res.stderr


def test_letting_go_of_a_users_simulation_with_moves_pending_warns() -> None:
    opts = SumoOptions(net_file=bundled_net("highway"), step_length=0.1, seed=42)
    libsumo.start(build_command(opts))
    try:
        session = SumoSession.attach(libsumo)
        session.define_controlled_type()
        session.add_controlled("ego", ["highway"], 0.0, 0.0, 0.0, 10.0)
        with pytest.warns(UserWarning, match="make one before libsumo.close"):
            session.close()
        libsumo.simulationStep()  # what the warning asks for: the next start is safe
        quiet = SumoSession.attach(libsumo)
        quiet.close()  # nothing pending: no warning (pytest's filter would not fail on one)
    finally:
        libsumo.close()
