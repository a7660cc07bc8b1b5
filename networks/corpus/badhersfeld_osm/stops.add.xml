<?xml version='1.0' encoding='UTF-8'?>
<additional xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/additional_file.xsd">
  <busStop id="-4256032973" name="Bad Hersfeld, Bahnhof" lane="-124416801#0_0" startPos="13.34" endPos="28.34" friendlyPos="true" lines="470 X33 380" />
  <busStop id="-4256032973@1737352" name="Bad Hersfeld, Bahnhof" lane="-124416801#0_0" startPos="13.34" endPos="28.34" friendlyPos="true" lines="470 X33 380" />
  <busStop id="-6205383609" name="Bad Hersfeld Bahnhof" lane="-124416801#0_0" startPos="28.44" endPos="43.44" friendlyPos="true" lines="360" />
  <busStop id="-6205383609@1738629" name="Bad Hersfeld Bahnhof" lane="-124416801#0_0" startPos="28.44" endPos="43.44" friendlyPos="true" lines="360" />
  <busStop id="2338372142" name="Breitenstraße" lane="124416778#0_0" startPos="11.24" endPos="26.24" friendlyPos="true" lines="X33">
    <access lane="-159980917_0" pos="0.00" length="56.48" friendlyPos="1" />
    <access lane="-720137340_0" pos="0.00" length="45.02" friendlyPos="1" />
    <access lane="104667478_0" pos="0.00" length="13.00" friendlyPos="1" />
    <access lane="159980917_0" pos="8.67" length="51.72" friendlyPos="1" />
    <access lane="720137340_0" pos="5.65" length="42.87" friendlyPos="1" />
  </busStop>
  <busStop id="253161832" name="Am Peterstor" lane="102344318_0" startPos="36.62" endPos="51.62" friendlyPos="true" lines="330 360 470 300 340 345">
    <access lane="-140124289#0_0" pos="81.07" length="97.83" friendlyPos="1" />
    <access lane="-140124291#2_0" pos="41.47" length="12.90" friendlyPos="1" />
    <access lane="-749371617_0" pos="0.00" length="102.41" friendlyPos="1" />
    <access lane="140124289#0_0" pos="0.00" length="96.87" friendlyPos="1" />
    <access lane="140124291#2_0" pos="62.95" length="6.90" friendlyPos="1" />
  </busStop>
  <busStop id="259997083" name="Am Peterstor" lane="102344315_0" startPos="33.13" endPos="48.13" friendlyPos="true" lines="470 360 300 340 345 330">
    <access lane="-140124289#0_0" pos="81.07" length="88.15" friendlyPos="1" />
    <access lane="-140124291#2_0" pos="32.83" length="26.85" friendlyPos="1" />
    <access lane="-683880889_0" pos="0.00" length="111.62" friendlyPos="1" />
    <access lane="140124289#0_0" pos="0.00" length="86.18" friendlyPos="1" />
    <access lane="140124291#2_0" pos="71.56" length="20.85" friendlyPos="1" />
  </busStop>
  <busStop id="4256032974" name="Breitenstraße" lane="124416778#0_0" startPos="6.11" endPos="21.11" friendlyPos="true" lines="360 380 340">
    <access lane="-159980917_0" pos="0.00" length="41.73" friendlyPos="1" />
    <access lane="-720137340_0" pos="0.00" length="30.02" friendlyPos="1" />
    <access lane="104667478_0" pos="0.00" length="28.02" friendlyPos="1" />
    <access lane="159980917_0" pos="8.67" length="38.45" friendlyPos="1" />
    <access lane="720137340_0" pos="5.65" length="29.72" friendlyPos="1" />
  </busStop>
  <busStop id="4256032976" name="Bad Hersfeld, Hainstraße" lane="101371626#3_0" startPos="13.73" endPos="28.73" friendlyPos="true" lines="X33">
    <access lane="-158179941#0_0" pos="0.00" length="26.17" friendlyPos="1" />
    <access lane="-443014117#6_0" pos="22.54" length="10.71" friendlyPos="1" />
    <access lane="158179941#0_0" pos="47.27" length="21.74" friendlyPos="1" />
    <access lane="197638009#3_0" pos="22.88" length="14.38" friendlyPos="1" />
    <access lane="443014117#6_0" pos="5.68" length="13.71" friendlyPos="1" />
  </busStop>
  <trainStop id="4267243042" name="Bad Hersfeld" lane="245858162_0" startPos="87.83" endPos="287.83" friendlyPos="true" lines="RE5 RB5 ICE 50">
    <access lane="126992242#2_0" pos="6.06" length="17.21" friendlyPos="1" />
    <access lane="126994906#1_0" pos="1.46" length="14.71" friendlyPos="1" />
    <access lane="489831134#0_0" pos="1.21" length="13.69" friendlyPos="1" />
    <access lane="489831134#1_0" pos="1.33" length="5.01" friendlyPos="1" />
    <access lane="489831135_0" pos="0.00" length="11.65" friendlyPos="1" />
  </trainStop>
  <busStop id="4425634911" name="Breitenstraße" lane="124416778#1_0" startPos="51.02" endPos="66.02" friendlyPos="true" lines="330 470 340 349 345">
    <access lane="104667478_0" pos="0.00" length="96.74" friendlyPos="1" />
    <access lane="369898238#0_0" pos="0.00" length="23.39" friendlyPos="1" />
    <access lane="369898238#1_0" pos="0.00" length="30.05" friendlyPos="1" />
    <access lane="65547471#5_0" pos="57.35" length="26.01" friendlyPos="1" />
    <access lane="65547471#6_0" pos="0.00" length="27.00" friendlyPos="1" />
  </busStop>
  <trainStop id="603236408" name="Bad Hersfeld" lane="245858167_0" startPos="0.00" endPos="200.00" friendlyPos="true" lines="RB5 ICE 50">
    <access lane="126994906#1_0" pos="1.46" length="13.88" friendlyPos="1" />
    <access lane="313932367#1_0" pos="4.70" length="9.31" friendlyPos="1" />
    <access lane="489831134#0_0" pos="0.00" length="4.25" friendlyPos="1" />
    <access lane="489831134#1_0" pos="0.00" length="12.65" friendlyPos="1" />
    <access lane="489831135_0" pos="0.00" length="10.70" friendlyPos="1" />
  </trainStop>
  <busStop id="6137947254" name="Breitenstraße" lane="159980918#0_0" startPos="0.00" endPos="12.15" friendlyPos="true" lines="360 470 380">
    <access lane="-159980917_0" pos="8.67" length="37.68" friendlyPos="1" />
    <access lane="128897284#1_0" pos="120.36" length="29.27" friendlyPos="1" />
    <access lane="140124288#0_0" pos="29.71" length="37.21" friendlyPos="1" />
    <access lane="197638009#0_0" pos="0.00" length="28.58" friendlyPos="1" />
    <access lane="900963648#1_0" pos="0.00" length="27.67" friendlyPos="1" />
  </busStop>
  <busStop id="6189585489" name="Bad Hersfeld Bahnhof" lane="325187141#1_0" startPos="26.09" endPos="41.09" friendlyPos="true" lines="330 300 340 349 345">
    <access lane="385107326#0_0" pos="6.05" length="11.50" friendlyPos="1" />
    <access lane="489831140#0_0" pos="0.20" length="12.73" friendlyPos="1" />
    <access lane="489831140#1_0" pos="0.00" length="13.98" friendlyPos="1" />
    <access lane="529932802_0" pos="0.83" length="16.39" friendlyPos="1" />
    <access lane="529932803_0" pos="0.74" length="11.46" friendlyPos="1" />
  </busStop>
</additional>