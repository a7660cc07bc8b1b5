<?xml version="1.0" encoding="UTF-8"?>
<!-- Cars on every approach and automated vehicles (vType av, which crossing.yaml selects) from
     the south, going north; flows sorted by begin, as SUMO reads them. -->
<routes>
    <vType id="car" length="4.5" width="1.8" maxSpeed="13.89"/>
    <vType id="av" length="4.5" width="1.8" maxSpeed="13.89"/>
    <flow id="ns" type="car" begin="0" end="60" period="9" from="N2C" to="C2S" departSpeed="max"/>
    <flow id="av" type="av" begin="1" end="60" period="6" from="S2C" to="C2N" departSpeed="max"/>
    <flow id="we" type="car" begin="2" end="60" period="7" from="W2C" to="C2E" departSpeed="max"/>
    <flow id="ew" type="car" begin="4" end="60" period="8" from="E2C" to="C2W" departSpeed="max"/>
</routes>
