name: badhersfeld_osm
description: 'Bad Hersfeld (Hesse, Germany), the town centre: OSM import with the OSM web wizard''s options
  (signals, roundabouts, sidewalks, cycle ways); multimodal randomTrips demand.'
source: OpenStreetMap extract BadHersfeld/osm/osm_bbox.osm.xml.gz of DLR-TS/sumo-scenarios (https://github.com/DLR-TS/sumo-scenarios),
  cut here (badhersfeld.osm.xml.gz)
license: ODbL 1.0 (OpenStreetMap); the repository is EPL-2.0 (its LICENSE, copied here)
cut: cut_osm + netconvert --keep-edges.in-geo-boundary, box south 50.8640 west 9.6980 north 50.8740 east
  9.7220
net:
- net.net.xml.gz
routes:
- demand.rou.xml.gz
additional:
- stops.add.xml
cav_from: car
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus badhersfeld_osm
