"""Networks this project did not design, built once per session with SUMO's own tools
(:mod:`nets`)."""

from __future__ import annotations

from pathlib import Path

import pytest

from . import nets


@pytest.fixture(scope="session")
def foreign_nets(tmp_path_factory) -> dict[str, Path]:
    """netgenerate's 3x3 grid (100 m, 2 lanes, default 3.2 m lanes), the same with traffic
    lights, a random network, and the netconvert motorway with an on-ramp and a lane drop."""
    out = tmp_path_factory.mktemp("foreign_nets")
    return {"grid": nets.grid(out), "grid_tls": nets.grid(out, tls=True),
            "rand": nets.random_net(out, seed=1), "motorway": nets.motorway(out)}
