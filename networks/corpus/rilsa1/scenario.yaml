name: rilsa1
description: 'SUMO''s real-world junction example RiLSA 1: a four-arm signalised junction, from the German
  signal guideline RiLSA''s worked examples; its own flows (cars PKW, 15 m trucks LKW) and signal program.'
source: SUMO's tools, sumolib/scenario/scenarios/RealWorld/RiLSA_example1 (rilsa1.net.xml, rilsa1_tls.add.xml,
  vtypes.add.xml, the flows makeRoutes.py writes)
license: EPL-2.0 OR GPL-2.0-or-later (Eclipse SUMO; see https://www.eclipse.org/legal/epl-2.0/)
cut: the flows expanded into the trips SUMO departs (equally spaced over each flow's hour), those departing
  in [0, 300) s
net:
- net.net.xml.gz
routes:
- demand.rou.xml.gz
additional:
- vtypes.add.xml
- rilsa1_tls.add.xml
cav_from: PKW
built_with: python -m sumo_cfs.scenarios.corpus_build SRC networks/corpus rilsa1
