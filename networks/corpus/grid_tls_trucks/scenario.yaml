name: grid_tls_trucks
description: netgenerate --grid with SUMO's defaults (5 x 5 junctions, 100 m, one lane) and traffic lights
  at every junction (--default-junction-type traffic_light); cars and 20 % 12 m trucks from randomTrips.
source: generated with SUMO's netgenerate and randomTrips.py (no third-party data)
license: generated; no third-party data
cut: none
net:
- net.net.xml.gz
routes:
- demand.rou.xml.gz
cav_from: car
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus grid_tls_trucks
