<?xml version="1.0" encoding="UTF-8"?>
<add>
    <tlLogic id="0" type="static" programID="own" offset="0">
        <phase duration="1" state="rrryrrrr"/>
        <phase duration="3" state="rrrrrrrr"/>
        <phase duration="39" state="GGrrrGGG"/>
        <phase duration="1" state="yyrrrGGG"/>
        <phase duration="2" state="yyrrryyy"/>
        <phase duration="1" state="rrrrryyy"/>
        <phase duration="1" state="rrrrrrrr"/>
        <phase duration="2" state="rrGrrrrr"/>
        <phase duration="7" state="rrGGrrrr"/>
        <phase duration="3" state="rryGrrrr"/>
        <phase duration="1" state="rrrGrrrr"/>
        <phase duration="16" state="rrrGGrrr"/>
        <phase duration="1" state="rrrGyrrr"/>
        <phase duration="2" state="rrryyrrr"/>
    </tlLogic>
</add>

