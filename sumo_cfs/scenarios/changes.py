"""Where the network lets a vehicle change lanes: a lane's ``changeLeft`` and ``changeRight``
attributes, the vClasses that may change from it to its left or right neighbour (all where the
attribute is absent; ``all`` and class names as in SUMO's permissions). sumolib does not read them,
so :func:`attach` reads them from the network file once, beside sumolib's network."""

from __future__ import annotations

import gzip
import io
import weakref
import xml.etree.ElementTree as ET
from pathlib import Path

from sumolib.net.lane import SUMO_VEHICLE_CLASSES

# sumolib lane -> (classes that may change left, classes that may change right); None: all
_RULES: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def _classes(text: str | None) -> frozenset[str] | None:
    if text is None:
        return None
    names = set(text.split())
    return frozenset(SUMO_VEHICLE_CLASSES) if "all" in names else frozenset(names)


def attach(net, net_file: Path) -> None:
    """Record the lane-change restrictions of ``net_file``'s lanes on the sumolib ``net``."""
    opener = gzip.open if str(net_file).endswith(".gz") else open
    with opener(net_file, "rb") as f:
        data = f.read()
    if b"changeLeft" not in data and b"changeRight" not in data:  # most networks: nothing to read
        return
    lanes = {ln.getID(): ln for e in net.getEdges(withInternal=True) for ln in e.getLanes()}
    for _, el in ET.iterparse(io.BytesIO(data)):
        if el.tag == "lane" and el.get("id") in lanes and (
                "changeLeft" in el.attrib or "changeRight" in el.attrib):
            _RULES[lanes[el.get("id")]] = (_classes(el.get("changeLeft")),
                                           _classes(el.get("changeRight")))
        elif el.tag == "edge":
            el.clear()


def may_change(lane, left: bool, vclass: str | None) -> bool:
    """Whether a ``vclass`` vehicle may change from the sumolib ``lane`` to its left (else
    right) neighbour."""
    rule = _RULES.get(lane, (None, None))[0 if left else 1]
    return rule is None or vclass is None or vclass in rule
