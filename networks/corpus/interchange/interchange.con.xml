<connections>
    <connection from="main_in" to="weave" fromLane="0" toLane="1"/>
    <connection from="main_in" to="weave" fromLane="1" toLane="2"/>
    <connection from="main_in" to="weave" fromLane="2" toLane="3"/>
    <connection from="ramp" to="weave" fromLane="0" toLane="0"/>
    <connection from="weave" to="exit" fromLane="0" toLane="0"/>
    <connection from="weave" to="exit" fromLane="1" toLane="0"/>
    <connection from="weave" to="main_mid" fromLane="1" toLane="0"/>
    <connection from="weave" to="main_mid" fromLane="2" toLane="1"/>
    <connection from="weave" to="main_mid" fromLane="3" toLane="2"/>
    <connection from="main_mid" to="connector" fromLane="0" toLane="0"/>
    <connection from="main_mid" to="connector" fromLane="1" toLane="1"/>
    <connection from="main_mid" to="main_east" fromLane="1" toLane="0"/>
    <connection from="main_mid" to="main_east" fromLane="2" toLane="1"/>
</connections>
