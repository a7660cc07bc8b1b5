<?xml version="1.0" encoding="UTF-8"?>
<!-- Straight three-lane highway of the CFS-DMPC paper (Zhou & Liu, ICRA 2021), Fig. 5 left.
     The x axis is the centre line of the middle lane ("Lane 1"); traffic runs in +x.
     The road starts at x = -100 (not 0) so that a vehicle whose centre is at x = 0 (front bumper
     at x = 1.9) lies well inside the lane; it ends at x = 3000. -->
<nodes xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/nodes_file.xsd">
    <node id="start" x="-100.00" y="0.00" type="dead_end"/>
    <node id="end" x="3000.00" y="0.00" type="dead_end"/>
</nodes>
