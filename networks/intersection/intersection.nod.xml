<?xml version="1.0" encoding="UTF-8"?>
<!-- Four-way intersection of the CFS-DMPC paper (Zhou & Liu, ICRA 2021), Fig. 5 right.
     Junction centre at (0, 25); the y axis is the road centre line of the north-south road and
     y = 25 that of the east-west road. Each arm reaches 200 m from the centre.
     The centre is an all-way stop (the paper's "four-way-stop intersection"); this only governs
     SUMO's own vehicles, the planner-controlled ones are placed with moveToXY. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="C" x="0.00" y="25.00" type="allway_stop"/>
    <node id="N" x="0.00" y="225.00" type="dead_end"/>
    <node id="S" x="0.00" y="-175.00" type="dead_end"/>
    <node id="E" x="200.00" y="25.00" type="dead_end"/>
    <node id="W" x="-200.00" y="25.00" type="dead_end"/>
</nodes>
