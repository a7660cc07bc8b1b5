name: bologna_pasubio
description: 'Bologna (Italy), the Pasubio area: signalised urban streets with bus lanes; its own demand.'
source: DLR-TS/sumo-scenarios (https://github.com/DLR-TS/sumo-scenarios), folder bologna/pasubio (net
  pasubio_buslanes.net.xml, routes pasubio.rou.xml and pasubio_busses.rou.xml, additional pasubio_vtypes/bus_stops/tls.add.xml)
license: EPL-2.0 (the repository's LICENSE, copied here)
cut: the vehicles departing in [0, 300) s of both route files, unchanged; the net as shipped (gzipped)
net:
- net.net.xml.gz
routes:
- demand0.rou.xml.gz
- demand1.rou.xml.gz
additional:
- pasubio_vtypes.add.xml
- pasubio_bus_stops.add.xml
- pasubio_tls.add.xml
cav_from: private
cav_model: passenger1
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus bologna_pasubio
