<?xml version="1.0" encoding="UTF-8"?>
<!-- A signalised four-way crossing for the own-TraCI-loop example: junction C with a
     traffic light, arms 150 m long. Built with:
     netconvert -n crossing.nod.xml -e crossing.edg.xml --no-turnarounds true -o crossing.net.xml -->
<nodes>
    <node id="C" x="0" y="0" type="traffic_light"/>
    <node id="N" x="0" y="150" type="dead_end"/>
    <node id="S" x="0" y="-150" type="dead_end"/>
    <node id="E" x="150" y="0" type="dead_end"/>
    <node id="W" x="-150" y="0" type="dead_end"/>
</nodes>
