<?xml version="1.0" encoding="UTF-8"?>
<add>
    <tlLogic id="0" type="static" programID="own" offset="0">
        <phase duration="5" state="rrrrrorrrrrr"/>
        <phase duration="28" state="rrrrrorrrGGG"/>
        <phase duration="3" state="rrrGGorrryyy"/>
        <phase duration="2" state="rrrGGorrrrrr"/>
        <phase duration="2" state="rrrGGGrrrrrr"/>
        <phase duration="2" state="rrrGGGrrrrrr"/>
        <phase duration="9" state="rrrGGGrrrrrr"/>
        <phase duration="3" state="rrryyorrrrrr"/>
        <phase duration="3" state="rrrrrorrrrrr"/>
        <phase duration="4" state="rrrrrorrrrrr"/>
        <phase duration="22" state="GGgrroGGgrrr"/>
        <phase duration="3" state="yyyrroyyyrrr"/>
        <phase duration="1" state="rrrrrorrrrrr"/>
    </tlLogic>
</add>

