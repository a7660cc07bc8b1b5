<nodes>
    <node id="in" x="0" y="0"/>
    <node id="ramp_in" x="200" y="-150"/>
    <node id="weave_start" x="700" y="0"/>
    <node id="weave_end" x="1200" y="0"/>
    <node id="ramp_out" x="1500" y="-150"/>
    <node id="fork" x="2000" y="0"/>
    <node id="east" x="3000" y="0"/>
    <node id="b_in" x="3300" y="-300"/>
    <node id="b_merge" x="2800" y="-800"/>
    <node id="b_out" x="2300" y="-1400"/>
</nodes>
