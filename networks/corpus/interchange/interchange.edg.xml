<edges>
    <edge id="main_in" from="in" to="weave_start" numLanes="3" speed="33.33" priority="3"/>
    <edge id="ramp" from="ramp_in" to="weave_start" numLanes="1" speed="22.22" priority="1"/>
    <edge id="weave" from="weave_start" to="weave_end" numLanes="4" speed="33.33" priority="3"/>
    <edge id="exit" from="weave_end" to="ramp_out" numLanes="1" speed="22.22" priority="1"/>
    <edge id="main_mid" from="weave_end" to="fork" numLanes="3" speed="33.33" priority="3"/>
    <edge id="main_east" from="fork" to="east" numLanes="2" speed="33.33" priority="3"/>
    <edge id="connector" from="fork" to="b_merge" numLanes="2" speed="22.22" priority="2"/>
    <edge id="b_main" from="b_in" to="b_merge" numLanes="2" speed="33.33" priority="3"/>
    <edge id="b_out" from="b_merge" to="b_out" numLanes="3" speed="33.33" priority="3"/>
</edges>
