<?xml version="1.0" encoding="UTF-8"?>
<!-- The one edge of the free-space network, far from the origin (see open.nod.xml). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="far" from="a" to="b" priority="1" numLanes="1" width="4.00" speed="30.00"/>
</edges>
