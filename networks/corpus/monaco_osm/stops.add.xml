<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-25T04:02:35.518508+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <type-files value="/work/venv/lib/python3.11/site-packages/sumo/data/typemap/osmNetconvert.typ.xml,/work/venv/lib/python3.11/site-packages/sumo/data/typemap/osmNetconvertUrbanDe.typ.xml,/work/venv/lib/python3.11/site-packages/sumo/data/typemap/osmNetconvertPedestrians.typ.xml,/work/venv/lib/python3.11/site-packages/sumo/data/typemap/osmNetconvertBicycle.typ.xml"/>
        <osm-files value="networks/corpus/monaco_osm/monaco.osm.xml.gz"/>
    </input>

    <output>
        <output-file value="networks/corpus/monaco_osm/net.net.xml.gz"/>
        <output.street-names value="true"/>
        <output.original-names value="true"/>
        <ptstop-output value="networks/corpus/monaco_osm/stops.add.xml"/>
        <ptline-clean-up value="true"/>
    </output>

    <projection>
        <proj.utm value="true"/>
    </projection>

    <processing>
        <geometry.remove value="true"/>
    </processing>

    <tls_building>
        <tls.discard-simple value="true"/>
        <tls.join value="true"/>
        <tls.guess-signals value="true"/>
        <tls.default-type value="actuated"/>
    </tls_building>

    <ramp_guessing>
        <ramps.guess value="true"/>
    </ramp_guessing>

    <edge_removal>
        <keep-edges.in-geo-boundary value="7.417,43.737,7.429,43.745"/>
    </edge_removal>

    <junctions>
        <junctions.join value="true"/>
    </junctions>

    <pedestrian>
        <crossings.guess value="true"/>
    </pedestrian>

    <railway>
        <railway.topology.repair value="true"/>
    </railway>

    <formats>
        <osm.bike-access value="true"/>
        <osm.sidewalks value="true"/>
    </formats>

</netconvertConfiguration>
-->

<additional xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/additional_file.xsd">
</additional>
