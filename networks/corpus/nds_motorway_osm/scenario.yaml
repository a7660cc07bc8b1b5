name: nds_motorway_osm
description: 'Braunschweig-Nord (Lower Saxony, Germany): a motorway interchange with ramps from the OSM
  main roads of the Testfeld Niedersachsen; OSM web wizard''s options; cars and 15 % 12 m trucks.'
source: OpenStreetMap extract TestfeldNDS/osm/TestfeldNDS_main_roads.osm.xml.gz of DLR-TS/sumo-scenarios
  (https://github.com/DLR-TS/sumo-scenarios), cut here (nds_motorway.osm.xml.gz)
license: ODbL 1.0 (OpenStreetMap); the repository is EPL-2.0 (its LICENSE, copied here)
cut: cut_osm + netconvert --keep-edges.in-geo-boundary, box south 52.3000 west 10.4950 north 52.3200 east
  10.5350
net:
- net.net.xml.gz
routes:
- demand.rou.xml.gz
additional:
- stops.add.xml
cav_from: car
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus nds_motorway_osm
