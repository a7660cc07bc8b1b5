name: grid_priority_trucks
description: netgenerate --grid with SUMO's defaults (5 x 5 priority junctions, 100 m, one lane); cars
  and 20 % 12 m trucks from randomTrips.
source: generated with SUMO's netgenerate and randomTrips.py (no third-party data)
license: generated; no third-party data
cut: none
net:
- net.net.xml.gz
routes:
- demand.rou.xml.gz
cav_from: car
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus grid_priority_trucks
