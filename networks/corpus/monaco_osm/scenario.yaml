name: monaco_osm
description: 'Monaco, Monte Carlo: OSM import with the OSM web wizard''s options (sidewalks, bike access,
  actuated signals, roundabouts, tunnels, bus stops); multimodal randomTrips demand (cars, 15 % 12 m trucks,
  buses, bicycles, pedestrians).'
source: OpenStreetMap extract tools/data/network.osm of lcodeca/MoSTScenario (https://github.com/lcodeca/MoSTScenario),
  cut here to the box given below (monaco.osm.xml.gz)
license: ODbL 1.0 (OpenStreetMap); the MoST repository is GPL-3.0 (its LICENSE.md, copied here)
cut: cut_osm + netconvert --keep-edges.in-geo-boundary, box south 43.7370 west 7.4170 north 43.7450 east
  7.4290
net:
- net.net.xml.gz
routes:
- demand.rou.xml.gz
additional:
- stops.add.xml
cav_from: car
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus monaco_osm
