name: interchange
description: 'netconvert from plain XML (interchange.*.xml here): a 3-lane motorway with an on-ramp whose
  lane is the auxiliary lane of a 500 m weaving section to an off-ramp, then a fork into a 2-lane through
  road and a 2-lane connector that merges with a second 2-lane motorway into 3 lanes; cars and 15 % 12
  m trucks between the fringes (randomTrips, fringe factor 1000).'
source: generated with SUMO's netconvert and randomTrips.py (no third-party data)
license: generated; no third-party data
cut: none
net:
- net.net.xml.gz
routes:
- demand.rou.xml.gz
cav_from: car
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus interchange
