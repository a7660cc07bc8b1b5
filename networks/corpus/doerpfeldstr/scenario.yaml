name: doerpfeldstr
description: 'Berlin-Adlershof, Doerpfeldstrasse (Germany): OSM network with tram, cycle ways and sidewalks;
  its routeSampler car and bicycle demand from counts.'
source: DLR-TS/sumo-scenarios (https://github.com/DLR-TS/sumo-scenarios), folder Doerpfeldstr (net.net.xml.gz,
  samplertrips.rou.xml, samplertrips_bike.rou.xml, vtypes.add.xml)
license: EPL-2.0 (the repository's LICENSE, copied here); map data from OpenStreetMap (ODbL 1.0)
cut: the vehicles departing in [50300, 50600) s (the scenario's begin and 300 s), shifted by -50300 s
net:
- net.net.xml.gz
routes:
- demand0.rou.xml.gz
- demand1.rou.xml.gz
additional:
- vtypes.add.xml
cav_from: DEFAULT_VEHTYPE
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus doerpfeldstr
