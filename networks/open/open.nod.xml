<?xml version="1.0" encoding="UTF-8"?>
<!-- Free space for the paper's unstructured-road scenario: no road within 400 m of the origin.
     SUMO needs a network, so a single short edge lies far away; controlled vehicles move off-road
     with moveToXY(keepRoute=2), where SUMO only mirrors them (it checks no collisions off the
     road, so the project's own footprint check is the only one). -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="a" x="-500.00" y="-500.00" type="dead_end"/>
    <node id="b" x="-400.00" y="-500.00" type="dead_end"/>
</nodes>
