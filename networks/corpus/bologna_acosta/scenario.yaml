name: bologna_acosta
description: 'Bologna (Italy), the Andrea Costa area: signalised urban streets with bus lanes; its own
  demand (cars, bikes as vClass ignoring, buses with stops).'
source: DLR-TS/sumo-scenarios (https://github.com/DLR-TS/sumo-scenarios), folder bologna/acosta (net acosta_buslanes.net.xml,
  routes acosta.rou.xml and acosta_busses.rou.xml, additional acosta_vtypes/bus_stops/tls.add.xml)
license: EPL-2.0 (the repository's LICENSE, copied here)
cut: the vehicles departing in [0, 300) s of both route files, unchanged; the net as shipped (gzipped)
net:
- net.net.xml.gz
routes:
- demand0.rou.xml.gz
- demand1.rou.xml.gz
additional:
- acosta_vtypes.add.xml
- acosta_bus_stops.add.xml
- acosta_tls.add.xml
cav_from: private
cav_model: passenger1
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus bologna_acosta
