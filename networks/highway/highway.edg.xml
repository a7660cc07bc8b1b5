<?xml version="1.0" encoding="UTF-8"?>
<!-- One edge for the whole road so that every route is the single edge "highway".
     spreadType="center": the edge line (y = 0) is the road centre, so the lane centres are
     y = -4 (highway_0, SUMO index 0 = rightmost), y = 0 (highway_1), y = +4 (highway_2).
     speed = 60 m/s so that the paper's 50 m/s overtaking vehicle is never capped by SUMO. -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="highway" from="start" to="end" priority="1" numLanes="3" width="4.00" speed="60.00" spreadType="center"/>
</edges>
