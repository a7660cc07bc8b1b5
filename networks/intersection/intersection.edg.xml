<?xml version="1.0" encoding="UTF-8"?>
<!-- One 4 m lane per direction and arm: "X2C" approaches the centre C from arm X, "C2X" leaves it.
     The two edges of an arm run along the same axis in opposite directions; with the default
     spreadType="right" each lane lies to the right of that axis, so the lane centres are
       northbound (S2C, C2N) x = +2     southbound (N2C, C2S) x = -2
       eastbound  (W2C, C2E) y = 23     westbound  (E2C, C2W) y = 27
     and the paper's start points (2, 0), (-2, 50), (-25, 23), (25, 27) lie on S2C, N2C, W2C, E2C.
     No connection file: netconvert's default connections give right, straight and left from every
     approach (U-turns are switched off on the command line with no-turnarounds). -->
<edges xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/edges_file.xsd">
    <edge id="S2C" from="S" to="C" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
    <edge id="C2N" from="C" to="N" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
    <edge id="N2C" from="N" to="C" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
    <edge id="C2S" from="C" to="S" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
    <edge id="W2C" from="W" to="C" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
    <edge id="C2E" from="C" to="E" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
    <edge id="E2C" from="E" to="C" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
    <edge id="C2W" from="C" to="W" priority="1" numLanes="1" width="4.00" speed="20.00" spreadType="right"/>
</edges>
