name: wildau
description: 'Wildau (Brandenburg, Germany): an OSM-based town network; its randomTrips passenger demand.'
source: DLR-TS/sumo-scenarios (https://github.com/DLR-TS/sumo-scenarios), folder Wildau (net.net.xml.gz,
  randomTrips/osm.passenger.rou.xml)
license: EPL-2.0 (the repository's LICENSE, copied here); map data from OpenStreetMap (ODbL 1.0)
cut: the vehicles departing in [54000, 54300) s, departures shifted by -54000 s (a run starts at 0)
net:
- net.net.xml.gz
routes:
- demand0.rou.xml.gz
cav_from: veh_passenger
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus wildau
